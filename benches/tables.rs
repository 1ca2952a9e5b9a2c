//! The paper's Tables 1 and 2 in form, on the shared bunny and dragon: for
//! each offset, Greedy, Hybrid, the overhead bounds (LP, Thm 3, Thm 4), the
//! best lower bound, |B_eps| and the time. `seconds` is the whole pipeline
//! for that row alone (the candidate stage, computed once per mesh, is
//! added to every row). Goals (Cover issue): hybrid within 1% of the best
//! lower bound or proven optimal; at most 1 s per row on the bunny and
//! 1.5 s on the dragon (2 cores, release). Each row ends with whether it
//! meets them (`gap ok`/`gap MISSED`, `time ok`/`time MISSED`; no time goal
//! for other meshes), and a summary line counts the misses. The rows come
//! from `pipeline::table`, as in `ballcover table`.
//!
//! `BALLCOVER_BENCH_MESHES` (comma separated, relative to the data folder)
//! and `BALLCOVER_BENCH_OFFSETS` (`1%` or mesh units, comma separated) override the
//! defaults; `BALLCOVER_BENCH_DETAIL=1` adds a line of stage times and
//! counters per row; `BALLCOVER_BENCH_ENGINE=highs` (built with
//! `--features highs`) selects the HiGHS engine.

use ballcover::mesh::{self, ValidMesh};
use ballcover::pipeline::table;
use ballcover::{testdata, Settings};

/// The goal on a row's seconds for the paper's two meshes.
fn time_goal(rel: &str) -> Option<f64> {
    if rel.contains("bunny_closed_34834v") {
        Some(1.0)
    } else if rel.contains("dragon_closed_50000v") {
        Some(1.5)
    } else {
        None
    }
}

/// Whether a row meets the gap goal: proven optimal, or at most 1% above
/// the best lower bound.
fn gap_ok(balls: usize, lower_bound: usize, optimal: bool) -> bool {
    optimal || (balls as f64) <= 1.01 * lower_bound as f64
}

fn list(var: &str, default: &str) -> Vec<String> {
    std::env::var(var)
        .unwrap_or_else(|_| default.to_string())
        .split(',')
        .map(|s| s.trim().to_string())
        .collect()
}

/// FNV-1a over the chosen indices and the bits of the chosen balls.
fn fingerprint(chosen: &[u32], balls: &[ballcover::geom::Ball]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for &c in chosen {
        eat(c as u64);
    }
    for b in balls {
        b.center.iter().for_each(|x| eat(x.to_bits()));
        eat(b.radius.to_bits());
    }
    h
}

fn main() {
    let meshes = list(
        "BALLCOVER_BENCH_MESHES",
        "organic/bunny_closed_34834v.obj,organic/dragon_closed_50000v.obj",
    );
    let offsets: Vec<ballcover::settings::Offset> = list(
        "BALLCOVER_BENCH_OFFSETS",
        "0.00001%,0.0001%,0.001%,0.01%,0.1%,1%,2%,3%",
    )
    .iter()
    .map(|s| s.parse().expect("an offset, like `1%` or `0.002`"))
    .collect();
    // The quality metrics are not part of the pipeline's time.
    let mut s = Settings {
        quality: None,
        ..Settings::default()
    };
    // `BALLCOVER_BENCH_ENGINE=highs` (with `--features highs`) selects HiGHS.
    if std::env::var("BALLCOVER_BENCH_ENGINE").is_ok_and(|e| e == "highs") {
        s.cover.engine = ballcover::cover::Engine::Highs;
        // `BALLCOVER_BENCH_HIGHS_LIMIT` (seconds per HiGHS solve).
        if let Some(t) = std::env::var("BALLCOVER_BENCH_HIGHS_LIMIT")
            .ok()
            .and_then(|t| t.parse().ok())
        {
            s.cover.highs_time_limit_s = t;
        }
        s.cover
            .validate()
            .expect("this build has the `highs` feature");
    }
    println!(
        "engine: {:?}, HiGHS limit per solve {} s",
        s.cover.engine, s.cover.highs_time_limit_s
    );
    let (mut rows_total, mut gap_missed, mut time_missed) = (0, 0, 0);
    for rel in &meshes {
        let m = mesh::load(&testdata::mesh_path(rel), None, &s).expect("readable");
        let v = ValidMesh::new(m, &s).expect("valid");
        let t = table(&v, &s, &offsets).expect("table");
        let pole_s = t.candidate_seconds;
        println!(
            "{rel}: |P| = {}, |B_eps| = {}, candidate stage {:.3} s",
            v.mesh().positions.len(),
            t.candidates,
            pole_s
        );
        println!(
            "{:>9} {:>7} {:>7} {:>5} {:>6} {:>6} {:>7} {:>7} {:>8} {:>10} {:>9} {:>8}  goals",
            "Offset %",
            "Greedy",
            "Hybrid",
            "LP",
            "Thm 3",
            "Thm 4",
            "LB",
            "gap %",
            "optimal",
            "nonzeros",
            "cover s",
            "seconds"
        );
        for row in &t.rows {
            let a = &row.result;
            let r = &a.report;
            let b = |x: Option<usize>| x.map_or("•".to_string(), |v| v.to_string());
            let gap = gap_ok(r.balls, r.lower_bound, r.optimal);
            let time = time_goal(rel).map(|g| row.seconds <= g);
            rows_total += 1;
            gap_missed += usize::from(!gap);
            time_missed += usize::from(time == Some(false));
            println!(
                "{:>9} {:>7} {:>7} {:>5} {:>6} {:>6} {:>7} {:>7.2} {:>8} {:>10} {:>9.3} {:>8.3}  gap {}, time {}{}",
                row.offset_percent,
                b(r.greedy_balls),
                r.balls,
                b(r.overhead_bounds.lp),
                b(r.overhead_bounds.thm3),
                b(r.overhead_bounds.thm4),
                r.lower_bound,
                100.0 * r.balls.saturating_sub(r.lower_bound) as f64 / r.lower_bound.max(1) as f64,
                if r.optimal { "yes" } else { "no" },
                r.nonzeros,
                row.cover_seconds,
                row.seconds,
                if gap { "ok" } else { "MISSED" },
                match time {
                    Some(true) => "ok",
                    Some(false) => "MISSED",
                    None => "(no goal)",
                },
                r.error.as_ref().map_or(String::new(), |e| format!("; {e}"))
            );
            if std::env::var_os("BALLCOVER_BENCH_FINGERPRINT").is_some() {
                println!(
                    "          chosen {} balls, fingerprint {:016x}",
                    a.cover.chosen.len(),
                    fingerprint(&a.cover.chosen, &a.balls)
                );
            }
            if std::env::var_os("BALLCOVER_BENCH_DETAIL").is_some() {
                let ct = &a.cover.timings;
                let st = &a.cover.stats;
                println!(
                    "          incidence {:.0} ms | solve {:.0} ms: reduce {:.0} (first {:.0}), split {:.0}, exact {:.0}, greedy {:.0}, bounds {:.0} | reduced {}b {}p {}nz, {} comps (largest {}b), picks {}, exact {}, nodes {}, limit hits {} | highs mip {} (optimal {}, time limit {}), lp optimal {} failed {} | {:?}",
                    r.timings_ms.incidence, ct.total_ms, ct.reduce_ms, ct.first_reduce_ms, ct.components_ms, ct.exact_ms, ct.greedy_ms, ct.bounds_ms,
                    st.reduced_balls, st.reduced_points, st.reduced_nonzeros, st.components, st.largest_component_balls,
                    a.cover.greedy_picks, st.exact_solved, st.nodes, st.node_limit_hits,
                    st.highs_mip_solves, st.highs_mip_optimal, st.highs_mip_time_limit, st.highs_lp_optimal, st.highs_lp_failed,
                    a.cover.status
                );
            }
        }
        println!();
    }
    println!(
        "goals: {rows_total} rows, gap goal missed in {gap_missed}, time goal missed in {time_missed}"
    );
    println!("threads: {}", rayon::current_num_threads());
}
