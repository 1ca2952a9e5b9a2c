//! Self-intersections: pairs of triangles that meet other than along their
//! shared edge or corner, decided by exact orientation tests.
//!
//! A closed surface that passes through itself has no well-defined inside
//! near the crossing, so the labelling stage treats Voronoi vertices near
//! such triangles with extra care, and `check` reports them (as a warning:
//! the paper's preconditions assume a proper boundary, but many real meshes,
//! such as the shared dragon, have a few). Candidate pairs come from a
//! uniform grid over the triangles' bounding boxes.

use super::TriMesh;
use crate::geom::predicates::{orient2d_projected, orient3d};
use crate::geom::{self, Point3};
use rayon::prelude::*;

#[inline]
fn sgn(x: f64) -> i8 {
    (x > 0.0) as i8 - (x < 0.0) as i8
}

/// Does the closed segment `[a, b]` meet the closed triangle `(c, d, e)`?
/// Exact; a segment in the triangle's plane is tested in 2D.
fn segment_meets_triangle(a: Point3, b: Point3, c: Point3, d: Point3, e: Point3) -> bool {
    let sa = sgn(orient3d(c, d, e, a));
    let sb = sgn(orient3d(c, d, e, b));
    if sa != 0 && sa == sb {
        return false;
    }
    if sa == 0 && sb == 0 {
        return coplanar_segment_meets_triangle(a, b, c, d, e);
    }
    let o1 = sgn(orient3d(a, b, c, d));
    let o2 = sgn(orient3d(a, b, d, e));
    let o3 = sgn(orient3d(a, b, e, c));
    (o1 >= 0 && o2 >= 0 && o3 >= 0) || (o1 <= 0 && o2 <= 0 && o3 <= 0)
}

/// The projection plane that keeps a triangle non-degenerate.
fn projection_axis(c: Point3, d: Point3, e: Point3) -> usize {
    let n = geom::cross(geom::sub(d, c), geom::sub(e, c));
    let (ax, ay, az) = (n[0].abs(), n[1].abs(), n[2].abs());
    if ax >= ay && ax >= az {
        0
    } else if ay >= az {
        1
    } else {
        2
    }
}

fn coplanar_segment_meets_triangle(a: Point3, b: Point3, c: Point3, d: Point3, e: Point3) -> bool {
    let drop = projection_axis(c, d, e);
    let o = |p, q, r| sgn(orient2d_projected(p, q, r, drop));
    let inside = |x: Point3| {
        let (s1, s2, s3) = (o(c, d, x), o(d, e, x), o(e, c, x));
        (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0)
    };
    if inside(a) || inside(b) {
        return true;
    }
    let crosses = |p: Point3, q: Point3| {
        let (s1, s2) = (o(a, b, p), o(a, b, q));
        let (s3, s4) = (o(p, q, a), o(p, q, b));
        s1 * s2 <= 0 && s3 * s4 <= 0 && !(s1 == 0 && s2 == 0)
    };
    crosses(c, d) || crosses(d, e) || crosses(e, c)
}

/// Do triangles `s` and `t` meet other than in the corners they share?
fn triangles_meet(m: &TriMesh, s: usize, t: usize) -> bool {
    let (ts, tt) = (m.triangles[s], m.triangles[t]);
    let mut shared = [0u32; 3];
    let mut n_shared = 0;
    for v in ts {
        if tt.contains(&v) {
            shared[n_shared] = v;
            n_shared += 1;
        }
    }
    let p = |v: u32| m.positions[v as usize];
    match n_shared {
        0 => {
            let [a, b, c] = ts.map(p);
            let [d, e, f] = tt.map(p);
            // Each triangle's corners all strictly on one side of the
            // other's plane: apart.
            let side = |x, y, z, q: [Point3; 3]| q.map(|w| sgn(orient3d(x, y, z, w)));
            let s1 = side(a, b, c, [d, e, f]);
            if s1[0] != 0 && s1[0] == s1[1] && s1[1] == s1[2] {
                return false;
            }
            let s2 = side(d, e, f, [a, b, c]);
            if s2[0] != 0 && s2[0] == s2[1] && s2[1] == s2[2] {
                return false;
            }
            // Two meeting triangles have an edge of one meeting the other.
            [(a, b), (b, c), (c, a)]
                .iter()
                .any(|&(x, y)| segment_meets_triangle(x, y, d, e, f))
                || [(d, e), (e, f), (f, d)]
                    .iter()
                    .any(|&(x, y)| segment_meets_triangle(x, y, a, b, c))
        }
        1 => {
            // (v, a, b) and (v, c, d) meet beyond v only through the edge
            // opposite v of one of them.
            let v = shared[0];
            let opp = |tri: [u32; 3]| {
                let k = tri.iter().position(|&x| x == v).expect("shared");
                (p(tri[(k + 1) % 3]), p(tri[(k + 2) % 3]))
            };
            let ((a, b), (c, d)) = (opp(ts), opp(tt));
            let pv = p(v);
            segment_meets_triangle(a, b, pv, c, d) || segment_meets_triangle(c, d, pv, a, b)
        }
        // Triangles on a common edge (or equal) meet beyond it only when
        // folded flat onto each other, which the duplicate and winding
        // checks see.
        _ => false,
    }
}

/// The triangles that meet another triangle other than along a shared edge
/// or corner, sorted.
///
/// ```
/// use ballcover::mesh::{self_intersecting_triangles, TriMesh};
/// let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
/// assert!(self_intersecting_triangles(&cube).is_empty());
/// // Two cubes that overlap: their faces cross.
/// let mut m = cube.clone();
/// let other = ballcover::shapes::cuboid([0.5; 3], [1.5; 3]);
/// m.positions.extend(other.positions);
/// m.triangles.extend(other.triangles.iter().map(|t| t.map(|i| i + 8)));
/// assert!(!self_intersecting_triangles(&m).is_empty());
/// ```
pub fn self_intersecting_triangles(m: &TriMesh) -> Vec<u32> {
    let n = m.triangles.len();
    if n < 2 || !m.positions.iter().all(|p| p.iter().all(|c| c.is_finite())) {
        return Vec::new();
    }
    let boxes: Vec<(Point3, Point3)> = m
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            (
                [0, 1, 2].map(|k| a[k].min(b[k]).min(c[k])),
                [0, 1, 2].map(|k| a[k].max(b[k]).max(c[k])),
            )
        })
        .collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut sizes: Vec<f64> = Vec::with_capacity(n);
    for (bl, bh) in &boxes {
        for k in 0..3 {
            lo[k] = lo[k].min(bl[k]);
            hi[k] = hi[k].max(bh[k]);
        }
        sizes.push((0..3).map(|k| bh[k] - bl[k]).fold(0.0, f64::max));
    }
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let mut sorted = sizes.clone();
    sorted.sort_unstable_by(f64::total_cmp);
    // Cells twice the median triangle size (at most 1024 per axis); the few
    // triangles much larger than a cell (filled holes, CAD faces) are kept
    // out of the grid and tested against what their box covers.
    let h = (2.0 * sorted[n / 2])
        .max(extent / 1024.0)
        .max(f64::MIN_POSITIVE);
    let large = |t: usize| sizes[t] > 8.0 * h;
    let cell = |x: f64, k: usize| (((x - lo[k]) / h).floor().max(0.0) as i64).min(1 << 20);
    let key = |i: i64, j: i64, k: i64| ((i as u64) << 42) | ((j as u64) << 21) | k as u64;
    let cells_of = |t: usize, f: &mut dyn FnMut(u64)| {
        let (bl, bh) = boxes[t];
        let (c0, c1) = (
            [0, 1, 2].map(|k| cell(bl[k], k)),
            [0, 1, 2].map(|k| cell(bh[k], k)),
        );
        for i in c0[0]..=c1[0] {
            for j in c0[1]..=c1[1] {
                for k in c0[2]..=c1[2] {
                    f(key(i, j, k));
                }
            }
        }
    };
    let mut entries: Vec<(u64, u32)> = Vec::new();
    let mut big: Vec<u32> = Vec::new();
    for t in 0..n {
        if large(t) {
            big.push(t as u32);
        } else {
            cells_of(t, &mut |c| entries.push((c, t as u32)));
        }
    }
    entries.sort_unstable();
    let overlap = |s: usize, t: usize| {
        (0..3).all(|k| boxes[s].0[k] <= boxes[t].1[k] && boxes[t].0[k] <= boxes[s].1[k])
    };
    let groups: Vec<&[(u64, u32)]> = entries
        .chunk_by(|a, b| a.0 == b.0)
        .filter(|g| g.len() > 1)
        .collect();
    let mut hits: Vec<u32> = groups
        .par_iter()
        .flat_map_iter(|g| {
            let cell_key = g[0].0;
            let mut found = Vec::new();
            for (x, &(_, s)) in g.iter().enumerate() {
                for &(_, t) in &g[x + 1..] {
                    let (s, t) = (s as usize, t as usize);
                    if !overlap(s, t) {
                        continue;
                    }
                    // Test each pair once: in the cell of the lower corner
                    // of the boxes' intersection.
                    let corner = [0, 1, 2].map(|k| cell(boxes[s].0[k].max(boxes[t].0[k]), k));
                    if key(corner[0], corner[1], corner[2]) != cell_key {
                        continue;
                    }
                    if triangles_meet(m, s, t) {
                        found.push(s as u32);
                        found.push(t as u32);
                    }
                }
            }
            found
        })
        .collect();
    // Large triangles against the grid's triangles in the cells they cover,
    // and against each other.
    let big_hits: Vec<u32> = big
        .par_iter()
        .enumerate()
        .flat_map_iter(|(x, &s)| {
            let s = s as usize;
            let mut others: Vec<u32> = Vec::new();
            cells_of(s, &mut |c| {
                let from = entries.partition_point(|e| e.0 < c);
                others.extend(entries[from..].iter().take_while(|e| e.0 == c).map(|e| e.1));
            });
            others.extend(big[x + 1..].iter().copied());
            others.sort_unstable();
            others.dedup();
            let mut found = Vec::new();
            for t in others {
                let t = t as usize;
                if overlap(s, t) && triangles_meet(m, s, t) {
                    found.push(s as u32);
                    found.push(t as u32);
                }
            }
            found
        })
        .collect();
    hits.extend(big_hits);
    hits.sort_unstable();
    hits.dedup();
    hits
}
