//! Protrusion at a chosen offset (issue 22): on every shared mesh that
//! `approx` accepts, `--cover surface --offset X` with the default sampling
//! and tightening, the measured largest protrusion (sampled, beyond the
//! mesh) against the goal of at most 1.5 times the offset plus the
//! spacing, and the certified protrusion bound (the largest radius less
//! the centre's distance to the surface) against the measured figure: a
//! bound must never be below what was measured. Lengths in % of the
//! bounding-box diagonal. Run with `cargo bench --bench offset`
//! (`BALLCOVER_OFFSET_BENCH=1%,3%` picks the offsets).

use std::time::Instant;

use ballcover::mesh::{self, ValidMesh};
use ballcover::settings::{CoverTarget, Offset};
use ballcover::{pipeline, testdata, Settings};

fn main() {
    let offsets: Vec<String> = std::env::var("BALLCOVER_OFFSET_BENCH")
        .unwrap_or_else(|_| "1%,3%".to_string())
        .split(',')
        .map(str::to_string)
        .collect();
    println!("| mesh | offset | balls | spacing | protr max | goal 1.5 offset + spacing | certified bound | s | goal | bound holds |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let root = testdata::data_dir();
    let (mut rows, mut met, mut held, mut bounded, mut refused) = (0, 0, 0, 0, 0);
    for path in testdata::mesh_files() {
        let name = path
            .strip_prefix(&root)
            .unwrap_or(&path)
            .display()
            .to_string();
        let s0 = Settings::default();
        let v = match mesh::load(&path, None, &s0)
            .map_err(|e| e.to_string())
            .and_then(|m| ValidMesh::new(m, &s0).map_err(|e| e.to_string()))
        {
            Ok(v) => v,
            Err(e) => {
                refused += 1;
                println!(
                    "| {name} | - | refused: {} |",
                    e.lines().next().unwrap_or("")
                );
                continue;
            }
        };
        let r = v.report();
        let diag = ballcover::geom::dist2(r.bbox_min, r.bbox_max).sqrt();
        let pct = |x: f64| 100.0 * x / diag;
        for o in &offsets {
            let offset: Offset = o.parse().expect("an offset");
            let s = Settings {
                target: CoverTarget::Surface,
                offset,
                ..Settings::default()
            };
            let t = Instant::now();
            let a = match pipeline::approx(&v, &s) {
                Ok(a) => a,
                Err(e) => {
                    println!("| {name} | {o} | failed: {e} |");
                    rows += 1;
                    continue;
                }
            };
            let secs = t.elapsed().as_secs_f64();
            rows += 1;
            let q = a.report.quality.as_ref().expect("metrics");
            let spacing = a.report.sampling.spacing.unwrap_or(0.0);
            let goal = 1.5 * a.report.eps + spacing;
            let ok = q.max_protrusion <= goal;
            met += ok as usize;
            let holds = q.certified_protrusion.map(|c| c >= q.max_protrusion);
            if let Some(h) = holds {
                bounded += 1;
                held += h as usize;
            }
            println!(
                "| {name} | {o} | {} | {:.2} | {:.2} | {:.2} | {} | {secs:.2} | {} | {} |",
                a.balls.len(),
                pct(spacing),
                pct(q.max_protrusion),
                pct(goal),
                q.certified_protrusion
                    .map_or("none (open)".to_string(), |c| format!("{:.2}", pct(c))),
                if ok { "ok" } else { "MISSED" },
                match holds {
                    Some(true) => "yes",
                    Some(false) => "NO",
                    None => "-",
                },
            );
        }
    }
    println!();
    println!(
        "rows within 1.5 offset + spacing: {met} of {rows}: {}",
        if met == rows { "ok" } else { "MISSED" }
    );
    println!(
        "certified bound at least the measured protrusion: {held} of {bounded} rows with a bound: {}",
        if held == bounded { "ok" } else { "MISSED" }
    );
    println!("meshes refused by the checker: {refused}");
}
