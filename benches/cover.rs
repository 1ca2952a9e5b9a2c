//! Synthetic set-cover benchmark that resembles the real use: points on a
//! closed surface (a torus whose tube radius varies around the ring), one
//! candidate ball per point, tangent inside the surface at that point, at
//! offsets of 0.1%, 1%, 2%, 3% of the bounding box's longest edge. Prints a
//! table in the form of the paper's Tables 1 and 2.
//!
//! `cargo bench --bench cover`; `BALLCOVER_BENCH_POINTS` sets the number
//! of points (default 35000), `BALLCOVER_BENCH_OFFSETS` the offsets in
//! percent (comma separated).

use std::f64::consts::TAU;
use std::time::Instant;

use ballcover::cover::{incidence, solve, verify, CoverSettings};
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

fn main() {
    let n: usize = std::env::var("BALLCOVER_BENCH_POINTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(35_000);
    let offsets: Vec<f64> = std::env::var("BALLCOVER_BENCH_OFFSETS")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![0.1, 1.0, 2.0, 3.0]);
    let shape = bumpy_torus(n, 7);
    let mut settings = CoverSettings::default();
    if let Some(v) = std::env::var("BALLCOVER_BENCH_LP_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        settings.lp_max_iterations = v;
        settings.lp_time_limit_s = 1e6;
    }
    println!(
        "bumpy torus, {} points, {} candidate balls, longest bbox edge {:.3}",
        shape.points.len(),
        shape.balls.len(),
        shape.diag
    );
    println!(
        "{:>8} {:>7} {:>7} {:>7} {:>5} {:>5} {:>5} {:>6} {:>10} {:>8} {:>8} {:>8} {:>8}",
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
    for &off in &offsets {
        let eps = off / 100.0 * shape.diag;
        let t = Instant::now();
        let inst = incidence(&shape.points, &shape.balls, eps, &shape.generators)
            .expect("every point generates its own ball");
        let t_inc = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let r = solve(&inst, &settings);
        let t_solve = t.elapsed().as_secs_f64();
        verify(&inst, &r.chosen).expect("hybrid result is a cover");
        let ob = &r.overhead_bounds;
        let show = |o: Option<usize>| o.map_or("-".to_string(), |v| v.to_string());
        println!(
            "{:>8} {:>7} {:>7} {:>7} {:>5} {:>5} {:>5} {:>6} {:>10} {:>8.3} {:>8.3} {:>8.3} {:>8}",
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
