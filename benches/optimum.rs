//! Fewer balls and a tighter bound (issue 21): ballcover against the HiGHS
//! MILP figures of the issue on the same candidate sets (the inner-pole
//! balls of the vertices, every vertex covered; the instance that
//! `pipeline::approx` solves).
//!
//! Per row: the MILP's count and LP optimum (from the issue), then ours
//! with the default settings (balls / lower bound / seconds of `solve`)
//! and with the anytime mode of a 10 s budget (`time_limit_s = 10`,
//! `anytime = true`, as `--time-limit 10` sets them), then the goals:
//! * `a`: on the three small rows, the default run proves the optimum in
//!   under 2 s;
//! * `b`: the lower bound is at least `ceil(LP)` (default run / anytime
//!   run);
//! * `c`: on the large rows, the anytime count is at most the MILP's;
//! * `speed`: the default run is no slower than the figure measured on
//!   main before this work (`BASE_S`, same machine; the machine is shared,
//!   so it is printed, not asserted: the bench reports `slower` beyond
//!   +25%).
//!
//! `cargo bench --bench optimum`. Environment: `BALLCOVER_BENCH_ROWS`
//! (comma-separated row numbers, 1-based, default all),
//! `BALLCOVER_BENCH_ANYTIME_S` (the anytime budget, default 10; 0 skips
//! the anytime runs), `BALLCOVER_BENCH_VERBOSE` (stats and timings of each
//! row on stderr).

use std::time::Instant;

use ballcover::cover::{incidence, solve, verify, CoverSettings, Instance};
use ballcover::mesh::{self, ValidMesh};
use ballcover::{testdata, Settings};

/// One row of the table.
struct Row {
    mesh: &'static str,
    offset_pct: f64,
    /// The MILP's count (proven optimal on the small rows).
    milp: usize,
    /// Whether the MILP proved it optimal.
    milp_optimal: bool,
    /// The LP optimum (`None`: not given in the issue).
    lp: Option<f64>,
    /// Seconds of the default `solve` on main before this work (this
    /// bench, this machine).
    base_s: f64,
}

const ROWS: [Row; 8] = [
    Row {
        mesh: "organic/bunny_closed_3485v.off",
        offset_pct: 2.5,
        milp: 79,
        milp_optimal: true,
        lp: Some(77.83),
        base_s: 0.07,
    },
    Row {
        mesh: "organic/bunny_closed_3485v.off",
        offset_pct: 1.0,
        milp: 231,
        milp_optimal: true,
        lp: Some(228.28),
        base_s: 0.13,
    },
    Row {
        mesh: "genus/fertility_g4.off",
        offset_pct: 1.0,
        milp: 169,
        milp_optimal: true,
        lp: Some(165.38),
        base_s: 0.12,
    },
    Row {
        mesh: "organic/bunny_closed_34834v.obj",
        offset_pct: 1.0,
        milp: 311,
        milp_optimal: false,
        lp: Some(278.18),
        base_s: 0.96,
    },
    Row {
        mesh: "organic/bunny_closed_34834v.obj",
        offset_pct: 3.0,
        milp: 70,
        milp_optimal: false,
        lp: Some(66.77),
        base_s: 1.1,
    },
    Row {
        mesh: "organic/bunny_closed_34834v.obj",
        offset_pct: 0.1,
        milp: 3340,
        milp_optimal: false,
        lp: Some(3298.55),
        base_s: 0.57,
    },
    Row {
        mesh: "organic/dragon_closed_50000v.obj",
        offset_pct: 1.0,
        milp: 446,
        milp_optimal: false,
        lp: Some(420.97),
        base_s: 1.46,
    },
    Row {
        mesh: "organic/dragon_closed_50000v.obj",
        offset_pct: 3.0,
        milp: 110,
        milp_optimal: false,
        lp: None,
        base_s: 1.6,
    },
];

/// The vertex instance of a shared mesh at an offset (percent of the
/// longest bounding-box edge).
fn instance(rel: &str, offset_pct: f64) -> Instance {
    let s = Settings::default();
    let m = mesh::load(&testdata::mesh_path(rel), None, &s).expect("readable");
    let v = ValidMesh::new(m, &s).expect("valid");
    let c = ballcover::candidates::candidates(&v, &s).expect("candidates");
    let (balls, generators) = c.pole_balls();
    let eps = offset_pct / 100.0 * v.report().bbox_longest_edge;
    incidence(&v.mesh().positions, &balls, eps, &generators).expect("incidence")
}

fn ok(b: bool) -> &'static str {
    if b {
        "ok"
    } else {
        "MISSED"
    }
}

fn main() {
    let rows: Vec<usize> = std::env::var("BALLCOVER_BENCH_ROWS")
        .ok()
        .map(|s| {
            s.split(',')
                .filter_map(|x| x.trim().parse::<usize>().ok())
                .filter(|&i| (1..=ROWS.len()).contains(&i))
                .map(|i| i - 1)
                .collect()
        })
        .unwrap_or_else(|| (0..ROWS.len()).collect());
    let anytime_s: f64 = std::env::var("BALLCOVER_BENCH_ANYTIME_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    println!(
        "| mesh, offset | MILP | LP | ceil | default balls/LB/s | base s | anytime {anytime_s} s balls/LB/s | a | b default/anytime | c | speed |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let mut missed = 0;
    for &i in &rows {
        let row = &ROWS[i];
        let inst = instance(row.mesh, row.offset_pct);
        let t = Instant::now();
        let d = solve(&inst, &CoverSettings::default());
        let d_s = t.elapsed().as_secs_f64();
        verify(&inst, &d.chosen).expect("default result is a cover");
        let verbose = std::env::var_os("BALLCOVER_BENCH_VERBOSE").is_some();
        if verbose {
            eprintln!(
                "{} {}%: {} points, {} balls, {} nonzeros",
                row.mesh,
                row.offset_pct,
                inst.num_points(),
                inst.num_balls(),
                inst.nonzeros()
            );
            eprintln!("    default stats {:?}", d.stats);
            eprintln!("    default timings {:?}", d.timings);
        }
        let ceil_lp = row.lp.map(|l| l.ceil() as usize);
        let small = row.milp_optimal;
        let goal_a = if small {
            ok(d.optimal && d.count == row.milp && d_s < 2.0)
        } else {
            "-"
        };
        let b_default = ceil_lp.map_or("-", |c| ok(d.lower_bound >= c));
        let (any_cell, b_any, goal_c) = if anytime_s > 0.0 {
            let s = CoverSettings {
                time_limit_s: anytime_s,
                anytime: true,
                ..CoverSettings::default()
            };
            let t = Instant::now();
            let a = solve(&inst, &s);
            let a_s = t.elapsed().as_secs_f64();
            verify(&inst, &a.chosen).expect("anytime result is a cover");
            if verbose {
                eprintln!("    anytime stats {:?}", a.stats);
                eprintln!("    anytime timings {:?}", a.timings);
            }
            assert!(a.lower_bound <= a.count, "a bound above the count");
            (
                format!("{} / {} / {:.2}", a.count, a.lower_bound, a_s),
                ceil_lp.map_or("-", |c| ok(a.lower_bound >= c)),
                if small { "-" } else { ok(a.count <= row.milp) },
            )
        } else {
            ("-".to_string(), "-", "-")
        };
        let speed = if d_s <= 1.25 * row.base_s {
            "ok"
        } else {
            "slower"
        };
        missed += [goal_a, b_default, b_any, goal_c]
            .iter()
            .filter(|&&g| g == "MISSED")
            .count();
        println!(
            "| {} {}% | {}{} | {} | {} | {} / {} / {:.2} | {:.2} | {} | {} | {} / {} | {} | {} |",
            row.mesh,
            row.offset_pct,
            row.milp,
            if row.milp_optimal { " opt" } else { "" },
            row.lp.map_or("-".to_string(), |l| format!("{l:.2}")),
            ceil_lp.map_or("-".to_string(), |c| c.to_string()),
            d.count,
            d.lower_bound,
            d_s,
            row.base_s,
            any_cell,
            goal_a,
            b_default,
            b_any,
            goal_c,
            speed
        );
    }
    println!("goals missed: {missed}");
}
