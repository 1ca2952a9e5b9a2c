//! Refinement of a triangle mesh: more sample points on the same surface.
//!
//! Both refinements only split triangles at edge midpoints, so the surface
//! (as a point set) does not move, a closed manifold mesh stays closed and
//! manifold, and every new triangle keeps its parent's winding. Flat regions
//! become regular patterns of coplanar, collinear and cocircular vertices:
//! the degenerate input the later stages must survive.
//!
//! Each new vertex is the rounded midpoint `0.5 * (p + q)`: exact when `p +
//! q` is representable (integer lattices, `f32` input), otherwise off the
//! segment by an ulp, so that a flat facet becomes nearly flat slivers.

use crate::geom::{self, Point3};
use crate::mesh::TriMesh;
use std::collections::HashMap;

/// Splits every triangle into four at its edge midpoints.
///
/// ```
/// let c = ballcover::shapes::cuboid([0.0; 3], [1.0, 1.0, 1.0]);
/// let s = ballcover::refine::midpoint_split(&c);
/// assert_eq!((s.positions.len(), s.triangles.len()), (8 + 18, 48));
/// assert!(ballcover::mesh::validate(&s).valid);
/// ```
pub fn midpoint_split(mesh: &TriMesh) -> TriMesh {
    split_marked(mesh, |_, _| true)
}

/// Splits edges at their midpoints until no edge is longer than
/// `max_edge` (a triangle with one, two or three split edges becomes two,
/// three or four). Returns the mesh unchanged when no edge is longer;
/// `max_edge` must be positive and finite.
///
/// ```
/// let c = ballcover::shapes::cuboid([0.0; 3], [4.0, 1.0, 1.0]);
/// let s = ballcover::refine::split_long_edges(&c, 1.0);
/// let p = &s.positions;
/// let longest = s
///     .triangles
///     .iter()
///     .flat_map(|t| (0..3).map(move |k| ballcover::geom::dist2(p[t[k] as usize], p[t[(k + 1) % 3] as usize])))
///     .fold(0.0f64, f64::max);
/// assert!(longest <= 1.0);
/// assert!(ballcover::mesh::validate(&s).valid);
/// ```
pub fn split_long_edges(mesh: &TriMesh, max_edge: f64) -> TriMesh {
    assert!(
        max_edge > 0.0 && max_edge.is_finite(),
        "split_long_edges: the longest edge must be positive, got {max_edge}"
    );
    let limit2 = max_edge * max_edge;
    let mut m = mesh.clone();
    loop {
        let long = |p: Point3, q: Point3| geom::dist2(p, q) > limit2;
        let any = m.triangles.iter().any(|t| {
            (0..3).any(|k| {
                long(
                    m.positions[t[k] as usize],
                    m.positions[t[(k + 1) % 3] as usize],
                )
            })
        });
        if !any {
            return m;
        }
        m = split_marked(&m, long);
    }
}

/// The number of triangles [`split_long_edges`] would make, counted
/// without building them; the count stops growing past `stop_at` (the
/// result is then `> stop_at`, and the work stays proportional to it).
///
/// ```
/// let c = ballcover::shapes::cuboid([0.0; 3], [4.0, 1.0, 1.0]);
/// let real = ballcover::refine::split_long_edges(&c, 0.3).triangles.len() as u64;
/// assert_eq!(ballcover::refine::count_long_edge_split(&c, 0.3, u64::MAX), real);
/// assert!(ballcover::refine::count_long_edge_split(&c, 0.3, 100) > 100);
/// ```
pub fn count_long_edge_split(mesh: &TriMesh, max_edge: f64, stop_at: u64) -> u64 {
    let limit2 = max_edge * max_edge;
    let mut n = 0u64;
    let mut stack: Vec<[Point3; 3]> = Vec::new();
    for t in &mesh.triangles {
        stack.push(t.map(|i| mesh.positions[i as usize]));
        while let Some(t) = stack.pop() {
            if n > stop_at {
                return n;
            }
            let long = [0, 1, 2].map(|k| geom::dist2(t[k], t[(k + 1) % 3]) > limit2);
            if !long.iter().any(|&x| x) {
                n += 1;
                continue;
            }
            // The same children as `subdivide`, by position.
            let mut pos = t.to_vec();
            let mut m = [None; 3];
            for k in 0..3 {
                if long[k] {
                    let (p, q) = (t[k], t[(k + 1) % 3]);
                    pos.push([
                        0.5 * (p[0] + q[0]),
                        0.5 * (p[1] + q[1]),
                        0.5 * (p[2] + q[2]),
                    ]);
                    m[k] = Some(pos.len() as u32 - 1);
                }
            }
            let mut children = Vec::with_capacity(4);
            subdivide([0, 1, 2], m, &pos, &mut children);
            stack.extend(children.iter().map(|c| c.map(|i| pos[i as usize])));
        }
    }
    n
}

/// One pass: every edge `split(p, q)` accepts is split at its midpoint, and
/// every triangle re-triangulated over its split edges.
fn split_marked(mesh: &TriMesh, split: impl Fn(Point3, Point3) -> bool) -> TriMesh {
    let mut pos = mesh.positions.clone();
    // Looked up only, never iterated: the new vertices are numbered in the
    // order the triangles first meet their edges.
    let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
    let mut tris = Vec::with_capacity(mesh.triangles.len() * 4);
    let mut parent = Vec::with_capacity(mesh.triangles.len() * 4);
    for (f, &t) in mesh.triangles.iter().enumerate() {
        let mut m = [None; 3];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (p, q) = (pos[a as usize], pos[b as usize]);
            if !split(p, q) {
                continue;
            }
            let next = pos.len() as u32;
            let v = *mid.entry((a.min(b), a.max(b))).or_insert(next);
            if v == next {
                pos.push([
                    0.5 * (p[0] + q[0]),
                    0.5 * (p[1] + q[1]),
                    0.5 * (p[2] + q[2]),
                ]);
            }
            m[k] = Some(v);
        }
        let before = tris.len();
        subdivide(t, m, &pos, &mut tris);
        parent.extend(std::iter::repeat_n(f, tris.len() - before));
    }
    let mut out = TriMesh::from_parts(pos, tris, &mesh.provenance.source);
    // Every new triangle still names the face record its parent came from,
    // so that a defect is reported where the user can find it.
    out.provenance.triangle_face = parent
        .iter()
        .map(|&f| {
            mesh.provenance
                .triangle_face
                .get(f)
                .copied()
                .unwrap_or(f as u32)
        })
        .collect();
    out.provenance.face_line = mesh.provenance.face_line.clone();
    out.provenance.format = mesh.provenance.format;
    out.provenance.stored_faces = mesh.provenance.stored_faces;
    out
}

/// The triangles of `t = [a, b, c]` with midpoint `m[k]` on edge `k` (from
/// `t[k]` to `t[k + 1]`) where that edge is split, in `t`'s winding.
fn subdivide(t: [u32; 3], m: [Option<u32>; 3], pos: &[Point3], out: &mut Vec<[u32; 3]>) {
    match m {
        [None, None, None] => out.push(t),
        [Some(ab), Some(bc), Some(ca)] => {
            let [a, b, c] = t;
            out.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        _ => {
            // Rotate so that the split edges come first: one split edge is
            // edge 0; two are edges 0 and 1.
            let splits = m.iter().filter(|x| x.is_some()).count();
            let r = (0..3)
                .find(|&r| {
                    (0..splits).all(|k| m[(r + k) % 3].is_some())
                        && (splits..3).all(|k| m[(r + k) % 3].is_none())
                })
                .expect("a rotation puts the split edges first");
            let [a, b, c] = [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
            let m0 = m[r].expect("edge 0 is split");
            if splits == 1 {
                out.extend([[a, m0, c], [m0, b, c]]);
            } else {
                let m1 = m[(r + 1) % 3].expect("edge 1 is split");
                // The corner b is cut off; the quad a, m0, m1, c is split
                // along its shorter diagonal (ties: from a).
                out.push([m0, b, m1]);
                let p = |v: u32| pos[v as usize];
                if geom::dist2(p(a), p(m1)) <= geom::dist2(p(m0), p(c)) {
                    out.extend([[a, m0, m1], [a, m1, c]]);
                } else {
                    out.extend([[a, m0, c], [m0, m1, c]]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn longest_edge(m: &TriMesh) -> f64 {
        m.triangles
            .iter()
            .flat_map(|t| {
                (0..3).map(move |k| {
                    geom::dist2(
                        m.positions[t[k] as usize],
                        m.positions[t[(k + 1) % 3] as usize],
                    )
                })
            })
            .fold(0.0f64, f64::max)
            .sqrt()
    }

    #[test]
    fn refinements_keep_the_surface_closed_and_its_volume() {
        let base = crate::shapes::torus(2.0, 0.5, 12, 6);
        let before = crate::mesh::validate(&base);
        for m in [midpoint_split(&base), split_long_edges(&base, 0.3)] {
            let r = crate::mesh::validate(&m);
            assert!(r.valid, "{:?}", r.defects);
            assert_eq!(r.genus, Some(1));
            assert!((r.volume - before.volume).abs() < 1e-12 * before.volume);
            assert!((r.surface_area - before.surface_area).abs() < 1e-12 * before.surface_area);
        }
        assert!(longest_edge(&split_long_edges(&base, 0.3)) <= 0.3);
    }

    #[test]
    fn a_split_triangle_keeps_its_face_record() {
        let c = crate::shapes::cuboid([0.0; 3], [8.0, 1.0, 1.0]);
        let s = split_long_edges(&c, 2.0);
        assert_eq!(s.triangles.len(), s.provenance.triangle_face.len());
        assert!(s.provenance.triangle_face.iter().all(|&f| f < 12));
        // Every record is still represented.
        for f in 0..12 {
            assert!(s.provenance.triangle_face.contains(&f));
        }
    }
}
