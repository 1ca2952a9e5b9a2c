//! How large can a triangle be near a sample point? An upper bound per
//! point, for the rule that a Voronoi edge far from every sample point
//! cannot meet the surface (see `candidates::free_edges`).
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

/// Relative growth of the boxes entered in the grid: covers the rounding of
/// their bounds and of the cell indices, which are monotone in the
/// coordinate, so that a point inside a box in exact arithmetic always
/// finds its cell marked.
const BOX_PAD: f64 = 1e-9;

/// Most cells of the finest level, per point.
const CELLS_PER_POINT: usize = 4;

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
            let (s, t): (f64, f64) = (rng.gen(), rng.gen());
            let (s, t) = if s + t > 1.0 {
                (1.0 - s, 1.0 - t)
            } else {
                (s, t)
            };
            let x = [0, 1, 2].map(|k| a[k] + s * (b[k] - a[k]) + t * (c[k] - a[k]));
            let nearest = geom::dist2(x, a)
                .min(geom::dist2(x, b))
                .min(geom::dist2(x, c));
            assert!(
                nearest <= l2 / 3.0 * (1.0 + 1e-12),
                "{a:?} {b:?} {c:?} {x:?}"
            );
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
