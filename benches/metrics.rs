//! What the quality metrics cost (issue 22: "metrics must cost at most
//! 10% of a run"): for each row, `ballcover approx` as the library runs it
//! (default settings, metrics on), the run's `total` (every stage before
//! the metrics), the `quality` stage, its share of the total, and "met" or
//! "MISSED" against 10%. Each row is run `RUNS` times and the fastest
//! taken (the machine may be shared; the quality stage and the total are
//! taken from the same run). Run with `cargo bench --bench metrics`.

use ballcover::mesh::{self, ValidMesh};
use ballcover::{pipeline, testdata, Settings};

/// The goal: the quality stage at most this share of the total.
const GOAL: f64 = 0.10;

/// Runs per row (the fastest is kept).
const RUNS: usize = 3;

fn main() {
    let rows = [
        ("organic/bunny_closed_34834v.obj", "0.00001%"),
        ("organic/bunny_closed_34834v.obj", "0.1%"),
        ("organic/bunny_closed_34834v.obj", "1%"),
        ("organic/bunny_closed_34834v.obj", "3%"),
        ("organic/dragon_closed_50000v.obj", "1%"),
    ];
    println!(
        "{:<34} {:>9} {:>7} {:>9} {:>11} {:>9} {:>8}  goal",
        "mesh", "offset", "balls", "total ms", "quality ms", "verify ms", "share %"
    );
    let mut met = 0;
    for (rel, offset) in rows {
        let settings = Settings {
            offset: offset.parse().expect("an offset"),
            ..Settings::default()
        };
        let m = mesh::load(&testdata::mesh_path(rel), None, &settings).expect("the mesh reads");
        let valid = ValidMesh::new(m, &settings).expect("the mesh is accepted");
        let best = (0..RUNS)
            .map(|_| {
                let a = pipeline::approx(&valid, &settings).expect("the pipeline runs");
                (a.balls.len(), a.report.timings_ms)
            })
            .min_by(|a, b| a.1.total.total_cmp(&b.1.total))
            .expect("at least one run");
        let (balls, t) = best;
        let share = t.quality / t.total;
        let ok = share <= GOAL;
        met += usize::from(ok);
        println!(
            "{:<34} {:>9} {:>7} {:>9.0} {:>11.0} {:>9.0} {:>8.1}  {}",
            rel,
            offset,
            balls,
            t.total,
            t.quality,
            t.verify,
            100.0 * share,
            if ok { "met" } else { "MISSED" }
        );
    }
    println!(
        "{met} of {} rows within {:.0}% (quality over total)",
        rows.len(),
        100.0 * GOAL
    );
}
