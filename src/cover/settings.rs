//! Settings of the set-cover stage: every limit and tolerance is a named,
//! documented field with a default.

/// Why a [`CoverSettings`] is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid cover setting `{name}`: {reason}")]
pub struct CoverSettingsError {
    /// Name of the field.
    pub name: &'static str,
    /// What is wrong with it.
    pub reason: String,
}

/// Limits and tolerances of [`solve`](super::solve).
///
/// # Example
/// ```
/// use ballcover::cover::CoverSettings;
/// let s = CoverSettings { exact_max_balls: 32, ..CoverSettings::default() };
/// assert!(s.validate().is_ok());
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoverSettings {
    /// A component counts as "small" (solved exactly by branch and bound,
    /// step 3 of Figure 2) when it has at most this many balls after the
    /// reductions. Default 96.
    pub exact_max_balls: usize,
    /// ... and at most this many points. Default 4096.
    pub exact_max_points: usize,
    /// Branch-and-bound node limit per component. A component whose search
    /// hits it is treated as large: it gets a greedy pick (counted in
    /// Theorem 3), and the result's status says a limit was hit. Default
    /// 20000.
    pub exact_node_limit: u64,
    /// Subgradient steps at the root of each branch and bound, whose
    /// multipliers give a Lagrangian bound at every node (0: off). Default
    /// 100.
    pub exact_lp_iterations: usize,
    /// Branch-and-bound node limit for [`solve_exact`](super::solve_exact)
    /// on a whole instance. Default 10 million.
    pub solve_exact_node_limit: u64,
    /// Wall-clock limit of the hybrid, in seconds. Once passed, no more
    /// exact solving is attempted: what remains is finished by greedy picks
    /// (status [`TimeLimit`](super::Status::TimeLimit)). Default 60.
    pub time_limit_s: f64,
    /// Compute the LP-relaxation bound (by Lagrangian subgradient ascent,
    /// each iterate a valid bound, plus a dual-feasible repair of the best
    /// multipliers; with [`Engine::Highs`], from HiGHS's LP duals). Default
    /// `true`.
    pub lp_bound: bool,
    /// Subgradient iterations per component for the LP bound. Default 400.
    pub lp_max_iterations: usize,
    /// Total wall-clock budget for the LP bound, in seconds, counted from
    /// the start of the greedy phase (with the default engine the bound is
    /// computed alongside it, on the other core). Default 1.
    pub lp_time_limit_s: f64,
    /// Subtracted from every fractional lower bound before rounding it up,
    /// to absorb floating-point rounding (the bounds themselves are exact
    /// expressions of the multipliers, never trusted solver output).
    /// Default 1e-6.
    pub bound_tolerance: f64,
    /// Also run the pure greedy algorithm and report its count. Default
    /// `true`.
    pub greedy_baseline: bool,
    /// After the hybrid, drop chosen balls that the other chosen balls make
    /// redundant (only possible after greedy picks; the Theorem 3 bound
    /// shrinks by the same number). Default `true`.
    pub remove_redundant: bool,
    /// After that, rounds of two-for-one swaps over the chosen balls: two
    /// chosen balls are replaced by one unchosen ball containing every
    /// point that only they cover (0: off). A round that finds nothing ends
    /// the step; the hybrid's time limit also applies. Default 8.
    #[serde(default = "default_swap_rounds")]
    pub swap_rounds: usize,
    /// Which ball a pick in step 4 takes. Theorem 3 holds for any rule.
    /// Default [`PickRule::Greedy`], the paper's.
    pub pick_rule: PickRule,
    /// With [`PickRule::Greedy`], a component of at least this many balls
    /// takes its greedy picks in batches, with one reduction and one split
    /// after each batch instead of after each pick (each costs the whole
    /// component, so one pick at a time is quadratic on a component of a
    /// million points, as refined flat facets give). A batch is the balls
    /// with at least `1 - batch_band` times the most points, most first,
    /// that share no point with an earlier ball of the batch (with a band
    /// of 0: the picks the greedy rule would make next without the
    /// reductions between them, as their counts are untouched by the
    /// others). Every one counts as a greedy pick, so Theorem 3 holds for
    /// any value (`usize::MAX`: never). Default 20000.
    #[serde(default = "default_batch_min_balls")]
    pub batch_min_balls: usize,
    /// Batches are taken only on a component that needs at least this
    /// many balls by its points over its largest ball's (each ball holds
    /// at most that many): few picks cost little one at a time, while a
    /// batch of few disjoint large balls costs as much as one pick and
    /// takes fewer (on the scale bench's million-vertex bunny at 3%, whose
    /// 100 balls each hold thousands of points, batches doubled the
    /// cover's time; there the component needs about 12 by this count,
    /// and at 0.1%, where batches pay, about 400). Any value is valid.
    /// Default 100.
    #[serde(default = "default_batch_min_cover")]
    pub batch_min_cover: usize,
    /// The band of a batch (see
    /// [`batch_min_balls`](Self::batch_min_balls)): a pick may hold this
    /// fraction fewer points than the most. In `[0, 1)`. Default 0.5: on
    /// the scale bench's 500,000-vertex bunny at 0.1%, 0.1 took 29 batches
    /// and 20.1 s to cover (6,197 balls), 0.5 took 7 batches and 11.8 s
    /// (6,241 balls); the plain greedy takes 7,577.
    #[serde(default = "default_batch_band")]
    pub batch_band: f64,
    /// Subgradient iterations per pick for [`PickRule::Lagrangian`]
    /// (warm-started from the previous pick's multipliers). Default 30.
    pub pick_lp_iterations: usize,
    /// With [`PickRule::Lagrangian`], one subgradient solve serves this
    /// many consecutive picks (the later ones use its averages). Default 1.
    pub pick_lp_reuse: usize,
    /// The exact and LP engine. Default [`Engine::BranchAndBound`] (pure
    /// Rust). [`Engine::Highs`] needs the cargo feature `highs`;
    /// [`validate`](Self::validate) rejects it otherwise (and [`solve`]
    /// falls back to branch and bound).
    ///
    /// [`solve`]: super::solve
    #[serde(default)]
    pub engine: Engine,
    /// With [`Engine::Highs`]: a component is solved by the HiGHS integer
    /// program when it has at most this many balls (after the reductions).
    /// Default 20000.
    #[serde(default = "default_highs_max_balls")]
    pub highs_max_balls: usize,
    /// With [`Engine::Highs`]: wall-clock limit of each HiGHS solve (integer
    /// program or LP), in seconds; also capped by what is left of
    /// [`time_limit_s`](Self::time_limit_s). Hitting it is a status (the
    /// component is treated as large, or the LP bound falls back to the
    /// Lagrangian ascent), never an error. Default 5.
    #[serde(default = "default_highs_time_limit_s")]
    pub highs_time_limit_s: f64,
    /// The anytime mode (the CLI's `--time-limit` turns it on): after the
    /// hybrid, spend what is left of [`time_limit_s`](Self::time_limit_s)
    /// on a near-exact LP bound of each large component (an interior-point
    /// solve, or above [`ipm_max_nonzeros`](Self::ipm_max_nonzeros) a
    /// first-order one, whose duals are verified as a Lagrangian bound) and on
    /// large-neighbourhood search (free the chosen balls of a region,
    /// re-solve it exactly), reporting each improvement through the
    /// progress hook ([`set_progress_hook`](super::set_progress_hook)).
    /// Deterministic when it ends by
    /// [`anytime_node_budget`](Self::anytime_node_budget), not when it ends
    /// by the time limit. Default `false` (the hybrid alone, as fast as
    /// before, but for the small-instance search of
    /// [`small_search_max_nonzeros`](Self::small_search_max_nonzeros)).
    #[serde(default)]
    pub anytime: bool,
    /// Total branch-and-bound nodes the large-neighbourhood search may
    /// spend (0: no budget, only the time limit ends it). A run that ends
    /// by this budget is deterministic. Default 0.
    #[serde(default)]
    pub anytime_node_budget: u64,
    /// Chosen balls freed per neighbourhood at the start of the
    /// large-neighbourhood search (it adapts: more after neighbourhoods
    /// solved fast without a gain, fewer after node-limit hits). Default 10.
    #[serde(default = "default_lns_free_balls")]
    pub lns_free_balls: usize,
    /// Branch-and-bound node limit of one neighbourhood. Default 5000.
    #[serde(default = "default_lns_node_limit")]
    pub lns_node_limit: u64,
    /// The interior-point LP bound is computed for components with at most
    /// this many nonzeros; larger ones get the first-order LP bound
    /// (restarted primal-dual hybrid gradient, see
    /// [`pdlp_max_iterations`](Self::pdlp_max_iterations)) instead: there
    /// the interior-point solves of the column generation take seconds
    /// each and do not finish. Default 250000.
    #[serde(default = "default_ipm_max_nonzeros")]
    pub ipm_max_nonzeros: usize,
    /// Iteration limit of the first-order LP bound of the anytime mode (on
    /// the components above [`ipm_max_nonzeros`](Self::ipm_max_nonzeros));
    /// it shares the interior-point bounds' time
    /// ([`ipm_time_share`](Self::ipm_time_share)), which usually ends it
    /// first on large components. An iteration costs two passes over the
    /// component's nonzeros. Deterministic when it ends by this limit. Any
    /// value is valid (0: only the starting multipliers, the shares).
    /// Default 20000.
    #[serde(default = "default_pdlp_max_iterations")]
    pub pdlp_max_iterations: usize,
    /// Without the anytime mode, the LP bound of a component above
    /// [`ipm_max_nonzeros`](Self::ipm_max_nonzeros) is this many
    /// iterations of the same first-order method instead of the
    /// subgradient ascent (0: the ascent), computed on the other core
    /// while the hybrid solves the component, as the ascent is, and
    /// within [`lp_time_limit_s`](Self::lp_time_limit_s). Off by default
    /// because it is not free: on the optimum bench's bunny 1% and dragon
    /// 1% rows, 256 iterations raised the default run's bound from 269 to
    /// 275 and from 403 to 414, but the run took up to 0.2 s longer (a
    /// shared machine, noisy). Any value is valid. Default 0.
    #[serde(default = "default_pdlp_default_iterations")]
    pub pdlp_default_iterations: usize,
    /// Relative margin taken off the interior-point duals before they are
    /// evaluated as a Lagrangian bound: `u <- u (1 - margin)`, so duals a
    /// hair infeasible in the solver's own accuracy become feasible (the
    /// bound is valid for any `u >= 0` anyway; this only keeps it from
    /// losing to the infeasibility penalty). Default 1e-7.
    #[serde(default = "default_ipm_dual_margin")]
    pub ipm_dual_margin: f64,
    /// In the anytime mode (and the small-instance search, see
    /// [`small_search_max_nonzeros`](Self::small_search_max_nonzeros)),
    /// the interior-point bounds may use this fraction
    /// of what is left of the time limit after the hybrid (the rest goes
    /// to the search). Default 0.5.
    #[serde(default = "default_ipm_time_share")]
    pub ipm_time_share: f64,
    /// Without the anytime mode, an instance whose first reduction leaves
    /// at most this many nonzeros and at most
    /// [`small_search_max_balls`](Self::small_search_max_balls) balls still
    /// gets the anytime mode's steps (the interior-point LP bound, the
    /// large-neighbourhood search), within
    /// [`small_search_node_budget`](Self::small_search_node_budget) nodes
    /// and the time limit, no progress reports. The search's cost does not
    /// shrink with the instance (the node budget is fixed) while the
    /// hybrid's does, so it is kept to instances where it takes under a
    /// second; larger ones keep the hybrid alone, as fast as before. (The
    /// pipeline turns it off in the steps of a count search and in the
    /// rounds of `pipeline::rounds`.) Any value is valid (0: only instances
    /// that the reductions solve).
    /// Default 50000.
    #[serde(default = "default_small_search_max_nonzeros")]
    pub small_search_max_nonzeros: usize,
    /// The other size limit of that search: balls left by the first
    /// reduction. The interior-point solves grow with the balls (and with
    /// the points, about as many), not only with the nonzeros: a reduced
    /// matrix of few nonzeros but many balls (a large mesh at a small
    /// offset) costs the interior-point bound about a second. Any value is
    /// valid. Default 3000.
    #[serde(default = "default_small_search_max_balls")]
    pub small_search_max_balls: usize,
    /// Branch-and-bound nodes of that search (0: no search without the
    /// anytime mode; any value is valid). Deterministic unless the time
    /// limit ends it. Default 50000.
    #[serde(default = "default_small_search_node_budget")]
    pub small_search_node_budget: u64,
}

fn default_small_search_max_nonzeros() -> usize {
    50_000
}

fn default_small_search_max_balls() -> usize {
    3_000
}

fn default_small_search_node_budget() -> u64 {
    50_000
}

fn default_ipm_time_share() -> f64 {
    0.5
}

fn default_lns_free_balls() -> usize {
    10
}

fn default_lns_node_limit() -> u64 {
    5000
}

fn default_ipm_max_nonzeros() -> usize {
    250_000
}

fn default_pdlp_max_iterations() -> usize {
    20_000
}

fn default_pdlp_default_iterations() -> usize {
    0
}

fn default_ipm_dual_margin() -> f64 {
    1e-7
}

fn default_batch_min_balls() -> usize {
    20_000
}

fn default_batch_min_cover() -> usize {
    100
}

fn default_batch_band() -> f64 {
    0.5
}

fn default_swap_rounds() -> usize {
    8
}

fn default_highs_max_balls() -> usize {
    20_000
}

fn default_highs_time_limit_s() -> f64 {
    5.0
}

/// The engine for exact solving of components and for the LP bound.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Engine {
    /// Pure Rust: branch and bound with packing, share and Lagrangian bounds
    /// (components up to [`CoverSettings::exact_max_balls`] balls), and the
    /// LP bound by Lagrangian subgradient ascent.
    #[default]
    BranchAndBound,
    /// HiGHS (cargo feature `highs`): its integer program on components up
    /// to [`CoverSettings::highs_max_balls`] balls, and the LP relaxation
    /// for the LP bound (verified through its duals).
    Highs,
}

impl Engine {
    /// Whether this build can run the engine.
    ///
    /// ```
    /// use ballcover::cover::Engine;
    /// assert!(Engine::BranchAndBound.available());
    /// assert_eq!(Engine::Highs.available(), cfg!(feature = "highs"));
    /// ```
    pub fn available(self) -> bool {
        match self {
            Engine::BranchAndBound => true,
            Engine::Highs => cfg!(feature = "highs"),
        }
    }
}

/// How to get a build with HiGHS, for messages: from a checkout of the
/// source, or from crates.io.
pub const HIGHS_BUILD_HINT: &str = "rebuild with `cargo install --path . --features highs` \
     in a checkout of ballcover (or `cargo install ballcover --features highs`); it needs \
     cmake and libclang";

impl std::str::FromStr for Engine {
    type Err = String;

    /// `rust` ([`Engine::BranchAndBound`]) or `highs` ([`Engine::Highs`],
    /// refused with [`HIGHS_BUILD_HINT`] in a build without the feature).
    ///
    /// ```
    /// use ballcover::cover::Engine;
    /// assert_eq!("rust".parse::<Engine>().unwrap(), Engine::BranchAndBound);
    /// assert!("fast".parse::<Engine>().unwrap_err().contains("expected `rust` or `highs`"));
    /// ```
    fn from_str(s: &str) -> Result<Engine, String> {
        let engine = match s {
            "rust" => Engine::BranchAndBound,
            "highs" => Engine::Highs,
            _ => return Err(format!("unknown engine `{s}`: expected `rust` or `highs`")),
        };
        if !engine.available() {
            return Err(format!("this build has no HiGHS: {HIGHS_BUILD_HINT}"));
        }
        Ok(engine)
    }
}

/// How step 4 of the hybrid chooses its ball.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PickRule {
    /// The ball covering the most points of the reduced component (the
    /// points rule 3 kept), ties to the lowest index: the paper's greedy
    /// pick.
    Greedy,
    /// The ball covering the most points of the whole instance not yet
    /// covered, ties to the lowest index.
    GreedyAllUncovered,
    /// The ball most often in the Lagrangian solutions of a few
    /// subgradient steps on the component (a rough LP value), ties to more
    /// points, then the lowest index.
    Lagrangian,
}

impl Default for CoverSettings {
    fn default() -> Self {
        CoverSettings {
            exact_max_balls: 96,
            exact_max_points: 4096,
            exact_node_limit: 20_000,
            exact_lp_iterations: 100,
            solve_exact_node_limit: 10_000_000,
            time_limit_s: 60.0,
            lp_bound: true,
            lp_max_iterations: 400,
            lp_time_limit_s: 1.0,
            bound_tolerance: 1e-6,
            greedy_baseline: true,
            remove_redundant: true,
            swap_rounds: default_swap_rounds(),
            batch_min_balls: default_batch_min_balls(),
            batch_min_cover: default_batch_min_cover(),
            batch_band: default_batch_band(),
            pick_rule: PickRule::Greedy,
            pick_lp_iterations: 30,
            pick_lp_reuse: 1,
            engine: Engine::BranchAndBound,
            highs_max_balls: default_highs_max_balls(),
            highs_time_limit_s: default_highs_time_limit_s(),
            anytime: false,
            anytime_node_budget: 0,
            lns_free_balls: default_lns_free_balls(),
            lns_node_limit: default_lns_node_limit(),
            ipm_max_nonzeros: default_ipm_max_nonzeros(),
            ipm_dual_margin: default_ipm_dual_margin(),
            pdlp_max_iterations: default_pdlp_max_iterations(),
            pdlp_default_iterations: default_pdlp_default_iterations(),
            ipm_time_share: default_ipm_time_share(),
            small_search_max_nonzeros: default_small_search_max_nonzeros(),
            small_search_max_balls: default_small_search_max_balls(),
            small_search_node_budget: default_small_search_node_budget(),
        }
    }
}

impl CoverSettings {
    /// Checks every field.
    ///
    /// ```
    /// use ballcover::cover::CoverSettings;
    /// let bad = CoverSettings { bound_tolerance: -1.0, ..CoverSettings::default() };
    /// assert!(bad.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), CoverSettingsError> {
        let err = |name, reason: &str| {
            Err(CoverSettingsError {
                name,
                reason: reason.to_string(),
            })
        };
        if self.exact_node_limit == 0 {
            return err("exact_node_limit", "must be at least 1");
        }
        if self.solve_exact_node_limit == 0 {
            return err("solve_exact_node_limit", "must be at least 1");
        }
        for (name, v) in [
            ("time_limit_s", self.time_limit_s),
            ("lp_time_limit_s", self.lp_time_limit_s),
            ("highs_time_limit_s", self.highs_time_limit_s),
        ] {
            if v.is_nan() || v < 0.0 {
                return err(name, "must be a non-negative number of seconds");
            }
        }
        if !self.engine.available() {
            return err("engine", "this build has no HiGHS (cargo feature `highs`)");
        }
        if self.lns_free_balls < 2 {
            return err("lns_free_balls", "must be at least 2");
        }
        if self.lns_node_limit == 0 {
            return err("lns_node_limit", "must be at least 1");
        }
        if !(self.batch_band.is_finite() && (0.0..1.0).contains(&self.batch_band)) {
            return err("batch_band", "must be in [0, 1)");
        }
        if !(self.ipm_time_share.is_finite() && (0.0..=1.0).contains(&self.ipm_time_share)) {
            return err("ipm_time_share", "must be in [0, 1]");
        }
        if !(self.ipm_dual_margin.is_finite() && (0.0..0.5).contains(&self.ipm_dual_margin)) {
            return err("ipm_dual_margin", "must be in [0, 0.5)");
        }
        // `anytime_node_budget`, `ipm_max_nonzeros`, `pdlp_max_iterations`,
        // `pdlp_default_iterations` and the `small_search_*` limits are valid at any value (0 turns
        // the budget off, the search off, the interior-point bound off, or
        // leaves the first-order bound at its start).
        if !(self.bound_tolerance.is_finite() && (0.0..0.5).contains(&self.bound_tolerance)) {
            return err("bound_tolerance", "must be in [0, 0.5)");
        }
        Ok(())
    }
}
