//! Set-cover benchmark that prints tables in the form of the paper's
//! Tables 1 and 2 (offset %, Greedy, Hybrid, best lower bound, LP / Thm 3 /
//! Thm 4 overhead bounds, nonzeros, seconds for incidence and solve).
//!
//! 1. Synthetic: points on a closed surface (a torus whose tube radius
//!    varies around the ring), one candidate ball per point, tangent inside
//!    the surface at that point.
//! 2. The shared meshes (`BALLCOVER_DATA` or `../shared/data/meshes`; a
//!    missing mesh fails the bench), with the real pipeline's candidates:
//!    the inner-pole balls of `candidates::candidates`, the vertex instance
//!    that `pipeline::approx` solves.
//!
//! `cargo bench --bench cover`. Environment:
//! `BALLCOVER_BENCH_POINTS` (torus points, default 35000),
//! `BALLCOVER_BENCH_OFFSETS` (percent, comma separated, default
//! `0.1,1,2,3`), `BALLCOVER_BENCH_MESHES` (comma separated paths under the
//! data folder, default the 34834-vertex bunny), `BALLCOVER_BENCH_SKIP_TORUS`,
//! `BALLCOVER_BENCH_PICK` (`greedy` | `all` | `lagrangian`),
//! `BALLCOVER_BENCH_PICK_ITERS`, `BALLCOVER_BENCH_PICK_REUSE`,
//! `BALLCOVER_BENCH_EXACT_MAX`, `BALLCOVER_BENCH_LP_ITERS`,
//! `BALLCOVER_BENCH_VERBOSE` (stats and timings per row).

use std::f64::consts::TAU;
use std::time::Instant;

use ballcover::cover::{incidence, solve, verify, CoverSettings, PickRule};
use ballcover::geom::{Ball, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct Shape {
    points: Vec<Point3>,
    balls: Vec<Ball>,
    generators: Vec<Vec<u32>>,
    diag: f64,
}

/// Torus with ring radius 1 and tube radius `a(t) = 0.3 (1 + 0.35 sin 3t)`.
/// Ball `i` touches point `i` from inside: centre `p - r n` with `n` the
/// tube's outward direction at `p` and `r` between 60% and 95% of the
/// local tube radius.
fn bumpy_torus(n: usize, seed: u64) -> Shape {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let a = |t: f64| 0.3 * (1.0 + 0.35 * (3.0 * t).sin());
    let mut points = Vec::with_capacity(n);
    let mut balls = Vec::with_capacity(n);
    while points.len() < n {
        let t = rng.gen_range(0.0..TAU);
        let f = rng.gen_range(0.0..TAU);
        let at = a(t);
        // Area weight of the tube parametrisation: (1 + a cos f) a.
        if rng.gen_range(0.0..1.5 * 0.405) > (1.0 + at * f.cos()) * at {
            continue;
        }
        let n_dir = [t.cos() * f.cos(), t.sin() * f.cos(), f.sin()];
        let c = [t.cos(), t.sin(), 0.0];
        let p = [
            c[0] + at * n_dir[0],
            c[1] + at * n_dir[1],
            c[2] + at * n_dir[2],
        ];
        let r = at * rng.gen_range(0.6..0.95);
        points.push(p);
        balls.push(Ball {
            center: [
                p[0] - r * n_dir[0],
                p[1] - r * n_dir[1],
                p[2] - r * n_dir[2],
            ],
            radius: r,
        });
    }
    let generators = (0..n as u32).map(|i| vec![i]).collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let diag = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    Shape {
        points,
        balls,
        generators,
        diag,
    }
}

/// The real pipeline's candidates for a shared mesh: the pole balls before
/// the offset and their generators (what `pipeline::cover_instance` passes
/// to the incidence for the vertex cover). Panics when the mesh is missing.
fn pipeline_candidates(rel: &str) -> Shape {
    use ballcover::mesh::{self, ValidMesh};
    use ballcover::{testdata, Settings};
    let s = Settings::default();
    let m = mesh::load(&testdata::mesh_path(rel), None, &s).expect("readable");
    let v = ValidMesh::new(m, &s).expect("valid");
    let c = ballcover::candidates::candidates(&v, &s).expect("candidates");
    let (balls, generators) = c.pole_balls();
    Shape {
        points: v.mesh().positions.clone(),
        balls,
        generators,
        diag: v.report().bbox_longest_edge,
    }
}

fn table(name: &str, shape: &Shape, offsets: &[f64], settings: &CoverSettings) {
    println!(
        "{name}: {} points, {} candidate balls, longest bbox edge {:.3}",
        shape.points.len(),
        shape.balls.len(),
        shape.diag
    );
    println!(
        "{:>8} {:>7} {:>7} {:>7} {:>5} {:>5} {:>5} {:>6} {:>10} {:>8} {:>8} {:>8} {:>9}",
        "offset%",
        "Greedy",
        "Hybrid",
        "LB",
        "LP",
        "Thm3",
        "Thm4",
        "opt",
        "nonzeros",
        "inc_s",
        "solve_s",
        "total_s",
        "status"
    );
    for &off in offsets {
        let eps = off / 100.0 * shape.diag;
        let t = Instant::now();
        let inst = incidence(&shape.points, &shape.balls, eps, &shape.generators)
            .expect("every point generates its own ball");
        let t_inc = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let r = solve(&inst, settings);
        let t_solve = t.elapsed().as_secs_f64();
        verify(&inst, &r.chosen).expect("hybrid result is a cover");
        let ob = &r.overhead_bounds;
        let show = |o: Option<usize>| o.map_or("-".to_string(), |v| v.to_string());
        println!(
            "{:>8} {:>7} {:>7} {:>7} {:>5} {:>5} {:>5} {:>6} {:>10} {:>8.3} {:>8.3} {:>8.3} {:>9}",
            off,
            show(r.greedy_count),
            r.count,
            r.lower_bound,
            show(ob.lp),
            show(ob.thm3),
            show(ob.thm4),
            r.optimal,
            inst.nonzeros(),
            t_inc,
            t_solve,
            t_inc + t_solve,
            format!("{:?}", r.status)
        );
        if std::env::var_os("BALLCOVER_BENCH_VERBOSE").is_some() {
            println!("    stats {:?}", r.stats);
            println!("    timings {:?}", r.timings);
            println!(
                "    greedy picks {}, forced before greedy {}",
                r.greedy_picks, r.forced_before_greedy
            );
        }
    }
}

fn main() {
    let n: usize = std::env::var("BALLCOVER_BENCH_POINTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(35_000);
    let offsets: Vec<f64> = std::env::var("BALLCOVER_BENCH_OFFSETS")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![0.1, 1.0, 2.0, 3.0]);
    let mut settings = CoverSettings::default();
    if let Some(v) = std::env::var("BALLCOVER_BENCH_LP_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        settings.lp_max_iterations = v;
        settings.lp_time_limit_s = 1e6;
    }
    match std::env::var("BALLCOVER_BENCH_PICK").as_deref() {
        Ok("all") => settings.pick_rule = PickRule::GreedyAllUncovered,
        Ok("lagrangian") => settings.pick_rule = PickRule::Lagrangian,
        _ => {}
    }
    if let Some(v) = std::env::var("BALLCOVER_BENCH_PICK_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        settings.pick_lp_iterations = v;
    }
    if let Some(v) = std::env::var("BALLCOVER_BENCH_EXACT_MAX")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        settings.exact_max_balls = v;
    }
    if let Some(v) = std::env::var("BALLCOVER_BENCH_PICK_REUSE")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        settings.pick_lp_reuse = v;
    }
    if std::env::var_os("BALLCOVER_BENCH_SKIP_TORUS").is_none() {
        table("bumpy torus", &bumpy_torus(n, 7), &offsets, &settings);
    }
    // The shared meshes, with the pipeline's candidates; a missing mesh
    // fails (testdata::mesh_path panics with the folder to set).
    let meshes = std::env::var("BALLCOVER_BENCH_MESHES")
        .unwrap_or_else(|_| "organic/bunny_closed_34834v.obj".to_string());
    for m in meshes.split(',').filter(|m| !m.is_empty()) {
        let t = Instant::now();
        let shape = pipeline_candidates(m);
        println!("(candidate stage in {:.2} s)", t.elapsed().as_secs_f64());
        table(m, &shape, &offsets, &settings);
    }
}
