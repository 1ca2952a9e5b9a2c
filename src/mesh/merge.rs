//! Merging vertices that are closer than a tolerance, after reading.
//!
//! Readers weld only bit-identical positions. CAD exports often write one
//! corner a few times with round-off noise far below any feature (for
//! example `0` and `2.4e-18` on a part a few units long), which leaves
//! cracks that are not in the design. [`merge_close_vertices`] merges such
//! vertices when they agree within [`Tolerances::merge_relative`] of the
//! longest bounding-box edge in every coordinate; the count is reported, so
//! the repair is never silent, and a tolerance of 0 turns it off.
//!
//! [`Tolerances::merge_relative`]: crate::settings::Tolerances::merge_relative

use super::read::weld::KeyHasher;
use super::TriMesh;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;

/// Merges every vertex with an earlier one that lies within `relative`
/// times the longest bounding-box edge in every coordinate (max-norm),
/// keeps the earliest position of each class, and drops the merged ones.
/// Returns the number of vertices merged away (also stored in
/// `mesh.provenance.merged_vertices`).
///
/// ```
/// use ballcover::mesh::{merge_close_vertices, TriMesh};
/// let mut m = TriMesh::from_parts(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 2e-17, 0.0]],
///     vec![[0, 1, 2], [2, 3, 0]],
///     "noisy",
/// );
/// assert_eq!(merge_close_vertices(&mut m, 1e-10), 1);
/// assert_eq!(m.positions.len(), 3);
/// assert_eq!(m.triangles[1], [2, 1, 0]);
/// ```
pub fn merge_close_vertices(mesh: &mut TriMesh, relative: f64) -> usize {
    let n = mesh.positions.len();
    let finite = mesh
        .positions
        .iter()
        .all(|p| p.iter().all(|c| c.is_finite()));
    if n == 0 || relative <= 0.0 || !finite {
        return 0; // non-finite coordinates are for validation to report
    }
    let (lo, hi) = crate::geom::bounding_box(&mesh.positions);
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let tol = relative * extent;
    if tol <= 0.0 || !tol.is_finite() {
        return 0;
    }
    // Cells relative to the box corner, a few vertices to a cell on a
    // surface and never smaller than `tol`: the index stays below
    // 2 sqrt(n) + 1/relative, so it fits an i64. The vertices within `tol`
    // of p lie in the cells that the box p +- 2 tol meets (the cell index is
    // monotone in the coordinate), usually p's cell alone.
    let size = tol.max(extent / (2.0 * (n as f64).sqrt()));
    let cell = |x: f64, k: usize| -> i64 { ((x - lo[k]) / size).floor() as i64 };
    let mut grid: HashMap<[i64; 3], Vec<u32>, BuildHasherDefault<KeyHasher>> =
        HashMap::with_capacity_and_hasher(n, Default::default());
    let mut rep: Vec<u32> = (0..n as u32).collect();
    for (v, p) in mesh.positions.iter().enumerate() {
        let c = [0, 1, 2].map(|k| cell(p[k], k));
        let range = |k: usize| cell(p[k] - 2.0 * tol, k)..=cell(p[k] + 2.0 * tol, k);
        let mut best = u32::MAX;
        for x in range(0) {
            for y in range(1) {
                for z in range(2) {
                    let Some(list) = grid.get(&[x, y, z]) else {
                        continue;
                    };
                    for &w in list {
                        let q = &mesh.positions[w as usize];
                        if (0..3).all(|k| (p[k] - q[k]).abs() <= tol) {
                            best = best.min(rep[w as usize]);
                        }
                    }
                }
            }
        }
        if best != u32::MAX {
            rep[v] = best;
        } else {
            grid.entry(c).or_default().push(v as u32);
        }
    }
    apply_representatives(mesh, &rep)
}

/// Merges every vertex with the first one at the bit-identical position
/// (`-0.0` and `0.0` alike), as the readers weld. Refinement can make such
/// copies where a mesh crosses itself (the midpoints of two crossing
/// diagonals coincide) and Delaunay refuses coincident points. Returns the
/// number merged away.
///
/// ```
/// use ballcover::mesh::{weld_identical, TriMesh};
/// let mut m = TriMesh::from_parts(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-0.0, 0.0, 0.0]],
///     vec![[0, 1, 2], [3, 2, 1]],
///     "copies",
/// );
/// assert_eq!(weld_identical(&mut m), 1);
/// assert_eq!(m.triangles[1], [0, 2, 1]);
/// ```
pub fn weld_identical(mesh: &mut TriMesh) -> usize {
    let n = mesh.positions.len();
    let mut first: HashMap<[u64; 3], u32, BuildHasherDefault<KeyHasher>> =
        HashMap::with_capacity_and_hasher(n, Default::default());
    let rep: Vec<u32> = (0..n)
        .map(|v| {
            *first
                .entry(super::read::weld::weld_key(mesh.positions[v]))
                .or_insert(v as u32)
        })
        .collect();
    apply_representatives(mesh, &rep)
}

/// Keeps each vertex `v` with `rep[v] == v` (in order), maps every other to
/// `rep[v]` (an earlier kept vertex) and drops it; returns the number
/// dropped (added to `mesh.provenance.merged_vertices`).
fn apply_representatives(mesh: &mut TriMesh, rep: &[u32]) -> usize {
    let n = mesh.positions.len();
    let merged = rep
        .iter()
        .enumerate()
        .filter(|&(v, &r)| r as usize != v)
        .count();
    if merged == 0 {
        return 0;
    }
    let mut new_index = vec![u32::MAX; n];
    let mut positions = Vec::with_capacity(n - merged);
    let mut records = Vec::with_capacity(n - merged);
    for v in 0..n {
        if rep[v] as usize == v {
            new_index[v] = positions.len() as u32;
            positions.push(mesh.positions[v]);
            records.push(
                mesh.provenance
                    .vertex_record
                    .get(v)
                    .copied()
                    .unwrap_or(v as u32),
            );
        }
    }
    for t in &mut mesh.triangles {
        *t = t.map(|v| new_index[rep[v as usize] as usize]);
    }
    mesh.positions = positions;
    mesh.provenance.vertex_record = records;
    mesh.provenance.merged_vertices += merged;
    merged
}

/// Sets to zero every coordinate whose magnitude is below `relative` times
/// the longest bounding-box edge: round-off noise such as `-3.8e-33` on a
/// part one unit long, which would put the exact predicates outside their
/// safe exponent range. Returns the number of coordinates changed (also
/// added to `mesh.provenance.snapped_coordinates`).
///
/// ```
/// use ballcover::mesh::{snap_tiny_coordinates, TriMesh};
/// let mut m = TriMesh::from_parts(
///     vec![[0.0, 0.0, -3.8e-33], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
///     vec![[0, 1, 2]],
///     "noisy",
/// );
/// assert_eq!(snap_tiny_coordinates(&mut m, 1e-20), 1);
/// assert_eq!(m.positions[0], [0.0, 0.0, 0.0]);
/// ```
pub fn snap_tiny_coordinates(mesh: &mut TriMesh, relative: f64) -> usize {
    let (lo, hi) = crate::geom::bounding_box(&mesh.positions);
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let below = relative * extent;
    if !(below > 0.0 && below.is_finite()) {
        return 0;
    }
    let mut snapped = 0;
    for p in &mut mesh.positions {
        for c in p.iter_mut() {
            if *c != 0.0 && c.abs() < below {
                *c = 0.0;
                snapped += 1;
            }
        }
    }
    mesh.provenance.snapped_coordinates += snapped;
    snapped
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The grid against all pairs: each vertex joins the earliest kept
    /// vertex within the tolerance, on clusters of noisy copies.
    #[test]
    fn merging_agrees_with_all_pairs() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let mut merged = 0;
        for case in 0..40 {
            let n = 50 + case * 20;
            let relative = [1e-10, 1e-6, 1e-3, 2e-2][case % 4];
            let mut positions: Vec<[f64; 3]> = Vec::new();
            for _ in 0..n {
                let p = if positions.is_empty() || rng.gen_bool(0.6) {
                    [0; 3].map(|_| rng.gen_range(-1.0..1.0))
                } else {
                    let q = positions[rng.gen_range(0..positions.len())];
                    let s = relative * 2.0 * rng.gen_range(0.0..1.6);
                    q.map(|x| x + rng.gen_range(-s..s))
                };
                positions.push(p);
            }
            let triangles: Vec<[u32; 3]> = (0..n as u32 - 2).map(|i| [i, i + 1, i + 2]).collect();
            let mut m = TriMesh::from_parts(positions.clone(), triangles.clone(), "test");
            merged += merge_close_vertices(&mut m, relative);
            // The reference, by all pairs.
            let (lo, hi) = crate::geom::bounding_box(&positions);
            let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
            let tol = relative * extent;
            let mut rep: Vec<usize> = (0..n).collect();
            for v in 0..n {
                rep[v] = (0..v)
                    .find(|&w| {
                        rep[w] == w
                            && (0..3).all(|k| (positions[v][k] - positions[w][k]).abs() <= tol)
                    })
                    .unwrap_or(v);
            }
            let kept: Vec<usize> = (0..n).filter(|&v| rep[v] == v).collect();
            let expect: Vec<[f64; 3]> = kept.iter().map(|&v| positions[v]).collect();
            assert_eq!(m.positions, expect, "case {case}");
            let index = |v: usize| kept.binary_search(&rep[v]).unwrap() as u32;
            for (t, tri) in triangles.iter().enumerate() {
                assert_eq!(
                    m.triangles[t],
                    tri.map(|v| index(v as usize)),
                    "case {case}"
                );
            }
        }
        assert!(merged > 500, "the test merges ({merged})");
    }
}
