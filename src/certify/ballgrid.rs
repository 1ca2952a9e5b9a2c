//! Balls binned in a uniform grid by their bounding boxes: "which balls
//! may hold this point" in a cell's list, whatever the spread of radii (a
//! kd-tree over centres has to search the largest radius around every
//! point). Shared by the verdict and the metrics.

use crate::geom::{Ball, Point3};

/// Most cells along one axis of [`BallGrid`].
const GRID_CELLS_PER_AXIS: usize = 64;

/// Balls binned by the cells their bounding boxes overlap, so that a point
/// meets only the balls of its cell. A ball that would fill more than an
/// eighth of the cells goes to a list every query reads.
pub(crate) struct BallGrid<'a> {
    balls: &'a [Ball],
    lo: Point3,
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    members: Vec<u32>,
    big: Vec<u32>,
}

impl<'a> BallGrid<'a> {
    pub(crate) fn new(balls: &'a [Ball]) -> Self {
        let (lo, hi) = Ball::bounding_box(balls);
        // About one ball per cell, within the cap.
        let per_axis = ((balls.len() as f64).cbrt().ceil() as usize).clamp(1, GRID_CELLS_PER_AXIS);
        let (cell, dims) = grid_shape(lo, hi, per_axis, balls.is_empty());
        let total = dims[0] * dims[1] * dims[2];
        let mut grid = BallGrid {
            balls,
            lo,
            cell,
            dims,
            start: vec![0; total + 1],
            members: Vec::new(),
            big: Vec::new(),
        };
        let ranges: Vec<Option<[(usize, usize); 3]>> = balls
            .iter()
            .map(|b| {
                let r = [0, 1, 2].map(|k| {
                    (
                        grid.index(b.center[k] - b.radius, k),
                        grid.index(b.center[k] + b.radius, k),
                    )
                });
                let cells: usize = r.iter().map(|(a, z)| z - a + 1).product();
                (cells <= total.div_ceil(8).max(8)).then_some(r)
            })
            .collect();
        let each = |r: &[(usize, usize); 3], f: &mut dyn FnMut(usize)| {
            for i in r[0].0..=r[0].1 {
                for j in r[1].0..=r[1].1 {
                    for k in r[2].0..=r[2].1 {
                        f((i * dims[1] + j) * dims[2] + k);
                    }
                }
            }
        };
        for (b, r) in ranges.iter().enumerate() {
            match r {
                Some(r) => each(r, &mut |c| grid.start[c + 1] += 1),
                None => grid.big.push(b as u32),
            }
        }
        for c in 0..total {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        grid.members = vec![0; grid.start[total] as usize];
        // Largest balls first in every list: a point is most often in one
        // of them, and a search stops at the first ball that holds it.
        let by_size = largest_first(balls);
        for &b in &by_size {
            if let Some(r) = &ranges[b as usize] {
                each(r, &mut |c| {
                    grid.members[fill[c] as usize] = b;
                    fill[c] += 1;
                });
            }
        }
        grid.big.sort_by(|&a, &b| {
            balls[b as usize]
                .radius
                .total_cmp(&balls[a as usize].radius)
                .then(a.cmp(&b))
        });
        grid
    }

    /// The cell along axis `k` of coordinate `x`, clamped into the grid.
    fn index(&self, x: f64, k: usize) -> usize {
        cell_index(x, self.lo[k], self.cell, self.dims[k])
    }

    /// The balls that may hold `p`: its cell's and the big ones; none when
    /// `p` lies outside every ball's bounding box.
    pub(crate) fn near(&self, p: Point3) -> impl Iterator<Item = &Ball> + '_ {
        self.near_indexed(p).map(|(_, b)| b)
    }

    /// As [`Self::near`], with each ball's index.
    pub(crate) fn near_indexed(&self, p: Point3) -> impl Iterator<Item = (u32, &Ball)> + '_ {
        let inside = (0..3)
            .all(|k| p[k] >= self.lo[k] && p[k] <= self.lo[k] + self.cell * self.dims[k] as f64);
        let cell = if inside && !self.balls.is_empty() {
            let [i, j, k] = [0, 1, 2].map(|a| self.index(p[a], a));
            (i * self.dims[1] + j) * self.dims[2] + k
        } else {
            0
        };
        let own: &[u32] = if inside && !self.balls.is_empty() {
            &self.members[self.start[cell] as usize..self.start[cell + 1] as usize]
        } else {
            &[]
        };
        own.iter()
            .chain(&self.big)
            .map(move |&b| (b, &self.balls[b as usize]))
    }

    /// Is `p` in a ball (squared distance at most the squared radius)?
    pub(crate) fn covers(&self, p: Point3) -> bool {
        self.near(p).any(|b| b.contains(p))
    }

    /// Does one ball hold all three corners?
    pub(crate) fn holds_triangle(&self, corners: [Point3; 3]) -> bool {
        self.near(corners[0])
            .any(|b| corners.iter().all(|&c| b.contains(c)))
    }
}

/// Cells per ball that [`CoverGrid`] aims at. Finer cells mean shorter
/// lists for the points no ball holds whole, and more cells for each
/// sphere to cross (the build's cost). On the bunny's 12 789 medial balls
/// at 0.00001% (CPU time of 8 metric runs, on a loaded machine), 1 to 4
/// cost within the noise of each other and 8 about a tenth more.
const COVER_CELLS_PER_BALL: f64 = 4.0;

/// Most cells along one axis of [`CoverGrid`] (at most 96³ cells).
const COVER_CELLS_PER_AXIS: usize = 96;

/// No ball in a cell's `full` slot.
const NONE: u32 = u32::MAX;

/// "Is this point in some ball (other than ball `i`)?" for many points: a
/// uniform grid where each cell knows two balls that hold all of it, if
/// any, and lists the balls whose sphere crosses it (largest first). A
/// point in a cell some ball holds is answered at once, any other by the
/// few balls that cross its cell, however deep it is inside large balls
/// (the quality metrics ask this of every sample; [`BallGrid`] lists every
/// ball whose box overlaps a cell, which for medial balls of all sizes is
/// a hundred balls a cell). Exact: the answers are those of
/// [`Ball::contains`] over every ball. A ball spanning more than an eighth
/// of the cells, or not finite, goes to a list every query reads.
pub(crate) struct CoverGrid {
    lo: Point3,
    cell: f64,
    dims: [usize; 3],
    /// Per cell, up to two balls that hold the whole cell (largest first).
    full: Vec<[u32; 2]>,
    start: Vec<u32>,
    /// The balls crossing each cell, copied, with their indices.
    members: Vec<(Ball, u32)>,
    big: Vec<(Ball, u32)>,
}

impl CoverGrid {
    pub(crate) fn new(balls: &[Ball]) -> Self {
        use rayon::prelude::*;
        let finite = |b: &Ball| {
            b.radius >= 0.0 && b.radius.is_finite() && b.center.iter().all(|c| c.is_finite())
        };
        let good: Vec<Ball> = balls.iter().copied().filter(finite).collect();
        let (lo, hi) = Ball::bounding_box(&good);
        let per_axis = ((good.len() as f64 * COVER_CELLS_PER_BALL).cbrt().ceil() as usize)
            .clamp(1, COVER_CELLS_PER_AXIS);
        let (cell, dims) = grid_shape(lo, hi, per_axis, good.is_empty());
        let total = dims[0] * dims[1] * dims[2];
        let index = |x: f64, k: usize| cell_index(x, lo[k], cell, dims[k]);
        // Largest first: a point is most often in one of them, a search
        // stops at the first that holds it, and the `full` slots keep the
        // largest.
        let by_size = largest_first(balls);
        // Per ball (in size order): `None` for the big list, else the
        // cells it crosses and the rows of cells it holds whole
        // (`(first cell, count)` along the last axis).
        type Rows = (Vec<u32>, Vec<(u32, u32)>);
        let per_ball: Vec<Option<Rows>> = by_size
            .par_iter()
            .map(|&b| {
                let ball = &balls[b as usize];
                if !finite(ball) {
                    return None;
                }
                let r = [0, 1, 2].map(|k| {
                    (
                        index(ball.center[k] - ball.radius, k),
                        index(ball.center[k] + ball.radius, k),
                    )
                });
                let cells: usize = r.iter().map(|(a, z)| z - a + 1).product();
                if cells > total.div_ceil(8).max(8) {
                    return None;
                }
                // A cell is widened by a billionth of its side (a point's
                // cell index rounds), and radii by a relative 1e-9 either
                // way, so that rounding never drops a ball from a cell that
                // holds one of its points, nor calls a cell held that
                // holds a point outside.
                let pad = cell * 1e-9;
                let r2 = ball.radius * ball.radius;
                let (reach2, hold2) = (r2 * (1.0 + 1e-9), r2 * (1.0 - 1e-9));
                let (mut crossing, mut held) = (Vec::new(), Vec::new());
                // Nearest and farthest squared distance along axis `a` from
                // the centre to slab `n` of cells.
                let along = |a: usize, n: usize| {
                    let x0 = lo[a] + n as f64 * cell - pad;
                    let x1 = lo[a] + (n + 1) as f64 * cell + pad;
                    let x = ball.center[a];
                    let near = (x0 - x).max(x - x1).max(0.0);
                    let far = (x - x0).max(x1 - x);
                    (near * near, far * far)
                };
                for i in r[0].0..=r[0].1 {
                    let (ni, fi) = along(0, i);
                    for j in r[1].0..=r[1].1 {
                        let (nj, fj) = along(1, j);
                        let row = ((i * dims[1] + j) * dims[2]) as u32;
                        // Along the row, the cells the ball reaches and those
                        // it holds are runs, the second inside the first:
                        // walk in from both ends to the held run.
                        let reaches = |k: usize| ni + nj + along(2, k).0 <= reach2;
                        let holds = |k: usize| fi + fj + along(2, k).1 <= hold2;
                        let (mut a, mut z) = (r[2].0, r[2].1);
                        while a <= z && !reaches(a) {
                            a += 1;
                        }
                        while z >= a && !reaches(z) {
                            if z == 0 {
                                break;
                            }
                            z -= 1;
                        }
                        if a > z || !reaches(z) {
                            continue;
                        }
                        let mut k = a;
                        while k <= z && !holds(k) {
                            crossing.push(row + k as u32);
                            k += 1;
                        }
                        if k > z {
                            continue;
                        }
                        let first = k;
                        let mut last = z;
                        while !holds(last) {
                            crossing.push(row + last as u32);
                            last -= 1;
                        }
                        held.push((row + first as u32, (last - first + 1) as u32));
                    }
                }
                Some((crossing, held))
            })
            .collect();
        let mut full = vec![[NONE; 2]; total];
        let mut big = Vec::new();
        for (&b, rows) in by_size.iter().zip(&per_ball) {
            match rows {
                None => big.push((balls[b as usize], b)),
                Some((_, held)) => {
                    for &(first, n) in held {
                        for slot in &mut full[first as usize..(first + n) as usize] {
                            if slot[0] == NONE {
                                slot[0] = b;
                            } else if slot[1] == NONE {
                                slot[1] = b;
                            }
                        }
                    }
                }
            }
        }
        // A cell two balls hold is answered without its list: it keeps
        // none (deep in a union of large balls, most cells).
        let listed = |c: u32| full[c as usize][1] == NONE;
        let mut start = vec![0u32; total + 1];
        for (crossing, _) in per_ball.iter().flatten() {
            for &c in crossing.iter().filter(|&&c| listed(c)) {
                start[c as usize + 1] += 1;
            }
        }
        for c in 0..total {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut members = vec![
            (
                Ball {
                    center: [0.0; 3],
                    radius: 0.0
                },
                0u32
            );
            start[total] as usize
        ];
        for (&b, rows) in by_size.iter().zip(&per_ball) {
            if let Some((crossing, _)) = rows {
                for &c in crossing.iter().filter(|&&c| listed(c)) {
                    members[fill[c as usize] as usize] = (balls[b as usize], b);
                    fill[c as usize] += 1;
                }
            }
        }
        CoverGrid {
            lo,
            cell,
            dims,
            full,
            start,
            members,
            big,
        }
    }

    /// `p`'s cell, if it is in the grid.
    fn cell_of(&self, p: Point3) -> Option<usize> {
        let inside = (0..3)
            .all(|k| p[k] >= self.lo[k] && p[k] <= self.lo[k] + self.cell * self.dims[k] as f64);
        inside.then(|| {
            let [i, j, k] =
                [0, 1, 2].map(|a| cell_index(p[a], self.lo[a], self.cell, self.dims[a]));
            (i * self.dims[1] + j) * self.dims[2] + k
        })
    }

    /// Is `p` in a ball other than ball `skip`?
    pub(crate) fn covers_except(&self, p: Point3, skip: Option<u32>) -> bool {
        let skip = skip.unwrap_or(NONE);
        let own: &[(Ball, u32)] = match self.cell_of(p) {
            Some(c) => {
                let [a, b] = self.full[c];
                // `b` is another ball than `a`: if `a` is the one skipped,
                // `b` (if any) holds `p`.
                if (a != NONE && a != skip) || b != NONE {
                    return true;
                }
                &self.members[self.start[c] as usize..self.start[c + 1] as usize]
            }
            None => &[],
        };
        own.iter()
            .chain(&self.big)
            .any(|(ball, b)| *b != skip && ball.contains(p))
    }

    /// The distance from `p` to the nearest ball (`|p - c| - r`, at least
    /// 0; infinity with no ball). The nearest ball's point nearest `p` is
    /// on the union's boundary (inside another ball, that ball would be
    /// nearer), so in a cell that no ball holds, whose list has that ball:
    /// the search opens the cells in rings around `p`'s, each only if it
    /// is nearer than the best so far, and stops when the next ring is
    /// farther than that.
    pub(crate) fn gap(&self, p: Point3) -> f64 {
        let consider = |list: &[(Ball, u32)], best: f64| {
            list.iter()
                .filter(|(b, _)| b.radius >= 0.0)
                .map(|(b, _)| crate::geom::dist2(p, b.center).sqrt() - b.radius)
                .fold(best, f64::min)
        };
        let mut best = consider(&self.big, f64::INFINITY);
        let at = [0, 1, 2].map(|a| cell_index(p[a], self.lo[a], self.cell, self.dims[a]) as isize);
        let dims = self.dims.map(|d| d as isize);
        let widest = (0..3)
            .map(|a| at[a].max(dims[a] - 1 - at[a]))
            .max()
            .unwrap_or(0);
        for ring in 0..=widest {
            let range = |a: usize| (at[a] - ring).max(0)..=(at[a] + ring).min(dims[a] - 1);
            for i in range(0) {
                for j in range(1) {
                    let shell = (i - at[0]).abs() == ring || (j - at[1]).abs() == ring;
                    let ks: &[isize] = if shell {
                        &[]
                    } else {
                        &[at[2] - ring, at[2] + ring]
                    };
                    let open = |k: isize, best: f64| {
                        let c = ((i * dims[1] + j) * dims[2] + k) as usize;
                        let (s, e) = (self.start[c] as usize, self.start[c + 1] as usize);
                        if s == e {
                            return best;
                        }
                        let mut d2 = 0.0;
                        for (a, n) in [(0, i), (1, j), (2, k)] {
                            let x0 = self.lo[a] + n as f64 * self.cell;
                            let d = (x0 - p[a]).max(p[a] - x0 - self.cell).max(0.0);
                            d2 += d * d;
                        }
                        // Widened as the cells are (see `new`).
                        if d2.sqrt() <= best + self.cell * 1e-9 {
                            consider(&self.members[s..e], best)
                        } else {
                            best
                        }
                    };
                    if shell {
                        for k in range(2) {
                            best = open(k, best);
                        }
                    } else {
                        for &k in ks.iter().filter(|&&k| (0..dims[2]).contains(&k)) {
                            best = open(k, best);
                        }
                    }
                }
            }
            // Every cell of the next ring is at least `ring` cells from
            // `p`'s (and from `p`, which is in or beyond its cell).
            if best <= ring as f64 * self.cell {
                break;
            }
        }
        best.max(0.0)
    }
}

/// The ball indices, largest radius first (ties: lowest index).
fn largest_first(balls: &[Ball]) -> Vec<u32> {
    let mut by_size: Vec<u32> = (0..balls.len() as u32).collect();
    by_size.sort_by(|&a, &b| {
        balls[b as usize]
            .radius
            .total_cmp(&balls[a as usize].radius)
            .then(a.cmp(&b))
    });
    by_size
}

/// The cube cells of a grid over the box `lo..hi`: their side, `per_axis`
/// of them along the longest side, and how many along each axis (one
/// cell when there is nothing to hold).
fn grid_shape(lo: Point3, hi: Point3, per_axis: usize, empty: bool) -> (f64, [usize; 3]) {
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
    let cell = if extent > 0.0 {
        extent / per_axis as f64
    } else {
        1.0
    };
    let dims = [0, 1, 2].map(|k| {
        if empty {
            1
        } else {
            (((hi[k] - lo[k]) / cell).floor() as usize + 1).min(per_axis)
        }
    });
    (cell, dims)
}

/// The cell along one axis of coordinate `x`, clamped into `0..dim`.
fn cell_index(x: f64, lo: f64, cell: f64, dim: usize) -> usize {
    let i = ((x - lo) / cell).floor();
    if i.is_nan() || i < 0.0 {
        0
    } else {
        (i as usize).min(dim - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// [`CoverGrid`] answers as the brute force over every ball does, on
    /// balls of mixed sizes (some large enough for the big list, some not
    /// finite), for points in and around them, with and without a ball
    /// skipped; and its gap is the brute force's nearest ball.
    #[test]
    fn cover_grid_is_the_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
        for round in 0..30 {
            let mut balls: Vec<Ball> = (0..rng.gen_range(1..400))
                .map(|_| Ball {
                    center: [rng.r#gen(), rng.r#gen(), rng.r#gen()],
                    radius: match rng.gen_range(0..20) {
                        0 => rng.gen_range(0.3..2.0),
                        1..=4 => rng.gen_range(0.05..0.3),
                        _ => rng.gen_range(0.0..0.05),
                    },
                })
                .collect();
            if round % 5 == 0 {
                balls.push(Ball {
                    center: [f64::NAN, 0.5, 0.5],
                    radius: 0.2,
                });
            }
            let grid = CoverGrid::new(&balls);
            for _ in 0..3000 {
                let p: Point3 = [0, 1, 2].map(|_| rng.gen_range(-0.3..1.3));
                let skip = rng.gen_range(0..balls.len()) as u32;
                let brute = balls.iter().any(|b| b.contains(p));
                assert_eq!(
                    grid.covers_except(p, None),
                    brute,
                    "round {round}, point {p:?}"
                );
                let brute = (0..balls.len()).any(|b| b as u32 != skip && balls[b].contains(p));
                assert_eq!(grid.covers_except(p, Some(skip)), brute, "round {round}");
                let brute = balls
                    .iter()
                    .filter(|b| b.radius >= 0.0)
                    .map(|b| crate::geom::dist2(p, b.center).sqrt() - b.radius)
                    .fold(f64::INFINITY, f64::min)
                    .max(0.0);
                assert_eq!(grid.gap(p), brute, "round {round}, point {p:?}");
            }
            // Points on the spheres, where rounding decides.
            for (i, b) in balls.iter().enumerate().take(50) {
                let d: Point3 = [0, 1, 2].map(|_| rng.gen_range(-1.0..1.0));
                let n = crate::geom::norm(d).max(1e-9);
                let p = [0, 1, 2].map(|k| b.center[k] + b.radius * d[k] / n);
                let brute = (0..balls.len()).any(|o| o != i && balls[o].contains(p));
                assert_eq!(grid.covers_except(p, Some(i as u32)), brute);
            }
        }
    }
}
