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

use super::TriMesh;
use std::collections::HashMap;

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
    // Cells of side `tol` relative to the box corner: the cell index stays
    // below 1/relative, so it fits an i64; a close pair lies in the same or
    // an adjacent cell.
    let cell =
        |p: &[f64; 3]| -> [i64; 3] { [0, 1, 2].map(|k| ((p[k] - lo[k]) / tol).floor() as i64) };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut rep: Vec<u32> = (0..n as u32).collect();
    for (v, p) in mesh.positions.iter().enumerate() {
        let c = cell(p);
        let mut best = u32::MAX;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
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
