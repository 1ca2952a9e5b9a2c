//! Polygon triangulation by ear clipping with exact orientation tests.
//!
//! A polygon with more than 3 vertices is projected on the coordinate plane
//! that is most nearly parallel to it (the one that drops the largest
//! component of its Newell normal) and ear-clipped there with
//! [`orient2d_projected`], an exact predicate, so every clipped ear is
//! truly convex and contains no other polygon vertex. Triangles keep the
//! polygon's winding.
//!
//! Degenerate polygons (a repeated vertex, a zero or non-finite Newell
//! normal) are fanned from their first vertex: their degenerate triangles
//! are then reported by validation. A polygon in which no ear can be found
//! (self-intersecting in its plane), or whose clipping exceeds a work
//! budget linear in its size, is a [`PolygonFailure`], never a silent fan
//! that could put triangles outside the polygon. Every polygon of `k`
//! vertices gives exactly `k - 2` triangles, and the result is
//! deterministic.

use crate::geom::predicates::orient2d_projected;

/// Reusable buffers, so that triangulating many polygons allocates once.
#[derive(Default)]
pub(super) struct Scratch {
    prev: Vec<usize>,
    next: Vec<usize>,
    alive: Vec<bool>,
    /// Orientation sign of each vertex's corner: > 0 convex, 0 flat, < 0 reflex.
    corner: Vec<i8>,
    in_list: Vec<bool>,
    nonconvex: Vec<usize>,
    sorted: Vec<u32>,
}

/// Why a polygon could not be triangulated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum PolygonFailure {
    /// No ear can be cut: the polygon crosses itself in its plane.
    NotSimple,
    /// Ear clipping ran past its work budget (a huge non-convex polygon).
    TooComplex,
}

/// Appends the triangles of polygon `poly` (indices into `positions`) to
/// `out`: `poly.len() - 2` of them (none for fewer than 3 vertices). On
/// failure, `out` is left as it was.
pub(super) fn triangulate(
    poly: &[u32],
    positions: &[[f64; 3]],
    out: &mut Vec<[u32; 3]>,
    s: &mut Scratch,
) -> Result<(), PolygonFailure> {
    let k = poly.len();
    if k < 3 {
        return Ok(());
    }
    if k == 3 {
        out.push([poly[0], poly[1], poly[2]]);
        return Ok(());
    }
    match plane(poly, positions, s) {
        Some((drop, sign)) => {
            let before = out.len();
            let result = ear_clip(poly, positions, drop, sign, out, s);
            if result.is_err() {
                out.truncate(before);
            }
            result
        }
        None => {
            fan(poly.iter().copied(), out);
            Ok(())
        }
    }
}

/// Fans a polygon from its first vertex.
fn fan(mut poly: impl Iterator<Item = u32>, out: &mut Vec<[u32; 3]>) {
    let Some(first) = poly.next() else { return };
    let Some(mut last) = poly.next() else { return };
    for v in poly {
        out.push([first, last, v]);
        last = v;
    }
}

/// Work (corner tests) that ear clipping may spend on one polygon: a fixed
/// guard against runaway input, not a tolerance. It classifies no measured
/// quantity and cannot change a triangulation, only refuse one: a polygon
/// that needs more is reported as [`PolygonFailure`] with its face, never
/// triangulated silently. Real faces (quads, n-gons of CAD exports) use a
/// tiny fraction of it.
const EAR_CLIP_BASE_WORK: u64 = 4096;
/// See [`EAR_CLIP_BASE_WORK`]: the part of the budget that grows with the
/// polygon's corners.
const EAR_CLIP_WORK_PER_CORNER: u64 = 256;

/// The projection plane of a non-degenerate polygon: the axis to drop and
/// the sign of the Newell normal along it. `None` for a polygon with a
/// repeated vertex or a zero or non-finite normal.
fn plane(poly: &[u32], positions: &[[f64; 3]], s: &mut Scratch) -> Option<(usize, f64)> {
    // A repeated vertex (welded indices, so also a repeated position).
    if poly.len() <= 32 {
        for (i, a) in poly.iter().enumerate() {
            if poly[i + 1..].contains(a) {
                return None;
            }
        }
    } else {
        s.sorted.clear();
        s.sorted.extend_from_slice(poly);
        s.sorted.sort_unstable();
        if s.sorted.windows(2).any(|w| w[0] == w[1]) {
            return None;
        }
    }
    // Newell normal, relative to the first vertex for accuracy.
    let o = positions[poly[0] as usize];
    let mut n = [0.0f64; 3];
    for (i, &a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        let p = positions[a as usize];
        let q = positions[b as usize];
        let (p, q) = (
            [p[0] - o[0], p[1] - o[1], p[2] - o[2]],
            [q[0] - o[0], q[1] - o[1], q[2] - o[2]],
        );
        n[0] += (p[1] - q[1]) * (p[2] + q[2]);
        n[1] += (p[2] - q[2]) * (p[0] + q[0]);
        n[2] += (p[0] - q[0]) * (p[1] + q[1]);
    }
    if !n.iter().all(|c| c.is_finite()) {
        return None;
    }
    let mut drop = 0;
    for axis in 1..3 {
        if n[axis].abs() > n[drop].abs() {
            drop = axis;
        }
    }
    if n[drop] == 0.0 {
        return None;
    }
    Some((drop, n[drop].signum()))
}

fn ear_clip(
    poly: &[u32],
    positions: &[[f64; 3]],
    drop: usize,
    sign: f64,
    out: &mut Vec<[u32; 3]>,
    s: &mut Scratch,
) -> Result<(), PolygonFailure> {
    let k = poly.len();
    let p = |i: usize| positions[poly[i] as usize];
    // Orientation of a corner in the polygon's own sense: > 0 turns the
    // same way as the polygon.
    let orient =
        |a: usize, b: usize, c: usize| -> f64 { orient2d_projected(p(a), p(b), p(c), drop) * sign };
    let corner_of = |o: f64| -> i8 {
        if o > 0.0 {
            1
        } else if o < 0.0 {
            -1
        } else {
            0
        }
    };

    s.prev.clear();
    s.next.clear();
    s.prev.extend((0..k).map(|i| (i + k - 1) % k));
    s.next.extend((0..k).map(|i| (i + 1) % k));
    s.alive.clear();
    s.alive.resize(k, true);
    s.corner.clear();
    s.in_list.clear();
    s.in_list.resize(k, false);
    s.nonconvex.clear();
    for i in 0..k {
        let c = corner_of(orient(s.prev[i], i, s.next[i]));
        s.corner.push(c);
        if c <= 0 {
            s.in_list[i] = true;
            s.nonconvex.push(i);
        }
    }

    let mut budget: u64 = EAR_CLIP_BASE_WORK + EAR_CLIP_WORK_PER_CORNER * k as u64;
    let mut remaining = k;
    let mut i = 1 % k;
    let mut misses = 0;
    while remaining > 3 {
        let (a, b) = (s.prev[i], s.next[i]);
        let mut ear = s.corner[i] > 0;
        if ear {
            budget = budget.saturating_sub(1 + s.nonconvex.len() as u64);
            for &j in &s.nonconvex {
                if !s.alive[j] || s.corner[j] > 0 || j == a || j == i || j == b {
                    continue;
                }
                if orient(a, i, j) >= 0.0 && orient(i, b, j) >= 0.0 && orient(b, a, j) >= 0.0 {
                    ear = false;
                    break;
                }
            }
        } else {
            budget = budget.saturating_sub(1);
        }
        if budget == 0 {
            return Err(PolygonFailure::TooComplex);
        }
        if !ear {
            misses += 1;
            if misses > remaining {
                return Err(PolygonFailure::NotSimple);
            }
            i = b;
            continue;
        }
        out.push([poly[a], poly[i], poly[b]]);
        s.alive[i] = false;
        s.next[a] = b;
        s.prev[b] = a;
        remaining -= 1;
        misses = 0;
        for v in [a, b] {
            let c = corner_of(orient(s.prev[v], v, s.next[v]));
            s.corner[v] = c;
            if c <= 0 && !s.in_list[v] {
                s.in_list[v] = true;
                s.nonconvex.push(v);
            }
        }
        i = b;
    }
    // The last triangle.
    let start = (0..k).find(|&j| s.alive[j]).unwrap_or(0);
    let mut rest = Vec::with_capacity(remaining);
    let mut j = start;
    for _ in 0..remaining {
        rest.push(poly[j]);
        j = s.next[j];
    }
    fan(rest.into_iter(), out);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area2(t: [u32; 3], p: &[[f64; 3]]) -> f64 {
        let (a, b, c) = (p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    }

    #[test]
    fn convex_quad_is_a_fan_from_the_first_vertex() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let mut out = Vec::new();
        triangulate(&[0, 1, 2, 3], &p, &mut out, &mut Scratch::default()).unwrap();
        assert_eq!(out, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn non_convex_polygon_triangles_all_positive() {
        // An arrow head whose fan from vertex 0 would leave the polygon.
        let p = [
            [0.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [0.0, 2.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        for rot in 0..4 {
            let poly: Vec<u32> = (0..4).map(|i| ((i + rot) % 4) as u32).collect();
            let mut out = Vec::new();
            triangulate(&poly, &p, &mut out, &mut Scratch::default()).unwrap();
            assert_eq!(out.len(), 2);
            let total: f64 = out.iter().map(|&t| area2(t, &p)).sum();
            assert!(out.iter().all(|&t| area2(t, &p) > 0.0), "{rot}: {out:?}");
            assert_eq!(total, 2.0);
        }
    }

    #[test]
    fn collinear_vertex_gives_no_zero_area_triangle() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        let mut out = Vec::new();
        triangulate(&[0, 1, 2, 3], &p, &mut out, &mut Scratch::default()).unwrap();
        assert_eq!(out.len(), 2);
        assert!(out.iter().all(|&t| area2(t, &p) > 0.0), "{out:?}");
    }

    #[test]
    fn degenerate_polygons_fan() {
        let p = [[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]];
        let mut out = Vec::new();
        triangulate(&[0, 1, 2, 3], &p, &mut out, &mut Scratch::default()).unwrap();
        assert_eq!(out, vec![[0, 1, 2], [0, 2, 3]]);
        out.clear();
        triangulate(&[0, 1, 1, 2], &p, &mut out, &mut Scratch::default()).unwrap();
        assert_eq!(out, vec![[0, 1, 1], [0, 1, 2]]);
    }
}
