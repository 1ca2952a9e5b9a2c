//! A first-order LP bound for components too large for the interior-point
//! solve: restarted primal-dual hybrid gradient (PDHG) with diagonal
//! preconditioning, adaptive restarts and primal-weight updates as in PDLP
//! (Applegate et al., 2021), iterated in the reflected Halpern form of
//! r2HPDHG (Lu and Yang, 2024).
//!
//! Why: the interior-point bound ([`ipm_bound`](super::ipm::ipm_bound))
//! factorises a matrix that grows with the component and does not finish
//! on the shared meshes' large components (0.5 to 1 million nonzeros); the
//! subgradient ascent of the bounds module stalls 3-4% below the LP. PDHG
//! only multiplies by the matrix and its transpose, so an iteration costs
//! two passes over the nonzeros, and with restarts it converges linearly
//! on LPs, to the 0.05% that the bound needs in a few thousand iterations.
//!
//! The LP is `min sum_b x_b` subject to `sum_{b ∋ p} x_b >= 1` for every
//! point and `0 <= x <= 1`, with multipliers `u >= 0` of the point rows.
//! Its dual objective at any `u >= 0` is the Lagrangian value `L(u) =
//! sum_p u_p + sum_b min(0, 1 - sum_{p in b} u_p)` (the bounds module),
//! which is a lower bound on the optimum whatever `u` is. The iterates are
//! only multiplier vectors: the bound returned is the exact value of `L`
//! (and of its dual-feasible repair, see
//! [`dual_repair`](super::bounds::dual_repair)) at the best dual iterate
//! found, so it is valid however the iteration ended (iteration limit,
//! time limit, or not converged).
//!
//! Preconditioning: with the step sizes `tau_b = eta / (omega |b|)` and
//! `sigma_p = eta omega / deg(p)` (Pock and Chambolle's diagonal steps for
//! a 0/1 matrix) the scaled matrix has norm exactly 1, so a fixed `eta <
//! 1` is a valid step without a norm estimate. `omega` (the primal weight)
//! balances the primal and dual steps and is updated at every restart from
//! the distances the iterates moved, as in PDLP.
//!
//! Iteration: with `T` one PDHG step (projected: `x` in the box, `u >=
//! 0`), `z <- a ((1 + r) T(z) - r z) + (1 - a) z0`, `a = (k + 1) / (k +
//! 2)` after `k` steps since the last restart `z0` ([`REFLECTION`] `r`).
//! Every [`CHECK_EVERY`] iterations `T(z)` is evaluated: its KKT error
//! (primal residual and gap), its dual bound as it is and repaired, and
//! the objective of a feasible repair of its primal (an upper bound on the
//! LP, so the iteration stops once the rounded bound reaches its rounding
//! up: no larger integer bound exists). The method restarts from `T(z)`
//! when the KKT error has fallen enough since the last restart, or
//! stopped falling, or the restart is long overdue (PDLP's criteria).
//!
//! Deterministic: every product sums its row in a fixed order (each row on
//! one thread, whatever the number of threads), and every reduction is
//! sequential, so a fixed iteration count gives the same bound; the
//! deadline may end it earlier (then the bound is that of the iterates so
//! far, still valid).

#![allow(clippy::needless_range_loop)] // index loops over parallel arrays

use rayon::prelude::*;

use super::bounds::{ceil_bound, dual_repair, shares, Packed};
use super::deadline::Deadline;
use super::sub::Sub;

// Controls of the iteration. As with the subgradient ascent's, none touches
// validity (the bound is an exact `L(u)`); they trade speed for strength.
/// The step-size factor: the steps are `eta` times the largest that the
/// theory allows (the scaled matrix has norm 1).
const ETA: f64 = 0.99;
/// The KKT error and the bound are evaluated, and a restart considered,
/// every this many iterations (about seven extra passes over the nonzeros
/// each time).
const CHECK_EVERY: usize = 64;
/// Restart when the candidate's KKT error is at most this fraction of the
/// error at the last restart (PDLP's sufficient decay).
const RESTART_SUFFICIENT: f64 = 0.2;
/// ... or at most this fraction and larger than at the previous check
/// (PDLP's necessary decay, with no more local progress).
const RESTART_NECESSARY: f64 = 0.8;
/// ... or when the iterations since the last restart exceed this fraction
/// of all the iterations so far (PDLP's artificial restart).
const RESTART_ARTIFICIAL: f64 = 0.36;
/// The reflection of the Halpern iteration: `z <- a ((1 + r) T(z) - r z) +
/// (1 - a) z0` with `r` this (1: fully reflected, about half the
/// iterations of the plain `r = 0` and of PDLP's averaging on the shared
/// meshes' components).
const REFLECTION: f64 = 1.0;
/// Iterations per stall window: at the end of each, the bound's values at
/// the last three window ends predict its limit (see
/// [`extrapolated_gain`]), and the iteration stops when even
/// [`STALL_SAFETY`] times the predicted further gain would not round the
/// bound up to a larger integer. A heuristic: it only ends the iteration
/// early, the bound stays that of the iterates so far.
const STALL_WINDOW: usize = 512;
/// The margin on the predicted further gain of the stall test (the
/// prediction is low: on the shared meshes' components the bound still
/// rose 3 to 5 times the predicted gain; the test stops there only
/// because the LP itself rounds to the same integer).
const STALL_SAFETY: f64 = 4.0;
/// Smoothing of the primal weight at a restart: `log omega <- theta log
/// (du / dx) + (1 - theta) log omega` (PDLP's 0.5).
const PRIMAL_WEIGHT_SMOOTHING: f64 = 0.5;
/// The iteration stops once the rounded bound reaches `ceil(upper -
/// UPPER_EPS)`, `upper` the objective of a feasible repair of a primal
/// iterate (a margin for the floating-point error of that sum).
const UPPER_EPS: f64 = 1e-9;
/// Matrices with fewer entries are multiplied on one thread.
const PARALLEL_NNZ: usize = 100_000;
/// Rows per parallel task.
const ROWS_PER_TASK: usize = 512;

/// What one run of [`pdlp_bound`] did, for the statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct PdlpOutcome {
    /// The bound (before rounding): the best `L(u)` over the evaluated
    /// dual iterates and their repairs.
    pub bound: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Restarts done.
    pub restarts: usize,
    /// Whether the relative gap test ended it (else the iteration limit,
    /// the deadline or the upper bound did).
    pub converged: bool,
}

/// Column indices of a [`Csr`]: `u16` when they fit (half the memory
/// traffic of the products), else `u32`.
enum Idx {
    U16(Vec<u16>),
    U32(Vec<u32>),
}

impl Idx {
    fn new(s: &Sub, n_rows: usize, row: impl Fn(usize) -> Vec<u32>, n_cols: usize) -> Idx {
        let all = (0..n_rows).flat_map(row);
        if n_cols <= 1 << 16 {
            Idx::U16(all.map(|k| k as u16).collect())
        } else {
            let mut v = Vec::with_capacity(s.nnz());
            v.extend(all);
            Idx::U32(v)
        }
    }
}

/// The sum of `v` at the indices `idx`, in four interleaved partial sums
/// (independent additions the processor overlaps), added at the end: a
/// fixed order, so the same value on every run.
#[inline]
fn gather_sum<I: Copy, V: Copy + Into<f64>>(idx: &[I], v: &[V], at: impl Fn(I) -> usize) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut chunks = idx.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            acc[k] += v[at(c[k])].into();
        }
    }
    for (k, &i) in chunks.remainder().iter().enumerate() {
        acc[k] += v[at(i)].into();
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// Compressed rows of both directions, for the two products.
struct Csr {
    /// Ball `b` is `b_idx[b_off[b]..b_off[b + 1]]` (its points).
    b_off: Vec<u32>,
    b_idx: Idx,
    /// Point `p` is `p_idx[p_off[p]..p_off[p + 1]]` (its balls).
    p_off: Vec<u32>,
    p_idx: Idx,
    parallel: bool,
}

/// CSR offsets of rows of the given lengths.
fn offsets(lens: impl Iterator<Item = usize>) -> Vec<u32> {
    let mut off = vec![0u32];
    let mut at = 0u32;
    for l in lens {
        at += l as u32;
        off.push(at);
    }
    off
}

impl Csr {
    fn new(s: &Sub) -> Csr {
        Csr {
            b_off: offsets((0..s.nb()).map(|b| s.ball_len(b))),
            b_idx: Idx::new(s, s.nb(), |b| s.ball(b).to_vec(), s.np()),
            p_off: offsets((0..s.np()).map(|p| s.point_len(p))),
            p_idx: Idx::new(s, s.np(), |p| s.point(p).to_vec(), s.nb()),
            parallel: s.nnz() >= PARALLEL_NNZ,
        }
    }

    /// The balls of point `p`.
    fn point_balls(&self, p: usize) -> Vec<usize> {
        let r = self.p_off[p] as usize..self.p_off[p + 1] as usize;
        match &self.p_idx {
            Idx::U16(i) => i[r].iter().map(|&k| k as usize).collect(),
            Idx::U32(i) => i[r].iter().map(|&k| k as usize).collect(),
        }
    }

    /// The points of ball `b`.
    fn ball_points(&self, b: usize) -> Vec<usize> {
        let r = self.b_off[b] as usize..self.b_off[b + 1] as usize;
        match &self.b_idx {
            Idx::U16(i) => i[r].iter().map(|&k| k as usize).collect(),
            Idx::U32(i) => i[r].iter().map(|&k| k as usize).collect(),
        }
    }

    /// `out[r] = sum_{k in row r} v[k]` over the rows `off`/`idx`.
    fn rows<V: Copy + Into<f64> + Sync>(
        off: &[u32],
        idx: &Idx,
        v: &[V],
        out: &mut [f64],
        parallel: bool,
    ) {
        let row = |r: usize| -> f64 {
            let e = off[r] as usize..off[r + 1] as usize;
            match idx {
                Idx::U16(i) => gather_sum(&i[e], v, |k| k as usize),
                Idx::U32(i) => gather_sum(&i[e], v, |k| k as usize),
            }
        };
        if parallel {
            out.par_chunks_mut(ROWS_PER_TASK)
                .enumerate()
                .for_each(|(t, o)| {
                    for (i, ov) in o.iter_mut().enumerate() {
                        *ov = row(t * ROWS_PER_TASK + i);
                    }
                });
        } else {
            for (r, ov) in out.iter_mut().enumerate() {
                *ov = row(r);
            }
        }
    }

    /// The loads `sum_{p in b} u_p` of every ball.
    fn loads(&self, u: &[f64], out: &mut [f64]) {
        Csr::rows(&self.b_off, &self.b_idx, u, out, self.parallel)
    }

    /// The coverage `sum_{b ∋ p} x_b` of every point.
    fn coverage(&self, x: &[f64], out: &mut [f64]) {
        Csr::rows(&self.p_off, &self.p_idx, x, out, self.parallel)
    }

    /// [`loads`](Self::loads) of `u` rounded to `f32` (the iteration's
    /// products: half the memory of the vector read at random).
    fn loads32(&self, u: &[f32], out: &mut [f64]) {
        Csr::rows(&self.b_off, &self.b_idx, u, out, self.parallel)
    }

    /// [`coverage`](Self::coverage) of `x` rounded to `f32`.
    fn coverage32(&self, x: &[f32], out: &mut [f64]) {
        Csr::rows(&self.p_off, &self.p_idx, x, out, self.parallel)
    }
}

/// `L(u)` from the loads of `u` (sequential sums, ball order).
fn lagrangian(u: &[f64], loads: &[f64]) -> f64 {
    let mut l: f64 = u.iter().sum();
    for &a in loads {
        if a > 1.0 {
            l += 1.0 - a;
        }
    }
    l
}

/// The further gain of the bound that its last three window values
/// predict, when their gains shrink (Aitken's extrapolation of a geometric
/// sequence: gains `d1`, `d2 = q d1` leave `d2 q / (1 - q)`); `None` when
/// there are fewer than three values or the gains do not shrink.
fn extrapolated_gain(window: &[f64]) -> Option<f64> {
    let [b0, b1, b2] = window.get(window.len().checked_sub(3)?..)? else {
        return None;
    };
    let (d1, d2) = (b1 - b0, b2 - b1);
    if !(d1 > 0.0 && d2 >= 0.0 && d2 < d1) {
        return None;
    }
    let q = d2 / d1;
    Some(d2 * q / (1.0 - q))
}

/// `sum_b x'_b` for a feasible `x' >= x` made from `x` (in `[0,1]`, not
/// necessarily feasible): in point order, each point covered less than 1
/// raises its ball of largest `x` (ties: lowest index) by its deficit,
/// capped at 1 (a ball at 1 covers the point). An upper bound on the LP
/// optimum.
fn primal_repair(csr: &Csr, x: &[f64], cov: &mut [f64]) -> f64 {
    let mut x = x.to_vec();
    csr.coverage(&x, cov);
    for p in 0..cov.len() {
        let d = 1.0 - cov[p];
        if d <= 0.0 {
            continue;
        }
        let balls = csr.point_balls(p);
        let mut best = balls[0];
        for &b in &balls {
            if x[b] > x[best] {
                best = b;
            }
        }
        let old = x[best];
        let new = (old + d).min(1.0);
        x[best] = new;
        cov[p] = cov[p].max(1.0);
        for q in csr.ball_points(best) {
            if q != p {
                cov[q] += new - old;
            }
        }
    }
    x.iter().sum()
}

/// The KKT error of a primal-dual pair and its dual objective.
struct Eval {
    kkt: f64,
    dual: f64,
}

/// The KKT error of `(x, u)` in the scaled norms (see the module
/// documentation): the weighted primal residual and the gap between `sum
/// x` and `L(u)` (the box makes every reduced cost dual feasible, so the
/// dual residual is zero).
fn evaluate(
    csr: &Csr,
    x: &[f64],
    u: &[f64],
    omega: f64,
    inv_deg: &[f64],
    cov: &mut [f64],
    loads: &mut [f64],
) -> Eval {
    csr.coverage(x, cov);
    csr.loads(u, loads);
    let mut res = 0.0;
    for p in 0..cov.len() {
        let r = 1.0 - cov[p];
        if r > 0.0 {
            res += r * r * inv_deg[p];
        }
    }
    let dual = lagrangian(u, loads);
    let gap = x.iter().sum::<f64>() - dual;
    Eval {
        kkt: (omega * res + gap * gap).sqrt(),
        dual,
    }
}

/// The restarted-PDHG LP bound of `s` (before rounding), with at most
/// `iters` iterations, started from `x` = the balls `start` (local
/// indices, typically the cover's) and `u` = the shares. `ub` is a known
/// cover size: the iteration stops once the bound rounds up to it (with
/// `ceil_bound(_, tol)`, as the caller rounds), or to the rounded-up
/// objective of a feasible primal repair.
pub(crate) fn pdlp_bound(
    s: &Sub,
    start: &[usize],
    ub: f64,
    tol: f64,
    iters: usize,
    deadline: Deadline,
) -> PdlpOutcome {
    let (nb, np) = (s.nb(), s.np());
    let mut out = PdlpOutcome::default();
    if np == 0 {
        return out;
    }
    let csr = Csr::new(s);
    let inv_len: Vec<f64> = (0..nb).map(|b| 1.0 / s.ball_len(b) as f64).collect();
    let inv_deg: Vec<f64> = (0..np).map(|p| 1.0 / s.point_len(p) as f64).collect();
    // The iterate z = (x, u), its PDHG step T(z) = (xt, ut), and the
    // anchor z0 = (x0, u0) of the Halpern iteration (the last restart).
    let mut x = vec![0.0; nb];
    for &b in start {
        x[b] = 1.0;
    }
    let mut u = shares(s);
    let (mut xt, mut ut) = (x.clone(), u.clone());
    let (mut x0, mut u0) = (x.clone(), u.clone());
    // Initial primal weight: ||c|| / ||b|| in the scaled space (PDLP).
    let mut omega = (inv_len.iter().sum::<f64>() / inv_deg.iter().sum::<f64>()).sqrt();
    let (mut loads, mut cov) = (vec![0.0; nb], vec![0.0; np]);
    // The vectors of the iteration's products, rounded to `f32`.
    let (mut xbar32, mut u32) = (vec![0.0f32; nb], vec![0.0f32; np]);
    let (mut ev_loads, mut ev_cov) = (vec![0.0; nb], vec![0.0; np]);
    let mut best_u = u.clone();
    let first = evaluate(&csr, &x, &u, omega, &inv_deg, &mut ev_cov, &mut ev_loads);
    let mut best = first.dual;
    let mut kkt_restart = first.kkt;
    let mut kkt_prev = f64::INFINITY;
    let mut since_restart = 0usize;
    let mut upper = f64::INFINITY;
    let packed = Packed::new(s);
    let mut scratch = vec![0.0; np];
    // The best bound at the end of every stall window.
    let mut window: Vec<f64> = Vec::new();
    csr.loads(&u, &mut loads);
    for it in 0..iters {
        if ceil_bound(best, tol) as f64 >= ub {
            break;
        }
        if it % 8 == 0 && deadline.passed() {
            break;
        }
        let (tau, sigma) = (ETA / omega, ETA * omega);
        // T(z), primal: xt = clamp(x - tau_b (1 - load_b)), extrapolated
        // to 2 xt - x for the dual step.
        for b in 0..nb {
            xt[b] = (x[b] - tau * inv_len[b] * (1.0 - loads[b])).clamp(0.0, 1.0);
            xbar32[b] = (2.0 * xt[b] - x[b]) as f32;
        }
        // T(z), dual: ut = max(0, u + sigma_p (1 - coverage_p(2 xt - x))).
        csr.coverage32(&xbar32, &mut cov);
        // Reflected Halpern: z <- a ((1 + r) T(z) - r z) + (1 - a) z0.
        let k = since_restart as f64;
        let (a, r) = ((k + 1.0) / (k + 2.0), REFLECTION);
        for b in 0..nb {
            x[b] = a * ((1.0 + r) * xt[b] - r * x[b]) + (1.0 - a) * x0[b];
        }
        for p in 0..np {
            ut[p] = (u[p] + sigma * inv_deg[p] * (1.0 - cov[p])).max(0.0);
            u[p] = a * ((1.0 + r) * ut[p] - r * u[p]) + (1.0 - a) * u0[p];
            u32[p] = u[p] as f32;
        }
        csr.loads32(&u32, &mut loads);
        since_restart += 1;
        out.iterations = it + 1;
        if (it + 1) % CHECK_EVERY != 0 {
            continue;
        }
        // T(z) is a projected pair (x in the box, u >= 0): its dual value,
        // as it is and repaired, is a bound; its primal repair an upper
        // bound.
        let e = evaluate(&csr, &xt, &ut, omega, &inv_deg, &mut ev_cov, &mut ev_loads);
        if e.dual > best {
            best = e.dual;
            best_u.copy_from_slice(&ut);
        }
        scratch.copy_from_slice(&ut);
        let repaired = dual_repair(s, &packed, &mut scratch);
        if repaired > best {
            best = repaired;
            best_u.copy_from_slice(&scratch);
        }
        upper = upper.min(primal_repair(&csr, &xt, &mut ev_cov));
        if ceil_bound(best, tol) as f64 >= (upper - UPPER_EPS).ceil() {
            // No larger integer bound exists: the LP optimum is at most
            // `upper`.
            out.converged = true;
            break;
        }
        if (it + 1) % STALL_WINDOW == 0 {
            window.push(best);
            if let Some(gain) = extrapolated_gain(&window) {
                if ceil_bound(best + STALL_SAFETY * gain, tol) <= ceil_bound(best, tol) {
                    break;
                }
            }
        }
        let restart = e.kkt <= RESTART_SUFFICIENT * kkt_restart
            || (e.kkt <= RESTART_NECESSARY * kkt_restart && e.kkt > kkt_prev)
            || since_restart as f64 >= RESTART_ARTIFICIAL * (it + 1) as f64;
        kkt_prev = e.kkt;
        if !restart {
            continue;
        }
        // Restart from T(z); the primal weight from the scaled distances
        // moved since the last restart.
        let dx: f64 = (0..nb)
            .map(|b| (xt[b] - x0[b]).powi(2) / inv_len[b])
            .sum::<f64>()
            .sqrt();
        let du: f64 = (0..np)
            .map(|p| (ut[p] - u0[p]).powi(2) / inv_deg[p])
            .sum::<f64>()
            .sqrt();
        if dx > 1e-12 && du > 1e-12 {
            let t = PRIMAL_WEIGHT_SMOOTHING;
            omega = (t * (du / dx).ln() + (1.0 - t) * omega.ln()).exp();
        }
        x.copy_from_slice(&xt);
        u.copy_from_slice(&ut);
        x0.copy_from_slice(&xt);
        u0.copy_from_slice(&ut);
        since_restart = 0;
        kkt_restart = e.kkt;
        kkt_prev = f64::INFINITY;
        out.restarts += 1;
        csr.loads(&u, &mut loads);
    }
    // The exact evaluations of the best multipliers.
    let mut xs = vec![false; nb];
    let direct = packed.value(&best_u, &mut xs);
    let repaired = dual_repair(s, &packed, &mut best_u);
    out.bound = direct.max(repaired);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cover::greedy::greedy_sub;
    use crate::cover::ipm::ipm_bound;
    use crate::cover::{solve_exact, CoverSettings, Instance};

    /// Random instances: intervals, and balls of random points (each
    /// point also in a singleton ball, so a cover exists).
    fn instances() -> Vec<Instance> {
        let mut rng = crate::cover::Lcg(2021);
        let mut v = Vec::new();
        for _ in 0..12 {
            v.push(rng.intervals((20, 15), 30, 9).2);
        }
        for _ in 0..12 {
            let np = 25 + rng.next(40) as usize;
            let nb = 20 + rng.next(40) as usize;
            let lists: Vec<Vec<u32>> = (0..nb)
                .map(|_| {
                    (0..2 + rng.next(8))
                        .map(|_| rng.next(np as u64) as u32)
                        .collect()
                })
                .chain((0..np as u32).map(|p| vec![p]))
                .collect();
            v.push(Instance::from_ball_lists(np, &lists).unwrap());
        }
        v
    }

    /// The bound is at most the exact optimum and at most a known cover,
    /// at most the interior-point LP bound (the LP optimum to the solver's
    /// accuracy), and rounds up to the same integer.
    #[test]
    fn pdlp_bound_is_valid_and_near_the_lp() {
        for (i, inst) in instances().iter().enumerate() {
            let s = Sub::from_instance(inst);
            let cover = greedy_sub(&s);
            let start: Vec<usize> = cover.iter().map(|&b| b as usize).collect();
            let exact = solve_exact(inst, &CoverSettings::default());
            assert!(exact.proven, "instance {i}");
            let o = pdlp_bound(&s, &start, f64::INFINITY, 1e-6, 20_000, Deadline::none());
            assert!(o.bound <= exact.count as f64 + 1e-9, "instance {i}: {o:?}");
            assert!(o.bound <= cover.len() as f64 + 1e-9, "instance {i}");
            let lp = ipm_bound(&s, &start, Deadline::none(), 1e-7).unwrap();
            assert!(
                o.bound <= lp + 1e-5 * (1.0 + lp),
                "instance {i}: {o:?} lp {lp}"
            );
            // It may stop early, once no larger integer bound exists.
            assert_eq!(
                ceil_bound(o.bound, 1e-6),
                ceil_bound(lp, 1e-6),
                "instance {i}: {o:?} lp {lp}"
            );
        }
    }

    /// The stall test's extrapolation: a geometric sequence's remaining
    /// gain, nothing without three values or with gains that do not
    /// shrink.
    #[test]
    fn extrapolation_of_shrinking_gains() {
        let g = extrapolated_gain(&[0.0, 4.0, 6.0]).unwrap();
        assert!((g - 2.0).abs() < 1e-12, "{g}");
        assert_eq!(extrapolated_gain(&[1.0, 2.0]), None);
        assert_eq!(extrapolated_gain(&[0.0, 1.0, 3.0]), None);
        assert_eq!(extrapolated_gain(&[0.0, 0.0, 0.0]), None);
    }

    /// A fixed iteration count gives the same bound bit for bit.
    #[test]
    fn pdlp_bound_is_deterministic() {
        let inst = &instances()[3];
        let s = Sub::from_instance(inst);
        let start: Vec<usize> = greedy_sub(&s).iter().map(|&b| b as usize).collect();
        let a = pdlp_bound(&s, &start, f64::INFINITY, 1e-6, 500, Deadline::none());
        let b = pdlp_bound(&s, &start, f64::INFINITY, 1e-6, 500, Deadline::none());
        assert_eq!(a.bound.to_bits(), b.bound.to_bits());
        assert_eq!(a.iterations, b.iterations);
    }
}
