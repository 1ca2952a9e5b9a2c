//! The whole pipeline: a valid mesh in, the chosen balls and a report out
//! (mesh -> Delaunay -> labels -> candidates -> incidence -> cover), with
//! the time of every stage.

use crate::candidates::{candidates, CandidateStats, Candidates, CandidatesError};
use crate::certify::metrics::{quality, Quality};
use crate::cover::{self, CoverError, CoverResult, OverheadBounds, Status};
use crate::geom::Ball;
use crate::mesh::ValidMesh;
use crate::settings::Settings;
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
}

/// Time per stage, in milliseconds.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct PipelineTimings {
    /// Delaunay tetrahedralization.
    pub delaunay: f64,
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
}

/// What `ballcover approx` reports.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ApproxReport {
    /// Sample points |P|.
    pub points: usize,
    /// Candidate balls |B_eps|.
    pub candidates: usize,
    /// Balls chosen |B_f|.
    pub balls: usize,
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
    /// The offset, in mesh units.
    pub eps: f64,
    /// The offset, in percent of the longest bounding-box edge.
    pub offset_percent: f64,
    /// Nonzeros of the incidence matrix.
    pub nonzeros: usize,
    /// Quality of the chosen balls (surface coverage, protrusion, volume
    /// ratio), when `Settings::quality` asks for it.
    pub quality: Option<Quality>,
    /// Statistics of the candidate stage.
    pub candidate_stats: CandidateStats,
    /// Time per stage.
    pub timings_ms: PipelineTimings,
}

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
    let c = candidates(mesh, settings)?;
    cover_candidates(mesh, &c, settings)
}

/// The set-cover stage over computed candidates (the offset is the one the
/// candidates were built with).
pub fn cover_candidates(
    mesh: &ValidMesh,
    c: &Candidates,
    settings: &Settings,
) -> Result<Approximation, PipelineError> {
    let eps = c.stats.eps;
    let t0 = Instant::now();
    let unshifted: Vec<Ball> = c
        .balls
        .iter()
        .zip(&c.pole_radius)
        .map(|(b, &r)| Ball {
            center: b.center,
            radius: r,
        })
        .collect();
    let generators: Vec<Vec<u32>> = (0..c.balls.len())
        .map(|b| c.generators_of(b).to_vec())
        .collect();
    let inst = cover::incidence(&mesh.mesh().positions, &unshifted, eps, &generators)?;
    let incidence_ms = ms(t0);
    let t1 = Instant::now();
    let res = cover::solve(&inst, &settings.cover);
    let cover_ms = ms(t1);
    let balls: Vec<Ball> = res.chosen.iter().map(|&b| c.balls[b as usize]).collect();
    let t2 = Instant::now();
    let m = mesh.mesh();
    let quality = settings
        .quality
        .as_ref()
        .map(|q| quality(&m.positions, &m.triangles, mesh.report().volume, &balls, q));
    let quality_ms = ms(t2);
    let t = &c.stats.timings_ms;
    let timings_ms = PipelineTimings {
        delaunay: t.delaunay,
        label: t.label,
        candidates: t.candidates,
        incidence: incidence_ms,
        cover: cover_ms,
        total: t.delaunay + t.label + t.candidates + incidence_ms + cover_ms,
        quality: quality_ms,
    };
    let report = ApproxReport {
        points: c.stats.points,
        candidates: c.balls.len(),
        balls: res.count,
        greedy_balls: res.greedy_count,
        greedy_picks: res.greedy_picks,
        forced_before_greedy: res.forced_before_greedy,
        lower_bound: res.lower_bound,
        overhead_bounds: res.overhead_bounds.clone(),
        optimal: res.optimal,
        status: res.status,
        eps,
        offset_percent: c.stats.offset_percent,
        nonzeros: res.nonzeros,
        quality,
        candidate_stats: c.stats.clone(),
        timings_ms,
    };
    let balls = res.chosen.iter().map(|&b| c.balls[b as usize]).collect();
    Ok(Approximation {
        balls,
        report,
        cover: res,
    })
}
