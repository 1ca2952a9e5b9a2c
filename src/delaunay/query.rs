//! Queries for the next stages: vertex stars (the Voronoi cell of a vertex
//! has the circumcentres of its incident finite tetrahedra as vertices) and
//! circumcentres.

use super::Delaunay;
use crate::geom::predicates::signed_volume6;
use crate::geom::{cross, dot, norm, Point3};

/// Finite tetrahedra incident to each vertex, in compressed rows.
#[derive(Debug)]
pub(crate) struct Star {
    offsets: Vec<u32>,
    tets: Vec<u32>,
    /// Whether each vertex is on the convex hull (its Voronoi cell is
    /// unbounded).
    hull: Vec<bool>,
}

impl Star {
    fn build(dt: &Delaunay) -> Star {
        let n = dt.points.len();
        let mut offsets = vec![0u32; n + 1];
        for tet in &dt.tets[..dt.n_finite] {
            for &w in &tet.v {
                offsets[w as usize + 1] += 1;
            }
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill: Vec<u32> = offsets[..n].to_vec();
        let mut tets = vec![0u32; 4 * dt.n_finite];
        for (t, tet) in dt.tets[..dt.n_finite].iter().enumerate() {
            for &w in &tet.v {
                let f = &mut fill[w as usize];
                tets[*f as usize] = t as u32;
                *f += 1;
            }
        }
        let mut hull = vec![false; n];
        for tet in &dt.tets[dt.n_finite..] {
            for &w in &tet.v {
                if w != super::INFINITE {
                    hull[w as usize] = true;
                }
            }
        }
        Star {
            offsets,
            tets,
            hull,
        }
    }
}

/// Relative disagreement of the squared distances from a computed
/// circumcentre to the four vertices above which it is recomputed exactly
/// (round-off on a well-shaped tetrahedron stays near 1e-15).
const CIRCUMCENTER_CHECK: f64 = 1e-10;

impl Delaunay {
    /// The finite tetrahedra incident to vertex `v`, in increasing order:
    /// their circumcentres are the vertices of the Voronoi cell of `v`. The
    /// table for all vertices is built on the first call (about
    /// `16 * num_finite_tets() + 5 * num_vertices()` bytes), then shared.
    ///
    /// # Panics
    /// When `v >= num_vertices()`.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// for t in dt.incident_finite_tets(4) {
    ///     assert!(dt.tet_vertices(*t as usize).contains(&4));
    /// }
    /// assert_eq!(dt.incident_finite_tets(4).len(), 1);
    /// ```
    pub fn incident_finite_tets(&self, v: usize) -> &[u32] {
        let star = self.star.get_or_init(|| Star::build(self));
        &star.tets[star.offsets[v] as usize..star.offsets[v + 1] as usize]
    }

    /// Whether vertex `v` lies on the convex hull of the points (a vertex
    /// of an infinite tetrahedron): then its Voronoi cell is unbounded and
    /// [`Delaunay::incident_finite_tets`] lists only its finite vertices.
    /// Uses the table built on the first call of either method.
    ///
    /// # Panics
    /// When `v >= num_vertices()`.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let mut pts = vec![[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 4.0]];
    /// pts.push([0.5, 0.5, 0.5]);
    /// let dt = Delaunay::new(&pts).unwrap();
    /// assert!(dt.is_hull_vertex(0) && !dt.is_hull_vertex(4));
    /// ```
    pub fn is_hull_vertex(&self, v: usize) -> bool {
        self.star.get_or_init(|| Star::build(self)).hull[v]
    }

    /// The circumcentre of the finite tetrahedron `t` (a vertex of the
    /// Voronoi diagram), computed relative to its first vertex `a` as
    /// `a + (|u|^2 (v x w) + |v|^2 (w x u) + |w|^2 (u x v)) / (2 det[u, v, w])`
    /// with `u, v, w` its edge vectors from `a`. The determinant has an
    /// exactly correct sign and is never zero (tetrahedra are never flat),
    /// so the result is finite unless it overflows; for nearly flat
    /// tetrahedra it is far away (and less accurate, relative to its
    /// distance).
    ///
    /// # Panics
    /// When `t` is not a finite tetrahedron.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// let c = dt.circumcenter(0);
    /// assert!(c.iter().all(|x| (x - 1.0).abs() < 1e-15));
    /// ```
    pub fn circumcenter(&self, t: usize) -> Point3 {
        let (a, off) = self.circum_offset(t);
        [a[0] + off[0], a[1] + off[1], a[2] + off[2]]
    }

    /// The circumradius of the finite tetrahedron `t`: the length of the
    /// offset from its first vertex computed in [`Delaunay::circumcenter`].
    ///
    /// # Panics
    /// When `t` is not a finite tetrahedron.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// assert!((dt.circumradius(0) - 3f64.sqrt()).abs() < 1e-15);
    /// ```
    pub fn circumradius(&self, t: usize) -> f64 {
        norm(self.circum_offset(t).1)
    }

    /// [`circumcenter`](Self::circumcenter) and the square of
    /// [`circumradius`](Self::circumradius) of the finite tetrahedron `t`,
    /// from one construction.
    ///
    /// # Panics
    /// When `t` is not a finite tetrahedron.
    ///
    /// # Example
    /// ```
    /// # use ballcover::delaunay::Delaunay;
    /// let pts = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]];
    /// let dt = Delaunay::new(&pts).unwrap();
    /// let (c, r2) = dt.circumsphere(0);
    /// assert_eq!(c, dt.circumcenter(0));
    /// assert!((r2 - 3.0).abs() < 1e-14);
    /// ```
    pub fn circumsphere(&self, t: usize) -> (Point3, f64) {
        let (a, off) = self.circum_offset(t);
        ([a[0] + off[0], a[1] + off[1], a[2] + off[2]], dot(off, off))
    }

    fn circum_offset(&self, t: usize) -> (Point3, Point3) {
        assert!(
            self.is_finite(t),
            "circumcenter of tetrahedron {t}, which is not finite"
        );
        let v = self.tets[t].v;
        let p = |k: usize| self.points[v[k] as usize];
        let (a, b, c, d) = (p(0), p(1), p(2), p(3));
        let u = crate::geom::sub(b, a);
        let w1 = crate::geom::sub(c, a);
        let w2 = crate::geom::sub(d, a);
        let den = 2.0 * signed_volume6(a, b, c, d);
        let (lu, l1, l2) = (dot(u, u), dot(w1, w1), dot(w2, w2));
        let c12 = cross(w1, w2);
        let c2u = cross(w2, u);
        let cu1 = cross(u, w1);
        let off = [
            (lu * c12[0] + l1 * c2u[0] + l2 * cu1[0]) / den,
            (lu * c12[1] + l1 * c2u[1] + l2 * cu1[1]) / den,
            (lu * c12[2] + l1 * c2u[2] + l2 * cu1[2]) / den,
        ];
        // A nearly flat tetrahedron's floating-point circumcentre can be
        // wrong in every digit: when the four distances from it disagree
        // beyond round-off, compute it exactly and round once.
        let r2 = dot(off, off);
        let spread = [u, w1, w2]
            .iter()
            .map(|e| (dot(crate::geom::sub(off, *e), crate::geom::sub(off, *e)) - r2).abs())
            .fold(0.0, f64::max);
        if spread > CIRCUMCENTER_CHECK * r2 || spread.is_nan() {
            if let Some(exact) =
                crate::geom::exact_circumcenter::circumcenter_offset_exact(a, b, c, d)
            {
                return (a, exact);
            }
        }
        (a, off)
    }
}
