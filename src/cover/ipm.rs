//! A near-exact LP bound by an interior-point solve (the pure-Rust
//! `clarabel` crate), verified independently of the solver.
//!
//! The LP relaxation of a component, `min sum_b x_b` subject to `sum_{b ∋
//! p} x_b >= 1` for every point and `x >= 0`, is handed to the solver as
//! `A x + s = b`, `s >= 0`. Its duals of the point rows are multipliers
//! `u >= 0`; whatever the solver's accuracy or status (solved, time limit,
//! iteration limit), they are only used as a Lagrangian multiplier vector:
//! the bound is `L(u)` (see the bounds module), an exact expression valid
//! for every `u >= 0`, evaluated after shrinking `u` by
//! [`CoverSettings::ipm_dual_margin`](super::CoverSettings::ipm_dual_margin)
//! and, separately, after the dual-feasible repair; the larger is returned.
//! The caller rounds it up with the bound tolerance.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};

use super::bounds::{dual_repair, Packed};
use super::deadline::Deadline;
use super::sub::Sub;

/// Columns priced into the restricted LP per round: at least this many,
/// or as many as are already in it if more.
const MIN_NEW_COLUMNS: usize = 64;

/// The interior-point LP bound of `s` (before rounding), or `None` when the
/// solver could not be set up or there is no time left.
///
/// Column generation: the LP is solved over a subset of the balls (those
/// of `start`, local indices, typically the cover's, plus the largest ball
/// of every point, so that it is feasible); the duals price the other
/// balls, and the most violated ones join, until none is violated (the LP
/// optimum, to the solver's accuracy) or the deadline. Every round's duals
/// are evaluated as a Lagrangian bound of the whole component, so each is
/// valid on its own; the best is returned.
pub(crate) fn ipm_bound(s: &Sub, start: &[usize], deadline: Deadline, margin: f64) -> Option<f64> {
    let (nb, np) = (s.nb(), s.np());
    if np == 0 {
        return Some(0.0);
    }
    let mut in_lp = vec![false; nb];
    let mut cols: Vec<usize> = Vec::new();
    let add = |b: usize, cols: &mut Vec<usize>, in_lp: &mut [bool]| {
        if !in_lp[b] {
            in_lp[b] = true;
            cols.push(b);
        }
    };
    for &b in start {
        add(b, &mut cols, &mut in_lp);
    }
    for p in 0..np {
        if let Some(&b) = s
            .point(p)
            .iter()
            .max_by_key(|&&b| (s.ball_len(b as usize), b))
        {
            add(b as usize, &mut cols, &mut in_lp);
        }
    }
    let packed = Packed::new(s);
    let mut best: Option<f64> = None;
    let mut x = vec![false; nb];
    while let Some(z) = restricted_duals(s, &cols, deadline) {
        let scale = 1.0 - margin;
        let mut u: Vec<f64> = z
            .iter()
            .map(|&v| {
                if v.is_finite() {
                    (v * scale).max(0.0)
                } else {
                    0.0
                }
            })
            .collect();
        let direct = packed.value(&u, &mut x);
        // Pricing with the solver's duals (before the repair changes them).
        let mut violated: Vec<(f64, usize)> = (0..nb)
            .filter(|&b| !in_lp[b])
            .map(|b| {
                let load: f64 = s.ball(b).iter().map(|&p| u[p as usize]).sum();
                (1.0 - load, b)
            })
            .filter(|&(r, _)| r < -PRICING_EPS)
            .collect();
        let repaired = dual_repair(s, &packed, &mut u);
        let v = direct.max(repaired);
        best = Some(best.map_or(v, |b: f64| b.max(v)));
        if violated.is_empty() || deadline.passed() {
            break;
        }
        violated.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let take = MIN_NEW_COLUMNS.max(cols.len());
        for &(_, b) in violated.iter().take(take) {
            add(b, &mut cols, &mut in_lp);
        }
    }
    best
}

/// The solver's gap and feasibility tolerances: its duals only steer the
/// bound (which is evaluated exactly), and 1e-6 relative is well below the
/// rounding that matters.
const IPM_TOL: f64 = 1e-6;

/// A reduced cost below `-PRICING_EPS` prices a ball into the restricted
/// LP (solver noise above it is not a violation worth a round).
const PRICING_EPS: f64 = 1e-7;

/// The duals of the point rows of the LP over the balls `cols` of `s`
/// (every point must be in one of them), `None` when the solver cannot be
/// set up or there is no time left.
fn restricted_duals(s: &Sub, cols: &[usize], deadline: Deadline) -> Option<Vec<f64>> {
    let np = s.np();
    let n = cols.len();
    let left = deadline.remaining_s();
    if left <= 0.0 {
        return None;
    }
    // Column k (ball cols[k]): its points (-1), then its own row x >= 0.
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    colptr.push(0);
    for (k, &b) in cols.iter().enumerate() {
        rowval.extend(s.ball(b).iter().map(|&p| p as usize));
        rowval.push(np + k);
        colptr.push(rowval.len());
    }
    let nzval = vec![-1.0; rowval.len()];
    let a = CscMatrix::new(np + n, n, colptr, rowval, nzval);
    let p = CscMatrix::zeros((n, n));
    let q = vec![1.0; n];
    let mut rhs = vec![-1.0; np + n];
    rhs[np..].iter_mut().for_each(|v| *v = 0.0);
    let cones = [SupportedConeT::NonnegativeConeT(np + n)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .time_limit(if left.is_finite() { left } else { f64::MAX })
        .max_threads(1)
        .tol_gap_abs(IPM_TOL)
        .tol_gap_rel(IPM_TOL)
        .tol_feas(IPM_TOL)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings).ok()?;
    solver.solve();
    let z = &solver.solution.z;
    (z.len() >= np).then(|| z[..np].to_vec())
}
