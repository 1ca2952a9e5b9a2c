//! The HiGHS engine (cargo feature `highs`): the integer program of a
//! component as the exact engine, and its LP relaxation as the LP bound.
//!
//! Model: one column per ball (cost 1), one row per point (`sum_{b ∋ p}
//! x_b >= 1`). The integer program has binary columns, the LP has `x >= 0`
//! (no upper bound, so that its dual is exactly `max sum_p y_p` subject to
//! `sum_{p in b} y_p <= 1`, `y >= 0`).
//!
//! What is trusted:
//! * **LP bound: nothing.** The row duals `y` that HiGHS returns are clipped
//!   to `y >= 0` and the bound is the Lagrangian value `L(y) = sum_p y_p +
//!   sum_b min(0, 1 - sum_{p in b} y_p)`, valid for every `y >= 0` (see the
//!   bounds module). A wrong or inaccurate dual only gives a weaker bound.
//!   Only an `Optimal` status is used (a time limit means no bound from
//!   HiGHS; the caller falls back to the Lagrangian ascent).
//! * **Exact engine: the status and the dual bound.** The returned cover is
//!   checked (it must cover every point). It is reported optimal only when
//!   HiGHS's status is `Optimal` *and* `ceil(dual - tol * (1 + |dual|))`
//!   (with `dual = objective - mip_gap * |objective|` and `tol` =
//!   [`CoverSettings::bound_tolerance`](super::CoverSettings::bound_tolerance))
//!   reaches the cover's size. The dual bound of a search stopped by the
//!   time limit is still reported as the component's lower bound (same
//!   rounding); it rests on HiGHS's own bound computation.

use highs::{ColProblem, HighsModelStatus, Sense};

use super::bounds::{ceil_bound, lagrangian_value};
use super::exact::Bnb;
use super::sub::Sub;

/// How a HiGHS solve ended, for the statistics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum HighsEnd {
    Optimal,
    TimeLimit,
    Other,
}

fn end_of(s: HighsModelStatus) -> HighsEnd {
    match s {
        HighsModelStatus::Optimal => HighsEnd::Optimal,
        HighsModelStatus::ReachedTimeLimit => HighsEnd::TimeLimit,
        _ => HighsEnd::Other,
    }
}

fn model(s: &Sub, integer: bool) -> ColProblem {
    let mut pb = ColProblem::default();
    let rows: Vec<_> = (0..s.np()).map(|_| pb.add_row(1.0..)).collect();
    for b in 0..s.nb() {
        let entries: Vec<_> = s.ball(b).iter().map(|&p| (rows[p as usize], 1.0)).collect();
        if integer {
            pb.add_integer_column(1.0, 0.0..=1.0, entries);
        } else {
            pb.add_column(1.0, 0.0.., entries);
        }
    }
    pb
}

fn covers(s: &Sub, chosen: &[u32]) -> bool {
    let mut cov = vec![false; s.np()];
    for &b in chosen {
        for &p in s.ball(b as usize) {
            cov[p as usize] = true;
        }
    }
    cov.iter().all(|&c| c)
}

/// The integer program of `s` with a time limit (seconds, capped at one
/// day). Returns local ball indices; `chosen` is empty when no verified
/// cover was found.
pub(crate) fn mip(s: &Sub, time_limit_s: f64, tol: f64) -> (Bnb, HighsEnd) {
    let failed = || {
        (
            Bnb {
                chosen: Vec::new(),
                proven: false,
                lower: 0,
                nodes: 0,
            },
            HighsEnd::Other,
        )
    };
    let Ok(mut m) = model(s, true).try_optimise(Sense::Minimise) else {
        return failed();
    };
    m.make_quiet();
    // HiGHS takes a finite time limit: an unlimited budget (infinite
    // seconds) becomes one day, a cap of the option's range, not a setting.
    m.set_option("time_limit", time_limit_s.clamp(0.0, 86_400.0));
    m.set_option("mip_rel_gap", 0.0);
    // The objective is integral: an absolute gap below 1 proves optimality.
    // A fixed consequence of integrality, not a tolerance: 1 - 1e-3 keeps
    // HiGHS's own round-off of the gap from reaching 1; the dual bound it
    // reports is still rounded with `bound_tolerance` before it is used.
    m.set_option("mip_abs_gap", 1.0 - 1e-3);
    let Ok(solved) = m.try_solve() else {
        return failed();
    };
    let end = end_of(solved.status());
    let sol = solved.get_solution();
    let chosen: Vec<u32> = sol
        .columns()
        .iter()
        .enumerate()
        .filter(|&(_, &v)| v > 0.5)
        .map(|(b, _)| b as u32)
        .collect();
    let chosen = if !chosen.is_empty() && covers(s, &chosen) {
        chosen
    } else {
        Vec::new()
    };
    // The dual bound is read only with a verified incumbent (the gap is
    // undefined otherwise).
    let lower = if chosen.is_empty() {
        0
    } else {
        let obj = solved.objective_value();
        let dual = obj - solved.mip_gap() * obj.abs();
        if dual.is_finite() {
            ceil_bound(dual, tol).min(chosen.len())
        } else {
            0
        }
    };
    let proven = end == HighsEnd::Optimal && !chosen.is_empty() && lower >= chosen.len();
    (
        Bnb {
            chosen,
            proven,
            lower,
            nodes: 0,
        },
        end,
    )
}

/// The LP bound of `s`: `L(y)` at HiGHS's optimal row duals (see the module
/// docs), or `None` when HiGHS did not report an optimal LP in time.
pub(crate) fn lp_bound(s: &Sub, time_limit_s: f64) -> (Option<f64>, HighsEnd) {
    let Ok(mut m) = model(s, false).try_optimise(Sense::Minimise) else {
        return (None, HighsEnd::Other);
    };
    m.make_quiet();
    m.set_option("time_limit", time_limit_s.clamp(0.0, 86_400.0));
    // Interior point with crossover: much faster than simplex on these
    // LPs, and crossover still gives basic duals to verify.
    m.set_option("solver", "ipm");
    let Ok(solved) = m.try_solve() else {
        return (None, HighsEnd::Other);
    };
    let end = end_of(solved.status());
    if end != HighsEnd::Optimal {
        return (None, end);
    }
    let sol = solved.get_solution();
    let mut x = vec![false; s.nb()];
    // Either sign convention of the duals: both are valid multipliers
    // after clipping; keep the better.
    let mut best = f64::NEG_INFINITY;
    for sign in [1.0, -1.0] {
        let y: Vec<f64> = sol
            .dual_rows()
            .iter()
            .map(|&v| (sign * v).max(0.0))
            .collect();
        if y.len() == s.np() {
            best = best.max(lagrangian_value(s, &y, &mut x));
        }
    }
    (best.is_finite().then_some(best), end)
}
