//! The paper's hybrid algorithm (Figure 2) and its overhead bounds.
//!
//! 1. Reduce ([`reduce`](super::reduce)) until no rule fires.
//! 2. Split into connected components.
//! 3. A component with at most [`CoverSettings::exact_max_balls`] balls and
//!    [`CoverSettings::exact_max_points`] points is "small" and solved by
//!    branch and bound. If the search hits
//!    [`CoverSettings::exact_node_limit`], the component is treated as large
//!    (and exact solving is retried on its descendants only once they have
//!    at most 3/4 of its balls).
//! 4. A large component gets one greedy pick (the ball covering the most of
//!    its points, lowest index on ties), and goes back to step 1.
//!
//! # Bounds
//! Let `B̂` be the balls chosen before the first greedy pick: those forced
//! by the first reduction, plus the optimal covers of the components of the
//! first decomposition that branch and bound solved. Let `R` be the other
//! components of the first decomposition. The reductions keep the optimum
//! and components are independent, so `OPT = |B̂| + sum_{c in R} OPT(c)`.
//! With `|B_f|` the final count:
//! * **Theorem 3**: `|B_f| - OPT <= k`, the number of greedy picks (each
//!   pick raises the overhead by at most one; exact parts add none). When
//!   `r` balls are dropped at the end (redundant ones, and one per
//!   two-for-one swap), the bound is `k - r`.
//! * **Theorem 4**: `OPT >= |B̂| + ceil(sum_{p} share(p))`, the sum over the
//!   points of the components in `R` (the points not yet covered by `B̂` that
//!   survived the first reduction), and `share(p) = 1 / max |b ∩ R-points|`
//!   over the balls `b` of `R` containing `p`, i.e. shares w.r.t. `B_eps \
//!   B̂` restricted to the reduced matrix. Summing over *all* of `P` while
//!   subtracting `|B̂|` would count the points covered by `B̂` twice and is
//!   not a valid bound; restricting the balls to the reduced ones only makes
//!   the shares larger, which is valid because the reduced matrix has the
//!   same optimum.
//! * **LP**: `OPT >= |B̂| + sum_{c in R} ceil(L_c)`, `L_c` a Lagrangian bound
//!   of the LP relaxation of component `c` (see the bounds module docs):
//!   the best of the subgradient ascent and of its dual-feasible repair,
//!   or, with [`Engine::Highs`], the Lagrangian value at HiGHS's optimal LP
//!   duals (the ascent when HiGHS's LP does not finish in time).
//!
//! Each overhead bound is `|B_f|` minus the corresponding lower bound.
//! [`CoverResult::lower_bound`] is the best valid bound: per component of
//! `R` the larger of `count_c - k_c` (Theorem 3 on that component) and
//! `ceil(L_c)` and the lower bound of a failed exact solve of `c` (branch
//! and bound's root bound, or HiGHS's dual bound at its time limit), summed,
//! plus `|B̂|`; or the Theorem 4 bound if larger.
//!
//! With [`Engine::Highs`], "small" means at most
//! [`CoverSettings::highs_max_balls`] balls, and after a failed (time
//! limited) solve exact solving is retried only on descendants with at most
//! a quarter of the balls.

use std::time::{Duration, Instant};

use super::bounds::{ceil_bound, lagrangian_bound, share_sum, shares, subgradient};
use super::deadline::Deadline;
use super::exact::bnb;
use super::greedy::{best_ball, greedy, greedy_sub};
use super::improve::two_for_one;
use super::instance::Instance;
use super::ipm::ipm_bound;
use super::lns::{lns, LnsLimits};
use super::pdlp::pdlp_bound;
use super::reduce::{reduce_sub_until, Dirty, ReductionStats};
use super::settings::{CoverSettings, Engine, PickRule};
use super::sub::Sub;

/// How a solve ended. Solving never fails; a limit is a status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Status {
    /// The cover is proven optimal.
    Optimal,
    /// A cover, not proven optimal; no limit was hit.
    Feasible,
    /// A branch-and-bound node limit, or with
    /// [`Engine::Highs`](super::Engine::Highs) a per-solve HiGHS time
    /// limit, was hit somewhere (that component got greedy picks instead);
    /// the cover is valid, not proven optimal.
    NodeLimit,
    /// The time limit passed; the rest was finished greedily. Valid cover.
    TimeLimit,
    /// A proven lower bound exceeds the size of the cover found: a bug, not
    /// a property of the input. The cover itself is valid (every point is
    /// covered), but no bound of this result can be trusted;
    /// [`CoverResult::error`] says which bound failed. Checked in every
    /// build, never clamped.
    InternalError,
}

/// One report of the anytime mode ([`CoverSettings::anytime`]): the best
/// cover so far and the best proven lower bound. Never `count <
/// lower_bound`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Progress {
    /// Balls of the best cover found so far (a valid cover).
    pub count: usize,
    /// The best proven lower bound on the optimum.
    pub lower_bound: usize,
    /// Seconds since [`solve`] started.
    pub elapsed_s: f64,
}

/// Overheads `|B_f| - OPT` proven by each method of Section 3 (`None` where
/// not computed).
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct OverheadBounds {
    /// From the LP relaxation of the reduced components.
    pub lp: Option<usize>,
    /// Theorem 3: the number of greedy picks, less the balls removed at the
    /// end (redundant ones and one per two-for-one swap).
    pub thm3: Option<usize>,
    /// Theorem 4: the share bound.
    pub thm4: Option<usize>,
}

/// Wall-clock times, in milliseconds.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct CoverTimings {
    /// Reductions (all passes, including those after greedy picks).
    pub reduce_ms: f64,
    /// ... of which the first reduction (of the whole instance).
    pub first_reduce_ms: f64,
    /// Connected components.
    pub components_ms: f64,
    /// Branch and bound.
    pub exact_ms: f64,
    /// The pure greedy baseline.
    pub greedy_ms: f64,
    /// Lower bounds (shares, LP).
    pub bounds_ms: f64,
    /// Choosing the ball of each pick (only [`PickRule::Lagrangian`]
    /// takes noticeable time).
    pub pick_ms: f64,
    /// The two-for-one swaps after the hybrid.
    pub improve_ms: f64,
    /// The anytime mode's large-neighbourhood search.
    pub lns_ms: f64,
    /// Everything in [`solve`].
    pub total_ms: f64,
}

/// Counters of what the hybrid did.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct CoverStats {
    /// Reduction rule counts, over all reductions.
    pub reductions: ReductionStats,
    /// Balls / points / nonzeros left after the first reduction.
    pub reduced_balls: usize,
    /// See `reduced_balls`.
    pub reduced_points: usize,
    /// See `reduced_balls`.
    pub reduced_nonzeros: usize,
    /// Components of the first decomposition.
    pub components: usize,
    /// Balls of the largest of them.
    pub largest_component_balls: usize,
    /// Components solved exactly (over the whole run).
    pub exact_solved: usize,
    /// Branch-and-bound searches that hit the node limit.
    pub node_limit_hits: usize,
    /// Branch-and-bound nodes, total.
    pub nodes: u64,
    /// Balls dropped at the end because the other chosen balls cover all
    /// their points (see [`CoverSettings::remove_redundant`]).
    pub redundant_removed: usize,
    /// Two-for-one swaps after the hybrid (see
    /// [`CoverSettings::swap_rounds`]).
    pub swaps: usize,
    /// Batches of greedy picks on large components (see
    /// [`CoverSettings::batch_min_balls`]).
    pub batches: usize,
    /// HiGHS integer programs run ([`Engine::Highs`](super::Engine::Highs)).
    pub highs_mip_solves: usize,
    /// ... of which proven optimal.
    pub highs_mip_optimal: usize,
    /// ... of which stopped by the time limit.
    pub highs_mip_time_limit: usize,
    /// Neighbourhoods re-solved by the anytime mode's large-neighbourhood
    /// search ([`CoverSettings::anytime`]).
    pub lns_neighbourhoods: usize,
    /// ... of which re-covered with fewer balls.
    pub lns_improvements: usize,
    /// Branch-and-bound nodes of that search.
    pub lns_nodes: u64,
    /// Components whose LP bound the anytime mode's interior-point solve
    /// computed.
    pub ipm_solves: usize,
    /// Components of the anytime mode above
    /// [`CoverSettings::ipm_max_nonzeros`] whose LP bound the first-order
    /// method (restarted PDHG) computed instead.
    pub pdlp_solves: usize,
    /// Iterations of those runs, in total.
    pub pdlp_iterations: usize,
    /// Components whose LP bound came from HiGHS's LP (optimal status,
    /// verified duals).
    pub highs_lp_optimal: usize,
    /// HiGHS LPs that did not end optimal (time limit or other): the
    /// Lagrangian ascent gave that bound.
    pub highs_lp_failed: usize,
}

/// The result of [`solve`]. Serializable. The pipeline's JSON report keys
/// map to it as: `balls` = [`count`](Self::count), `greedy_balls` =
/// [`greedy_count`](Self::greedy_count), `greedy_picks`,
/// `forced_before_greedy`, `lower_bound`, `overhead_bounds` (`lp`, `thm3`,
/// `thm4`) and `optimal` = the fields of the same names.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CoverResult {
    /// Chosen balls (indices into the instance), sorted.
    pub chosen: Vec<u32>,
    /// `|B_f| = chosen.len()`.
    pub count: usize,
    /// Size of the pure greedy cover, if
    /// [`CoverSettings::greedy_baseline`].
    pub greedy_count: Option<usize>,
    /// Greedy picks `k` of the hybrid.
    pub greedy_picks: usize,
    /// `|B̂|`: balls chosen before the first greedy pick.
    pub forced_before_greedy: usize,
    /// Best proven lower bound on the optimum.
    pub lower_bound: usize,
    /// Overhead bounds of Section 3.
    pub overhead_bounds: OverheadBounds,
    /// `true` when `count` is proven optimal.
    pub optimal: bool,
    /// How the solve ended.
    pub status: Status,
    /// With [`Status::InternalError`]: which proven bound contradicted the
    /// cover, and by how much.
    pub error: Option<String>,
    /// Nonzeros of the incidence matrix.
    pub nonzeros: usize,
    /// Counters.
    pub stats: CoverStats,
    /// Timings.
    pub timings: CoverTimings,
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

struct Run<'a> {
    inst: &'a Instance,
    settings: &'a CoverSettings,
    /// Points of the instance covered by `chosen[..synced]`.
    covered: Vec<bool>,
    synced: usize,
    /// Lagrangian multipliers per instance point (NaN: none yet).
    u: Vec<f64>,
    /// Averaged Lagrangian solutions of the last solve, per instance ball.
    xbar: Vec<f64>,
    since_solve: usize,
    t_pick: Duration,
    deadline: Deadline,
    chosen: Vec<u32>,
    picks: usize,
    stats: CoverStats,
    time_hit: bool,
    t_reduce: Duration,
    t_split: Duration,
    t_exact: Duration,
    /// A lower bound on the optimum of the subproblem of the last failed
    /// [`try_exact`](Self::try_exact) (0 if none).
    last_lower: usize,
}

impl Run<'_> {
    fn highs(&self) -> bool {
        self.settings.engine == Engine::Highs && Engine::Highs.available()
    }

    fn small(&self, s: &Sub, retry_below: usize) -> bool {
        if self.highs() {
            return s.nb() <= self.settings.highs_max_balls.min(retry_below);
        }
        s.nb() <= self.settings.exact_max_balls.min(retry_below)
            && s.np() <= self.settings.exact_max_points
    }

    /// After a failed exact solve of a component with `nb` balls, exact
    /// solving is retried on its descendants with fewer balls than this.
    fn retry_below(&self, nb: usize) -> usize {
        if self.highs() {
            nb / 4
        } else {
            nb * 3 / 4
        }
    }

    /// The ball of `c` that covers the most points of the instance not yet
    /// covered (ties: lowest index).
    fn best_ball_all_uncovered(&mut self, c: &Sub) -> usize {
        for &b in &self.chosen[self.synced..] {
            for &p in self.inst.ball_points(b as usize) {
                self.covered[p as usize] = true;
            }
        }
        self.synced = self.chosen.len();
        let mut best = (0, 0);
        for (i, &b) in c.balls.iter().enumerate() {
            let n = self
                .inst
                .ball_points(b as usize)
                .iter()
                .filter(|&&p| !self.covered[p as usize])
                .count();
            if n > best.0 {
                best = (n, i);
            }
        }
        best.1
    }

    /// The ball of `c` most often chosen by the Lagrangian solutions of a
    /// few subgradient steps, warm-started from the multipliers of earlier
    /// picks (ties: more points, then lowest index).
    fn best_ball_lagrangian(&mut self, c: &Sub) -> usize {
        let t = Instant::now();
        if self.since_solve + 1 < self.settings.pick_lp_reuse.max(1)
            && c.balls.iter().any(|&b| self.xbar[b as usize] > 0.0)
        {
            // Reuse the last solve's averages (by global ball index).
            self.since_solve += 1;
            let mut best = 0;
            for b in 1..c.nb() {
                let (xb, xbest) = (
                    self.xbar[c.balls[b] as usize],
                    self.xbar[c.balls[best] as usize],
                );
                if xb > xbest || (xb == xbest && c.ball_len(b) > c.ball_len(best)) {
                    best = b;
                }
            }
            self.t_pick += t.elapsed();
            return best;
        }
        self.since_solve = 0;
        let sh = shares(c);
        let mut u: Vec<f64> = (0..c.np())
            .map(|p| {
                let g = self.u[c.points[p] as usize];
                if g.is_nan() {
                    sh[p]
                } else {
                    g
                }
            })
            .collect();
        let ub = greedy_sub(c).len() as f64;
        let mut xbar = vec![0.0; c.nb()];
        subgradient(
            c,
            &mut u,
            ub,
            self.settings.pick_lp_iterations,
            Deadline::none(),
            Some(&mut xbar),
        );
        for (&g, &v) in c.points.iter().zip(&u) {
            self.u[g as usize] = v;
        }
        for (&g, &v) in c.balls.iter().zip(&xbar) {
            self.xbar[g as usize] = v;
        }
        let mut best = 0;
        for b in 1..c.nb() {
            if xbar[b] > xbar[best] || (xbar[b] == xbar[best] && c.ball_len(b) > c.ball_len(best)) {
                best = b;
            }
        }
        self.t_pick += t.elapsed();
        best
    }

    /// Tries branch and bound; on success records the cover and returns
    /// `true`.
    fn try_exact(&mut self, s: &Sub) -> bool {
        if self.deadline.passed() {
            self.time_hit = true;
            return false;
        }
        let t = Instant::now();
        let r = if self.highs() {
            self.highs_mip(s)
        } else {
            bnb(
                s,
                self.settings.exact_node_limit,
                self.deadline,
                self.settings.bound_tolerance,
                self.settings.exact_lp_iterations,
            )
        };
        self.t_exact += t.elapsed();
        self.stats.nodes += r.nodes;
        self.last_lower = r.lower;
        if r.proven {
            self.stats.exact_solved += 1;
            self.chosen
                .extend(r.chosen.iter().map(|&b| s.balls[b as usize]));
            true
        } else {
            if self.deadline.passed() {
                self.time_hit = true;
            } else {
                self.stats.node_limit_hits += 1;
            }
            false
        }
    }

    #[cfg(feature = "highs")]
    fn highs_mip(&mut self, s: &Sub) -> super::exact::Bnb {
        let limit = self
            .settings
            .highs_time_limit_s
            .min(self.deadline.remaining_s());
        let (r, end) = super::highs::mip(s, limit, self.settings.bound_tolerance);
        self.stats.highs_mip_solves += 1;
        match end {
            super::highs::HighsEnd::Optimal if r.proven => self.stats.highs_mip_optimal += 1,
            super::highs::HighsEnd::TimeLimit => self.stats.highs_mip_time_limit += 1,
            _ => {}
        }
        r
    }

    #[cfg(not(feature = "highs"))]
    fn highs_mip(&mut self, _s: &Sub) -> super::exact::Bnb {
        unreachable!("Engine::Highs is unavailable without the `highs` feature")
    }

    /// The LP bound of a component of R (before rounding).
    fn lp_bound(&mut self, c: &Sub, ub: f64, deadline: Deadline) -> f64 {
        let mut deadline = deadline;
        if self.highs() {
            if let Some(v) = self.highs_lp(c) {
                return v;
            }
            // The LP ran out of time: the ascent gets its own budget.
            deadline = Deadline::after(Instant::now(), self.settings.lp_time_limit_s);
        }
        lagrangian_bound(c, ub, self.settings.lp_max_iterations, deadline)
    }

    #[cfg(feature = "highs")]
    fn highs_lp(&mut self, c: &Sub) -> Option<f64> {
        let limit = self
            .settings
            .highs_time_limit_s
            .min(self.deadline.remaining_s());
        let (v, _) = super::highs::lp_bound(c, limit);
        if v.is_some() {
            self.stats.highs_lp_optimal += 1;
        } else {
            self.stats.highs_lp_failed += 1;
        }
        v
    }

    #[cfg(not(feature = "highs"))]
    fn highs_lp(&mut self, _c: &Sub) -> Option<f64> {
        None
    }

    fn reduce<'s>(&mut self, s: Sub<'s>, dirty: Option<Dirty>) -> Sub<'s> {
        let t = Instant::now();
        let mut st = ReductionStats::default();
        let r = reduce_sub_until(s, &mut self.chosen, &mut st, dirty, self.deadline);
        self.stats.reductions.add(&st);
        self.t_reduce += t.elapsed();
        r
    }

    fn split<'s>(&mut self, s: Sub<'s>) -> Vec<Sub<'s>> {
        let t = Instant::now();
        let r = s.split();
        self.t_split += t.elapsed();
        r
    }

    /// Steps 3-4 and back to 1, on a component that is not yet solved:
    /// returns the number of greedy picks spent on it.
    fn solve_large(&mut self, s: Sub, first_tried: bool) -> usize {
        let picks0 = self.picks;
        let nb = s.nb();
        let first = if first_tried {
            self.retry_below(nb)
        } else {
            usize::MAX
        };
        let mut stack: Vec<(Sub, usize)> = vec![(s, first)];
        while let Some((c, retry_below)) = stack.pop() {
            // Past the time limit, what is left of each component is
            // finished by the plain greedy in one pass over its incidence,
            // not pick by pick with a reduction and a split after each
            // (each costs the whole component: quadratic on a component of
            // a million points). Every ball it takes counts as a greedy
            // pick, so Theorem 3 still holds.
            if self.deadline.passed() {
                self.time_hit = true;
                let picks = greedy_sub(&c);
                self.picks += picks.len();
                self.chosen
                    .extend(picks.iter().map(|&b| c.balls[b as usize]));
                continue;
            }
            let mut retry = retry_below;
            if self.small(&c, retry) {
                if self.try_exact(&c) {
                    continue;
                }
                retry = self.retry_below(c.nb());
            }
            // A component needs at least its points over its largest
            // ball's balls: batches pay when that is many.
            if self.settings.pick_rule == PickRule::Greedy
                && c.nb() >= self.settings.batch_min_balls
                && c.np()
                    >= self
                        .settings
                        .batch_min_cover
                        .saturating_mul(c.ball_len(best_ball(&c)))
            {
                let batch = batch_picks(&c, self.settings.batch_band);
                self.chosen.extend(batch.iter().map(|&b| c.balls[b]));
                self.picks += batch.len();
                self.stats.batches += 1;
                let (rest, db, dp) = c.without_balls_and_their_points(&batch);
                let rest = self.reduce(rest, Some((db, dp)));
                let mut parts = self.split(rest);
                parts.reverse();
                stack.extend(parts.into_iter().map(|p| (p, retry)));
                continue;
            }
            let b = match self.settings.pick_rule {
                PickRule::Greedy => best_ball(&c),
                PickRule::GreedyAllUncovered => self.best_ball_all_uncovered(&c),
                PickRule::Lagrangian => self.best_ball_lagrangian(&c),
            };
            self.chosen.push(c.balls[b]);
            self.picks += 1;
            let (rest, db, dp) = c.without_ball_and_its_points(b);
            let rest = self.reduce(rest, Some((db, dp)));
            let mut parts = self.split(rest);
            parts.reverse();
            stack.extend(parts.into_iter().map(|p| (p, retry)));
        }
        self.picks - picks0
    }
}

/// A batch of greedy picks on `s` (local indices, at least one; see
/// [`CoverSettings::batch_min_balls`]): the balls with at least `1 - band`
/// times the most points, most points first (ties: lowest index), each
/// sharing no point with an earlier one of the batch. The first is
/// [`best_ball`]'s pick. With `band` 0, each later one has as many points
/// as the first and, sharing none with the earlier picks, still has them
/// all after those: it is the greedy rule's next pick (lowest index among
/// the most points) unless a reduction between the picks would have
/// changed the counts. With a band, each pick holds at least that share
/// of the greedy rule's next pick, as in the parallel greedy set covers
/// (Berger, Rompel and Shor; Blelloch, Peng and Tangwongsan).
fn batch_picks(s: &Sub, band: f64) -> Vec<usize> {
    let most = s.ball_len(best_ball(s));
    // The band never leaves out a ball with the most points.
    let floor = ((most as f64 * (1.0 - band)).ceil() as usize).clamp(1, most.max(1));
    let mut order: Vec<usize> = (0..s.nb()).filter(|&b| s.ball_len(b) >= floor).collect();
    order.sort_by_key(|&b| (std::cmp::Reverse(s.ball_len(b)), b));
    let mut taken = vec![false; s.np()];
    let mut batch = Vec::new();
    for b in order {
        if s.ball(b).iter().all(|&p| !taken[p as usize]) {
            for &p in s.ball(b) {
                taken[p as usize] = true;
            }
            batch.push(b);
        }
    }
    batch
}

/// Runs the hybrid algorithm of Figure 2 and computes the bounds of
/// Section 3. Never fails; see [`Status`].
///
/// # Example
/// ```
/// use ballcover::cover::{solve, CoverSettings, Instance};
/// // A 6-cycle of points covered by pairs: optimum 3.
/// let lists: Vec<Vec<u32>> = (0..6).map(|i| vec![i, (i + 1) % 6]).collect();
/// let inst = Instance::from_ball_lists(6, &lists).unwrap();
/// let r = solve(&inst, &CoverSettings::default());
/// assert_eq!(r.count, 3);
/// assert!(r.optimal);
/// assert!(r.lower_bound <= r.count);
/// ```
pub fn solve(inst: &Instance, settings: &CoverSettings) -> CoverResult {
    solve_with_progress(inst, settings, &super::report_progress)
}

/// [`solve`], reporting the anytime mode's progress to `on_progress`
/// instead of the global hook ([`set_progress_hook`](super::set_progress_hook)):
/// once when the search starts, then after each improvement. Without
/// [`CoverSettings::anytime`] nothing is reported.
pub fn solve_with_progress(
    inst: &Instance,
    settings: &CoverSettings,
    on_progress: &dyn Fn(&Progress),
) -> CoverResult {
    let start = Instant::now();
    let mut fixed;
    let settings = if settings.bound_tolerance.is_finite() && settings.bound_tolerance >= 0.0 {
        settings
    } else {
        fixed = settings.clone();
        fixed.bound_tolerance = CoverSettings::default().bound_tolerance;
        &fixed
    };
    let mut timings = CoverTimings::default();
    let mut run = Run {
        inst,
        covered: vec![false; inst.num_points()],
        synced: 0,
        u: if settings.pick_rule == PickRule::Lagrangian {
            vec![f64::NAN; inst.num_points()]
        } else {
            Vec::new()
        },
        xbar: if settings.pick_rule == PickRule::Lagrangian {
            vec![0.0; inst.num_balls()]
        } else {
            Vec::new()
        },
        since_solve: 0,
        t_pick: Duration::ZERO,
        settings,
        deadline: Deadline::after(Instant::now(), settings.time_limit_s),
        chosen: Vec::new(),
        picks: 0,
        stats: CoverStats::default(),
        time_hit: false,
        t_reduce: Duration::ZERO,
        t_split: Duration::ZERO,
        t_exact: Duration::ZERO,
        last_lower: 0,
    };
    // First reduction and decomposition.
    // The greedy baseline (sequential) runs on the other core meanwhile.
    let (s0, greedy_run) = rayon::join(
        || run.reduce(Sub::from_instance(inst), None),
        || {
            settings.greedy_baseline.then(|| {
                let t = Instant::now();
                (greedy(inst).len(), t.elapsed())
            })
        },
    );
    let greedy_count = greedy_run.map(|(n, t)| {
        timings.greedy_ms = ms(t);
        n
    });
    timings.first_reduce_ms = ms(run.t_reduce);
    run.stats.reduced_balls = s0.nb();
    run.stats.reduced_points = s0.np();
    run.stats.reduced_nonzeros = s0.nnz();
    let comps = run.split(s0);
    run.stats.components = comps.len();
    run.stats.largest_component_balls = comps.iter().map(Sub::nb).max().unwrap_or(0);
    // Small components of the first decomposition, solved before any pick.
    // (component, exact tried, lower bound from the failed exact try)
    let mut rest: Vec<(Sub, bool, usize)> = Vec::new();
    for c in comps {
        let tried = run.small(&c, usize::MAX);
        run.last_lower = 0;
        if tried && run.try_exact(&c) {
            continue;
        }
        rest.push((c, tried, run.last_lower));
    }
    let forced_before_greedy = run.chosen.len();
    // Lower bounds that need R's matrices, before they are consumed.
    let t_bounds = Instant::now();
    let share_total: f64 = rest.iter().map(|(c, _, _)| share_sum(c)).sum();
    let mut bounds_time = t_bounds.elapsed();
    // The large components: steps 3-4 and back to 1, per component of R.
    // With the default engine, a component's LP bound (a pure function of
    // the component) is computed on the other core while the hybrid solves
    // it; its Polyak target is then the greedy cover of the component, which
    // is known in advance.
    let lp_deadline = Deadline::after(Instant::now(), settings.lp_time_limit_s);
    let concurrent_lp = settings.lp_bound && !run.highs();
    let mut per_comp: Vec<(usize, usize, Option<f64>)> = Vec::with_capacity(rest.len());
    for (c, tried, _) in &rest {
        let before = run.chosen.len();
        let (k_c, lp) = if concurrent_lp {
            let (k_c, (lp, t)) = rayon::join(
                || run.solve_large(c.clone(), *tried),
                || {
                    let t = Instant::now();
                    let greedy = greedy_sub(c);
                    let ub = greedy.len() as f64;
                    let pdlp_iters = settings.pdlp_default_iterations;
                    let l = if c.nnz() > settings.ipm_max_nonzeros && pdlp_iters > 0 {
                        // Large: a few PDHG iterations, about the ascent's
                        // cost and a tighter bound.
                        let start: Vec<usize> = greedy.iter().map(|&b| b as usize).collect();
                        let tol = settings.bound_tolerance;
                        pdlp_bound(c, &start, ub, tol, pdlp_iters, lp_deadline).bound
                    } else {
                        lagrangian_bound(c, ub, settings.lp_max_iterations, lp_deadline)
                    };
                    (l, t.elapsed())
                },
            );
            bounds_time += t;
            (k_c, Some(lp))
        } else {
            (run.solve_large(c.clone(), *tried), None)
        };
        per_comp.push((run.chosen.len() - before, k_c, lp));
    }
    // The other LP bounds per component of R, after solving, so that the
    // Polyak target is the hybrid's count on that component.
    let t = Instant::now();
    let mut lp_total = forced_before_greedy;
    let mut combined = forced_before_greedy;
    // Per component of R: its LP bound, its other bounds, its count.
    let mut comp_bounds: Vec<(usize, usize, usize)> = Vec::with_capacity(rest.len());
    for ((c, _, exact_lower), &(count_c, k_c, lp)) in rest.iter().zip(&per_comp) {
        let lp_c = if settings.lp_bound {
            let l = lp.unwrap_or_else(|| run.lp_bound(c, count_c as f64, lp_deadline));
            ceil_bound(l, settings.bound_tolerance)
        } else {
            0
        };
        let other = (count_c - k_c).max(*exact_lower);
        lp_total += lp_c;
        combined += lp_c.max(other);
        comp_bounds.push((lp_c, other, count_c));
    }
    bounds_time += t.elapsed();
    let picks = run.picks;
    // Theorem 3 on the cover as the hybrid built it.
    let lb3 = run.chosen.len() - picks;
    // The default finish: redundant balls dropped, two-for-one swaps.
    let finish = |run: &mut Run, chosen: &[u32], deadline: Deadline| {
        let mut c = chosen.to_vec();
        c.sort_unstable();
        let mut removed = 0;
        if settings.remove_redundant && picks > 0 {
            let before = c.len();
            c = remove_redundant(inst, &c);
            removed = before - c.len();
        }
        let mut swaps = 0;
        if settings.swap_rounds > 0 && picks > 0 {
            (c, swaps) = two_for_one(inst, &c, settings.swap_rounds, deadline);
        }
        run.stats.redundant_removed = removed;
        run.stats.swaps = swaps;
        c
    };
    let t = Instant::now();
    let (hybrid_cover, deadline) = (run.chosen.clone(), run.deadline);
    let finished = finish(&mut run, &hybrid_cover, deadline);
    timings.improve_ms = ms(t.elapsed());
    // Small instances get the same steps without the anytime mode, within
    // a node budget (see `CoverSettings::small_search_max_nonzeros`).
    let small_search = !settings.anytime
        && settings.small_search_node_budget > 0
        && run.stats.reduced_nonzeros <= settings.small_search_max_nonzeros
        && run.stats.reduced_balls <= settings.small_search_max_balls;
    if settings.anytime || small_search {
        let t = Instant::now();
        let budget = if settings.anytime {
            settings.anytime_node_budget
        } else {
            settings.small_search_node_budget
        };
        let (lp_gain, combined_gain) = anytime(
            &mut run,
            &rest,
            &per_comp,
            &mut comp_bounds,
            forced_before_greedy,
            &|count, lower| {
                if settings.anytime {
                    on_progress(&Progress {
                        count,
                        lower_bound: lower,
                        elapsed_s: start.elapsed().as_secs_f64(),
                    })
                }
            },
            &mut timings,
            finished.len(),
            budget,
        );
        lp_total += lp_gain;
        combined += combined_gain;
        bounds_time += t
            .elapsed()
            .saturating_sub(Duration::from_secs_f64(timings.lns_ms / 1e3));
        // The search's cover, finished too (the swaps are bounded by their
        // rounds, not by the passed deadline), unless the default finish
        // of the hybrid's cover is smaller.
        let (stats_redundant, stats_swaps) = (run.stats.redundant_removed, run.stats.swaps);
        let searched_cover = run.chosen.clone();
        let searched = finish(&mut run, &searched_cover, Deadline::none());
        if searched.len() < finished.len() {
            run.chosen = searched;
        } else {
            run.chosen = finished;
            run.stats.redundant_removed = stats_redundant;
            run.stats.swaps = stats_swaps;
        }
    } else {
        run.chosen = finished;
    }
    let lb4 = forced_before_greedy + ceil_bound(share_total, settings.bound_tolerance);
    let count = run.chosen.len();
    let verdict = judge(
        count,
        &LowerBounds {
            thm3: lb3,
            thm4: lb4,
            lp: settings.lp_bound.then_some(lp_total),
            combined,
        },
        run.time_hit,
        run.stats.node_limit_hits > 0,
    );
    timings.reduce_ms = ms(run.t_reduce);
    timings.components_ms = ms(run.t_split);
    timings.exact_ms = ms(run.t_exact);
    timings.bounds_ms = ms(bounds_time);
    timings.pick_ms = ms(run.t_pick);
    timings.total_ms = ms(start.elapsed());
    CoverResult {
        count,
        chosen: run.chosen,
        greedy_count,
        greedy_picks: picks,
        forced_before_greedy,
        lower_bound: verdict.lower_bound,
        overhead_bounds: verdict.overhead_bounds,
        optimal: verdict.optimal,
        status: verdict.status,
        error: verdict.error,
        nonzeros: inst.nonzeros(),
        stats: run.stats,
        timings,
    }
}

/// The anytime mode ([`CoverSettings::anytime`]), or the small-instance
/// search with `node_budget` nodes (0: none), on the components of R,
/// after the hybrid covered them: first the interior-point LP bound of
/// each component whose bounds leave a gap (the first-order one of the
/// pdlp module above [`CoverSettings::ipm_max_nonzeros`]; largest gaps
/// first, within [`CoverSettings::ipm_time_share`] of the time left), then the
/// large-neighbourhood search on each component's own reduced matrix, from
/// the hybrid's cover of it (largest gaps first, each with a share of the
/// time left proportional to its gap). `run.chosen` keeps the balls chosen
/// before R (`..forced`) and then each component's balls in turn, as the
/// hybrid left them; the improved covers replace them in place. Returns how
/// much the LP and the combined bounds rose.
#[allow(clippy::too_many_arguments)]
fn anytime(
    run: &mut Run,
    rest: &[(Sub, bool, usize)],
    per_comp: &[(usize, usize, Option<f64>)],
    comp_bounds: &mut [(usize, usize, usize)],
    forced: usize,
    report: &dyn Fn(usize, usize),
    timings: &mut CoverTimings,
    finished: usize,
    node_budget: u64,
) -> (usize, usize) {
    let settings = run.settings;
    let lower =
        |cb: &[(usize, usize, usize)]| forced + cb.iter().map(|&(l, o, _)| l.max(o)).sum::<usize>();
    // Each component's balls in `run.chosen`.
    let mut ranges = Vec::with_capacity(rest.len());
    let mut at = forced;
    for &(count_c, _, _) in per_comp {
        ranges.push(at..at + count_c);
        at += count_c;
    }
    let gap = |cb: &(usize, usize, usize)| cb.2.saturating_sub(cb.0.max(cb.1));
    let mut order: Vec<usize> = (0..rest.len())
        .filter(|&i| gap(&comp_bounds[i]) > 0)
        .collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(gap(&comp_bounds[i])), i));
    if order.is_empty() || run.deadline.passed() {
        return (0, 0);
    }
    let total = run.chosen.len();
    // Reports name the best cover known: the search's, or the default
    // finish of the hybrid's (`finished` balls) while that is smaller.
    let best = std::cell::Cell::new(total.min(finished));
    let report = |count: usize, lower: usize| {
        best.set(best.get().min(count));
        report(best.get(), lower)
    };
    report(total, lower(comp_bounds));
    let (mut lp_gain, mut combined_gain) = (0, 0);
    let ipm_deadline = Deadline::after(
        Instant::now(),
        settings.ipm_time_share * run.deadline.remaining_s().min(1e9),
    );
    for &i in &order {
        let (lp_c, other, _) = comp_bounds[i];
        let c = &rest[i].0;
        if ipm_deadline.passed() {
            continue;
        }
        let start: Vec<usize> = run.chosen[ranges[i].clone()]
            .iter()
            .filter_map(|b| c.balls.binary_search(b).ok())
            .collect();
        let bound = if c.nnz() > settings.ipm_max_nonzeros {
            // Too large for the interior point: the first-order LP bound.
            let ub = comp_bounds[i].2 as f64;
            let (tol, iters) = (settings.bound_tolerance, settings.pdlp_max_iterations);
            let o = pdlp_bound(c, &start, ub, tol, iters, ipm_deadline);
            run.stats.pdlp_solves += 1;
            run.stats.pdlp_iterations += o.iterations;
            Some(o.bound)
        } else {
            let l = ipm_bound(c, &start, ipm_deadline, settings.ipm_dual_margin);
            run.stats.ipm_solves += usize::from(l.is_some());
            l
        };
        if let Some(l) = bound {
            let l = ceil_bound(l, settings.bound_tolerance);
            if l > lp_c {
                lp_gain += l - lp_c;
                combined_gain += l.max(other) - lp_c.max(other);
                comp_bounds[i].0 = l;
                report(total, lower(comp_bounds));
            }
        }
    }
    let t = Instant::now();
    let mut count = total;
    let gaps: usize = order.iter().map(|&i| gap(&comp_bounds[i])).sum();
    let mut gaps_left = gaps;
    for &i in &order {
        let g = gap(&comp_bounds[i]);
        if g == 0 || run.deadline.passed() {
            gaps_left -= g;
            continue;
        }
        let c = &rest[i].0;
        // The component's own matrix, as an instance.
        let lists: Vec<Vec<u32>> = (0..c.nb()).map(|b| c.ball(b).to_vec()).collect();
        let Ok(local) = Instance::from_ball_lists(c.np(), &lists) else {
            continue;
        };
        let start: Vec<u32> = run.chosen[ranges[i].clone()]
            .iter()
            .filter_map(|b| c.balls.binary_search(b).ok().map(|k| k as u32))
            .collect();
        if super::verify::verify(&local, &start).is_err() {
            // Cannot happen: the hybrid covers each component with its own
            // balls. Leave it as it is.
            gaps_left -= g;
            continue;
        }
        let share = run.deadline.remaining_s().min(1e9) * g as f64 / gaps_left.max(1) as f64;
        gaps_left -= g;
        let deadline = Deadline::after(Instant::now(), share);
        let limits = LnsLimits {
            free_balls: settings.lns_free_balls,
            node_limit: settings.lns_node_limit,
            node_budget: node_budget.saturating_sub(run.stats.lns_nodes),
            lower_bound: comp_bounds[i].0.max(comp_bounds[i].1),
            tol: settings.bound_tolerance,
            lp_iterations: settings.exact_lp_iterations,
        };
        if node_budget > 0 && limits.node_budget == 0 {
            break;
        }
        let base = count - start.len();
        let lb = lower(comp_bounds);
        let o = lns(&local, &start, limits, deadline, &mut |n| {
            if base + n < best.get() {
                report(base + n, lb)
            }
        });
        run.stats.lns_neighbourhoods += o.neighbourhoods;
        run.stats.lns_improvements += o.improvements;
        run.stats.lns_nodes += o.nodes;
        if o.chosen.len() < start.len() {
            count = base + o.chosen.len();
            // Replace the component's balls in place: the new ones, then
            // fillers dropped below (a range keeps its length until then).
            let new: Vec<u32> = o.chosen.iter().map(|&b| c.balls[b as usize]).collect();
            let r = ranges[i].clone();
            for (k, slot) in r.clone().enumerate() {
                run.chosen[slot] = new.get(k).copied().unwrap_or(u32::MAX);
            }
        }
    }
    run.chosen.retain(|&b| b != u32::MAX);
    run.time_hit |= run.deadline.passed();
    timings.lns_ms = ms(t.elapsed());
    (lp_gain, combined_gain)
}

/// The lower bounds on the optimum that one solve proved, each claimed
/// valid on its own.
#[derive(Clone, Debug)]
struct LowerBounds {
    /// Theorem 3 on the cover as the hybrid built it: `|B_f| - k`.
    thm3: usize,
    /// Theorem 4: `|B̂|` plus the rounded share sum.
    thm4: usize,
    /// The LP bound, when computed.
    lp: Option<usize>,
    /// Per component of R the best of its bounds, summed, plus `|B̂|`.
    combined: usize,
}

/// What the bounds prove about a cover of `count` balls.
#[derive(Clone, Debug, PartialEq)]
struct Verdict {
    lower_bound: usize,
    overhead_bounds: OverheadBounds,
    optimal: bool,
    status: Status,
    error: Option<String>,
}

/// Checks every lower bound against the cover it bounds, in every build: a
/// bound above `count` is a bug, reported as [`Status::InternalError`] with
/// a message (its overhead is `None`, nothing is clamped, and the result is
/// not optimal). Otherwise the cover is optimal exactly when the best bound
/// equals its size.
fn judge(count: usize, b: &LowerBounds, time_hit: bool, node_limit_hit: bool) -> Verdict {
    let named = [
        ("Theorem 3", Some(b.thm3)),
        ("Theorem 4", Some(b.thm4)),
        ("LP", b.lp),
        ("combined per-component", Some(b.combined)),
    ];
    let broken: Vec<String> = named
        .iter()
        .filter_map(|&(name, l)| {
            l.filter(|&l| l > count)
                .map(|l| format!("the {name} lower bound {l}"))
        })
        .collect();
    let lower_bound = b.thm3.max(b.thm4).max(b.combined);
    let overhead_bounds = OverheadBounds {
        lp: b.lp.and_then(|l| count.checked_sub(l)),
        thm3: count.checked_sub(b.thm3),
        thm4: count.checked_sub(b.thm4),
    };
    if !broken.is_empty() {
        return Verdict {
            lower_bound,
            overhead_bounds,
            optimal: false,
            status: Status::InternalError,
            error: Some(format!(
                "internal error: {} exceeds the {count} balls of a valid cover",
                broken.join(" and ")
            )),
        };
    }
    let optimal = count == lower_bound;
    let status = if optimal {
        Status::Optimal
    } else if time_hit {
        Status::TimeLimit
    } else if node_limit_hit {
        Status::NodeLimit
    } else {
        Status::Feasible
    };
    Verdict {
        lower_bound,
        overhead_bounds,
        optimal,
        status,
        error: None,
    }
}

/// Drops chosen balls whose points are all covered by other chosen balls,
/// smallest balls first (ties: highest index first), and returns the rest,
/// sorted. Only greedy picks can make an earlier choice redundant.
fn remove_redundant(inst: &Instance, chosen: &[u32]) -> Vec<u32> {
    let mut cover = vec![0u32; inst.num_points()];
    for &b in chosen {
        for &p in inst.ball_points(b as usize) {
            cover[p as usize] += 1;
        }
    }
    let mut order = chosen.to_vec();
    order.sort_unstable_by_key(|&b| (inst.ball_points(b as usize).len(), std::cmp::Reverse(b)));
    let mut keep = Vec::with_capacity(chosen.len());
    for b in order {
        let pts = inst.ball_points(b as usize);
        if pts.iter().all(|&p| cover[p as usize] >= 2) {
            for &p in pts {
                cover[p as usize] -= 1;
            }
        } else {
            keep.push(b);
        }
    }
    keep.sort_unstable();
    keep
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plain greedy rule, recounting after each pick: the lowest
    /// global index among the balls with the most uncovered points.
    fn greedy_in_pick_order(inst: &Instance) -> Vec<u32> {
        let mut covered = vec![false; inst.num_points()];
        let mut picks = Vec::new();
        loop {
            let count = |b: usize| {
                inst.ball_points(b)
                    .iter()
                    .filter(|&&p| !covered[p as usize])
                    .count()
            };
            let best = (0..inst.num_balls())
                .max_by_key(|&b| (count(b), std::cmp::Reverse(b)))
                .filter(|&b| count(b) > 0);
            let Some(b) = best else { break };
            for &p in inst.ball_points(b) {
                covered[p as usize] = true;
            }
            picks.push(b as u32);
        }
        picks
    }

    /// A batch is exactly the plain greedy rule's next picks (without
    /// reductions between them), on random instances with many ties.
    #[test]
    fn a_batch_is_the_greedy_rules_next_picks() {
        let mut rng = crate::cover::Lcg(909);
        let mut longest = 0;
        for _ in 0..300 {
            let n = 2 + rng.next(60) as u32;
            let lists: Vec<Vec<u32>> = (0..1 + rng.next(50))
                .map(|_| {
                    let k = 1 + rng.next(3);
                    (0..k).map(|_| rng.next(n as u64) as u32).collect()
                })
                .chain((0..n).map(|p| vec![p]))
                .collect();
            let inst = Instance::from_ball_lists(n as usize, &lists).unwrap();
            let s = Sub::from_instance(&inst);
            let batch: Vec<u32> = batch_picks(&s, 0.0).iter().map(|&b| s.balls[b]).collect();
            let want = greedy_in_pick_order(&inst);
            assert!(!batch.is_empty());
            assert_eq!(batch[..], want[..batch.len()]);
            longest = longest.max(batch.len());
            // With a band: the greedy pick first, disjoint picks within the
            // band, and every ball of the band left out shares a point with
            // a pick.
            let band = 0.4;
            let wide = batch_picks(&s, band);
            assert_eq!(wide[0], best_ball(&s));
            let most = s.ball_len(wide[0]) as f64;
            let mut owner = vec![usize::MAX; s.np()];
            for &b in &wide {
                assert!(s.ball_len(b) as f64 >= most * (1.0 - band));
                for &p in s.ball(b) {
                    assert_eq!(owner[p as usize], usize::MAX, "picks share a point");
                    owner[p as usize] = b;
                }
            }
            for b in (0..s.nb()).filter(|&b| s.ball_len(b) as f64 >= most * (1.0 - band)) {
                assert!(s.ball(b).iter().any(|&p| owner[p as usize] != usize::MAX));
            }
        }
        assert!(longest > 3, "batches of more than one pick: {longest}");
    }

    fn bounds(thm3: usize, thm4: usize, lp: Option<usize>, combined: usize) -> LowerBounds {
        LowerBounds {
            thm3,
            thm4,
            lp,
            combined,
        }
    }

    #[test]
    fn a_bound_above_the_count_is_an_internal_error_never_clamped() {
        for (b, culprit) in [
            (bounds(11, 3, Some(4), 5), "Theorem 3 lower bound 11"),
            (bounds(3, 12, Some(4), 5), "Theorem 4 lower bound 12"),
            (bounds(3, 4, Some(13), 5), "LP lower bound 13"),
            (
                bounds(3, 4, None, 14),
                "combined per-component lower bound 14",
            ),
        ] {
            let v = judge(10, &b, false, false);
            assert_eq!(v.status, Status::InternalError, "{b:?}");
            assert!(!v.optimal, "{b:?}");
            let msg = v.error.clone().expect("a message");
            assert!(msg.contains(culprit), "{msg}");
            assert!(msg.contains("10 balls"), "{msg}");
            // Reported as found, not clamped to the count.
            assert!(v.lower_bound > 10 || b.lp == Some(13), "{v:?}");
        }
        let v = judge(10, &bounds(11, 3, Some(13), 5), false, false);
        assert_eq!(v.overhead_bounds.thm3, None);
        assert_eq!(v.overhead_bounds.lp, None);
        assert_eq!(v.overhead_bounds.thm4, Some(7));
    }

    #[test]
    fn optimal_only_when_the_best_bound_equals_the_count() {
        let v = judge(10, &bounds(10, 3, Some(4), 5), true, true);
        assert_eq!(
            (v.optimal, v.status, v.error),
            (true, Status::Optimal, None)
        );
        assert_eq!(v.overhead_bounds.thm3, Some(0));
        for (time, node, status) in [
            (true, true, Status::TimeLimit),
            (false, true, Status::NodeLimit),
            (false, false, Status::Feasible),
        ] {
            let v = judge(10, &bounds(9, 3, Some(4), 8), time, node);
            assert_eq!((v.optimal, v.status), (false, status));
            assert_eq!(v.lower_bound, 9);
            assert_eq!(v.overhead_bounds.lp, Some(6));
        }
    }
}
