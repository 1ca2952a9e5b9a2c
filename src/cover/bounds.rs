//! Lower bounds on the optimum of a subproblem (Section 3).
//!
//! Both bounds are evaluated from multipliers `u >= 0` (one per point) as an
//! exact expression; nothing depends on a solver having converged:
//!
//! * **Lagrangian (LP) bound.** For any `u >= 0`,
//!   `L(u) = sum_p u_p + sum_b min(0, 1 - sum_{p in b} u_p)` is at most the
//!   LP optimum, hence at most the integer optimum: for a cover `x`,
//!   `sum_b x_b >= sum_b x_b + sum_p u_p (1 - sum_{b ∋ p} x_b)` and the right
//!   side is at least `L(u)` for every `x` in `[0,1]`. Subgradient ascent
//!   (Polyak steps towards the known upper bound) drives `L(u)` towards the
//!   LP optimum; the best value seen is kept.
//! * **Share bound (Theorem 4).** `u_p = share(p) = 1 / max_{b ∋ p} |b|`
//!   satisfies `sum_{p in b} u_p <= 1` for every ball, so `L(u) = sum_p
//!   share(p)`: the share bound is the Lagrangian bound at this particular
//!   dual-feasible point, which is also where the ascent starts (so the LP
//!   bound is never below it).
//!
//! Callers round up with a tolerance: `ceil(L - tol * (1 + |L|))`.

#![allow(clippy::needless_range_loop)] // index loops over parallel arrays

use std::sync::Mutex;

use rayon::prelude::*;

use super::deadline::Deadline;
use super::sub::Sub;

/// `share(p)` for every local point, w.r.t. the balls of `s`.
pub(crate) fn shares(s: &Sub) -> Vec<f64> {
    (0..s.np())
        .map(|p| {
            let m = s
                .point(p)
                .iter()
                .map(|&b| s.ball_len(b as usize))
                .max()
                .unwrap_or(1);
            1.0 / m as f64
        })
        .collect()
}

/// `sum_p share(p)` over the points of `s`.
pub(crate) fn share_sum(s: &Sub) -> f64 {
    shares(s).iter().sum()
}

/// `L(u)` and, through `x`, the balls with negative reduced cost (see
/// [`Packed::value`]; this packs `s` for a single evaluation).
#[cfg(any(test, feature = "highs"))]
pub(crate) fn lagrangian_value(s: &Sub, u: &[f64], x: &mut [bool]) -> f64 {
    Packed::new(s).value(u, x)
}

/// Matrices with fewer entries are evaluated on one thread.
const PARALLEL_NNZ: usize = 100_000;

/// Balls whose sums [`Packed`] interleaves.
const LANES: usize = 8;

/// The rows of a [`Packed`] matrix in groups of [`LANES`] consecutive
/// rows. The first `c` entries of the rows of a group (`c` its shortest
/// row's length) are interleaved, entry `i` of row `k` at `inter[start + i
/// * LANES + k]`, so one step of the inner loop reads one short run of
/// indices for all the lanes; the rest of each row (its tail, short since
/// rows are sorted by length) follows in `tails`. A last group of fewer
/// than [`LANES`] rows is all tails.
struct Layout<I> {
    /// Group `g` is `inter[ioff[g]..ioff[g + 1]]`.
    inter: Vec<I>,
    ioff: Vec<u32>,
    /// The tail of row `k` is `tails[toff[k]..toff[k + 1]]`.
    tails: Vec<I>,
    toff: Vec<u32>,
    /// The rows again in ball order, compact (ball `b` is
    /// `plain[poff[b]..poff[b + 1]]`), for [`Packed::count`].
    plain: Vec<I>,
    poff: Vec<u32>,
}

impl<I: Index> Layout<I> {
    /// Lays out the rows of `s` in the order `order` (by length),
    /// converting indices with `conv`.
    fn new(s: &Sub, order: &[u32], conv: impl Fn(u32) -> I) -> Layout<I> {
        let rows: Vec<&[u32]> = order.iter().map(|&b| s.ball(b as usize)).collect();
        let mut l = Layout {
            inter: Vec::with_capacity(s.nnz()),
            ioff: vec![0],
            tails: Vec::new(),
            toff: vec![0],
            plain: Vec::with_capacity(s.nnz()),
            poff: vec![0],
        };
        for b in 0..s.nb() {
            l.plain.extend(s.ball(b).iter().map(|&p| conv(p)));
            l.poff.push(l.plain.len() as u32);
        }
        for group in rows.chunks(LANES) {
            let common = if group.len() == LANES {
                group.iter().map(|r| r.len()).min().unwrap_or(0)
            } else {
                0
            };
            for i in 0..common {
                l.inter.extend(group.iter().map(|r| conv(r[i])));
            }
            l.ioff.push(l.inter.len() as u32);
            for r in group {
                l.tails.extend(r[common..].iter().map(|&p| conv(p)));
                l.toff.push(l.tails.len() as u32);
            }
        }
        l
    }

    /// Adds 1 to `cnt[p]` for every point `p` of every ball `first + k`
    /// with `x[k]`.
    fn count(&self, first: usize, x: &[bool], cnt: &mut [u32]) {
        for (k, _) in x.iter().enumerate().filter(|e| *e.1) {
            let b = first + k;
            for &p in &self.plain[self.poff[b] as usize..self.poff[b + 1] as usize] {
                cnt[p.at()] += 1;
            }
        }
    }

    /// As [`count`](Self::count) from ball 0, for large matrices
    /// (`parallel`) in two halves of the balls at once, the second into its
    /// own counts, then added (integers: the same result).
    fn count_all(&self, x: &[bool], cnt: &mut [u32], parallel: bool) {
        if !parallel {
            return self.count(0, x, cnt);
        }
        let h = x.len() / 2;
        let mut second = vec![0u32; cnt.len()];
        rayon::join(
            || self.count(0, &x[..h], cnt),
            || self.count(h, &x[h..], &mut second),
        );
        cnt.iter_mut().zip(&second).for_each(|(c, &d)| *c += d);
    }

    /// `r[k] = 1 - sum_{p in row k} u_p` for every row, in parallel chunks
    /// of groups for large matrices (`parallel`).
    fn reduced_costs(&self, u: &[f64], r: &mut [f64], parallel: bool) {
        const GROUPS: usize = 32;
        let groups = |first: usize, r: &mut [f64]| {
            for (k, rg) in r.chunks_mut(LANES).enumerate() {
                self.group(u, first + k, rg);
            }
        };
        if parallel {
            r.par_chunks_mut(GROUPS * LANES)
                .enumerate()
                .for_each(|(i, rs)| groups(i * GROUPS, rs));
        } else {
            groups(0, r);
        }
    }

    /// The reduced costs of the rows of group `g`. Each sum runs over its
    /// row in order, but the sums of the group advance together: the
    /// additions of one row depend on each other, those of different rows
    /// do not, so the processor overlaps them instead of waiting for each
    /// addition in turn.
    #[inline]
    fn group(&self, u: &[f64], g: usize, r: &mut [f64]) {
        // `Sum for f64` starts from -0.0.
        let mut acc = [-0.0f64; LANES];
        let block = &self.inter[self.ioff[g] as usize..self.ioff[g + 1] as usize];
        for e in block.chunks_exact(LANES) {
            for k in 0..LANES {
                acc[k] += u[e[k].at()];
            }
        }
        let first = g * LANES;
        for (k, rk) in r.iter_mut().enumerate() {
            let t = &self.tails[self.toff[first + k] as usize..self.toff[first + k + 1] as usize];
            for &p in t {
                acc[k] += u[p.at()];
            }
            *rk = 1.0 - acc[k];
        }
    }
}

/// Point indices of a [`Packed`] matrix: `u16` when the points fit (half
/// the memory traffic of the inner loop), else `u32`.
enum PackedIdx {
    U16(Layout<u16>),
    U32(Layout<u32>),
}

/// The ball rows of a subproblem packed for the Lagrangian's inner loop.
/// Rows are stored by increasing length (ties: lowest index), so the sums
/// that advance together have about equal lengths (see [`Layout`]); each
/// row keeps its points in their order, so every sum is added in the same
/// order as a plain per-ball sum and the values are bit for bit the same.
pub(crate) struct Packed {
    /// Packed row of each ball.
    pos: Vec<u32>,
    nnz: usize,
    idx: PackedIdx,
    /// Packed number of each point (see [`point_order`]).
    perm: Vec<u32>,
    /// `u` and the cover counts by packed point number.
    scratch: Mutex<(Vec<f64>, Vec<u32>)>,
}

/// A numbering of the points of `s` in which each ball's points are close
/// together: balls are visited breadth first (a ball's neighbours share a
/// point with it), and points are numbered as they are first met. The
/// Lagrangian reads `u` at the points of each ball; with this numbering
/// they lie in a few cache lines instead of spread over all of `u`.
fn point_order(s: &Sub) -> Vec<u32> {
    let (mut perm, mut next) = (vec![u32::MAX; s.np()], 0u32);
    let mut seen = vec![false; s.nb()];
    let mut queue = std::collections::VecDeque::new();
    for start in 0..s.nb() {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        queue.push_back(start);
        while let Some(b) = queue.pop_front() {
            for &p in s.ball(b) {
                if perm[p as usize] != u32::MAX {
                    continue;
                }
                perm[p as usize] = next;
                next += 1;
                for &c in s.point(p as usize) {
                    if !seen[c as usize] {
                        seen[c as usize] = true;
                        queue.push_back(c as usize);
                    }
                }
            }
        }
    }
    perm
}

impl Packed {
    /// Packs the ball rows of `s`.
    pub(crate) fn new(s: &Sub) -> Packed {
        let mut order: Vec<u32> = (0..s.nb() as u32).collect();
        order.sort_unstable_by_key(|&b| (s.ball_len(b as usize), b));
        let mut pos = vec![0u32; s.nb()];
        for (k, &b) in order.iter().enumerate() {
            pos[b as usize] = k as u32;
        }
        let perm = point_order(s);
        let idx = if s.np() <= 1 << 16 {
            PackedIdx::U16(Layout::new(s, &order, |p| perm[p as usize] as u16))
        } else {
            PackedIdx::U32(Layout::new(s, &order, |p| perm[p as usize]))
        };
        Packed {
            pos,
            nnz: s.nnz(),
            idx,
            scratch: Mutex::new((vec![0.0; s.np()], vec![0; s.np()])),
            perm,
        }
    }

    /// `cnt[p] = #{b ∋ p : x[b]}` for every point (`cnt` is overwritten).
    pub(crate) fn count(&self, x: &[bool], cnt: &mut [u32]) {
        let mut scratch = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let packed_cnt = &mut scratch.1;
        packed_cnt.iter_mut().for_each(|c| *c = 0);
        let parallel = self.nnz >= PARALLEL_NNZ;
        match &self.idx {
            PackedIdx::U16(l) => l.count_all(x, packed_cnt, parallel),
            PackedIdx::U32(l) => l.count_all(x, packed_cnt, parallel),
        }
        for (c, &q) in cnt.iter_mut().zip(&self.perm) {
            *c = packed_cnt[q as usize];
        }
    }

    /// `L(u)` and, through `x`, the balls with negative reduced cost.
    ///
    /// The reduced costs `1 - sum_{p in b} u_p` are computed in any order
    /// (in parallel for large matrices), each sum over its ball's points in
    /// order; they are then added in ball order: below [`PARALLEL_NNZ`]
    /// entries the negative ones onto `sum_p u_p`, else in chunks of 256
    /// balls, each from 0, and the chunk sums onto `sum_p u_p`. The value
    /// does not depend on the number of threads.
    pub(crate) fn value(&self, u: &[f64], x: &mut [bool]) -> f64 {
        const CHUNK: usize = 256;
        let mut r = vec![0.0; self.pos.len()];
        let parallel = self.nnz >= PARALLEL_NNZ;
        {
            let mut scratch = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
            let pu = &mut scratch.0;
            for (&v, &q) in u.iter().zip(&self.perm) {
                pu[q as usize] = v;
            }
            match &self.idx {
                PackedIdx::U16(l) => l.reduced_costs(pu, &mut r, parallel),
                PackedIdx::U32(l) => l.reduced_costs(pu, &mut r, parallel),
            }
        }
        let mut l: f64 = u.iter().sum();
        // The balls `first..` of one chunk: their signs in `xs`, the
        // negative reduced costs added to `part` in order.
        let chunk = |first: usize, xs: &mut [bool], mut part: f64| {
            for (k, xb) in xs.iter_mut().enumerate() {
                let rb = r[self.pos[first + k] as usize];
                *xb = rb < 0.0;
                if rb < 0.0 {
                    part += rb;
                }
            }
            part
        };
        if !parallel {
            return chunk(0, x, l);
        }
        let parts: Vec<f64> = x
            .chunks_mut(CHUNK)
            .enumerate()
            .map(|(i, xs)| chunk(i * CHUNK, xs, 0.0))
            .collect();
        l += parts.iter().sum::<f64>();
        l
    }
}

/// A packed point index.
trait Index: Copy + Sync {
    fn at(self) -> usize;
}

impl Index for u16 {
    #[inline]
    fn at(self) -> usize {
        self as usize
    }
}

impl Index for u32 {
    #[inline]
    fn at(self) -> usize {
        self as usize
    }
}

/// Rounds a fractional lower bound up, after subtracting a relative
/// tolerance that absorbs floating-point error
/// (`CoverSettings::bound_tolerance` is the one the solver uses).
///
/// ```
/// use ballcover::cover::ceil_bound;
/// assert_eq!(ceil_bound(3.0000000001, 1e-9), 3);
/// assert_eq!(ceil_bound(3.2, 1e-9), 4);
/// ```
pub fn ceil_bound(l: f64, tol: f64) -> usize {
    let v = (l - tol * (1.0 + l.abs())).ceil();
    if v.is_finite() && v > 0.0 {
        v as usize
    } else {
        0
    }
}

// Controls of the subgradient ascent. They are not tolerances: every
// iterate's Lagrangian value is a valid lower bound whatever they are (the
// bound is rounded with `CoverSettings::bound_tolerance`, the one tolerance
// that touches validity), so they only trade the ascent's speed against
// its strength. Fixed, with the values tuned on the shared meshes.
/// An improvement smaller than this is not one (f64 noise in a sum of
/// multipliers); also the margin for "ceil(best) already reaches the upper
/// bound".
const ASCENT_EPS: f64 = 1e-9;
/// Polyak's step uses at least this gap between the target and the current
/// value, so that the step never vanishes when they meet.
const MIN_POLYAK_GAP: f64 = 1e-3;
/// Steps without improvement before the step scale is halved.
const STALL_STEPS: usize = 30;
/// The ascent stops once the step scale falls below this.
const MIN_STEP_SCALE: f64 = 1e-4;

/// The best Lagrangian bound found (a valid lower bound on the optimum of
/// `s`, before rounding), starting from the shares, with at most `iters`
/// subgradient steps. `ub` is a known cover size (the Polyak target).
///
/// The returned value is the larger of the best `L(u)`
/// seen and the value of a dual-feasible repair of the best `u` (see
/// [`dual_repair`]); both are exact expressions of multipliers `u >= 0`, so
/// the bound is valid whether or not the ascent converged.
pub(crate) fn lagrangian_bound(s: &Sub, ub: f64, iters: usize, deadline: Deadline) -> f64 {
    let mut u = shares(s);
    // One packed copy for the ascent and the repair.
    let packed = Packed::new(s);
    let best = subgradient_packed(s, &packed, &mut u, ub, iters, deadline, None);
    best.max(dual_repair(s, &packed, &mut u))
}

/// Lagrangian multipliers `u >= 0` of the points of `inst` (by index),
/// from the shares and at most `iterations` subgradient steps with the
/// cover size `ub` as the target, stopping at the wall-clock limit
/// `time_limit_s` (seconds; infinite for none). The best `u` seen.
///
/// For a bound over a larger family of balls than `inst`'s (the rounds'
/// representative candidates stand for all of them): any `u >= 0` made
/// dual feasible over that family proves `sum_p u_p`, however it was found.
///
/// ```
/// use ballcover::cover::{lagrangian_multipliers, Instance};
/// // Three points on a path of two balls: {0, 1} and {1, 2}.
/// let inst = Instance::from_ball_lists(3, &[vec![0, 1], vec![1, 2]]).unwrap();
/// let u = lagrangian_multipliers(&inst, 2, 100, f64::INFINITY);
/// assert_eq!(u.len(), 3);
/// assert!(u.iter().all(|&x| x >= 0.0));
/// ```
pub fn lagrangian_multipliers(
    inst: &super::Instance,
    ub: usize,
    iterations: usize,
    time_limit_s: f64,
) -> Vec<f64> {
    let s = Sub::from_instance(inst);
    let mut u = shares(&s);
    let deadline = Deadline::after(std::time::Instant::now(), time_limit_s);
    let packed = Packed::new(&s);
    subgradient_packed(&s, &packed, &mut u, ub as f64, iterations, deadline, None);
    // `Sub` keeps every point of the instance, in order.
    let mut out = vec![0.0; inst.num_points()];
    for (k, &p) in s.points.iter().enumerate() {
        out[p as usize] = u[k];
    }
    out
}

/// Makes `u >= 0` dual feasible (`sum_{p in b} u_p <= 1` for every ball)
/// and then maximal, and returns its Lagrangian value (a valid bound; for a
/// feasible `u` it is `sum_p u_p`). First every `u_p` is divided by the
/// largest load `sum_{q in b} u_q` over the balls `b` containing `p` (when
/// above 1); then, points with the fewest balls first (ties: lowest
/// index), each `u_p` is raised by the smallest slack of its balls.
pub(crate) fn dual_repair(s: &Sub, packed: &Packed, u: &mut [f64]) -> f64 {
    let load = |u: &[f64], b: usize| s.ball(b).iter().map(|&p| u[p as usize]).sum::<f64>();
    let loads: Vec<f64> = (0..s.nb()).map(|b| load(u, b)).collect();
    for p in 0..s.np() {
        let m = s
            .point(p)
            .iter()
            .map(|&b| loads[b as usize])
            .fold(1.0, f64::max);
        u[p] /= m;
    }
    let mut slack: Vec<f64> = (0..s.nb()).map(|b| 1.0 - load(u, b)).collect();
    let mut order: Vec<u32> = (0..s.np() as u32).collect();
    order.sort_unstable_by_key(|&p| (s.point_len(p as usize), p));
    for p in order {
        let p = p as usize;
        let d = s
            .point(p)
            .iter()
            .map(|&b| slack[b as usize])
            .fold(f64::INFINITY, f64::min);
        if d > 0.0 && d.is_finite() {
            u[p] += d;
            for &b in s.point(p) {
                slack[b as usize] -= d;
            }
        }
    }
    let mut x = vec![false; s.nb()];
    packed.value(u, &mut x)
}

/// Subgradient ascent from `u` (left at the best multipliers found);
/// returns the best `L(u)`. With `xbar`, also the average over the
/// iterations of the Lagrangian solutions `x` (a rough LP primal).
pub(crate) fn subgradient(
    s: &Sub,
    u: &mut [f64],
    ub: f64,
    iters: usize,
    deadline: Deadline,
    xbar: Option<&mut [f64]>,
) -> f64 {
    subgradient_packed(s, &Packed::new(s), u, ub, iters, deadline, xbar)
}

/// [`subgradient`] over the packed rows `packed` of `s`.
fn subgradient_packed(
    s: &Sub,
    packed: &Packed,
    u: &mut [f64],
    ub: f64,
    iters: usize,
    deadline: Deadline,
    mut xbar: Option<&mut [f64]>,
) -> f64 {
    let mut x = vec![false; s.nb()];
    let mut cur = packed.value(u, &mut x);
    let mut best = cur;
    let mut u_best = u.to_vec();
    let mut lambda = 2.0;
    let mut stall = 0;
    let mut g = vec![0.0; s.np()];
    let mut cnt = vec![0u32; s.np()];
    let mut n_avg = 0usize;
    if let Some(xb) = xbar.as_deref_mut() {
        xb.iter_mut().for_each(|v| *v = 0.0);
    }
    for it in 0..iters {
        if let Some(xb) = xbar.as_deref_mut() {
            for b in 0..s.nb() {
                if x[b] {
                    xb[b] += 1.0;
                }
            }
            n_avg += 1;
        }
        if best > ub - 1.0 + ASCENT_EPS && xbar.is_none() {
            // ceil(best) already equals the upper bound: nothing to gain.
            break;
        }
        if it % 8 == 0 && deadline.passed() {
            break;
        }
        // Subgradient g_p = 1 - sum_{b ∋ p} x_b (for the x computed above).
        // Only the balls with x_b = 1 (usually few) are visited.
        // (Small integers: the same values as subtracting 1.0 per ball.)
        packed.count(&x, &mut cnt);
        for (gp, &c) in g.iter_mut().zip(&cnt) {
            *gp = 1.0 - c as f64;
        }
        let mut norm = 0.0;
        for p in 0..s.np() {
            if u[p] <= 0.0 && g[p] < 0.0 {
                g[p] = 0.0;
            }
            norm += g[p] * g[p];
        }
        if norm == 0.0 {
            break;
        }
        let step = lambda * (ub - cur).max(MIN_POLYAK_GAP) / norm;
        for p in 0..s.np() {
            u[p] = (u[p] + step * g[p]).max(0.0);
        }
        cur = packed.value(u, &mut x);
        if cur > best + ASCENT_EPS {
            best = cur;
            u_best.copy_from_slice(u);
            stall = 0;
        } else {
            stall += 1;
            if stall >= STALL_STEPS {
                lambda *= 0.5;
                stall = 0;
                if lambda < MIN_STEP_SCALE {
                    break;
                }
            }
        }
    }
    u.copy_from_slice(&u_best);
    if let Some(xb) = xbar {
        if n_avg > 0 {
            xb.iter_mut().for_each(|v| *v /= n_avg as f64);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cover::Instance;

    /// The packed, interleaved, renumbered sums give `L(u)` and `x` bit for
    /// bit as the plain per-ball sums do, below and above the parallel
    /// threshold, with `u16` and `u32` indices; the packed cover counts are
    /// those of the point lists.
    #[test]
    fn lagrangian_value_is_the_plain_sum() {
        let mut rng = crate::cover::Lcg(17);
        let mut next = |n: u64| rng.next(n);
        for (nb, np, len) in [
            (37usize, 50usize, 9u64),
            (1500, 3000, 140),
            (300, 70_000, 400),
        ] {
            let lists: Vec<Vec<u32>> = (0..nb)
                .map(|_| (0..1 + next(len)).map(|_| next(np as u64) as u32).collect())
                .chain((0..np as u32).map(|p| vec![p]))
                .collect();
            let inst = Instance::from_ball_lists(np, &lists).unwrap();
            let s = Sub::from_instance(&inst);
            assert_eq!(s.nnz() >= 100_000, nb > 100, "both paths");
            let u: Vec<f64> = (0..np).map(|_| next(1000) as f64 / 9973.0).collect();
            let r: Vec<f64> = (0..s.nb())
                .map(|b| 1.0 - s.ball(b).iter().map(|&p| u[p as usize]).sum::<f64>())
                .collect();
            let want_x: Vec<bool> = r.iter().map(|&r| r < 0.0).collect();
            let negative_sum =
                |init: f64, r: &[f64]| r.iter().filter(|&&r| r < 0.0).fold(init, |a, &r| a + r);
            let l: f64 = u.iter().sum();
            let want = if s.nnz() < 100_000 {
                negative_sum(l, &r)
            } else {
                // The parallel path adds the partial sums of chunks.
                l + r.chunks(256).map(|c| negative_sum(0.0, c)).sum::<f64>()
            };
            let mut x = vec![false; s.nb()];
            let got = lagrangian_value(&s, &u, &mut x);
            assert_eq!(got.to_bits(), want.to_bits(), "{nb} balls");
            assert_eq!(x, want_x);
            // The cover counts of the packed rows, against the point lists.
            let want_cnt: Vec<u32> = (0..s.np())
                .map(|p| s.point(p).iter().filter(|&&b| x[b as usize]).count() as u32)
                .collect();
            let packed = Packed::new(&s);
            let mut cnt = vec![7u32; s.np()];
            packed.count(&x, &mut cnt);
            assert_eq!(cnt, want_cnt, "{nb} balls");
            // The packed numbering is a permutation of the points.
            let mut perm = packed.perm.clone();
            perm.sort_unstable();
            assert!(perm.iter().enumerate().all(|(i, &q)| q as usize == i));
        }
    }
}
