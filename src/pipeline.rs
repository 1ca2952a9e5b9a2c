//! The whole pipeline: a valid mesh in, the chosen balls and a report out
//! (mesh -> Delaunay -> labels -> candidates -> incidence -> cover), with
//! the time of every stage.

use crate::candidates::{candidates, CandidateStats, Candidates, CandidatesError};
use crate::certify::metrics::{quality, Quality};
use crate::certify::verify::{verify_cover, CoverVerdict, VerifySettings};
use crate::cover::{self, CoverError, CoverResult, OverheadBounds, Status};
use crate::geom::Ball;
use crate::mesh::ValidMesh;
use crate::settings::{CoverTarget, Settings};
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
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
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
    /// What was covered.
    pub target: CoverTarget,
    /// With `--cover surface`: balls added for triangles that no candidate
    /// contains (included in `candidates`).
    pub surface_extra_candidates: usize,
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
    verified(mesh, settings, cover_candidates(mesh, &c, settings)?)
}

/// `a` if its balls pass the independent check ([`verify_cover`]: every
/// sample point covered, every centre inside or on the surface, no radius
/// above the box diagonal plus the offset, and with the surface target
/// every triangle in one ball), else [`PipelineError::Unverified`]. Every
/// function here that returns balls ends with it, so a wrong ball is never
/// returned, and so never written.
fn verified(
    mesh: &ValidMesh,
    settings: &Settings,
    mut a: Approximation,
) -> Result<Approximation, PipelineError> {
    let t = Instant::now();
    let m = mesh.mesh();
    let r = mesh.report();
    let diagonal = crate::geom::dist2(r.bbox_min, r.bbox_max).sqrt();
    let check = VerifySettings {
        on_surface_relative: settings.tolerances.on_surface_relative,
        surface: settings.target == CoverTarget::Surface,
        // A pole ball before the offset is empty of sample points, so no
        // larger than the diagonal; the margin is for its rounding.
        max_radius: Some((diagonal + a.report.eps) * (1.0 + 1e-9)),
    };
    let verdict = verify_cover(&m.positions, &m.triangles, &a.balls, &check);
    a.report.timings_ms.verify = ms(t);
    match verdict.failure() {
        None => Ok(a),
        Some(reason) => Err(PipelineError::Unverified {
            reason,
            verdict: Box::new(verdict),
        }),
    }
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
    let (unshifted, generators) = c.pole_balls();
    let mut all_balls = c.balls.clone();
    let (inst, extra) = match settings.target {
        CoverTarget::Vertices => (
            cover::incidence(&mesh.mesh().positions, &unshifted, eps, &generators)?,
            0,
        ),
        CoverTarget::Surface => {
            let (inst, added) = triangle_instance(mesh, unshifted, generators, eps)?;
            let n = added.len();
            all_balls.extend(added);
            (inst, n)
        }
    };
    let incidence_ms = ms(t0);
    let t1 = Instant::now();
    let res = cover::solve(&inst, &settings.cover);
    let cover_ms = ms(t1);
    let balls: Vec<Ball> = res.chosen.iter().map(|&b| all_balls[b as usize]).collect();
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
        prepare: t.prepare,
        voronoi: t.voronoi,
        label: t.label,
        candidates: t.candidates,
        incidence: incidence_ms,
        cover: cover_ms,
        total: t.total + incidence_ms + cover_ms,
        quality: quality_ms,
        verify: 0.0,
    };
    let report = ApproxReport {
        points: c.stats.points,
        candidates: all_balls.len(),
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
        target: settings.target,
        surface_extra_candidates: extra,
        quality,
        candidate_stats: c.stats.clone(),
        timings_ms,
    };
    Ok(Approximation {
        balls,
        report,
        cover: res,
    })
}

/// The smallest ball around a triangle: centred at its circumcentre when
/// that lies inside (an acute triangle), else at the middle of its longest
/// edge; the radius is the largest computed distance to a corner.
fn smallest_enclosing_ball(
    a: crate::geom::Point3,
    b: crate::geom::Point3,
    c: crate::geom::Point3,
) -> Ball {
    use crate::geom::{cross, dist2, dot, sub};
    let (ab, ac) = (sub(b, a), sub(c, a));
    let n = cross(ab, ac);
    let nn = dot(n, n);
    let mut centre = None;
    if nn > 0.0 {
        // Circumcentre relative to a: (|ab|^2 (ac x n) + |ac|^2 (n x ab)) / (2 |n|^2).
        let (l1, l2) = (dot(ab, ab), dot(ac, ac));
        let (p, q) = (cross(ac, n), cross(n, ab));
        let off = [0, 1, 2].map(|k| (l1 * p[k] + l2 * q[k]) / (2.0 * nn));
        let cc = [a[0] + off[0], a[1] + off[1], a[2] + off[2]];
        // Inside iff every angle is acute.
        let acute =
            dot(ab, ac) > 0.0 && dot(sub(a, b), sub(c, b)) > 0.0 && dot(sub(a, c), sub(b, c)) > 0.0;
        if acute {
            centre = Some(cc);
        }
    }
    let centre = centre.unwrap_or_else(|| {
        let edges = [(a, b), (b, c), (c, a)];
        let (p, q) = edges
            .into_iter()
            .max_by(|x, y| dist2(x.0, x.1).total_cmp(&dist2(y.0, y.1)))
            .expect("three edges");
        [
            (p[0] + q[0]) / 2.0,
            (p[1] + q[1]) / 2.0,
            (p[2] + q[2]) / 2.0,
        ]
    });
    Ball::around(centre, [a, b, c].into_iter())
}

/// The set-cover instance whose elements are the triangles: a ball covers a
/// triangle when it contains its three corners. Triangles that no candidate
/// contains get their smallest enclosing ball as an extra candidate
/// (returned with the offset added).
fn triangle_instance(
    mesh: &ValidMesh,
    mut unshifted: Vec<Ball>,
    mut generators: Vec<Vec<u32>>,
    eps: f64,
) -> Result<(cover::Instance, Vec<Ball>), PipelineError> {
    let m = mesh.mesh();
    let by_vertex = cover::incidence(&m.positions, &unshifted, eps, &generators)?;
    let common = |inst: &cover::Instance, t: &[u32; 3]| -> bool {
        let (a, b, c) = (
            inst.point_balls(t[0] as usize),
            inst.point_balls(t[1] as usize),
            inst.point_balls(t[2] as usize),
        );
        a.iter()
            .any(|x| b.binary_search(x).is_ok() && c.binary_search(x).is_ok())
    };
    let mut added = Vec::new();
    for t in &m.triangles {
        if !common(&by_vertex, t) {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let ball = smallest_enclosing_ball(a, b, c);
            unshifted.push(ball);
            let mut g = t.to_vec();
            g.sort_unstable();
            generators.push(g);
            added.push(Ball {
                center: ball.center,
                radius: ball.radius + eps,
            });
        }
    }
    let inst = if added.is_empty() {
        by_vertex
    } else {
        cover::incidence(&m.positions, &unshifted, eps, &generators)?
    };
    // Triangles per ball: each triangle listed by the balls containing all
    // three of its corners.
    let mut lists: Vec<Vec<u32>> = vec![Vec::new(); inst.num_balls()];
    for (t, tri) in m.triangles.iter().enumerate() {
        let (a, b, c) = (
            inst.point_balls(tri[0] as usize),
            inst.point_balls(tri[1] as usize),
            inst.point_balls(tri[2] as usize),
        );
        for &x in a {
            if b.binary_search(&x).is_ok() && c.binary_search(&x).is_ok() {
                lists[x as usize].push(t as u32);
            }
        }
    }
    Ok((
        cover::Instance::from_ball_lists(m.triangles.len(), &lists)?,
        added,
    ))
}

/// How `--count` found its offset.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CountSearch {
    /// The sphere count asked for.
    pub target: usize,
    /// The offset found, in percent of the longest bounding-box edge: the
    /// smallest tried whose result has at most `target` balls.
    pub offset_percent: f64,
    /// Offsets tried (percent) and the ball count at each, in order.
    pub steps: Vec<(f64, usize)>,
}

/// The smallest offset (within a factor `1 + precision`) whose result has
/// at most `n` balls, and that result. The poles are computed once; each
/// step of the search is a set cover at another offset (without the
/// greedy baseline and the LP bound, which only the final run computes).
/// The count is not strictly monotone in the offset, so the search keeps
/// the smallest offset it saw meet the target.
///
/// ```
/// use ballcover::{mesh::ValidMesh, pipeline::approx_count, shapes, Settings};
/// let s = Settings { quality: None, ..Settings::default() };
/// let torus = ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &s).unwrap();
/// let (a, search) = approx_count(&torus, &s, 10, 0.05).unwrap();
/// assert!(a.report.balls <= 10);
/// assert!(search.offset_percent > 0.0);
/// ```
pub fn approx_count(
    mesh: &ValidMesh,
    settings: &Settings,
    n: usize,
    precision: f64,
) -> Result<(Approximation, CountSearch), PipelineError> {
    use crate::settings::{Offset, SettingsError};
    if n == 0 {
        return Err(SettingsError::BadCount.into());
    }
    settings.validate()?;
    let poles = candidates(mesh, settings)?;
    let longest = mesh.report().bbox_longest_edge;
    let mut fast = settings.clone();
    fast.quality = None;
    fast.cover.greedy_baseline = false;
    fast.cover.lp_bound = false;
    let mut steps = Vec::new();
    let count_at = |pct: f64, steps: &mut Vec<(f64, usize)>| -> Result<usize, PipelineError> {
        let c = poles.with_offset(Offset::Percent(pct).length(longest), pct);
        let k = cover_candidates(mesh, &c, &fast)?.report.balls;
        steps.push((pct, k));
        Ok(k)
    };
    // A bracket: `lo` too small (more than n balls), `hi` small enough.
    let mut lo = 1e-6;
    if count_at(lo, &mut steps)? <= n {
        return finish(mesh, &poles, settings, lo, n, steps);
    }
    let mut hi = 1.0;
    // A ball grown by the box diagonal covers every point: at most 200%.
    while count_at(hi, &mut steps)? > n {
        lo = hi;
        hi *= 4.0;
        if hi > 400.0 {
            break;
        }
    }
    while hi / lo > 1.0 + precision {
        let mid = (lo * hi).sqrt();
        if count_at(mid, &mut steps)? <= n {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    finish(mesh, &poles, settings, hi, n, steps)
}

fn finish(
    mesh: &ValidMesh,
    poles: &Candidates,
    settings: &Settings,
    pct: f64,
    n: usize,
    steps: Vec<(f64, usize)>,
) -> Result<(Approximation, CountSearch), PipelineError> {
    let longest = mesh.report().bbox_longest_edge;
    let c = poles.with_offset(crate::settings::Offset::Percent(pct).length(longest), pct);
    let row = Settings {
        offset: crate::settings::Offset::Percent(pct),
        ..settings.clone()
    };
    let a = verified(mesh, settings, cover_candidates(mesh, &c, &row)?)?;
    Ok((
        a,
        CountSearch {
            target: n,
            offset_percent: pct,
            steps,
        },
    ))
}
