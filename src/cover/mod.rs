//! The set-cover stage (Section 3 of the paper): choose few balls of the
//! candidate set `B_eps` that still cover every sample point, and prove how
//! far from optimal the choice can be.
//!
//! Data flow:
//! 1. [`incidence`] (kd-tree range queries) or [`Instance::from_ball_lists`]
//!    builds the sparse incidence matrix, stored both ways (CSR, `u32`).
//!    Building can fail with a [`CoverError`]; nothing after it fails.
//! 2. [`solve`] runs the paper's hybrid (Figure 2): reductions
//!    ([`reduce`]), connected components, exact branch and bound on small
//!    components, otherwise one greedy pick, and again. It returns a
//!    [`CoverResult`] with a [`Status`], the three overhead bounds of Section
//!    3 and the best lower bound on the optimum.
//! 3. [`greedy`] is the pure greedy baseline (the paper's Greedy column);
//!    [`solve_exact`] runs branch and bound on a whole (small) instance.
//! 4. [`verify`] / [`verify_geometric`] check a choice independently.
//!
//! "Small" (step 3 of Figure 2) means at most
//! [`CoverSettings::exact_max_balls`] balls (default 96) and
//! [`CoverSettings::exact_max_points`] points (default 4096) after the
//! reductions; such a component is solved by branch and bound with a node
//! limit ([`CoverSettings::exact_node_limit`], default 20000). A component
//! whose search hits the limit is treated as large (it gets a greedy pick),
//! so every reported bound stays valid. The pick rule of step 4 is the
//! paper's greedy pick by default; [`PickRule::Lagrangian`] is a stronger,
//! slower option (Theorem 3 holds for any pick).
//!
//! Anytime mode ([`CoverSettings::anytime`], the CLI's explicit
//! `--time-limit`): after the hybrid, the time left goes to an
//! interior-point LP bound per component (`ipm`: column generation with
//! the pure-Rust `clarabel` solver; its duals are only multipliers whose
//! Lagrangian value is evaluated exactly, so the bound is valid whatever
//! the solver's accuracy) and to large-neighbourhood search (`lns`: free
//! the chosen balls of a region, re-solve the region by branch and bound
//! for fewer balls). Each improvement is reported ([`Progress`], through
//! [`solve_with_progress`] or [`set_progress_hook`]). Instances whose first
//! reduction leaves at most [`CoverSettings::small_search_max_nonzeros`]
//! nonzeros and [`CoverSettings::small_search_max_balls`] balls get the
//! same steps by default (no reports), within
//! [`CoverSettings::small_search_node_budget`] nodes.
//!
//! Engines ([`CoverSettings::engine`]): the default
//! [`Engine::BranchAndBound`] is pure Rust (branch and bound for small
//! components, Lagrangian ascent plus a dual-feasible repair for the LP
//! bound). With the cargo feature `highs`, [`Engine::Highs`] solves
//! components of up to [`CoverSettings::highs_max_balls`] balls with the
//! HiGHS integer program and takes the LP bound from HiGHS's LP duals
//! (verified: the bound is the Lagrangian value at those duals), each solve
//! limited by [`CoverSettings::highs_time_limit_s`].
//!
//! Determinism: every list is sorted, every tie is broken by the lowest
//! index, parallel loops only compute order-independent results, so the
//! same input gives the same output on any number of threads. (Time limits
//! are the exception: a run that hits one depends on the machine; the
//! anytime mode is deterministic when its node budget, not its time limit,
//! ends it.)
//!
//! Settings: [`solve`] uses the settings as given; call
//! [`CoverSettings::validate`] first (a negative tolerance is replaced by
//! the default, so an invalid setting can never produce an invalid bound).
//!
//! # Example
//! ```
//! use ballcover::cover::{solve, verify, CoverSettings, Instance, Status};
//! // 4 points, 4 balls: ball 0 = {0,1}, 1 = {1,2}, 2 = {2,3}, 3 = {0,1,2}.
//! let inst = Instance::from_ball_lists(4, &[vec![0, 1], vec![1, 2], vec![2, 3], vec![0, 1, 2]])
//!     .unwrap();
//! let res = solve(&inst, &CoverSettings::default());
//! assert_eq!(res.count, 2);
//! assert!(res.optimal);
//! assert_eq!(res.status, Status::Optimal);
//! assert!(verify(&inst, &res.chosen).is_ok());
//! ```

mod bounds;
mod deadline;
mod exact;
mod greedy;
#[cfg(feature = "highs")]
mod highs;
mod hybrid;
mod improve;
mod incidence;
mod instance;
mod ipm;
mod lns;
mod pdlp;
mod reduce;
mod settings;
mod sub;
mod verify;

/// A tiny deterministic generator for the unit tests (no dev-dependency
/// needed): `next(n)` is uniform enough in `0..n`.
#[cfg(test)]
pub(crate) struct Lcg(pub(crate) u64);

#[cfg(test)]
impl Lcg {
    pub(crate) fn next(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 33) % n
    }

    /// A random instance of intervals: `m` intervals of 1 to `max_width`
    /// consecutive points among `n` (`m` and `n` drawn above the given
    /// floors, below floor plus `spread`), then one singleton ball per
    /// point (balls `m..m + n`), so that it always has a cover.
    pub(crate) fn intervals(
        &mut self,
        floor: (u32, usize),
        spread: u64,
        max_width: u64,
    ) -> (u32, usize, Instance) {
        let n = floor.0 + self.next(spread) as u32;
        let m = floor.1 + self.next(spread) as usize;
        let mut lists: Vec<Vec<u32>> = (0..m)
            .map(|_| {
                let c = self.next(n as u64) as u32;
                let w = 1 + self.next(max_width) as u32;
                (c..(c + w).min(n)).collect()
            })
            .collect();
        for p in 0..n {
            lists.push(vec![p]);
        }
        let inst =
            Instance::from_ball_lists(n as usize, &lists).expect("intervals are an instance");
        (n, m, inst)
    }
}

pub use bounds::{ceil_bound, lagrangian_multipliers};
pub use exact::{solve_exact, ExactResult};
pub use greedy::greedy;
pub use hybrid::{
    solve, solve_with_progress, CoverResult, CoverStats, CoverTimings, OverheadBounds, Progress,
    Status,
};
pub use incidence::{estimate_nonzeros, incidence};
pub use instance::Instance;
pub use reduce::{reduce, Reduction, ReductionStats};
pub use settings::{CoverSettings, CoverSettingsError, Engine, PickRule, HIGHS_BUILD_HINT};
pub use verify::{verify, verify_geometric, GeometricCheck, VerifyError};

/// A receiver of the anytime mode's reports (see [`set_progress_hook`]).
pub type ProgressHook = Box<dyn Fn(&Progress) + Send + Sync>;

static PROGRESS_HOOK: std::sync::RwLock<Option<ProgressHook>> = std::sync::RwLock::new(None);

/// Sets (or with `None` clears) the process-wide receiver of the anytime
/// mode's progress ([`CoverSettings::anytime`]): every [`solve`] calls it
/// when its search starts and after each improvement, from the solving
/// thread. The CLI prints these lines on stderr. [`solve_with_progress`]
/// takes a receiver per call instead.
pub fn set_progress_hook(hook: Option<ProgressHook>) {
    *PROGRESS_HOOK.write().unwrap_or_else(|e| e.into_inner()) = hook;
}

pub(crate) fn report_progress(p: &Progress) {
    if let Some(h) = PROGRESS_HOOK
        .read()
        .unwrap_or_else(|e| e.into_inner())
        .as_ref()
    {
        h(p);
    }
}

/// Why an instance could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CoverError {
    /// A ball lists a point index `>= num_points`.
    #[error("ball {ball} lists point {point}, but there are only {num_points} points")]
    PointOutOfRange {
        /// The ball.
        ball: usize,
        /// The offending point index.
        point: u64,
        /// Number of points of the instance.
        num_points: usize,
    },
    /// A point is covered by no ball, so no cover exists.
    #[error("point {point} is covered by no ball")]
    Uncovered {
        /// The first uncovered point.
        point: usize,
    },
    /// More points, balls or nonzeros than `u32` indices can address.
    #[error("instance too large for u32 indices: {what} = {value}")]
    TooLarge {
        /// What overflowed.
        what: &'static str,
        /// Its value.
        value: u64,
    },
    /// The CSR offsets are not a valid non-decreasing offset array.
    #[error("invalid CSR offsets: {0}")]
    BadOffsets(String),
    /// `balls` and `generators` in [`incidence`] differ in length, or the
    /// offset is not a finite non-negative number.
    #[error("invalid incidence input: {0}")]
    BadInput(String),
}
