//! The whole pipeline: a valid mesh in, the chosen balls and a report out
//! (mesh -> Delaunay -> labels -> candidates -> incidence -> cover), with
//! the time of every stage.
//!
//! This module orchestrates ([`approx`], [`cover_candidates`], [`table`]);
//! `surface` builds the instance of `--cover surface`, and `count` is the
//! offset search of `--count` ([`approx_count`]).
//!
//! Time budget: [`CoverSettings::time_limit_s`](crate::cover::CoverSettings::time_limit_s)
//! caps all set covers of one call together: every step of
//! [`approx_count`] and every row of [`table`] gets what is left of it.

mod count;
mod memory;
pub mod rounds;
mod surface;
mod tighten;

pub use count::{approx_count, CountSearch};
pub use memory::{
    MemoryEstimate, BYTES_PER_NONZERO, BYTES_PER_POINT, SAMPLE_BALLS, SURFACE_NONZERO_FACTOR,
};
pub use rounds::RoundStats;

use crate::candidates::{candidates, CandidateStats, Candidates, CandidatesError};
use crate::certify::inside::{InsideOracle, InsideRule};
use crate::certify::metrics::{quality_with, Quality};
use crate::certify::verify::{verify_cover_with, CoverVerdict, VerifySettings};
use crate::cover::{self, CoverError, CoverResult, OverheadBounds, Status};
use crate::geom::Ball;
use crate::mesh::{InsideMethod, ValidMesh};
use crate::sample::{self, Sampling};
use crate::settings::{CoverTarget, Offset, Settings};
use crate::shrink::ShrinkStats;
use std::borrow::Cow;
use std::time::Instant;

/// Why the pipeline could not run.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The candidate stage failed.
    #[error(transparent)]
    Candidates(#[from] CandidatesError),
    /// The set-cover instance could not be built.
    #[error("set-cover instance: {0}")]
    Cover(#[from] CoverError),
    /// Invalid settings.
    #[error(transparent)]
    Settings(#[from] crate::settings::SettingsError),
    /// The surface could not be sampled as asked (`--spacing`).
    #[error(transparent)]
    Sample(#[from] crate::sample::SampleError),
    /// The estimated peak memory of the set cover is above
    /// `Settings::limits.memory_limit`: refused before the incidence
    /// matrix is built, with what would fit.
    #[error("{}", memory::refusal(*estimate, *limit, *nonzeros, *points, *balls, *offset_percent, *fitting_offset_percent))]
    MemoryLimit {
        /// The estimated peak, in bytes.
        estimate: u64,
        /// The limit, in bytes.
        limit: u64,
        /// The estimated incidence nonzeros.
        nonzeros: f64,
        /// Sample points.
        points: usize,
        /// Candidate balls.
        balls: usize,
        /// The offset asked for, in percent of the longest box edge.
        offset_percent: f64,
        /// The largest offset whose estimate fits (`None`: none does).
        fitting_offset_percent: Option<f64>,
    },
    /// The chosen balls failed the independent check (an internal error:
    /// never the input's fault). No ball is returned.
    #[error("internal error: the chosen balls failed the independent check: {reason}")]
    Unverified {
        /// What failed.
        reason: String,
        /// The whole verdict.
        verdict: Box<CoverVerdict>,
    },
}

/// Time per stage, in milliseconds.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PipelineTimings {
    /// Delaunay tetrahedralization.
    pub delaunay: f64,
    /// Self-intersection search and labeller set-up, concurrent with the
    /// Delaunay tetrahedralization.
    pub prepare: f64,
    /// Circumcentres and distance-sorted Voronoi cells.
    pub voronoi: f64,
    /// Labels and the pole search.
    pub label: f64,
    /// Building the candidate balls.
    pub candidates: f64,
    /// The incidence matrix.
    pub incidence: f64,
    /// The set cover (hybrid, greedy baseline and bounds).
    pub cover: f64,
    /// Everything above.
    pub total: f64,
    /// The quality metrics (not part of `total`).
    pub quality: f64,
    /// The independent check of the chosen balls (not part of `total`).
    pub verify: f64,
}

/// What `ballcover approx` reports.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ApproxReport {
    /// How inside was decided: the paper's exact ray shooting, or the
    /// generalized winding number (see the check report's repairs for why).
    pub inside_method: InsideMethod,
    /// Sample points |P| (the mesh's vertices plus `sampling.added`).
    pub points: usize,
    /// What the sampling stage (`--spacing`) did.
    pub sampling: Sampling,
    /// With `--cover surface` and [`Settings::shrink`]: what shrinking the
    /// chosen balls to their share of the triangles did.
    pub shrink: Option<ShrinkStats>,
    /// With `--cover surface` and [`Settings::fit`]: what moving the chosen
    /// balls to better centres did.
    pub fit: Option<crate::fit::FitStats>,
    /// With `--cover surface` and [`Settings::shrink`]: what shrinking
    /// each ball against the union of the others did.
    pub united: Option<crate::fit::UnionStats>,
    /// With `--cover surface` and [`Settings::fit`]: what the descent on
    /// the union's outside volume did.
    pub descent: Option<crate::fit::DescentStats>,
    /// Candidate balls |B_eps|.
    pub candidates: usize,
    /// Balls chosen |B_f| (`ball_count` in JSON: in a ball file `balls` is
    /// the list; readers take the old name too, see
    /// [`BallFileInfo`](crate::export::BallFileInfo)).
    #[serde(rename = "ball_count")]
    pub balls: usize,
    /// Balls of the set cover itself: what `lower_bound`, `optimal` and the
    /// overhead bounds speak of. The same as `balls`, except that tightening
    /// a surface cover may drop balls whose every part others hold (the
    /// union then covers the surface where no single ball holds a whole
    /// triangle, which the set cover's instance does not allow), leaving
    /// fewer.
    pub cover_balls: usize,
    /// Balls of the pure greedy algorithm (the paper's Greedy column).
    pub greedy_balls: Option<usize>,
    /// Greedy picks of the hybrid (Theorem 3's k).
    pub greedy_picks: usize,
    /// Balls forced before the first greedy pick (|B̂|).
    pub forced_before_greedy: usize,
    /// Best proven lower bound on the optimal number of balls.
    pub lower_bound: usize,
    /// Proven bounds on the overhead |B_f| - OPT (LP, Theorem 3, Theorem 4).
    pub overhead_bounds: OverheadBounds,
    /// Whether |B_f| is proven optimal.
    pub optimal: bool,
    /// How the set-cover solve ended.
    pub status: Status,
    /// With [`Status::InternalError`]: which proven bound contradicted the
    /// cover (a bug; no bound of this report can be trusted).
    pub error: Option<String>,
    /// The offset, in mesh units.
    pub eps: f64,
    /// The offset, in percent of the longest bounding-box edge.
    pub offset_percent: f64,
    /// Nonzeros of the incidence matrix.
    pub nonzeros: usize,
    /// The memory estimate made before the incidence matrix was built
    /// (`None` when the cover was solved in rounds, whose instances are
    /// built round by round).
    pub memory: Option<MemoryEstimate>,
    /// What was covered.
    pub target: CoverTarget,
    /// With `--cover surface`: balls added for triangles that no candidate
    /// contains (included in `candidates`).
    pub surface_extra_candidates: usize,
    /// When the vertex cover was solved in rounds of points
    /// ([`rounds`]): how many, and on how many points (`nonzeros` is then
    /// the last round's; `greedy_balls` is not computed).
    pub rounds: Option<RoundStats>,
    /// Quality of the chosen balls (surface coverage, protrusion, volume
    /// ratio), when `Settings::quality` asks for it.
    pub quality: Option<Quality>,
    /// Statistics of the candidate stage.
    pub candidate_stats: CandidateStats,
    /// Time per stage.
    pub timings_ms: PipelineTimings,
    /// What a user should know about the result (each a sentence): a
    /// vertex cover that leaves more than [`BARE_SURFACE_WARNING`] of the
    /// surface outside every ball.
    pub warnings: Vec<String>,
}

/// A vertex cover that leaves more than this fraction of the (sampled)
/// surface outside every ball gets a warning: between the vertices of
/// long triangles the surface can be bare.
pub const BARE_SURFACE_WARNING: f64 = 0.01;

/// The result of the pipeline.
#[derive(Clone, Debug)]
pub struct Approximation {
    /// The chosen balls (radius including the offset), in candidate order.
    pub balls: Vec<Ball>,
    /// The report.
    pub report: ApproxReport,
    /// The full set-cover result (indices into the candidates).
    pub cover: CoverResult,
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Runs the whole pipeline on a valid mesh.
///
/// ```
/// use ballcover::{mesh::ValidMesh, pipeline::approx, shapes, Settings};
/// let s = Settings { offset: "5%".parse().unwrap(), ..Settings::default() };
/// let torus = ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &s).unwrap();
/// let a = approx(&torus, &s).unwrap();
/// assert!(a.report.balls >= a.report.lower_bound);
/// assert!(a.report.balls < 288);
/// ```
pub fn approx(mesh: &ValidMesh, settings: &Settings) -> Result<Approximation, PipelineError> {
    settings.validate()?;
    let eps = settings.offset.length(mesh.report().bbox_longest_edge);
    let (work, sampling) = sample::sample(mesh, settings, eps)?;
    let c = candidates(&work, settings)?;
    let mut a = cover_candidates(&work, &c, settings)?;
    a.report.sampling = sampling;
    verified(mesh, settings, a)
}

/// The poles that several offsets share (the rows of [`table`], the steps
/// of [`approx_count`]): computed once on the sampled mesh, unless the
/// sampling follows the offset ([`sample::follows_offset`]); then each
/// offset samples and computes its own, except that consecutive offsets
/// whose spacing is the same (below a large offset the automatic spacing
/// stops at its point floor) share the last one's.
pub(crate) struct SharedPoles<'m> {
    fixed: Option<Sampled<'m>>,
    last: std::sync::Mutex<Option<(u64, bool, std::sync::Arc<Sampled<'m>>)>>,
}

/// A sampled mesh, its poles, and how it was sampled.
type Sampled<'m> = (Cow<'m, ValidMesh>, Candidates, Sampling);

impl<'m> SharedPoles<'m> {
    pub(crate) fn new(mesh: &'m ValidMesh, settings: &Settings) -> Result<Self, PipelineError> {
        let fixed = if sample::follows_offset(settings) {
            None
        } else {
            let eps = settings.offset.length(mesh.report().bbox_longest_edge);
            let (work, sampling) = sample::sample(mesh, settings, eps)?;
            let poles = candidates(&work, settings)?;
            Some((work, poles, sampling))
        };
        Ok(SharedPoles {
            fixed,
            last: std::sync::Mutex::new(None),
        })
    }

    /// Candidate balls computed once (0 when each offset has its own).
    pub(crate) fn candidates(&self) -> usize {
        self.fixed
            .as_ref()
            .map_or(0, |(_, poles, _)| poles.balls.len())
    }

    /// The set cover of `mesh` at offset `eps` (`pct` percent of the
    /// longest box edge); `auto_factor` is the automatic spacing over the
    /// offset when the sampling follows it.
    pub(crate) fn cover_at(
        &self,
        mesh: &'m ValidMesh,
        settings: &Settings,
        eps: f64,
        pct: f64,
        auto_factor: f64,
    ) -> Result<Approximation, PipelineError> {
        let mut a = match &self.fixed {
            Some((work, poles, sampling)) => {
                let mut a = cover_candidates(work, &poles.with_offset(eps, pct), settings)?;
                a.report.sampling = sampling.clone();
                a
            }
            None => {
                let spacing = sample::spacing_at(mesh, settings, eps, auto_factor)?;
                let key = spacing.map_or((u64::MAX, false), |(s, grown)| (s.to_bits(), grown));
                let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
                let sampled = match &*last {
                    Some((bits, grown, sampled)) if (*bits, *grown) == key => sampled.clone(),
                    _ => {
                        let (work, sampling) = sample::sample_at(mesh, settings, eps, auto_factor)?;
                        let c = candidates(&work, settings)?;
                        let sampled = std::sync::Arc::new((work, c, sampling));
                        *last = Some((key.0, key.1, sampled.clone()));
                        sampled
                    }
                };
                drop(last);
                let (work, c, sampling) = &*sampled;
                let mut a = cover_candidates(work, &c.with_offset(eps, pct), settings)?;
                a.report.sampling = sampling.clone();
                a
            }
        };
        a.report.offset_percent = pct;
        Ok(a)
    }
}

/// The balls at `settings.offset`, or with `count` the balls at the
/// smallest offset whose result has at most that many ([`approx_count`]),
/// with how the search went: what `approx` and `render` compute, and what
/// the Python package's `cover()` calls.
///
/// ```
/// use ballcover::{mesh::ValidMesh, pipeline::compute, shapes, Settings};
/// let s = Settings { quality: None, count_precision: 0.05, ..Settings::default() };
/// let torus = ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &s).unwrap();
/// let (a, search) = compute(&torus, &s, Some(10)).unwrap();
/// assert!(a.report.balls <= 10 && search.is_some());
/// assert!(compute(&torus, &s, None).unwrap().1.is_none());
/// ```
pub fn compute(
    mesh: &ValidMesh,
    settings: &Settings,
    count: Option<usize>,
) -> Result<(Approximation, Option<CountSearch>), PipelineError> {
    Ok(match count {
        None => (approx(mesh, settings)?, None),
        Some(n) => {
            let (a, s) = approx_count(mesh, settings, n)?;
            (a, Some(s))
        }
    })
}

/// The report as `approx --json` prints it (and as ball files and the
/// Python package carry it): the [`ApproxReport`]'s fields, with
/// `count_search` when the offset came from a `--count` search.
pub fn report_json(report: &ApproxReport, search: Option<&CountSearch>) -> serde_json::Value {
    // Serializing plain data into a `Value` cannot fail (no maps with
    // non-string keys, no failing `Serialize` impls).
    let mut v = serde_json::to_value(report).expect("the report serializes");
    if let Some(s) = search {
        v["count_search"] = serde_json::to_value(s).expect("the search serializes");
    }
    v
}

/// The fields a ball file of `approx -o` (and of `batch`) carries besides
/// its balls: `settings`, `report` and `count_search` (`null` without a
/// `--count` search). The JSON format adds the source mesh's record
/// ([`SourceInfo::json_fields`](crate::export::SourceInfo::json_fields)).
///
/// ```
/// use ballcover::{mesh::ValidMesh, pipeline, shapes, Settings};
/// let s = Settings { quality: None, ..Settings::default() };
/// let cube = ValidMesh::new(shapes::cuboid([0.0; 3], [1.0; 3]), &s).unwrap();
/// let a = pipeline::approx(&cube, &s).unwrap();
/// let f = pipeline::ball_file_fields(&s, &a.report, None);
/// assert_eq!(f["report"]["ball_count"], a.report.balls);
/// assert!(f["count_search"].is_null());
/// ```
pub fn ball_file_fields(
    settings: &Settings,
    report: &ApproxReport,
    search: Option<&CountSearch>,
) -> serde_json::Map<String, serde_json::Value> {
    // Plain data: serializing it into a `Value` cannot fail.
    let value = |v: serde_json::Result<serde_json::Value>| v.unwrap_or(serde_json::Value::Null);
    let mut m = serde_json::Map::new();
    m.insert(
        "settings".to_string(),
        value(serde_json::to_value(settings)),
    );
    m.insert("report".to_string(), value(serde_json::to_value(report)));
    m.insert(
        "count_search".to_string(),
        value(serde_json::to_value(search)),
    );
    m
}

/// Checks balls from anywhere (a file, another tool, a user's arrays)
/// against a mesh as `ballcover verify` does: [`verify_cover`] with the
/// mesh's inside rule and `settings`' surface tolerance and target, no
/// radius limit; and the quality figures, with default sampling.
pub fn verify_balls(
    mesh: &ValidMesh,
    balls: &[Ball],
    settings: &Settings,
    spacing: Option<f64>,
) -> (CoverVerdict, Quality) {
    let m = mesh.mesh();
    let check = VerifySettings {
        on_surface_relative: settings.tolerances.on_surface_relative,
        surface: settings.target == CoverTarget::Surface,
        max_radius: None,
        inside: inside_rule(mesh),
        spacing,
    };
    let checker = Checker::new(mesh);
    let oracle = checker.oracle();
    let v = verify_cover_with(oracle, &m.positions, &m.triangles, balls, &check);
    let q = quality_with(
        oracle,
        &m.positions,
        &m.triangles,
        mesh.report().volume,
        balls,
        &crate::certify::metrics::MetricSettings::default(),
    );
    (v, q)
}

/// `verify --json`'s fields for a verdict and its quality figures, less
/// `ball_file` (which only a file has): the CLI adds that, the Python
/// package returns this.
pub fn verify_json(v: &CoverVerdict, q: &Quality) -> serde_json::Value {
    serde_json::json!({
        "ball_count": v.balls,
        "coverage": {
            "points": v.vertices,
            "uncovered": v.uncovered_vertices,
            "first_uncovered": v.first_uncovered_vertex,
            "worst_margin": v.worst_margin,
        },
        "centres_outside": v.centres_outside,
        "first_centre_outside": v.first_centre_outside,
        "verdict": v,
        "quality": q,
        "valid": v.valid,
    })
}

/// The rule the independent checks decide centres by: the paper's parity
/// for a mesh on the exact path, else the winding number.
///
/// ```
/// use ballcover::{certify::inside::InsideRule, mesh::ValidMesh, pipeline, shapes, Settings};
/// let cube = ValidMesh::new(shapes::cuboid([0.0; 3], [1.0; 3]), &Settings::default()).unwrap();
/// assert_eq!(pipeline::inside_rule(&cube), InsideRule::Parity);
/// ```
pub fn inside_rule(mesh: &ValidMesh) -> InsideRule {
    match mesh.inside() {
        InsideMethod::Exact => InsideRule::Parity,
        InsideMethod::Winding => InsideRule::Winding,
    }
}

/// The final check and the metrics of ball sets on one mesh as given,
/// with one inside oracle over its triangles, built on first use and
/// shared by every ball set checked here (the rows of a table, a link's
/// result): the check and the metrics decide inside the same way, and pay
/// for the hierarchy once.
pub(crate) struct Checker<'m> {
    mesh: &'m ValidMesh,
    oracle: std::sync::OnceLock<InsideOracle>,
}

impl<'m> Checker<'m> {
    pub(crate) fn new(mesh: &'m ValidMesh) -> Self {
        Checker {
            mesh,
            oracle: std::sync::OnceLock::new(),
        }
    }

    fn oracle(&self) -> &InsideOracle {
        self.oracle.get_or_init(|| {
            let m = self.mesh.mesh();
            InsideOracle::with_rule(&m.positions, &m.triangles, inside_rule(self.mesh))
        })
    }

    /// `a` if its balls pass the independent check ([`verify_cover`]:
    /// every sample point covered, every centre inside or on the surface,
    /// no radius above the box diagonal plus the offset, and with the
    /// surface target every triangle in one ball), with the quality figures
    /// when `settings.quality` asks for them, else
    /// [`PipelineError::Unverified`]. Every function here that returns
    /// balls ends with it, so a wrong ball is never returned, and so never
    /// written.
    pub(crate) fn finish(
        &self,
        settings: &Settings,
        mut a: Approximation,
    ) -> Result<Approximation, PipelineError> {
        let t = Instant::now();
        let mesh = self.mesh;
        let m = mesh.mesh();
        let r = mesh.report();
        let diagonal = crate::geom::dist2(r.bbox_min, r.bbox_max).sqrt();
        let check = VerifySettings {
            on_surface_relative: settings.tolerances.on_surface_relative,
            surface: settings.target == CoverTarget::Surface,
            // A pole ball before the offset is empty of sample points, so
            // no larger than the diagonal; the margin is for its rounding.
            max_radius: Some((diagonal + a.report.eps) * (1.0 + 1e-9)),
            inside: inside_rule(mesh),
            spacing: a.report.sampling.spacing,
        };
        let verdict =
            verify_cover_with(self.oracle(), &m.positions, &m.triangles, &a.balls, &check);
        a.report.timings_ms.verify = ms(t);
        if let Some(reason) = verdict.failure() {
            return Err(PipelineError::Unverified {
                reason,
                verdict: Box::new(verdict),
            });
        }
        if let Some(q) = &settings.quality {
            let t = Instant::now();
            let quality = quality_with(
                self.oracle(),
                &m.positions,
                &m.triangles,
                r.volume,
                &a.balls,
                q,
            );
            a.report.timings_ms.quality = ms(t);
            a.report
                .warnings
                .extend(bare_surface_warning(settings.target, Some(&quality)));
            a.report.quality = Some(quality);
        }
        Ok(a)
    }
}

/// [`Checker::finish`] for one ball set.
pub(crate) fn verified(
    mesh: &ValidMesh,
    settings: &Settings,
    a: Approximation,
) -> Result<Approximation, PipelineError> {
    Checker::new(mesh).finish(settings, a)
}

/// The set-cover instance of `target` over computed candidates, and the
/// balls its columns stand for (radius including the offset): the
/// candidates, then with [`CoverTarget::Surface`] one ball for each triangle
/// that no candidate contains. [`cover_candidates`] solves this instance.
pub fn cover_instance(
    mesh: &ValidMesh,
    c: &Candidates,
    target: CoverTarget,
) -> Result<(cover::Instance, Vec<Ball>), PipelineError> {
    let eps = c.stats.eps;
    let (unshifted, generators) = c.pole_balls();
    let mut all_balls = c.balls.clone();
    let inst = match target {
        CoverTarget::Vertices => {
            cover::incidence(&mesh.mesh().positions, &unshifted, eps, &generators)?
        }
        CoverTarget::Surface => {
            let (inst, added) = surface::triangle_instance(mesh, unshifted, generators, eps)?;
            all_balls.extend(added);
            inst
        }
    };
    Ok((inst, all_balls))
}

/// The set-cover stage over computed candidates (the offset is the one the
/// candidates were built with). Its result is not yet checked and has no
/// quality figures: [`approx`] and [`table`] add both, on the mesh as
/// given, with one inside oracle.
pub fn cover_candidates(
    mesh: &ValidMesh,
    c: &Candidates,
    settings: &Settings,
) -> Result<Approximation, PipelineError> {
    let eps = c.stats.eps;
    let t0 = Instant::now();
    let estimate = memory::Estimate::new(&mesh.mesh().positions, c);
    let first = match settings.target {
        CoverTarget::Vertices => {
            rounds::first_round_estimated(&mesh.mesh().positions, c, settings, &estimate)
        }
        CoverTarget::Surface => None,
    };
    let by_rounds = match first {
        Some(first) => rounds::solve_by_rounds(&mesh.mesh().positions, c, settings, first)?,
        None => None,
    };
    let mut memory = None;
    let (res, all_balls, inst, round_stats, incidence_ms, solve_ms) = match by_rounds {
        // The rounds interleave building and solving: their time is all
        // the cover's.
        Some((res, stats)) => (res, c.balls.clone(), None, Some(stats), 0.0, ms(t0)),
        None => {
            // Before the incidence, whose size it estimates; its time is
            // counted with the incidence's.
            memory = Some(memory::check(&estimate, settings)?);
            let (inst, all_balls) = cover_instance(mesh, c, settings.target)?;
            let incidence_ms = ms(t0);
            let t1 = Instant::now();
            let res = cover::solve(&inst, &settings.cover);
            (res, all_balls, Some(inst), None, incidence_ms, ms(t1))
        }
    };
    let extra = all_balls.len() - c.balls.len();
    let mut balls: Vec<Ball> = res.chosen.iter().map(|&b| all_balls[b as usize]).collect();
    let t1 = Instant::now();
    let surface = settings.target == CoverTarget::Surface && inst.is_some();
    let tight = if surface {
        let depth: Vec<f64> = (0..all_balls.len())
            .map(|b| c.pole_radius.get(b).copied().unwrap_or(0.0))
            .collect();
        tighten::tighten(mesh, &all_balls, &depth, &res.chosen, &mut balls, settings)
    } else {
        tighten::Tightening::default()
    };
    let cover_ms = solve_ms + ms(t1);
    let t = &c.stats.timings_ms;
    let timings_ms = PipelineTimings {
        delaunay: t.delaunay,
        prepare: t.prepare,
        voronoi: t.voronoi,
        label: t.label,
        candidates: t.candidates,
        incidence: incidence_ms,
        cover: cover_ms,
        total: t.total + incidence_ms + cover_ms,
        quality: 0.0,
        verify: 0.0,
    };
    let report = ApproxReport {
        inside_method: mesh.inside(),
        points: c.stats.points,
        sampling: Sampling {
            vertices: c.stats.points,
            ..Sampling::default()
        },
        shrink: tight.shrink,
        fit: tight.fit,
        united: tight.united,
        descent: tight.descent,
        candidates: all_balls.len(),
        balls: balls.len(),
        cover_balls: res.count,
        greedy_balls: res.greedy_count,
        greedy_picks: res.greedy_picks,
        forced_before_greedy: res.forced_before_greedy,
        lower_bound: res.lower_bound,
        overhead_bounds: res.overhead_bounds.clone(),
        optimal: res.optimal,
        status: res.status,
        error: res.error.clone(),
        eps,
        offset_percent: c.stats.offset_percent,
        nonzeros: res.nonzeros,
        memory,
        target: settings.target,
        surface_extra_candidates: extra,
        rounds: round_stats,
        warnings: Vec::new(),
        quality: None,
        candidate_stats: c.stats.clone(),
        timings_ms,
    };
    Ok(Approximation {
        balls,
        report,
        cover: res,
    })
}

fn bare_surface_warning(target: CoverTarget, q: Option<&Quality>) -> Option<String> {
    let q = q?;
    let bare = 1.0 - q.surface_coverage;
    (target == CoverTarget::Vertices && bare > BARE_SURFACE_WARNING).then(|| {
        format!(
            "the balls cover every vertex but leave {:.1}% of the surface (sampled) outside \
             every ball: use `--cover surface` to cover the triangles too",
            100.0 * bare
        )
    })
}

/// What is left of a time budget of `limit_s` seconds that started at
/// `start` (never negative).
pub(crate) fn remaining_s(start: Instant, limit_s: f64) -> f64 {
    (limit_s - start.elapsed().as_secs_f64()).max(0.0)
}

/// One row of [`table`]: the paper's Tables 1 and 2 at one offset.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TableRow {
    /// The offset, in percent of the longest bounding-box edge.
    pub offset_percent: f64,
    /// The pure greedy count (the paper's Greedy column).
    pub greedy: Option<usize>,
    /// The hybrid's count |B_f|.
    pub hybrid: usize,
    /// Overhead bound from the LP relaxation.
    pub lp: Option<usize>,
    /// Overhead bound of Theorem 3.
    pub thm3: Option<usize>,
    /// Overhead bound of Theorem 4.
    pub thm4: Option<usize>,
    /// Best proven lower bound on the optimum.
    pub lower_bound: usize,
    /// Candidate balls |B_eps|.
    pub candidates: usize,
    /// Whether the count is proven optimal.
    pub optimal: bool,
    /// How the set cover ended.
    pub status: Status,
    /// With [`Status::InternalError`]: which bound failed.
    pub error: Option<String>,
    /// Quality of the row's balls, when `Settings::quality` asks for it
    /// (off by default in `ballcover table`: `--metrics`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quality: Option<Quality>,
    /// Seconds of this row's set cover (incidence, solve, the final check
    /// and the quality figures).
    pub cover_seconds: f64,
    /// The whole pipeline for this row alone: `cover_seconds` plus the
    /// candidate stage (computed once, added to every row).
    pub seconds: f64,
    /// The full result of the row.
    #[serde(skip)]
    pub result: Approximation,
}

/// The rows of [`table`] and what they share.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Table {
    /// Candidate balls (one per point), before any offset.
    pub candidates: usize,
    /// Seconds of the candidate stage (once for all rows).
    pub candidate_seconds: f64,
    /// One row per offset, in the order asked.
    pub rows: Vec<TableRow>,
}

/// The paper's table: the candidate stage once, then one set cover per
/// offset (each a percentage of the longest bounding-box edge or a length,
/// as [`Offset`] says).
/// The rows share one time budget, `settings.cover.time_limit_s`.
///
/// ```
/// use ballcover::{mesh::ValidMesh, pipeline::table, shapes, Settings};
/// let s = Settings { quality: None, ..Settings::default() };
/// let torus = ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &s).unwrap();
/// let offsets = ["1%".parse().unwrap(), "10%".parse().unwrap()];
/// let t = table(&torus, &s, &offsets).unwrap();
/// assert_eq!(t.rows.len(), 2);
/// assert!(t.rows[1].hybrid <= t.rows[0].hybrid);
/// assert!(t.rows.iter().all(|r| r.lower_bound <= r.hybrid));
/// ```
pub fn table(
    mesh: &ValidMesh,
    settings: &Settings,
    offsets: &[Offset],
) -> Result<Table, PipelineError> {
    for &o in offsets {
        o.check()?;
    }
    settings.validate()?;
    let longest = mesh.report().bbox_longest_edge;
    let t0 = Instant::now();
    let shared = SharedPoles::new(mesh, settings)?;
    let candidate_seconds = t0.elapsed().as_secs_f64();
    let checker = Checker::new(mesh);
    let budget = Instant::now();
    let mut rows = Vec::with_capacity(offsets.len());
    for &offset in offsets {
        let t = Instant::now();
        let pct = offset.percent(longest);
        let eps = offset.length(longest);
        let mut row_settings = Settings {
            offset,
            ..settings.clone()
        };
        row_settings.cover.time_limit_s = remaining_s(budget, settings.cover.time_limit_s);
        let a = shared.cover_at(mesh, &row_settings, eps, pct, sample::AUTO_SPACING)?;
        let a = checker.finish(&row_settings, a)?;
        let cover_seconds = t.elapsed().as_secs_f64();
        let r = &a.report;
        rows.push(TableRow {
            offset_percent: pct,
            greedy: r.greedy_balls,
            hybrid: r.balls,
            lp: r.overhead_bounds.lp,
            thm3: r.overhead_bounds.thm3,
            thm4: r.overhead_bounds.thm4,
            lower_bound: r.lower_bound,
            candidates: r.candidates,
            optimal: r.optimal,
            status: r.status,
            error: r.error.clone(),
            quality: r.quality.clone(),
            cover_seconds,
            seconds: cover_seconds + candidate_seconds,
            result: a,
        });
    }
    Ok(Table {
        candidates: shared.candidates(),
        candidate_seconds,
        rows,
    })
}
