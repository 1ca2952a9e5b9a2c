//! The `ballcover` command line: argument parsing, printing and exit codes
//! over the library.

use anyhow::{bail, Context};
use ballcover::mesh::{self, CheckReport, MeshFormat, TriMesh};
use ballcover::{shapes, Settings};
use clap::{Args, Parser, Subcommand};
use std::io::{Read, Write};
use std::path::PathBuf;
use std::process::ExitCode;

const EXIT_CODES: &str = "\
Exit codes:
  0  success (for `check`: the mesh meets the preconditions)
  1  the mesh does not meet the preconditions (closed, manifold, one shell,
     consistently and outwardly oriented, no degenerate faces)
  2  the file could not be read, or the command line is wrong";

/// Cover a closed triangle mesh with a near-minimal set of balls.
///
/// ballcover implements "Approximating Boundary-Triangulated Objects with
/// Balls": the mesh vertices are sampled, balls are centred at their inner
/// Voronoi poles, and a set-cover solver picks few of them, with a proof of
/// how far from minimal the result can be. Lengths are in the mesh's units.
#[derive(Parser, Debug)]
#[command(name = "ballcover", version, after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check that a mesh meets the paper's preconditions and report its
    /// measures and every defect with its location.
    ///
    /// The mesh must be one closed, edge- and vertex-manifold triangle
    /// surface, consistently wound with outward normals (positive volume),
    /// without degenerate or duplicate faces. Tunnels (genus > 0) are fine.
    #[command(after_help = EXIT_CODES)]
    Check(CheckArgs),
    /// Compute the candidate balls: one per inner Voronoi pole of the mesh
    /// vertices (plus radius-zero balls for points without a pole), grown by
    /// the offset, and print statistics of the stage.
    #[command(after_help = EXIT_CODES)]
    Candidates(CandidatesArgs),
    /// Run ballcover on a built-in shape (a trefoil-knot tube, 4,320
    /// vertices) that needs no input file.
    #[command(after_help = EXIT_CODES)]
    Demo(DemoArgs),
}

#[derive(Args, Debug)]
struct InputArgs {
    /// The mesh file: OBJ, STL (ASCII or binary), PLY (ASCII or binary) or
    /// OFF. `-` reads standard input (then --format is required).
    mesh: PathBuf,
    /// The file format, when the extension does not tell (or for `-`).
    #[arg(long, value_name = "obj|stl|ply|off")]
    format: Option<MeshFormat>,
    /// Accept a mesh whose only defect is inward orientation (negative
    /// volume) by flipping every triangle. Never done without this flag.
    #[arg(long)]
    fix_orientation: bool,
}

#[derive(Args, Debug)]
struct CheckArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Print the report as JSON on standard output instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct CandidatesArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Offset epsilon added to every ball's radius: a percentage of the
    /// longest bounding-box edge (`1%`) or a length in mesh units (`0.002`).
    #[arg(
        long,
        default_value = "1%",
        value_name = "EPS",
        allow_hyphen_values = true
    )]
    offset: ballcover::settings::Offset,
    /// Also label every Voronoi vertex and compare each label with an
    /// independent inside test (ray parity over a BVH); slower.
    #[arg(long)]
    check_labels: bool,
    /// Print the statistics as JSON on standard output instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct DemoArgs {
    /// Print the report as JSON on standard output instead of text.
    #[arg(long)]
    json: bool,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // clap prints help and version on stdout with exit 0, usage
            // errors on stderr with exit 2, as documented.
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Check(args) => check(args),
        Command::Candidates(args) => candidates(args),
        Command::Demo(args) => demo(args),
    }
}

/// Reads the mesh named on the command line (a path or `-`).
fn read_input(input: &InputArgs, settings: &Settings) -> anyhow::Result<TriMesh> {
    if input.mesh.as_os_str() == "-" {
        let Some(format) = input.format else {
            bail!("reading a mesh from standard input (`-`) needs --format obj|stl|ply|off");
        };
        let limit = settings.limits.max_file_bytes;
        let mut bytes = Vec::new();
        std::io::stdin()
            .take(limit.saturating_add(1))
            .read_to_end(&mut bytes)
            .context("cannot read standard input")?;
        if bytes.len() as u64 > limit {
            bail!("<stdin>: input is larger than the limit of {limit} bytes");
        }
        Ok(mesh::read_bytes(
            &bytes,
            format,
            "<stdin>",
            &settings.limits,
        )?)
    } else {
        Ok(mesh::read_path(
            &input.mesh,
            input.format,
            &settings.limits,
        )?)
    }
}

fn settings_for(input: &InputArgs) -> anyhow::Result<Settings> {
    let settings = Settings {
        fix_orientation: input.fix_orientation,
        ..Settings::default()
    };
    settings.validate()?;
    Ok(settings)
}

/// Validates, applying `--fix-orientation` when it is asked for and is the
/// only repair needed.
fn checked_report(mesh: TriMesh, settings: &Settings) -> CheckReport {
    match mesh::ValidMesh::new(mesh, settings) {
        Ok(valid) => valid.report().clone(),
        Err(invalid) => *invalid.report,
    }
}

fn check(args: CheckArgs) -> anyhow::Result<ExitCode> {
    let settings = settings_for(&args.input)?;
    let mesh = read_input(&args.input, &settings)?;
    let report = checked_report(mesh, &settings);
    print_report(&report, args.json)?;
    Ok(verdict_code(&report))
}

/// Reads and validates the input; an invalid mesh ends the command with
/// its report on stderr and exit code 1.
fn valid_input(
    input: &InputArgs,
    settings: &Settings,
) -> anyhow::Result<Result<mesh::ValidMesh, ExitCode>> {
    let m = read_input(input, settings)?;
    match mesh::ValidMesh::new(m, settings) {
        Ok(v) => Ok(Ok(v)),
        Err(invalid) => {
            eprintln!("error: {invalid}");
            Ok(Err(ExitCode::from(1)))
        }
    }
}

fn candidates(args: CandidatesArgs) -> anyhow::Result<ExitCode> {
    let mut settings = settings_for(&args.input)?;
    settings.offset = args.offset;
    settings.check_labels = args.check_labels;
    settings.validate()?;
    let mesh = match valid_input(&args.input, &settings)? {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    let c = ballcover::candidates::candidates(&mesh, &settings)?;
    let s = &c.stats;
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, s)?;
        writeln!(out)?;
    } else {
        writeln!(out, "mesh               {}", mesh.report().source)?;
        writeln!(out, "points             {}", s.points)?;
        writeln!(
            out,
            "voronoi vertices   {} finite ({:.2} per point)",
            s.voronoi_vertices,
            s.voronoi_vertices as f64 / s.points as f64
        )?;
        writeln!(
            out,
            "labelled           {} ({} inside), in {} rounds",
            s.labelled_vertices, s.inside_vertices, s.rounds
        )?;
        writeln!(
            out,
            "  decided by       bounding box {}, convex hull {}, at the point {}, a hit triangle {}, Lemma 2 {}",
            s.labels.bounding_box, s.labels.convex_hull, s.labels.at_point, s.labels.hit_triangle, s.labels.lemma2
        )?;
        writeln!(out, "points w/o pole    {}", s.poleless_points)?;
        writeln!(
            out,
            "offset             {} ({:.6}% of the longest box edge)",
            s.eps, s.offset_percent
        )?;
        writeln!(out, "candidates |B_eps| {}", s.candidates)?;
        if let Some(ch) = &s.label_check {
            writeln!(
                out,
                "label check        {} compared, {} disagree ({} we call inside; {} next to a self-intersection), {} near the surface, {} undecided, {} search mismatches",
                ch.compared, ch.disagreements, ch.inside_but_oracle_outside, ch.near_self_intersection, ch.near_surface, ch.undecided, ch.search_mismatches
            )?;
        }
        let t = &s.timings_ms;
        writeln!(
            out,
            "time (ms)          delaunay {:.1}, labels and poles {:.1}, balls {:.1}, check {:.1}",
            t.delaunay, t.label, t.candidates, t.check
        )?;
    }
    let disagree = s
        .label_check
        .as_ref()
        .is_some_and(|c| c.disagreements > 0 || c.search_mismatches > 0);
    Ok(ExitCode::from(if disagree { 1 } else { 0 }))
}

fn demo(args: DemoArgs) -> anyhow::Result<ExitCode> {
    let settings = Settings::default();
    let report = checked_report(shapes::demo_shape(), &settings);
    print_report(&report, args.json)?;
    Ok(verdict_code(&report))
}

fn verdict_code(report: &CheckReport) -> ExitCode {
    ExitCode::from(if report.valid { 0 } else { 1 })
}

fn print_report(report: &CheckReport, json: bool) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    if json {
        serde_json::to_writer_pretty(&mut out, report)?;
        writeln!(out)?;
    } else {
        out.write_all(report_text(report).as_bytes())?;
    }
    Ok(())
}

fn report_text(r: &CheckReport) -> String {
    let yes_no = |b: bool| if b { "yes" } else { "no" };
    let p = |v: [f64; 3]| format!("({:.6}, {:.6}, {:.6})", v[0], v[1], v[2]);
    let mut s = String::new();
    s += &format!("mesh               {}\n", r.source);
    s += &format!(
        "vertices           {} ({} records in the file",
        r.vertices, r.stored_vertices
    );
    if r.merged_vertices > 0 {
        s += &format!(
            "; {} merged with a vertex closer than the merge tolerance",
            r.merged_vertices
        );
    }
    if r.snapped_coordinates > 0 {
        s += &format!("; {} tiny coordinates set to zero", r.snapped_coordinates);
    }
    s += ")\n";
    s += &format!(
        "triangles          {} (from {} face records)\n",
        r.triangles, r.stored_faces
    );
    s += &format!("edges              {}\n", r.edges);
    s += &format!(
        "bounding box       {} to {}\n",
        p(r.bbox_min),
        p(r.bbox_max)
    );
    s += &format!("longest box edge   {:.6}\n", r.bbox_longest_edge);
    s += &format!("longest mesh edge  {:.6}  (L)\n", r.longest_edge);
    s += &format!("surface area       {:.6}\n", r.surface_area);
    s += &format!("volume             {:.6}\n", r.volume);
    s += &format!("shells             {}\n", r.shells);
    let genus = r.genus.map_or(
        "- (needs a closed manifold single shell)".to_string(),
        |g| g.to_string(),
    );
    s += &format!("genus              {genus}\n");
    s += &format!(
        "closed {}, manifold {}, oriented {}\n",
        yes_no(r.closed),
        yes_no(r.manifold),
        yes_no(r.oriented)
    );
    if r.self_intersecting_triangles > 0 {
        s += &format!(
            "warning            {} triangles cross other triangles (inside is ill-defined there)\n",
            r.self_intersecting_triangles
        );
    }
    if r.orientation_fixed {
        s += "orientation        was inward; every triangle flipped (--fix-orientation)\n";
    }
    if r.valid {
        s += "verdict            valid: the mesh meets ballcover's preconditions\n";
    } else {
        s += &format!(
            "verdict            INVALID: {} kind(s) of defect\n",
            r.defects.len()
        );
        for d in &r.defects {
            s += &format!(
                "  {} x{}: {}\n      first at {}\n",
                d.kind, d.count, d.message, d.first
            );
        }
    }
    s
}
