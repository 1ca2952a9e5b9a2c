//! Scale (issue 19): a closed mesh of about a million vertices at every
//! offset of the paper's tables, and five million at 1%, each row against
//! its goals (1M: at most 60 s and 8 GB peak per row; 5M: at most 300 s and
//! 20 GB), with the pure greedy's count and the lower bound beside the
//! hybrid's.
//!
//! The large meshes are generated, not stored: the shared bunny's long
//! edges split at their midpoints (`refine::split_long_edges`) until it
//! has at least the target number of vertices, which also makes every
//! original triangle a flat patch of coplanar and cocircular points (the
//! degenerate input of issue 16, at scale). Each row runs in a child
//! process of this bench, so that its peak resident memory (`VmHWM`) is
//! its own; `seconds` is the check of the mesh (`ValidMesh::new`) plus
//! `pipeline::approx` with default settings (metrics and the final check
//! included), not the generation. A row that exceeds three times its time
//! goal is stopped and reported as such; one the memory limit refuses
//! (`--memory-limit`'s default) is reported with the refusal. A row solved
//! in rounds has no pure greedy of its own: its `greedy` is the streaming
//! one (`pipeline::rounds::streaming_greedy`), run after the timed part and
//! after the peak is read, on the million-vertex rows (the goals of the
//! five-million row are its time and memory).
//!
//! Run with `cargo bench --bench scale`. `BALLCOVER_SCALE_ROWS` overrides the
//! rows (`VERTICES@OFFSET`, comma separated, e.g. `200000@1%,1000000@3%`);
//! `BALLCOVER_SCALE_MESH` the mesh (relative to the data folder);
//! `BALLCOVER_SCALE_DETAIL=1` adds each row's stage times.

use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use ballcover::mesh::{self, TriMesh, ValidMesh};
use ballcover::{candidates, pipeline, refine, testdata, Settings};

/// The environment variable that makes this binary one row's child.
const CHILD: &str = "BALLCOVER_SCALE_CHILD";

const PAPER_OFFSETS: [&str; 8] = [
    "0.00001%", "0.0001%", "0.001%", "0.01%", "0.1%", "1%", "2%", "3%",
];

/// Time (s) and peak memory (GB) goals of a row with this many vertices.
fn goals(vertices: u64) -> (f64, f64) {
    if vertices > 2_000_000 {
        (300.0, 20.0)
    } else {
        (60.0, 8.0)
    }
}

fn main() {
    if let Ok(row) = std::env::var(CHILD) {
        child(&row);
        return;
    }
    let rows: Vec<String> = match std::env::var("BALLCOVER_SCALE_ROWS") {
        Ok(v) => v.split(',').map(|s| s.trim().to_string()).collect(),
        Err(_) => PAPER_OFFSETS
            .iter()
            .map(|o| format!("1000000@{o}"))
            .chain(["5000000@1%".to_string()])
            .collect(),
    };
    println!(
        "{:>9} {:>9} {:>7} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>12}  goals",
        "vertices",
        "offset",
        "gen s",
        "balls",
        "greedy",
        "bound",
        "seconds",
        "peak GB",
        "est GB",
        "status"
    );
    let detail = std::env::var("BALLCOVER_SCALE_DETAIL").is_ok();
    let mut missed = 0;
    for row in &rows {
        let (n, _) = parse_row(row);
        let (time_goal, memory_goal) = goals(n);
        let exe = std::env::current_exe().expect("the bench knows its binary");
        let mut c = Command::new(exe)
            .env(CHILD, row)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("the row's child starts");
        let start = Instant::now();
        let stop_after = Duration::from_secs_f64(3.0 * time_goal + 120.0);
        let status = loop {
            if let Some(s) = c.try_wait().expect("the child can be waited for") {
                break Some(s);
            }
            if start.elapsed() > stop_after {
                let _ = c.kill();
                let _ = c.wait();
                break None;
            }
            std::thread::sleep(Duration::from_millis(200));
        };
        let mut out = String::new();
        if let Some(mut o) = c.stdout.take() {
            let _ = o.read_to_string(&mut out);
        }
        let line = out.lines().find_map(|l| l.strip_prefix("ROW "));
        match (status, line) {
            (Some(s), Some(line)) if s.success() => {
                let v: serde_json::Value = serde_json::from_str(line).expect("the child's row");
                let secs = v["seconds"].as_f64().unwrap_or(f64::NAN);
                let peak = v["peak_bytes"].as_f64().unwrap_or(f64::NAN) / 1e9;
                let balls = v["balls"].as_u64();
                let greedy = v["greedy"].as_u64();
                let ok_time = secs <= time_goal;
                let ok_memory = peak <= memory_goal;
                let ok_greedy = match (balls, greedy) {
                    (Some(b), Some(g)) => b <= g,
                    _ => true,
                };
                let ok = ok_time && ok_memory && ok_greedy && v["error"].is_null();
                missed += usize::from(!ok);
                // A refused or failed row has no balls: its goals are missed.
                let goals = if v["error"].is_null() {
                    format!(
                        "time {} memory {} count {}",
                        if ok_time { "ok" } else { "MISSED" },
                        if ok_memory { "ok" } else { "MISSED" },
                        if ok_greedy { "ok" } else { "MISSED" },
                    )
                } else {
                    "MISSED".to_string()
                };
                let show = |x: Option<u64>| x.map_or("-".to_string(), |x| x.to_string());
                println!(
                    "{:>9} {:>9} {:>7.1} {:>8} {:>8} {:>8} {:>8.1} {:>8.2} {:>7} {:>12}  {}{}",
                    v["vertices"],
                    v["offset"].as_str().unwrap_or("?"),
                    v["generate_seconds"].as_f64().unwrap_or(f64::NAN),
                    show(balls),
                    show(greedy),
                    show(v["lower_bound"].as_u64()),
                    secs,
                    peak,
                    v["estimated_peak_bytes"]
                        .as_f64()
                        .map_or("-".to_string(), |e| format!("{:.2}", e / 1e9)),
                    v["status"].as_str().unwrap_or("?"),
                    goals,
                    v["error"]
                        .as_str()
                        .map_or(String::new(), |e| format!("  error: {e}")),
                );
                if detail {
                    println!("          stages (ms): {}", v["timings_ms"]);
                    if !v["rounds"].is_null() {
                        println!("          rounds: {}", v["rounds"]);
                    }
                }
            }
            (None, _) => {
                missed += 1;
                println!(
                    "{row}: stopped after {:.0} s (goal {time_goal:.0} s)  MISSED",
                    start.elapsed().as_secs_f64()
                );
            }
            (Some(s), _) => {
                missed += 1;
                println!("{row}: the child failed ({s})  MISSED");
            }
        }
    }
    println!(
        "{} of {} rows meet their goals",
        rows.len() - missed,
        rows.len()
    );
}

fn parse_row(row: &str) -> (u64, String) {
    let (n, offset) = row
        .split_once('@')
        .unwrap_or_else(|| panic!("a row is VERTICES@OFFSET, got `{row}`"));
    let n = n.trim().replace('_', "");
    (
        n.parse().unwrap_or_else(|_| panic!("`{n}` is not a count")),
        offset.trim().to_string(),
    )
}

/// The mesh refined until it has at least `n` vertices: the longest-edge
/// limit found by bisection on the exact triangle count (a closed mesh of
/// genus g has `T / 2 + 2 - 2g` vertices; the vertices are counted again
/// after the split).
fn refined(base: &TriMesh, n: u64) -> TriMesh {
    let v0 = base.positions.len() as i64;
    let t0 = base.triangles.len() as i64;
    // Euler: V - E + F = 2 - 2g with E = 3F/2, so V = F/2 + (2 - 2g).
    let chi = v0 - t0 / 2;
    let vertices_for = |tris: u64| (tris as i64 / 2 + chi).max(0) as u64;
    let longest = base
        .triangles
        .iter()
        .flat_map(|t| {
            (0..3).map(move |k| {
                ballcover::geom::dist2(
                    base.positions[t[k] as usize],
                    base.positions[t[(k + 1) % 3] as usize],
                )
            })
        })
        .fold(0.0f64, f64::max)
        .sqrt();
    if vertices_for(t0 as u64) >= n {
        return base.clone();
    }
    // `hi` gives too few vertices, `lo` enough.
    let (mut lo, mut hi) = (longest / 2.0, longest);
    let stop = 2 * (n + n / 10);
    while vertices_for(refine::count_long_edge_split(base, lo, stop)) < n {
        hi = lo;
        lo /= 2.0;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if vertices_for(refine::count_long_edge_split(base, mid, stop)) >= n {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-4 * hi {
            break;
        }
    }
    refine::split_long_edges(base, lo)
}

/// Peak resident memory of this process, from `/proc/self/status`.
fn peak_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn child(row: &str) {
    let (n, offset) = parse_row(row);
    let rel = std::env::var("BALLCOVER_SCALE_MESH")
        .unwrap_or_else(|_| "organic/bunny_closed_34834v.obj".to_string());
    let settings = Settings {
        offset: offset.parse().expect("an offset"),
        ..Settings::default()
    };
    let t = Instant::now();
    let base = mesh::load(&testdata::mesh_path(&rel), None, &settings).expect("the mesh reads");
    let big = refined(&base, n);
    let generate_seconds = t.elapsed().as_secs_f64();
    let vertices = big.positions.len();
    drop(base);
    let t = Instant::now();
    let result = ValidMesh::new(big, &settings)
        .map_err(|e| e.to_string())
        .and_then(|v| {
            pipeline::approx(&v, &settings)
                .map(|a| (v, a))
                .map_err(|e| e.to_string())
        });
    let seconds = t.elapsed().as_secs_f64();
    let peak = peak_bytes();
    let row = match result {
        Ok((v, a)) => serde_json::json!({
            "vertices": vertices,
            "offset": offset,
            "generate_seconds": generate_seconds,
            "balls": a.report.balls,
            // The rounds run no pure greedy (it would need the whole
            // matrix): the bench runs the streaming one after the timed
            // part, on candidates computed again, for the count goal.
            "greedy": a.report.greedy_balls.or_else(|| {
                // Only where the goals ask for it: the million-vertex rows.
                let asked = n <= 2_000_000;
                a.report.rounds.as_ref().filter(|_| asked).map(|_| {
                    let c = candidates::candidates(&v, &settings).expect("the candidates again");
                    pipeline::rounds::streaming_greedy(&v.mesh().positions, &c).len()
                })
            }),
            "rounds": a.report.rounds,
            "lower_bound": a.report.lower_bound,
            "status": format!("{:?}", a.report.status),
            "seconds": seconds,
            "peak_bytes": peak,
            "estimated_peak_bytes": a.report.memory.as_ref().map(|m| m.peak_bytes),
            "memory": a.report.memory,
            "error": a.report.error,
            "timings_ms": a.report.timings_ms,
        }),
        Err(e) => serde_json::json!({
            "vertices": vertices,
            "offset": offset,
            "generate_seconds": generate_seconds,
            "status": "refused",
            "seconds": seconds,
            "peak_bytes": peak,
            "error": e,
        }),
    };
    println!("ROW {row}");
}
