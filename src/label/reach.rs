//! How large can a triangle be near a sample point? An upper bound per
//! point, for the rule that a Voronoi edge far from every sample point
//! cannot meet the surface (see `candidates::free_edges`).
//!
//! [`cell_reach_bound`] is the tight one: the largest `R_T` over the
//! triangles that can reach the point's Voronoi cell, each decided by
//! clipping the triangle ([`may_enter_cell`]). [`triangle_size_bound`] is
//! a coarser one from corner distances alone, used to find the points
//! near triangles that cross others.
//!
//! Every point `x` of a triangle `T` lies within `R_T` (its longest edge
//! over `sqrt(3)`, at least the radius of its smallest enclosing disk) of
//! one of its corners `q`. So if `x` has `a` as a nearest sample point,
//! `|x - a| <= R_T` and `|q - a| <= 2 R_T`. The bound at `a` is therefore
//! the largest `R_T` of a triangle with a corner `q` within `2 R_T` of `a`,
//! or anything above it: here the largest `rho_q` (the largest `R_T` at
//! `q`) over the points `q` whose box of half-width `2 rho_q` meets `a`'s
//! cell in a grid of the right level. Each point is entered in at most 8
//! cells of one level (levels double the cell size until a cell holds the
//! box), and a query reads one cell per level: linear in the points.

use super::f32_above;
use crate::geom::{self, Point3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// Relative growth of the boxes entered in the grid: covers the rounding of
/// their bounds and of the cell indices, which are monotone in the
/// coordinate, so that a point inside a box in exact arithmetic always
/// finds its cell marked.
const BOX_PAD: f64 = 1e-9;

/// Most cells of the finest level, per point.
const CELLS_PER_POINT: usize = 4;

/// Relative rounding allowance of [`may_enter_cell`]'s arithmetic, on
/// top of the slack (which it exceeds by six orders of magnitude).
const CELL_ROUNDING: f64 = 1e-12;

/// Most grid cells of [`cell_reach_bound`] per point: cells as wide as a
/// mean edge, unless that makes more.
const REACH_CELLS_PER_POINT: usize = 8;

/// For each point `a`, an upper bound, grown by `grow` and rounded up to
/// `f32`, on `R_T` over every triangle `T` that contains a point `x` whose
/// nearest sample point is `a` (so that `|x - a| <= R_T`, `x` being within
/// `R_T` of a corner of `T`). Those are `a`'s own triangles and the others
/// that may reach its Voronoi cell by [`may_enter_cell`] (with the
/// `slack` of constructed Voronoi vertices); the points a triangle may
/// reach lie within `R_T` of it, and are found in a grid over the points.
/// 0 for a point that no triangle reaches.
///
/// Most triangles of a good mesh reach no cell but their corners': the
/// bound is then the largest of a point's own triangles, where
/// [`triangle_size_bound`] takes every triangle with a corner within
/// `2 R_T`.
pub(crate) fn cell_reach_bound(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    own_r2: &[f64],
    grow: f64,
    slack: f64,
) -> Vec<f32> {
    let n = positions.len();
    let radius: Vec<f64> = own_r2.iter().map(|&r2| r2.sqrt() * grow).collect();
    let mut own = vec![0.0f32; n];
    for (tri, &r) in triangles.iter().zip(&radius) {
        for &v in tri {
            own[v as usize] = own[v as usize].max(f32_above(r));
        }
    }
    if n == 0 {
        return own;
    }
    let grid = PointGrid::new(positions, triangles, &own);
    // In the grid's order, so that nearby points' bounds are near in
    // memory. Non-negative f32 values order like their bits: an atomic
    // maximum.
    let bound: Vec<AtomicU32> = grid
        .start_bound
        .iter()
        .map(|&b| AtomicU32::new(b))
        .collect();
    triangles
        .par_iter()
        .zip(&radius)
        .with_min_len(1024)
        .for_each(|(tri, &r)| {
            let corners = tri.map(|v| positions[v as usize]);
            let bits = f32_above(r).to_bits();
            grid.for_each_near(&corners, r, bits, |i, a| {
                if bound[i].load(Ordering::Relaxed) >= bits || tri.contains(&grid.points[i]) {
                    return;
                }
                if may_enter_cell(a, corners, slack) {
                    bound[i].fetch_max(bits, Ordering::Relaxed);
                }
            });
        });
    for (&v, b) in grid.points.iter().zip(bound) {
        own[v as usize] = f32::from_bits(b.into_inner());
    }
    own
}

/// The points in a uniform grid, cell after cell.
struct PointGrid {
    lo: Point3,
    inv: f64,
    dims: [usize; 3],
    /// Per cell, the start of its points in `points` (one more at the end).
    start: Vec<u32>,
    points: Vec<u32>,
    /// The position of each of `points`: read in runs, not scattered.
    pos: Vec<Point3>,
    /// The bound each of `points` starts with (as `f32` bits). A cell's
    /// points are in increasing order of it: a triangle can only raise a
    /// bound below its own `R_T`, so a scan stops at the first that is not.
    start_bound: Vec<u32>,
    /// The smallest starting bound in each block of `BLOCK^3` cells: a
    /// triangle none of whose blocks holds a smaller one is skipped whole.
    block_least: Vec<u32>,
    block_dims: [usize; 3],
}

/// Cells per block side of [`PointGrid::block_least`].
const BLOCK: usize = 4;

impl PointGrid {
    /// Cells about as wide as the mean edge, or larger when that makes more
    /// than [`REACH_CELLS_PER_POINT`] cells per point.
    fn new(positions: &[Point3], triangles: &[[u32; 3]], own: &[f32]) -> Self {
        let (lo, hi) = geom::bounding_box(positions);
        let ext = [0, 1, 2].map(|k| hi[k] - lo[k]);
        let edges: f64 = triangles
            .iter()
            .map(|t| geom::dist2(positions[t[0] as usize], positions[t[1] as usize]).sqrt())
            .sum();
        let longest = ext[0].max(ext[1]).max(ext[2]);
        let mut g = edges / triangles.len().max(1) as f64;
        if !(g > 0.0 && g.is_finite()) {
            g = if longest > 0.0 { longest } else { 1.0 };
        }
        let cells = |g: f64| -> f64 { ext.iter().map(|&e| (e / g).floor() + 1.0).product() };
        while cells(g) > (REACH_CELLS_PER_POINT * positions.len() + 64) as f64 {
            g *= 2.0;
        }
        let dims = ext.map(|e| (e / g).floor() as usize + 1);
        let mut grid = PointGrid {
            lo,
            inv: 1.0 / g,
            dims,
            start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            points: vec![0; positions.len()],
            pos: Vec::new(),
            start_bound: Vec::new(),
            block_least: Vec::new(),
            block_dims: dims.map(|d| d.div_ceil(BLOCK)),
        };
        let cell_of: Vec<usize> = positions
            .iter()
            .map(|&x| grid.cell([0, 1, 2].map(|k| grid.index(k, x[k]))))
            .collect();
        for &c in &cell_of {
            grid.start[c + 1] += 1;
        }
        for c in 0..grid.start.len() - 1 {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (v, &c) in cell_of.iter().enumerate() {
            grid.points[fill[c] as usize] = v as u32;
            fill[c] += 1;
        }
        for c in 0..grid.start.len() - 1 {
            let cell = &mut grid.points[grid.start[c] as usize..grid.start[c + 1] as usize];
            cell.sort_unstable_by_key(|&v| (own[v as usize].to_bits(), v));
        }
        grid.pos = grid.points.iter().map(|&v| positions[v as usize]).collect();
        grid.start_bound = grid
            .points
            .iter()
            .map(|&v| own[v as usize].to_bits())
            .collect();
        let bd = grid.block_dims;
        grid.block_least = vec![u32::MAX; bd[0] * bd[1] * bd[2]];
        for (&c, &b) in cell_of.iter().zip(own) {
            let (l, rest) = (c % dims[2], c / dims[2]);
            let (j, i) = (rest % dims[1], rest / dims[1]);
            let k = ((i / BLOCK) * bd[1] + j / BLOCK) * bd[2] + l / BLOCK;
            grid.block_least[k] = grid.block_least[k].min(b.to_bits());
        }
        grid
    }

    /// The cell index of coordinate `x` along axis `k`, clamped (monotone
    /// in `x`).
    #[inline]
    fn index(&self, k: usize, x: f64) -> usize {
        let f = (x - self.lo[k]) * self.inv;
        if f >= 1.0 {
            (f as usize).min(self.dims[k] - 1)
        } else {
            0
        }
    }

    #[inline]
    fn cell(&self, [i, j, l]: [usize; 3]) -> usize {
        (i * self.dims[1] + j) * self.dims[2] + l
    }

    /// Calls `f` with the place in `points` and the position of every point
    /// within the box of the triangle grown by `r` (padded for rounding)
    /// whose starting bound is below `bits`.
    fn for_each_near(&self, t: &[Point3; 3], r: f64, bits: u32, mut f: impl FnMut(usize, Point3)) {
        let bounds = |k: usize| {
            let (a, b) = (
                t[0][k].min(t[1][k]).min(t[2][k]),
                t[0][k].max(t[1][k]).max(t[2][k]),
            );
            let pad = BOX_PAD * (r + a.abs().max(b.abs()));
            (a - r - pad, b + r + pad)
        };
        let (lo, hi) = (
            [0, 1, 2].map(|k| bounds(k).0),
            [0, 1, 2].map(|k| bounds(k).1),
        );
        let [x, y, z] = [0, 1, 2].map(|k| (self.index(k, lo[k]), self.index(k, hi[k])));
        let bd = self.block_dims;
        let any_below = (x.0 / BLOCK..=x.1 / BLOCK).any(|bi| {
            (y.0 / BLOCK..=y.1 / BLOCK).any(|bj| {
                (z.0 / BLOCK..=z.1 / BLOCK)
                    .any(|bl| self.block_least[(bi * bd[1] + bj) * bd[2] + bl] < bits)
            })
        });
        if !any_below {
            return;
        }
        for i in x.0..=x.1 {
            for j in y.0..=y.1 {
                let row = self.cell([i, j, z.0]);
                for c in row..=row + z.1 - z.0 {
                    for i in self.start[c] as usize..self.start[c + 1] as usize {
                        if self.start_bound[i] >= bits {
                            break;
                        }
                        let a = self.pos[i];
                        if (0..3).all(|k| a[k] >= lo[k] && a[k] <= hi[k]) {
                            f(i, a);
                        }
                    }
                }
            }
        }
    }
}

/// May the triangle `t` meet the Voronoi cell of the sample point `p` (not
/// one of its corners), or come within the slack of it? `false` only when
/// no point `x` of `t` is nearer `p` than all three corners `q`, allowing
/// `|x - p|^2 - |x - q|^2` (linear in `x`) up to `3 slack D^2`, `D` the
/// largest distance from `p` to a corner. A constructed Voronoi vertex `u`
/// off by up to `slack |u - p|` (the slack's premise, as in Lemma 1) puts
/// a point `x` of the segment from `u` to `p`, or of a Voronoi edge, at
/// most `slack |x - p|` outside the cell, where the difference is at most
/// `2 slack |x - p| |q - p| <= 2 slack D^2`.
pub(crate) fn may_enter_cell(p: Point3, t: [Point3; 3], slack: f64) -> bool {
    let to_p = t.map(|v| geom::dist2(v, p));
    let margin = (3.0 * slack + CELL_ROUNDING) * to_p[0].max(to_p[1]).max(to_p[2]);
    let (e01, e12, e20) = (
        geom::dist2(t[0], t[1]),
        geom::dist2(t[1], t[2]),
        geom::dist2(t[2], t[0]),
    );
    // Row i: at corner i, `|x - p|^2 - |x - q|^2 - margin` for q = corner
    // 0, 1, 2.
    let at = [
        [
            to_p[0] - margin,
            to_p[0] - e01 - margin,
            to_p[0] - e20 - margin,
        ],
        [
            to_p[1] - e01 - margin,
            to_p[1] - margin,
            to_p[1] - e12 - margin,
        ],
        [
            to_p[2] - e20 - margin,
            to_p[2] - e12 - margin,
            to_p[2] - margin,
        ],
    ];
    // Most triangles lie wholly beyond one of the half-planes.
    if (0..3).any(|k| at[0][k] > 0.0 && at[1][k] > 0.0 && at[2][k] > 0.0) {
        return false;
    }
    clipped_is_nonempty(at)
}

/// Is the part of a triangle where three linear functions are all `<= 0`
/// nonempty? `at[i]` holds their values at corner `i`; the triangle is
/// clipped by one function after the other, each vertex of the clipped
/// polygon carrying the three values.
fn clipped_is_nonempty(at: [[f64; 3]; 3]) -> bool {
    // A triangle clipped by three half-planes keeps at most six vertices.
    let mut poly = [[0.0f64; 3]; 6];
    let mut next = [[0.0f64; 3]; 6];
    poly[..3].copy_from_slice(&at);
    let mut len = 3;
    for k in 0..3 {
        let mut kept = 0;
        for i in 0..len {
            let (v, w) = (poly[i], poly[if i + 1 == len { 0 } else { i + 1 }]);
            if v[k] <= 0.0 {
                next[kept] = v;
                kept += 1;
            }
            if (v[k] <= 0.0) != (w[k] <= 0.0) {
                let s = v[k] / (v[k] - w[k]);
                next[kept] = [0, 1, 2].map(|j| v[j] + s * (w[j] - v[j]));
                kept += 1;
            }
        }
        if kept == 0 {
            return false;
        }
        std::mem::swap(&mut poly, &mut next);
        len = kept;
    }
    true
}

/// For each point, an upper bound on `R_T` over every triangle `T` among
/// `which` that contains a point whose nearest sample point is it (see the
/// module documentation), grown by `grow`, rounded up to `f32`; 0 when no
/// such triangle comes near. Points without triangles get the bound of the
/// triangles around them all the same.
pub(crate) fn triangle_size_bound(
    positions: &[Point3],
    triangles: &[[u32; 3]],
    own_r2: &[f64],
    which: impl Fn(usize) -> bool,
    grow: f64,
) -> Vec<f32> {
    let n = positions.len();
    let mut rho = vec![0.0f64; n];
    for (t, tri) in triangles.iter().enumerate() {
        if !which(t) {
            continue;
        }
        let r = own_r2[t].sqrt() * grow;
        for &v in tri {
            rho[v as usize] = rho[v as usize].max(r);
        }
    }
    if n == 0 {
        return Vec::new();
    }
    let (lo, hi) = geom::bounding_box(positions);
    let ext = [0, 1, 2].map(|k| hi[k] - lo[k]);
    let grid = Levels::new(lo, ext, &rho, n);
    let mut levels = grid.empty_cells();
    for (q, &r) in positions.iter().zip(&rho) {
        if r > 0.0 {
            grid.enter(&mut levels, *q, r);
        }
    }
    let level_max: Vec<f64> = levels
        .iter()
        .map(|cells| cells.iter().fold(0.0, |m: f64, &x| m.max(x)))
        .collect();
    positions
        .iter()
        .map(|&a| f32_above(grid.query(&levels, &level_max, a)))
        .collect()
}

/// The grid levels: level `k` has cells of size `g 2^k` from `lo`.
struct Levels {
    lo: Point3,
    /// Per level, the cell size and its inverse.
    size: Vec<f64>,
    inv: Vec<f64>,
    dims: Vec<[usize; 3]>,
}

impl Levels {
    fn new(lo: Point3, ext: [f64; 3], rho: &[f64], n: usize) -> Self {
        let mut sizes: Vec<f64> = rho.iter().copied().filter(|&r| r > 0.0).collect();
        // The finest cells hold the box of a small triangle's corner (a
        // tenth of them are smaller), unless that makes too many cells.
        let mut g = if sizes.is_empty() {
            1.0
        } else {
            let k = sizes.len() / 10;
            4.0 * *sizes.select_nth_unstable_by(k, f64::total_cmp).1
        };
        let longest = ext[0].max(ext[1]).max(ext[2]);
        if g <= 0.0 || !g.is_finite() {
            g = if longest > 0.0 { longest } else { 1.0 };
        }
        let cells = |g: f64| -> f64 { ext.iter().map(|&e| (e / g).floor() + 1.0).product() };
        while cells(g) > (CELLS_PER_POINT * n + 64) as f64 {
            g *= 2.0;
        }
        let mut dims = Vec::new();
        loop {
            let k = dims.len() as i32;
            let d = ext.map(|e| (e / (g * f64::powi(2.0, k))).floor() as usize + 1);
            dims.push(d);
            if d == [1, 1, 1] {
                break;
            }
        }
        let size: Vec<f64> = (0..dims.len())
            .map(|k| g * f64::powi(2.0, k as i32))
            .collect();
        let inv = size.iter().map(|s| 1.0 / s).collect();
        Levels {
            lo,
            size,
            inv,
            dims,
        }
    }

    fn empty_cells(&self) -> Vec<Vec<f64>> {
        self.dims
            .iter()
            .map(|d| vec![0.0; d[0] * d[1] * d[2]])
            .collect()
    }

    /// The cell index of coordinate `x` along axis `k` at `level`, clamped
    /// (monotone in `x`).
    #[inline]
    fn index(&self, level: usize, k: usize, x: f64) -> usize {
        let f = (x - self.lo[k]) * self.inv[level];
        if f >= 1.0 {
            (f as usize).min(self.dims[level][k] - 1)
        } else {
            0
        }
    }

    /// Enters `rho` in every cell of the right level that meets the box of
    /// half-width `2 rho` around `q`.
    fn enter(&self, levels: &mut [Vec<f64>], q: Point3, rho: f64) {
        let top = self.dims.len() - 1;
        let level = (0..=top)
            .find(|&k| self.size[k] >= 0.25 * rho)
            .unwrap_or(top);
        let d = self.dims[level];
        let range = |k: usize| {
            let pad = BOX_PAD * (2.0 * rho + q[k].abs() + self.lo[k].abs());
            let half = 2.0 * rho + pad;
            (
                self.index(level, k, q[k] - half),
                self.index(level, k, q[k] + half),
            )
        };
        let (x, y, z) = (range(0), range(1), range(2));
        let cells = &mut levels[level];
        for i in x.0..=x.1 {
            for j in y.0..=y.1 {
                for l in z.0..=z.1 {
                    let c = &mut cells[(i * d[1] + j) * d[2] + l];
                    *c = c.max(rho);
                }
            }
        }
    }

    /// The largest value entered in the cells containing `a`.
    fn query(&self, levels: &[Vec<f64>], level_max: &[f64], a: Point3) -> f64 {
        let mut best = 0.0f64;
        for (level, cells) in levels.iter().enumerate() {
            if level_max[level] <= best {
                continue;
            }
            let d = self.dims[level];
            let [i, j, l] = [0, 1, 2].map(|k| self.index(level, k, a[k]));
            best = best.max(cells[(i * d[1] + j) * d[2] + l]);
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Every point of a triangle lies within `R_T` of a corner, the fact
    /// the bound rests on.
    #[test]
    fn every_point_of_a_triangle_is_near_a_corner() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        for i in 0..20_000 {
            let mut p = || [0; 3].map(|_| rng.gen_range(-1.0..1.0));
            let (a, b, c) = (p(), p(), p());
            // Flat and obtuse ones too.
            let c = if i % 3 == 0 {
                [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]) + 0.01 * c[k])
            } else {
                c
            };
            let l2 = geom::dist2(a, b)
                .max(geom::dist2(b, c))
                .max(geom::dist2(c, a));
            let x = point_in_triangle(&mut rng, [a, b, c]);
            let nearest = geom::dist2(x, a)
                .min(geom::dist2(x, b))
                .min(geom::dist2(x, c));
            assert!(
                nearest <= l2 / 3.0 * (1.0 + 1e-12),
                "{a:?} {b:?} {c:?} {x:?}"
            );
        }
    }

    /// A uniformly random point of the triangle.
    fn point_in_triangle(rng: &mut impl Rng, [a, b, c]: [Point3; 3]) -> Point3 {
        let (s, t): (f64, f64) = (rng.r#gen(), rng.r#gen());
        let (s, t) = if s + t > 1.0 {
            (1.0 - s, 1.0 - t)
        } else {
            (s, t)
        };
        [0, 1, 2].map(|k| a[k] + s * (b[k] - a[k]) + t * (c[k] - a[k]))
    }

    fn random_point(rng: &mut impl Rng) -> Point3 {
        [0; 3].map(|_| rng.gen_range(-1.0..1.0))
    }

    /// Every triangle with a sampled point nearer `p` than all its corners
    /// is kept, and many are dropped.
    #[test]
    fn cell_filter_keeps_every_triangle_that_reaches_the_cell() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(47);
        let (mut reaching, mut dropped) = (0, 0);
        for case in 0..4000 {
            let t = [0; 3].map(|_| random_point(&mut rng));
            // Points anywhere, on the triangle's plane, and far away.
            let p = match case % 3 {
                0 => random_point(&mut rng),
                1 => {
                    let (s, r) = (rng.r#gen::<f64>(), rng.r#gen::<f64>() * 0.5);
                    [0, 1, 2].map(|k| t[0][k] + s * (t[1][k] - t[0][k]) + r * (t[2][k] - t[0][k]))
                }
                _ => random_point(&mut rng).map(|x| 3.0 * x),
            };
            let reaches = (0..=40).any(|i| {
                (0..=40 - i).any(|j| {
                    let (a, b) = (f64::from(i) / 40.0, f64::from(j) / 40.0);
                    let x: Point3 = [0, 1, 2]
                        .map(|k| t[0][k] + a * (t[1][k] - t[0][k]) + b * (t[2][k] - t[0][k]));
                    t.iter().all(|&q| geom::dist2(x, p) < geom::dist2(x, q))
                })
            });
            let kept = may_enter_cell(p, t, 1e-6);
            assert!(kept || !reaches, "case {case}: {t:?}, p {p:?}");
            reaching += usize::from(reaches);
            dropped += usize::from(!kept);
        }
        assert!(
            reaching > 200 && dropped > 1000,
            "{reaching} reaching, {dropped} dropped"
        );
    }

    #[test]
    fn clipping_finds_where_all_three_functions_are_negative() {
        // Each corner fails one function; the middle passes all three.
        assert!(clipped_is_nonempty([
            [1.0, -1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [-1.0, -1.0, 1.0]
        ]));
        // No function alone excludes the triangle, but the first needs
        // barycentric lambda_1 >= 0.55 and the second lambda_0 >= 0.55.
        assert!(!clipped_is_nonempty([
            [1.1, -0.9, -1.0],
            [-0.9, 1.1, -1.0],
            [1.1, 1.1, -1.0]
        ]));
        // Touching in one point of an edge counts as meeting.
        assert!(clipped_is_nonempty([
            [1.0, -1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [1.0, 1.0, -1.0]
        ]));
    }

    /// The reach bound against its definition, over all pairs: the same
    /// `f32` for every point.
    #[test]
    fn cell_reach_bound_is_the_brute_force_one() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        let mut meshes = vec![
            crate::shapes::torus(1.0, 0.4, 24, 12),
            crate::shapes::demo_shape(),
            crate::shapes::cuboid([0.0; 3], [5.0, 1.0, 0.2]),
        ];
        for rel in ["organic/bunny_closed_453v.obj", "cad/plate_holes_g5.stl"] {
            let path = crate::testdata::mesh_path(rel);
            meshes.push(crate::mesh::load(&path, None, &crate::Settings::default()).unwrap());
        }
        for (i, m) in meshes.iter().enumerate() {
            let mut pos = m.positions.clone();
            if i < 3 {
                for p in &mut pos {
                    for x in p.iter_mut() {
                        *x += rng.gen_range(-0.01..0.01);
                    }
                }
            }
            let r2 = super::super::own_r2(&pos, &m.triangles);
            let (grow, slack) = (1.0 + 1e-6, 1e-6);
            let fast = cell_reach_bound(&pos, &m.triangles, &r2, grow, slack);
            let mut reaching = 0;
            for (a, &b) in fast.iter().enumerate() {
                let mut want = 0.0f32;
                for (t, tri) in m.triangles.iter().enumerate() {
                    let corners = tri.map(|v| pos[v as usize]);
                    let mine = tri.contains(&(a as u32));
                    if mine || may_enter_cell(pos[a], corners, slack) {
                        want = want.max(f32_above(r2[t].sqrt() * grow));
                        reaching += usize::from(!mine);
                    }
                }
                assert_eq!(b, want, "mesh {i}, point {a}");
            }
            if i >= 3 {
                assert!(reaching > 0, "mesh {i}: no triangle reaches another cell");
            }
        }
    }

    /// The bound's promise on a real mesh: a point of a triangle lies
    /// within the bound of its nearest sample point, and that bound is at
    /// least the triangle's `R_T`.
    #[test]
    fn points_of_triangles_are_within_their_nearest_samples_bound() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(24);
        for rel in ["organic/dragon_closed_50000v.obj", "cad/fandisk_7229v.off"] {
            let path = crate::testdata::mesh_path(rel);
            let m = crate::mesh::load(&path, None, &crate::Settings::default()).unwrap();
            let r2 = super::super::own_r2(&m.positions, &m.triangles);
            let bound = cell_reach_bound(&m.positions, &m.triangles, &r2, 1.0, 1e-6);
            let tree = crate::geom::kdtree::KdTree::new(&m.positions);
            for _ in 0..20_000 {
                let t = rng.gen_range(0..m.triangles.len());
                let [a, b, c] = m.triangles[t].map(|v| m.positions[v as usize]);
                let x = point_in_triangle(&mut rng, [a, b, c]);
                // A corner lies within R_T, so the nearest sample does.
                let mut found = Vec::new();
                tree.within(x, r2[t] * (1.0 + 1e-9), &mut found);
                let near = *found
                    .iter()
                    .min_by(|&&p, &&q| {
                        geom::dist2(x, m.positions[p as usize])
                            .total_cmp(&geom::dist2(x, m.positions[q as usize]))
                    })
                    .expect("a corner within R_T");
                let d = geom::dist2(x, m.positions[near as usize]).sqrt();
                let rt = r2[t].sqrt();
                let bn = f64::from(bound[near as usize]);
                assert!(
                    bn >= rt && bn >= d,
                    "{rel}: triangle {t}, point {near}: {bn} < {rt} or {d}"
                );
            }
        }
    }

    /// The grid's bound against the definition, by brute force.
    #[test]
    fn the_bound_covers_every_triangle_within_reach() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
        for m in [
            crate::shapes::torus(1.0, 0.4, 24, 12),
            crate::shapes::demo_shape(),
            crate::shapes::cuboid([0.0; 3], [5.0, 1.0, 0.2]),
        ] {
            // Random sizes: move the vertices a little.
            let mut pos = m.positions.clone();
            for p in &mut pos {
                for x in p.iter_mut() {
                    *x += rng.gen_range(-0.01..0.01);
                }
            }
            let r2 = super::super::own_r2(&pos, &m.triangles);
            let bound = triangle_size_bound(&pos, &m.triangles, &r2, |_| true, 1.0);
            for (a, &b) in pos.iter().zip(&bound) {
                for (t, tri) in m.triangles.iter().enumerate() {
                    let rt = r2[t].sqrt();
                    if tri
                        .iter()
                        .any(|&q| geom::dist2(pos[q as usize], *a) <= 4.0 * r2[t])
                    {
                        assert!(f64::from(b) >= rt, "{a:?}: {b} < {rt}");
                    }
                }
            }
        }
    }
}
