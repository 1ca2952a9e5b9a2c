//! Times the library call that the Python package's `ballcover.cover`
//! makes, for `python/bench/overhead.py` (the Python call's overhead over
//! the library's): the mesh is read once, then each run validates it and
//! runs the pipeline (`ValidMesh::new` + `pipeline::approx`), as
//! `ballcover approx` does after reading. Prints one JSON line with the
//! time of every run in seconds.
//!
//! ```text
//! cargo run --release --example approx_time -- MESH [OFFSET] [RUNS]
//! ```

use ballcover::{mesh, pipeline, Settings};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: approx_time MESH [OFFSET (default 1%)] [RUNS (default 5)]");
        std::process::exit(2);
    };
    let offset = args.get(2).map_or("1%", String::as_str);
    let runs: usize = args
        .get(3)
        .map_or(Ok(5), |r| r.parse())
        .unwrap_or_else(|e| {
            eprintln!("RUNS: {e}");
            std::process::exit(2)
        });
    let settings = Settings {
        offset: offset.parse().unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        }),
        ..Settings::default()
    };
    let m = mesh::load(std::path::Path::new(path), None, &settings).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let mut seconds = Vec::with_capacity(runs);
    let mut balls = 0;
    for _ in 0..runs {
        let t = Instant::now();
        let valid = mesh::ValidMesh::new(m.clone(), &settings).expect("the mesh is accepted");
        let a = pipeline::approx(&valid, &settings).expect("the pipeline runs");
        seconds.push(t.elapsed().as_secs_f64());
        balls = std::hint::black_box(a.balls.len());
    }
    println!(
        "{}",
        serde_json::json!({"mesh": path, "offset": offset, "balls": balls, "seconds": seconds})
    );
}
