//! Voronoi edges that no triangle can meet, and the components of the
//! Voronoi graph they join: every vertex of a component has the same label,
//! so one ray (or one Lemma-2 label) decides them all.
//!
//! The Voronoi edge between the circumcentres of two tetrahedra that share
//! the face `a, b, c` consists of centres `x` of empty balls through `a, b,
//! c`: `a` is a nearest sample point of every `x` on it. A triangle `T`
//! that contains `x` has a corner within `R_T` of `x` (see
//! `label::reach`), so `|x - a| <= R_T`, and `T` is one of the triangles
//! that `Labeller::triangle_size_bound(a)` bounds. The edge therefore
//! meets no triangle when its distance from `a` exceeds that bound (for any
//! of `a, b, c`: the smallest bound of the three is used), and its two
//! ends lie on the same side of the surface. Like Lemmas 1 and 2, the test
//! runs on the constructed (rounded) circumcentres, with the critical
//! slack as margin: the bound is grown by it and the distance shrunk.
//!
//! Near triangles that cross other triangles, rays from different points
//! can disagree (inside is not well defined there), so a tetrahedron with
//! a vertex that such a triangle may reach joins no component.

use crate::delaunay::Delaunay;
use crate::geom::predicates::{orientation, Sign};
use crate::geom::{self, Point3};
use crate::label::Labeller;
use rayon::prelude::*;

/// The free-edge components of the finite Voronoi vertices.
pub(super) struct Components {
    /// Each tetrahedron's component, named by its smallest tetrahedron.
    pub root: Vec<u32>,
    /// Voronoi edges found free.
    pub free_edges: usize,
}

/// Finds the free Voronoi edges between finite tetrahedra and joins their
/// ends.
pub(super) fn free_edge_components(
    dt: &Delaunay,
    labeller: &Labeller<'_>,
    centres: &[Point3],
    far: &[bool],
    slack: f64,
) -> Components {
    let n = dt.num_finite_tets();
    // Tets with a vertex that a self-crossing triangle may reach (none when
    // the surface does not cross itself).
    let blocked: Vec<bool> = if labeller.has_self_intersections() {
        (0..n)
            .into_par_iter()
            .map(|t| {
                dt.tet_vertices(t)
                    .iter()
                    .any(|&v| labeller.near_self_intersection(v))
            })
            .collect()
    } else {
        vec![false; n]
    };
    // Bit i of a tet's mask: the edge across face i (towards a finite
    // tetrahedron of larger index, so each edge is looked at once) is free.
    let masks: Vec<u8> = (0..n)
        .into_par_iter()
        .map(|t| free_faces(dt, labeller, centres, (far, &blocked), slack, t))
        .collect();
    // The union-find is sequential: the other core builds the rays' index
    // meanwhile.
    let ((root, free_edges), ()) =
        rayon::join(|| join_free_edges(dt, &masks), || labeller.build_index());
    Components { root, free_edges }
}

/// Joins the ends of every free edge (`masks`, see [`free_faces`]): each
/// tet's component, named by its smallest member, and the number of free
/// edges.
fn join_free_edges(dt: &Delaunay, masks: &[u8]) -> (Vec<u32>, usize) {
    let n = masks.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let mut free_edges = 0;
    for (t, &mask) in masks.iter().enumerate() {
        if mask == 0 {
            continue;
        }
        for (i, &nb) in dt.tet_neighbors(t).iter().enumerate() {
            if mask & (1 << i) != 0 {
                free_edges += 1;
                union(&mut parent, t as u32, nb);
            }
        }
    }
    // A parent is never larger than its child (see `union`), so one pass in
    // increasing order finds every root from its parent's.
    let mut root = parent;
    for t in 0..n {
        root[t] = root[root[t] as usize];
    }
    (root, free_edges)
}

/// The mask of `t`'s free faces (see [`free_edge_components`]); `blocked`
/// marks the tets that join no component, `far` those certainly outside
/// the bounding box, whose centres are estimates only.
fn free_faces(
    dt: &Delaunay,
    labeller: &Labeller<'_>,
    centres: &[Point3],
    (far, blocked): (&[bool], &[bool]),
    slack: f64,
    t: usize,
) -> u8 {
    if blocked[t] {
        return 0;
    }
    let vs = dt.tet_vertices(t);
    let pts = dt.points();
    let u = centres[t];
    let bound = vs.map(|v| labeller.triangle_size_bound(v));
    // The edge's distance from a face vertex is at most its distance from
    // u, the circumradius: no face can be free unless it beats a bound (a
    // far centre's circumradius is beyond the box, so this never skips).
    let r = geom::dist2(u, pts[vs[0] as usize]).sqrt() * (1.0 - slack);
    if !far[t] && bound.iter().all(|&b| r <= b) {
        return 0;
    }
    let mut mask = 0u8;
    for (i, &nb) in dt.tet_neighbors(t).iter().enumerate() {
        let n = nb as usize;
        if n <= t || !dt.is_finite(n) || blocked[n] {
            continue;
        }
        if far[t] && far[n] {
            // Both ends are outside the box, so outside: they share a label
            // whatever the edge meets.
            mask |= 1 << i;
            continue;
        }
        // The face opposite vertex i, and the smallest bound on it.
        let (k, b) = (0..4)
            .filter(|&k| k != i)
            .map(|k| (k, bound[k]))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .expect("three face vertices");
        if !far[t] && r <= b {
            continue;
        }
        let a = pts[vs[k] as usize];
        let (d, error) = if far[t] || far[n] {
            // The far end is known only roughly, but the edge runs from the
            // near centre along the face's normal towards the far
            // tetrahedron's apex (the empty spheres through the face sweep
            // from one centre to the other): the ray from the near centre
            // holds the edge.
            let face: Vec<Point3> = (0..4)
                .filter(|&m| m != i)
                .map(|m| pts[vs[m] as usize])
                .collect();
            let (near, apex) = if far[t] {
                (centres[n], pts[vs[i] as usize])
            } else {
                let w = dt.tet_vertices(n);
                let apex = *w
                    .iter()
                    .find(|v| !vs.contains(v))
                    .expect("an opposite vertex");
                (u, pts[apex as usize])
            };
            match distance_to_ray_along_normal(a, near, [face[0], face[1], face[2]], apex) {
                Some(x) => x,
                None => continue,
            }
        } else {
            let v = centres[n];
            // The computed distance is off by round-off relative to the
            // farther end, not to the distance itself.
            let reach = geom::dist2(a, u).max(geom::dist2(a, v)).sqrt();
            (
                distance_to_segment(a, u, v),
                SEGMENT_DISTANCE_ROUNDING * reach,
            )
        };
        // Free only when the slack outweighs the round-off too.
        if d * (1.0 - slack) > b && d * slack > error {
            mask |= 1 << i;
        }
    }
    mask
}

/// The distance from `a` to the ray from `c` along the normal of the
/// triangle `face` that points to the side of `apex`, and a bound on its
/// round-off; `None` when the side is not decided (`apex` on the plane).
fn distance_to_ray_along_normal(
    a: Point3,
    c: Point3,
    face: [Point3; 3],
    apex: Point3,
) -> Option<(f64, f64)> {
    let side = match orientation(face[0], face[1], face[2], apex) {
        Sign::Positive => 1.0,
        Sign::Negative => -1.0,
        Sign::Zero => return None,
    };
    let (e1, e2) = (geom::sub(face[1], face[0]), geom::sub(face[2], face[0]));
    let n = geom::cross(e1, e2);
    let len = geom::norm(n);
    // sin of the face's angle at face[0]: the normal's direction is off by
    // about epsilon over it.
    let sine = len / (geom::norm(e1) * geom::norm(e2));
    if sine.is_nan() || sine <= 0.0 {
        return None;
    }
    let nu = n.map(|x| side * x / len);
    let w = geom::sub(a, c);
    let s = geom::dot(w, nu).max(0.0);
    let x = [w[0] - s * nu[0], w[1] - s * nu[1], w[2] - s * nu[2]];
    let reach = geom::norm(w);
    Some((
        geom::norm(x),
        SEGMENT_DISTANCE_ROUNDING * reach * (1.0 + 1.0 / sine),
    ))
}

/// A bound on the round-off of [`distance_to_segment`] relative to the
/// distance of the segment's farther end from `a`: a dozen roundings of
/// quantities of that size, each within `2^-53`, with room to spare. A
/// fixed property of the arithmetic, not a tolerance.
const SEGMENT_DISTANCE_ROUNDING: f64 = 64.0 * f64::EPSILON;

/// The distance from `a` to the segment from `u` to `v`.
fn distance_to_segment(a: Point3, u: Point3, v: Point3) -> f64 {
    let d = geom::sub(v, u);
    let w = geom::sub(a, u);
    let dd = geom::dot(d, d);
    let s = if dd > 0.0 {
        (geom::dot(w, d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = [u[0] + s * d[0], u[1] + s * d[1], u[2] + s * d[2]];
    geom::dist2(a, x).sqrt()
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// Joins the sets of `a` and `b` under the smaller root (deterministic:
/// every set's root is its smallest member, and every parent is smaller
/// than its child).
fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb) as usize] = ra.min(rb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_to_a_segment() {
        let (u, v) = ([0.0, 0.0, 0.0], [2.0, 0.0, 0.0]);
        assert_eq!(distance_to_segment([1.0, 3.0, 0.0], u, v), 3.0);
        assert_eq!(distance_to_segment([-3.0, 4.0, 0.0], u, v), 5.0);
        assert_eq!(distance_to_segment([5.0, 0.0, 4.0], u, v), 5.0);
        assert_eq!(distance_to_segment([1.0, 1.0, 0.0], u, u), 2f64.sqrt());
    }

    #[test]
    fn union_find_names_components_by_their_smallest_member() {
        let mut p: Vec<u32> = (0..6).collect();
        union(&mut p, 4, 2);
        union(&mut p, 5, 4);
        union(&mut p, 1, 3);
        let roots: Vec<u32> = (0..6).map(|x| find(&mut p, x)).collect();
        assert_eq!(roots, [0, 1, 2, 1, 2, 2]);
        assert!(p.iter().enumerate().all(|(x, &up)| up as usize <= x));
    }
}
