//! The checker that tests call: combinatorial validity, orientation and the
//! (perturbed) Delaunay property, all decided exactly.

use super::insert::in_conflict;
use super::tds::infinite_position;
use super::{Delaunay, INFINITE};
use crate::geom::predicates::{orientation, Sign, StaticFilter};

/// A violated invariant of a [`Delaunay`] tetrahedralization.
///
/// # Example
/// ```
/// use ballcover::delaunay::{Delaunay, SanityError};
/// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let check: Result<(), SanityError> = Delaunay::new(&pts).unwrap().sanity_check();
/// assert!(check.is_ok());
/// let e = SanityError::UnusedVertex(7);
/// assert_eq!(e.to_string(), "vertex 7 is in no tetrahedron");
/// ```
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SanityError {
    /// A vertex index is out of range, repeated, or a tetrahedron has more
    /// than one infinite vertex.
    #[error("tetrahedron {tet} has invalid vertices {verts:?}")]
    BadVertices {
        /// The tetrahedron.
        tet: usize,
        /// Its vertices.
        verts: [u32; 4],
    },
    /// Finite tetrahedra are not exactly `0..num_finite_tets()`.
    #[error("tetrahedron {tet} is numbered on the wrong side of the finite/infinite split")]
    Numbering {
        /// The tetrahedron.
        tet: usize,
    },
    /// Neighbour links are not symmetric or do not share the face.
    #[error(
        "tetrahedron {tet}: neighbour across face {face} is not linked back across the shared face"
    )]
    Adjacency {
        /// The tetrahedron.
        tet: usize,
        /// The face (opposite this vertex position).
        face: usize,
    },
    /// A finite tetrahedron is flat or negatively oriented.
    #[error("finite tetrahedron {tet} is not positively oriented ({orientation:?})")]
    Orientation {
        /// The tetrahedron.
        tet: usize,
        /// Its exact orientation.
        orientation: Sign,
    },
    /// The finite face of an infinite tetrahedron does not face outwards.
    #[error("hull face of infinite tetrahedron {tet} does not face away from the interior")]
    Hull {
        /// The infinite tetrahedron.
        tet: usize,
    },
    /// The vertex opposite a face is inside the (perturbed) circumsphere.
    #[error("face {face} of tetrahedron {tet} is not locally Delaunay")]
    NotDelaunay {
        /// The tetrahedron.
        tet: usize,
        /// The face (opposite this vertex position).
        face: usize,
    },
    /// The Euler characteristic of the triangulated 3-sphere (with the
    /// infinite vertex) is not 0, or that of the hull surface is not 2.
    #[error("Euler characteristic of the {what} is {chi}, expected {expected}")]
    Euler {
        /// "3-sphere" or "hull surface".
        what: &'static str,
        /// The value found.
        chi: i64,
        /// The value expected.
        expected: i64,
    },
    /// An input point is not a vertex of any tetrahedron.
    #[error("vertex {0} is in no tetrahedron")]
    UnusedVertex(usize),
}

impl Delaunay {
    /// Checks every invariant: valid vertex indices and numbering,
    /// symmetric adjacency across shared faces, positive orientation of
    /// every finite tetrahedron (exact), outward hull faces, the local
    /// Delaunay property across every face (exact, with the same symbolic
    /// perturbation as the construction, so it holds on degenerate input;
    /// it implies the global property), the Euler characteristics of the
    /// 3-sphere (0) and of the hull surface (2), and that every point is a
    /// vertex. Costs a few times the construction; meant for tests.
    ///
    /// # Errors
    /// The first violated invariant found.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts: Vec<[f64; 3]> = (0..27)
    ///     .map(|i| [(i % 3) as f64, ((i / 3) % 3) as f64, (i / 9) as f64])
    ///     .collect();
    /// Delaunay::new(&pts).unwrap().sanity_check().unwrap();
    /// ```
    pub fn sanity_check(&self) -> Result<(), SanityError> {
        let n = self.points.len();
        let nt = self.tets.len();
        let filter = StaticFilter::new(&self.points);
        let mut used = vec![false; n];
        for (t, tet) in self.tets.iter().enumerate() {
            let v = &tet.v;
            let bad = || SanityError::BadVertices { tet: t, verts: *v };
            let infs = v.iter().filter(|&&x| x == INFINITE).count();
            if infs > 1 || v.iter().any(|&x| x != INFINITE && x as usize >= n) {
                return Err(bad());
            }
            for i in 0..4 {
                for j in i + 1..4 {
                    if v[i] == v[j] {
                        return Err(bad());
                    }
                }
            }
            if (infs == 0) != (t < self.n_finite) {
                return Err(SanityError::Numbering { tet: t });
            }
            for &x in v {
                if x != INFINITE {
                    used[x as usize] = true;
                }
            }
        }
        if let Some(v) = used.iter().position(|&u| !u) {
            return Err(SanityError::UnusedVertex(v));
        }
        for t in 0..nt {
            let v = self.tets[t].v;
            for i in 0..4 {
                let adj = || SanityError::Adjacency { tet: t, face: i };
                let nb = self.tets[t].n[i] as usize;
                if nb >= nt || nb == t {
                    return Err(adj());
                }
                let back: Vec<usize> = (0..4)
                    .filter(|&j| self.tets[nb].n[j] as usize == t)
                    .collect();
                if back.len() != 1 {
                    return Err(adj());
                }
                let j = back[0];
                let w = self.tets[nb].v;
                let shares = (0..4)
                    .filter(|&k| k != i)
                    .all(|k| (0..4).filter(|&m| m != j).any(|m| w[m] == v[k]));
                if !shares || w.contains(&v[i]) {
                    return Err(adj());
                }
            }
            let p = |k: usize| self.points[v[k] as usize];
            match infinite_position(&v) {
                None => {
                    let o = orientation(p(0), p(1), p(2), p(3));
                    if o != Sign::Positive {
                        return Err(SanityError::Orientation {
                            tet: t,
                            orientation: o,
                        });
                    }
                }
                Some(k) => {
                    let inner = self.tets[t].n[k] as usize;
                    let apex = (0..4)
                        .map(|m| self.tets[inner].v[m])
                        .find(|x| !v.contains(x))
                        .expect("checked above");
                    if apex == INFINITE {
                        return Err(SanityError::Hull { tet: t });
                    }
                    let mut q = [self.points[apex as usize]; 4];
                    for (m, qm) in q.iter_mut().enumerate() {
                        if m != k {
                            *qm = p(m);
                        }
                    }
                    if orientation(q[0], q[1], q[2], q[3]) != Sign::Negative {
                        return Err(SanityError::Hull { tet: t });
                    }
                }
            }
            for i in 0..4 {
                let nb = self.tets[t].n[i] as usize;
                let w = self.tets[nb].v;
                let opp = w.iter().copied().find(|x| !v.contains(x)).expect("checked");
                if opp != INFINITE && in_conflict(&filter, &self.points, None, v, opp) {
                    return Err(SanityError::NotDelaunay { tet: t, face: i });
                }
            }
        }
        // Euler characteristic of the 3-sphere: V - E + F - T = 0 with
        // F = 2T; and of the hull surface: V - E + F = 2 with E = 3F/2.
        let mut edges: Vec<u64> = Vec::with_capacity(6 * nt);
        for tet in &self.tets {
            let v = tet.v;
            for i in 0..4 {
                for j in i + 1..4 {
                    let (a, b) = (v[i].min(v[j]), v[i].max(v[j]));
                    edges.push((u64::from(a) << 32) | u64::from(b));
                }
            }
        }
        edges.sort_unstable();
        edges.dedup();
        let chi = (n as i64 + 1) - edges.len() as i64 + nt as i64;
        if chi != 0 {
            return Err(SanityError::Euler {
                what: "3-sphere",
                chi,
                expected: 0,
            });
        }
        let hull_faces = nt - self.n_finite;
        let hull_vertices = edges
            .iter()
            .filter(|&&e| (e & 0xffff_ffff) as u32 == INFINITE)
            .count();
        let chi = hull_vertices as i64 - (3 * hull_faces / 2) as i64 + hull_faces as i64;
        if chi != 2 || hull_faces % 2 != 0 {
            return Err(SanityError::Euler {
                what: "hull surface",
                chi,
                expected: 2,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bipyramid(below: f64) -> Delaunay {
        let pts = [
            [1.0, 0.0, 0.0],
            [-0.5, 0.8, 0.0],
            [-0.5, -0.8, 0.0],
            [0.0, 0.0, 0.1],
            [0.0, 0.0, below],
        ];
        Delaunay::new(&pts).unwrap()
    }

    #[test]
    fn detects_non_delaunay_face() {
        let mut dt = bipyramid(-20.0);
        assert_eq!(dt.num_finite_tets(), 2);
        dt.sanity_check().unwrap();
        // Same topology, but now the apex below is inside the upper sphere.
        dt.points[4] = [0.0, 0.0, -0.1];
        assert!(matches!(
            dt.sanity_check(),
            Err(SanityError::NotDelaunay { .. })
        ));
        // The true Delaunay tetrahedralization of these points has three
        // tetrahedra around the vertical edge.
        let pts = dt.points.clone();
        assert_eq!(Delaunay::new(&pts).unwrap().num_finite_tets(), 3);
    }

    #[test]
    fn detects_bad_orientation_and_adjacency() {
        let mut dt = bipyramid(-20.0);
        let t = dt.tets[0];
        dt.tets[0].v.swap(0, 1);
        dt.tets[0].n.swap(0, 1);
        assert!(matches!(
            dt.sanity_check(),
            Err(SanityError::Orientation { tet: 0, .. })
        ));
        dt.tets[0] = t;
        dt.tets[0].n[0] = dt.tets[0].n[1];
        assert!(matches!(
            dt.sanity_check(),
            Err(SanityError::Adjacency { tet: 0, .. })
        ));
    }
}
