//! Pictures of the shared bunny (1% and 3%, balls over the mesh and beside
//! it) and dragon (1%, beside it, as the paper's Figure 4), with the time of
//! each render, into `$BALLCOVER_PICTURES` (default: the temporary folder).
//!
//! `cargo run --release --example pictures [bunny|dragon]` (default both).
//! The meshes come from the shared data folder (see `ballcover::testdata`).

use ballcover::export::{self, render, RenderOptions, Up};
use ballcover::mesh::{self, ValidMesh};
use ballcover::pipeline::approx;
use ballcover::settings::Offset;
use ballcover::{testdata, Settings};
use std::path::PathBuf;

fn picture(
    rel: &str,
    percent: f64,
    up: Up,
    views: &[(&str, bool)],
    dir: &std::path::Path,
) -> Result<(), Box<dyn std::error::Error>> {
    let s = Settings {
        offset: Offset::Percent(percent),
        quality: None,
        ..Settings::default()
    };
    let v = ValidMesh::new(mesh::load(&testdata::mesh_path(rel), None, &s)?, &s)?;
    let a = approx(&v, &s)?;
    println!(
        "{rel} at {percent}%: {} triangles, {} candidates, {} balls (lower bound {})",
        v.mesh().triangles.len(),
        a.report.candidates,
        a.balls.len(),
        a.report.lower_bound
    );
    let stem = std::path::Path::new(rel)
        .file_stem()
        .and_then(|x| x.to_str())
        .unwrap_or("mesh");
    for &(name, side_by_side) in views {
        let opts = RenderOptions {
            up,
            side_by_side,
            ..Default::default()
        };
        let t = std::time::Instant::now();
        let img = render(v.mesh(), &a.balls, &opts)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let p = dir.join(format!("{stem}_{percent}pct_{name}.png"));
        export::write_png(&p, &img, &[])?;
        println!("  {name}: {ms:.0} ms -> {}", p.display());
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let which = std::env::args().nth(1).unwrap_or_default();
    let dir = std::env::var_os("BALLCOVER_PICTURES")
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    if which.is_empty() || which == "bunny" {
        for percent in [1.0, 3.0] {
            picture(
                "organic/bunny_closed_34834v.obj",
                percent,
                Up::Z,
                &[("over", false), ("side", true)],
                &dir,
            )?;
        }
    }
    if which.is_empty() || which == "dragon" {
        picture(
            "organic/dragon_closed_50000v.obj",
            1.0,
            Up::Y,
            &[("side", true)],
            &dir,
        )?;
    }
    Ok(())
}
