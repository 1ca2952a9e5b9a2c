//! The `ballcover` command line: argument parsing, printing and exit codes
//! over the library.

use anyhow::{bail, Context};
use ballcover::export::SourceInfo;
use ballcover::mesh::{self, CheckReport, MeshFormat, TriMesh};
use ballcover::settings::{display_number, Offset};
use ballcover::{shapes, Settings};
use clap::{Args, Parser, Subcommand};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const EXIT_CODES: &str = "\
Exit codes (each command's --help lists its own):
  0  success: the mesh meets the preconditions; for `verify`, the cover is valid
  1  the mesh does not meet the preconditions (closed, manifold, one shell,
     consistently and outwardly oriented, no degenerate faces); for `verify`,
     also: a vertex or triangle is uncovered or a centre is outside the mesh;
     for `candidates --check-labels`, a label check failed; for `batch`,
     some mesh failed (the summary says which; the others were done)
  2  a file could not be read or written, or the command line is wrong
  3  internal error (`approx`, `table`, `render`, `demo`, `batch`): the balls failed
     their own independent check, or a proven lower bound exceeds the cover
     found (a bug: the message says which; no ball file is written)";

const CHECK_EXIT_CODES: &str = "\
Exit codes:
  0  the mesh meets the preconditions
  1  the mesh does not meet them (the report lists every defect)
  2  the file could not be read, or the command line is wrong";

const CANDIDATES_EXIT_CODES: &str = "\
Exit codes:
  0  success (with --check-labels: every label agrees)
  1  the mesh does not meet the preconditions, or (--check-labels) a label
     disagrees with the oracle or with the pole search
  2  the file could not be read, or the command line is wrong";

const APPROX_EXIT_CODES: &str = "\
Exit codes:
  0  success: the balls cover the target and passed the independent check
  1  the mesh does not meet the preconditions
  2  a file could not be read or the output cannot be written (checked
     before any work), or the command line is wrong
  3  internal error: the balls failed their own independent check, or a
     proven lower bound exceeds the cover found (a bug: the message says
     which; no ball file is written)";

const TABLE_EXIT_CODES: &str = "\
Exit codes:
  0  success
  1  the mesh does not meet the preconditions
  2  the file could not be read, the plot cannot be written (checked before
     any work), or the command line is wrong
  3  internal error: at some offset a proven lower bound exceeds the cover
     found (a bug: the row says which bound)";

const VERIFY_EXIT_CODES: &str = "\
Exit codes:
  0  every vertex is covered (with --cover surface: every triangle lies in one
     ball) and every centre is inside the mesh
  1  a vertex or triangle is uncovered, a centre is outside, or the mesh is
     invalid
  2  a file could not be read, or the command line is wrong";

const RENDER_EXIT_CODES: &str = "\
Exit codes:
  0  the picture was written
  1  the mesh does not meet the preconditions
  2  a file could not be read, the picture cannot be written (checked before
     any work; PNG only), or the command line is wrong
  3  internal error (without a ball file): the computed balls failed their
     own independent check (nothing is written)";

const DEMO_EXIT_CODES: &str = "\
Exit codes:
  0  the demo's cover verified and the picture was written
  1  the cover did not verify (a bug)
  2  the picture cannot be written (checked before any work; PNG only), or
     the command line is wrong
  3  internal error: the balls failed the pipeline's own check (a bug)";

/// Cover a closed triangle mesh with a near-minimal set of balls.
///
/// ballcover implements "Approximating Boundary-Triangulated Objects with
/// Balls": the mesh vertices are sampled, balls are centred at their inner
/// Voronoi poles, and a set-cover solver picks few of them, with a proof of
/// how far from minimal the result can be. Lengths are in the mesh's units.
#[derive(Parser, Debug)]
#[command(name = "ballcover", version, after_help = EXIT_CODES)]
struct Cli {
    /// No progress display on stderr (it is also off when stderr is not a
    /// terminal).
    #[arg(long, short = 'q', global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

/// A spinner on stderr naming the current stage; drawn only when stderr is
/// a terminal and `--quiet` is not given.
struct Progress(Option<indicatif::ProgressBar>);

impl Progress {
    fn new(quiet: bool) -> Self {
        use std::io::IsTerminal;
        if quiet || !std::io::stderr().is_terminal() {
            return Progress(None);
        }
        let bar = indicatif::ProgressBar::new_spinner();
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
        Progress(Some(bar))
    }

    fn stage(&self, what: &str) {
        if let Some(b) = &self.0 {
            b.set_message(what.to_string());
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}

thread_local! {
    static PROGRESS: std::cell::RefCell<Option<Progress>> = const { std::cell::RefCell::new(None) };
}

/// Removes the spinner before results are printed.
fn finish_progress() {
    PROGRESS.with(|p| p.borrow_mut().take());
}

/// Turns the spinner, if there is one, into a bar over `len` steps named
/// `what`, and returns a handle that threads can advance.
fn progress_bar(len: u64, what: &str) -> Option<indicatif::ProgressBar> {
    PROGRESS.with(|p| {
        let p = p.borrow();
        let bar = p.as_ref()?.0.as_ref()?.clone();
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{spinner} {prefix} [{bar:30}] {pos}/{len} {msg}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(what.to_string());
        bar.set_length(len);
        bar.set_position(0);
        bar.set_message(String::new());
        Some(bar)
    })
}

/// Names the current stage on the spinner, if there is one.
fn stage(what: &str) {
    PROGRESS.with(|p| {
        if let Some(p) = p.borrow().as_ref() {
            p.stage(what);
        }
    });
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check that a mesh meets the paper's preconditions and report its
    /// measures and every defect with its location.
    ///
    /// The mesh must be one closed, edge- and vertex-manifold triangle
    /// surface, consistently wound with outward normals (positive volume),
    /// without degenerate or duplicate faces. Tunnels (genus > 0) are fine.
    #[command(after_help = CHECK_EXIT_CODES)]
    Check(CheckArgs),
    /// Compute the candidate balls: one per inner Voronoi pole of the mesh
    /// vertices (plus radius-zero balls for points without a pole), grown by
    /// the offset, and print statistics of the stage.
    #[command(after_help = CANDIDATES_EXIT_CODES)]
    Candidates(CandidatesArgs),
    /// Run the whole pipeline: candidate balls, then a near-minimal subset
    /// that covers every vertex (the paper's hybrid set cover), with proven
    /// bounds on how far from optimal it is.
    #[command(after_help = APPROX_EXIT_CODES)]
    Approx(ApproxArgs),
    /// Print the paper's table (Tables 1 and 2): for each offset, the
    /// pure greedy count, the hybrid count, the three overhead bounds (LP,
    /// Theorem 3, Theorem 4) and |B_eps|. The poles are computed once.
    #[command(after_help = TABLE_EXIT_CODES)]
    Table(TableArgs),
    /// Check a ball file against a mesh independently of the pipeline:
    /// every vertex covered (brute force) and every centre inside the mesh
    /// (an independent ray-parity test). Exit 0 only if both hold.
    #[command(after_help = VERIFY_EXIT_CODES)]
    Verify(VerifyArgs),
    /// Draw the mesh with its balls to a PNG (like the paper's Figures 3
    /// and 4): balls shaded over the mesh, or beside it. Without a ball
    /// file, computes the balls as `approx` does first.
    #[command(after_help = RENDER_EXIT_CODES)]
    Render(RenderArgs),
    /// Run ballcover on a built-in shape (a trefoil-knot tube, 4,320
    /// vertices) that needs no input file.
    #[command(after_help = DEMO_EXIT_CODES)]
    Demo(DemoArgs),
    /// Cover every link of a robot (URDF) with balls in the link's own
    /// frame, and write a spherized URDF, cuRobo `collision_spheres.yml`,
    /// an SRDF fragment, a one-ball-per-link URDF and `balls.json` to a
    /// folder.
    #[command(after_help = ROBOT_EXIT_CODES)]
    Robot(RobotArgs),
    /// Cover many meshes in one run, as `approx` covers each: one output
    /// per mesh in OUT_DIR, `summary.csv` and `summary.jsonl` there, meshes
    /// in parallel, outputs that are up to date skipped.
    ///
    /// INPUTS are mesh files, folders (searched recursively for .obj, .stl,
    /// .ply and .off; hidden entries and OUT_DIR skipped) and list files:
    /// `@FILE`, or any file ending in .txt or .lst, with one mesh or folder
    /// per line, relative to the list's folder (blank lines and `#` lines
    /// skipped). Each output is the mesh's path below the deepest folder
    /// that holds every mesh, with the format's extension
    /// (`OUT_DIR/organic/bunny.json`); meshes that would share a name keep
    /// their own extension too (`a.obj.json`, `a.off.json`).
    ///
    /// Resumable: beside each output a stamp (`.NAME.batch.json`) records
    /// the settings' hash, the mesh's size and content hash, and the
    /// output's; a mesh whose stamp matches, whose output is intact and not
    /// older than the mesh, is `skipped` (--force redoes it). A mesh that
    /// fails is reported with its error and the others go on; it has no
    /// output afterwards.
    ///
    /// --jobs meshes run at a time (default: the number of cores), the
    /// largest files first; each mesh's own parallel work shares the same
    /// --jobs threads, so the cores are never oversubscribed. Rows are in
    /// input order whatever --jobs is. --time-limit applies to each mesh.
    #[command(after_help = BATCH_EXIT_CODES)]
    Batch(BatchArgs),
}

const BATCH_EXIT_CODES: &str = "\
Exit codes:
  0  every mesh is covered (`ok`) or its output was up to date (`skipped`)
  1  some mesh failed (it could not be read, does not meet the
     preconditions, or its output could not be written): the summary and
     standard error say which and why; the others were done
  2  the command line is wrong, an input folder or list cannot be read, no
     mesh was found, or OUT_DIR or the summary cannot be written
  3  some mesh hit an internal error (its balls failed their own check, a
     proven bound exceeded the cover, or the pipeline panicked: a bug);
     the others were done";

#[derive(Args, Debug)]
struct BatchArgs {
    /// Mesh files, folders and list files (`@FILE`, or a .txt / .lst file).
    #[arg(required = true, value_name = "INPUTS")]
    inputs: Vec<PathBuf>,
    /// The output folder (created if missing).
    #[arg(short = 'o', long, value_name = "OUT_DIR")]
    output: PathBuf,
    #[command(flatten)]
    read: ReadArgs,
    #[command(flatten)]
    compute: ComputeArgs,
    /// Format of every ball file, as for `approx --to`: json (with the
    /// report, the settings and the source mesh's hash), txt, csv, sph,
    /// yaml, urdf, ply, obj, gltf, glb.
    #[arg(long = "to", default_value = "json", value_name = "FORMAT")]
    to: ballcover::export::Format,
    /// Link name for the yaml and urdf formats.
    #[arg(long, default_value = "base_link", value_name = "NAME")]
    link: String,
    /// Meshes at a time, and threads in all. Default: the number of cores.
    #[arg(long, short = 'j', value_name = "N", value_parser = ballcover::settings::parse_count)]
    jobs: Option<usize>,
    /// Redo every mesh, even those whose output is up to date.
    #[arg(long)]
    force: bool,
    /// Print the summary's JSON lines on standard output instead of the
    /// table.
    #[arg(long)]
    json: bool,
}

const ROBOT_EXIT_CODES: &str = "\
Exit codes:
  0  success: every covered link's balls passed the independent check
  1  the URDF or a link's solid is refused (malformed XML, a joint to a
     missing link, a mesh with an empty solid)
  2  a file could not be read or written (a missing mesh, an unknown
     package), or the command line is wrong
  3  internal error: a link's balls failed their own independent check";

#[derive(Args, Debug)]
struct RobotArgs {
    /// The robot description (URDF).
    urdf: PathBuf,
    /// Output folder (created if missing): NAME_spherized.urdf,
    /// NAME_spherized_1.urdf, collision_spheres.yml, NAME_spheres.srdf,
    /// balls.json. Nothing is written when an error occurs.
    #[arg(short = 'o', long, value_name = "DIR")]
    output: Option<PathBuf>,
    /// Which elements are covered: `collision` (visual for a link without
    /// collision) or `visual` (collision for a link without visual).
    #[arg(long, default_value = "collision", value_name = "collision|visual")]
    geometry: String,
    /// Offset of every link: a percentage of the link's longest box edge
    /// (`1%`) or a length in metres (`0.005`, `5mm`, `0.5cm`, `0.005m`).
    #[arg(long, default_value = "1%", value_name = "EPS",
          value_parser = |s: &str| ballcover::robot::parse_length(s).map_err(|e| e.to_string()))]
    offset: Offset,
    /// A total ball budget for the robot: one common offset in metres for
    /// every link without an override, the smallest whose total is at most N.
    #[arg(long, value_name = "N", value_parser = ballcover::settings::parse_count)]
    count: Option<usize>,
    /// A ball count for one link (repeatable): LINK=N.
    #[arg(long = "link-count", value_name = "LINK=N")]
    link_count: Vec<String>,
    /// An offset for one link (repeatable): LINK=LEN, as for --offset.
    #[arg(long = "link-offset", value_name = "LINK=LEN")]
    link_offset: Vec<String>,
    /// Leave a link as it is (repeatable).
    #[arg(long = "skip-link", value_name = "LINK")]
    skip_link: Vec<String>,
    /// Skip (and report) links whose mesh file is missing instead of failing.
    #[arg(long)]
    skip_missing: bool,
    /// Where `package://NAME/...` leads (repeatable): NAME=DIR. Then the
    /// folders of ROS_PACKAGE_PATH are searched for a folder NAME.
    #[arg(long = "package", value_name = "NAME=DIR")]
    package: Vec<String>,
    /// What must be covered: `vertices` or `surface`, as for `approx --cover`.
    #[arg(long, default_value = "vertices", value_name = "vertices|surface")]
    cover: ballcover::settings::CoverTarget,
    #[command(flatten)]
    solver: SolverArgs,
    /// Reuse the links of DIR/balls.json (an earlier output folder) whose
    /// mesh files, elements and settings are unchanged; the table marks
    /// them `cached`.
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// Print the result as JSON on standard output instead of the table.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct InputArgs {
    /// The mesh file: OBJ, STL (ASCII or binary), PLY (ASCII or binary) or
    /// OFF. `-` reads standard input (then --format is required).
    mesh: PathBuf,
    #[command(flatten)]
    read: ReadArgs,
}

/// How a mesh is read and which mesh is accepted; shared by every command
/// that reads meshes (`batch` applies them to each).
#[derive(Args, Debug)]
struct ReadArgs {
    /// The file format, when the extension does not tell (or for `-`).
    #[arg(long, value_name = "obj|stl|ply|off")]
    format: Option<MeshFormat>,
    /// Accept a mesh whose only defect is inward orientation (negative
    /// volume) by flipping every triangle, also with `--inside exact`
    /// (`auto` flips it anyway, and says so).
    #[arg(long)]
    fix_orientation: bool,
    /// How inside is decided. `auto`: the paper's exact ray shooting for
    /// one closed, manifold, outward shell that does not cross itself
    /// (after dropping degenerate and repeated faces), else the generalized
    /// winding number, which takes several shells (their union), holes,
    /// non-manifold edges, flipped and self-intersecting shells. `exact`: refuse any mesh the paper's method does not take.
    /// `winding`: the winding number for every mesh.
    #[arg(long, value_name = "auto|exact|winding", default_value = "auto")]
    inside: ballcover::settings::InsideChoice,
    /// Multiply every coordinate by this on reading (`0.001` turns a mesh
    /// in millimetres into metres); the report and every output are in
    /// the scaled units.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    scale: f64,
}

#[derive(Args, Debug)]
struct CheckArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Also look for triangles that cross other triangles (a warning, not
    /// a defect: inside is ill-defined next to them).
    #[arg(long)]
    self_intersections: bool,
    /// Print the report as JSON on standard output instead of text.
    #[arg(long)]
    json: bool,
}

/// The offset option shared by the commands that compute balls.
#[derive(Args, Debug)]
struct OffsetArg {
    /// The paper's offset epsilon, added to the radius of every candidate
    /// ball (larger offsets allow fewer balls): a percentage of the longest
    /// bounding-box edge (`1%`) or a length in mesh units (`0.002`).
    #[arg(
        long,
        default_value = "1%",
        value_name = "EPS",
        allow_hyphen_values = true
    )]
    offset: Offset,
}

/// The set-cover engine and its time budgets, shared by the commands that
/// compute balls.
#[derive(Args, Debug)]
struct SolverArgs {
    /// The exact and LP engine: `rust` (branch and bound with Lagrangian
    /// bounds, always built) or `highs` (the HiGHS integer program and LP:
    /// stronger bounds, slower; needs a build with `--features highs`).
    #[arg(long, default_value = "rust", value_name = "rust|highs")]
    engine: ballcover::cover::Engine,
    /// With `--engine highs`: wall-clock limit of each HiGHS solve, in
    /// seconds (reaching it is reported, never an error). Default 5.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true,
          value_parser = ballcover::settings::parse_seconds)]
    highs_time_limit: Option<f64>,
    /// Wall-clock limit of all the set covers of the command together, in
    /// seconds (every `--count` step and every `table` row gets what is
    /// left): when it is reached the rest is finished greedily, and the
    /// report says so. Given to `approx`, `render` or `batch` without
    /// `--count`, it also turns on the anytime mode: the cover's budget is
    /// spent improving the cover (large-neighbourhood search) and the
    /// lower bound (an interior-point LP), each improvement printed on
    /// standard error with the best count and bound. Default 60 (without
    /// the anytime mode).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true,
          value_parser = ballcover::settings::parse_seconds)]
    time_limit: Option<f64>,
}

impl SolverArgs {
    /// Puts the engine and its budgets into `settings` (through the
    /// library's [`ballcover::settings::SolverOptions`], as Python does);
    /// prints the warning a HiGHS time limit without HiGHS gets.
    fn apply(&self, settings: &mut Settings) -> anyhow::Result<()> {
        let options = ballcover::settings::SolverOptions {
            engine: self.engine,
            time_limit_s: self
                .time_limit
                .unwrap_or(ballcover::cover::CoverSettings::default().time_limit_s),
            highs_time_limit_s: self.highs_time_limit,
            anytime: false,
        };
        if let Some(w) = options.apply(settings)? {
            eprintln!("warning: {w}");
        }
        Ok(())
    }
}

#[derive(Args, Debug)]
struct CandidatesArgs {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    eps: OffsetArg,
    /// Also label every Voronoi vertex by ray shooting and compare each
    /// label with an independent inside test (ray parity over a BVH) and
    /// with the label the pole search used; slower. Any disagreement or
    /// mismatch fails the check: exit 1.
    #[arg(long)]
    check_labels: bool,
    /// Print the statistics as JSON on standard output instead of text.
    #[arg(long)]
    json: bool,
}

/// What to compute: an offset or a ball count, and the cover target;
/// shared by `approx` and `render`.
#[derive(Args, Debug)]
struct ComputeArgs {
    #[command(flatten)]
    eps: OffsetArg,
    /// Instead of an offset: the smallest offset whose result has at most
    /// this many balls (a search over the offset; the poles are computed
    /// once). Reports the offset found.
    #[arg(long, value_name = "N", conflicts_with = "offset", allow_hyphen_values = true,
          value_parser = ballcover::settings::parse_count)]
    count: Option<usize>,
    /// What must be covered: `vertices` (the paper's problem) or `surface`
    /// (every point of every triangle: each triangle's corners lie in one
    /// common ball; triangles no candidate contains get a ball of their own).
    #[arg(long, default_value = "vertices", value_name = "vertices|surface")]
    cover: ballcover::settings::CoverTarget,
    #[command(flatten)]
    sampling: SamplingArgs,
    #[command(flatten)]
    solver: SolverArgs,
    /// The most memory the set cover may take: before its incidence matrix
    /// is built, the peak is estimated (from the points of a sample of the
    /// candidate balls) and a job above the limit is refused, with the
    /// offset that would fit. A size (`8G`, `500M`, bytes; powers of 1024),
    /// `off`, or `auto`: 90% of the memory available (MemAvailable in
    /// /proc/meminfo) when the check runs.
    #[arg(long, default_value = "auto", value_name = "auto|off|SIZE")]
    memory_limit: ballcover::settings::MemoryLimit,
}

/// How densely the surface is sampled, and whether surface-cover balls
/// shrink; shared by `approx`, `render` and `table`.
#[derive(Args, Debug)]
struct SamplingArgs {
    /// Split every edge longer than this at its midpoint before computing
    /// the poles (the surface does not move; the report says how many points
    /// were added): a percentage of the longest bounding-box edge (`1%`) or a
    /// length. `auto`: with `--cover surface` 1.5 times the offset (at 1
    /// every triangle would lie in the grown pole ball of each of its
    /// corners), grown where that would add more than 30,000 points, and
    /// finer where it would leave fewer than 3,000; with `--cover vertices`
    /// off.
    /// `off`: the vertices as they are.
    #[arg(
        long,
        default_value = "auto",
        value_name = "auto|off|LEN",
        allow_hyphen_values = true
    )]
    spacing: ballcover::settings::Spacing,
    /// With `--cover surface`: keep every chosen ball at the paper's radius
    /// (pole radius plus offset) and pole, instead of tightening it (moved
    /// to a better pole, shrunk to the parts of the surface no other ball
    /// holds; balls that need none are dropped).
    #[arg(long)]
    no_shrink: bool,
    /// With `--cover surface`: keep every chosen ball at the pole it was
    /// grown from (it still shrinks) instead of moving it to the inner pole
    /// that holds its share of the surface with the least of it outside.
    #[arg(long)]
    no_fit: bool,
}

impl SamplingArgs {
    fn apply(&self, settings: &mut Settings) {
        settings.spacing = self.spacing;
        settings.shrink = !self.no_shrink;
        settings.fit = !self.no_fit;
    }
}

#[derive(Args, Debug)]
struct ApproxArgs {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    compute: ComputeArgs,
    /// Write the chosen balls to this file (JSON: `balls` as a list of
    /// `{"center": [x, y, z], "radius": r}`, plus the source mesh with its
    /// hash, the ballcover version, the settings and the report). Written
    /// whole or not at all; checked before any work. `-` writes to standard
    /// output (JSON unless --to says otherwise; the report then goes to
    /// standard error).
    #[arg(short = 'o', long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Format of the ball file: json, txt, csv (`x y z r` lines), sph
    /// (SphereTree), yaml (cuRobo collision spheres), urdf (a link with one
    /// collision sphere per ball), ply, obj, gltf, glb (meshes of the balls).
    /// Default: from the extension of -o (JSON for `-`).
    #[arg(long = "to", value_name = "FORMAT")]
    to: Option<ballcover::export::Format>,
    /// Link name for the yaml and urdf formats.
    #[arg(long, default_value = "base_link", value_name = "NAME")]
    link: String,
    /// Print the report as JSON on standard output (standard error with
    /// `-o -`) instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct TableArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Offsets, comma separated, each as for `approx --offset`: a percentage
    /// of the longest bounding-box edge (`1%`) or a length in mesh units
    /// (`0.002`). The default is the paper's rows.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "EPS,EPS,...",
        allow_hyphen_values = true,
        default_value = "0.00001%,0.0001%,0.001%,0.01%,0.1%,1%,2%,3%"
    )]
    offsets: Vec<Offset>,
    /// What must be covered: `vertices` (the paper's problem) or `surface`
    /// (every triangle inside one ball), as for `approx --cover`.
    #[arg(long, default_value = "vertices", value_name = "vertices|surface")]
    cover: ballcover::settings::CoverTarget,
    /// Also measure the quality of every row's balls (vertex and sampled
    /// surface coverage, protrusion, volume ratio): slower, so off by
    /// default.
    #[arg(long)]
    metrics: bool,
    /// Also plot the ball counts (greedy, hybrid, best lower bound)
    /// against the offset, on a log axis, to this PNG (checked before any
    /// work).
    #[arg(long, value_name = "PNG")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    sampling: SamplingArgs,
    #[command(flatten)]
    solver: SolverArgs,
    /// Print the rows as JSON on standard output instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct VerifyArgs {
    #[command(flatten)]
    input: InputArgs,
    /// The ball file: any format `approx -o` writes that holds balls (json,
    /// sph, txt, csv, yaml, urdf), by its extension.
    balls: PathBuf,
    /// What must be covered: `vertices`, or `surface` (every point of every
    /// triangle in some ball: a triangle whose corners lie in one ball lies
    /// in it; any other is cut into parts, as `--spacing` cut it, then at
    /// its midpoints, until each part lies in one ball or a point in no
    /// ball is found; the largest gap found is reported).
    #[arg(long, default_value = "vertices", value_name = "vertices|surface")]
    cover: ballcover::settings::CoverTarget,
    /// With `--cover surface`: the spacing the balls were computed at (as
    /// for `approx --spacing`, a length or a percentage of the longest
    /// bounding-box edge). Default: what a ballcover JSON file records.
    #[arg(long, value_name = "LEN", allow_hyphen_values = true)]
    spacing: Option<Offset>,
    /// Print the result as JSON on standard output instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct RenderArgs {
    #[command(flatten)]
    input: InputArgs,
    /// A ball file to draw (any format `approx -o` writes that holds balls:
    /// json, sph, txt, csv, yaml, urdf). Default: compute the balls, as
    /// `approx` does with the options below.
    balls: Option<PathBuf>,
    /// The PNG to write (PNG only; checked before any work); `-` writes it
    /// to standard output.
    #[arg(short = 'o', long, value_name = "PNG")]
    output: PathBuf,
    #[command(flatten)]
    compute: ComputeArgs,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1024)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 768)]
    height: u32,
    /// View: degrees around the up axis from the front, positive to the right.
    #[arg(long, default_value_t = 35.0, allow_hyphen_values = true)]
    azimuth: f64,
    /// View: degrees above the horizon.
    #[arg(long, default_value_t = 25.0, allow_hyphen_values = true)]
    elevation: f64,
    /// The mesh's up axis: x, y, z, or auto (a flat base at the bottom of
    /// one axis if there is one, else the axis of the middle bounding-box
    /// extent).
    #[arg(long, default_value = "auto", value_name = "auto|x|y|z")]
    up: ballcover::export::Up,
    /// Draw the balls beside the mesh instead of over it.
    #[arg(long)]
    side_by_side: bool,
    /// Print what was drawn (and the report of the balls computed) as JSON
    /// on standard output (standard error with `-o -`) instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct DemoArgs {
    /// Where to write a picture of the result (PNG only; checked before any
    /// work); `-` writes it to standard output. `--picture` is the old
    /// spelling.
    #[arg(
        short = 'o',
        long,
        alias = "picture",
        default_value = "ballcover-demo.png",
        value_name = "PNG"
    )]
    output: PathBuf,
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
            eprintln!("error: {}", error_text(&e));
            let internal = e.chain().any(|c| {
                matches!(
                    c.downcast_ref::<ballcover::pipeline::PipelineError>(),
                    Some(ballcover::pipeline::PipelineError::Unverified { .. })
                )
            });
            ExitCode::from(if internal { 3 } else { 2 })
        }
    }
}

/// The error with its causes, each said once: an error whose message
/// already holds its cause's text (`"write failed: {0}"` over an I/O
/// error) does not get the cause appended again.
fn error_text(e: &anyhow::Error) -> String {
    let mut s = String::new();
    for cause in e.chain() {
        let t = cause.to_string();
        if s.contains(&t) {
            continue;
        }
        if !s.is_empty() {
            s.push_str(": ");
        }
        s.push_str(&t);
    }
    s
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    PROGRESS.with(|p| *p.borrow_mut() = Some(Progress::new(cli.quiet)));
    let result = dispatch(cli);
    PROGRESS.with(|p| p.borrow_mut().take());
    result
}

fn dispatch(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Check(args) => check(args),
        Command::Candidates(args) => candidates(args),
        Command::Approx(args) => approx(args),
        Command::Table(args) => table(args),
        Command::Verify(args) => verify(args),
        Command::Render(args) => render(args),
        Command::Demo(args) => demo(args),
        Command::Robot(args) => robot(args),
        Command::Batch(args) => batch(args),
    }
}

fn batch(args: BatchArgs) -> anyhow::Result<ExitCode> {
    use ballcover::batch::{self, BatchSettings, MeshStatus};
    let mut pipeline = args.read.settings()?;
    args.compute.apply(&mut pipeline)?;
    pipeline.validate()?;
    let settings = BatchSettings {
        pipeline,
        count: args.compute.count,
        mesh_format: args.read.format,
        format: args.to,
        link: args.link.clone(),
        jobs: args.jobs.unwrap_or(0),
        force: args.force,
    };
    stage("finding the meshes");
    let result = batch::plan(&args.inputs, &args.output, &settings).and_then(|plan| {
        for p in &plan.repeated {
            eprintln!(
                "warning: {} is named more than once; it is covered once",
                p.display()
            );
        }
        let bar = progress_bar(plan.meshes.len() as u64, "meshes");
        batch::run_plan(&plan, &args.output, &settings, &|row| {
            if let Some(b) = &bar {
                b.inc(1);
                // The file name alone: a whole path would wrap the line.
                let name = Path::new(&row.mesh)
                    .file_name()
                    .map_or(row.mesh.clone(), |n| n.to_string_lossy().into_owned());
                b.set_message(format!("{} {name}", row.status));
            }
        })
    });
    finish_progress();
    let result = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let mut out = std::io::stdout().lock();
    if args.json {
        for r in &result.rows {
            serde_json::to_writer(&mut out, r)?;
            writeln!(out)?;
        }
    } else {
        let b = |x: Option<usize>| x.map_or("-".to_string(), |v| v.to_string());
        writeln!(
            out,
            "{:<8} {:>7} {:>7} {:>8} {:>8}  mesh",
            "status", "balls", "LB", "points", "seconds"
        )?;
        for r in &result.rows {
            writeln!(
                out,
                "{:<8} {:>7} {:>7} {:>8} {:>8.2}  {}",
                r.status.to_string(),
                b(r.balls),
                b(r.lower_bound),
                b(r.points),
                r.seconds,
                r.mesh
            )?;
        }
        writeln!(
            out,
            "{} meshes: {} ok, {} skipped, {} failed, in {:.1} s with {} jobs",
            result.rows.len(),
            result.count(MeshStatus::Ok),
            result.count(MeshStatus::Skipped),
            result.count(MeshStatus::Failed),
            result.seconds,
            result.jobs
        )?;
        writeln!(
            out,
            "summary written to {} and {}",
            result.summary[0].display(),
            result.summary[1].display()
        )?;
    }
    let warned = result
        .rows
        .iter()
        .filter(|r| !r.warnings.is_empty())
        .count();
    if warned > 0 {
        eprintln!(
            "warning: {warned} meshes have warnings (the summary's `warnings` column says which)"
        );
    }
    for r in &result.rows {
        if let Some(e) = &r.error {
            // Most errors name the file already.
            if e.contains(&r.mesh) {
                eprintln!("error: {e}");
            } else {
                eprintln!("error: {}: {e}", r.mesh);
            }
        }
    }
    Ok(ExitCode::from(if result.internal_error() {
        3
    } else if result.count(MeshStatus::Failed) > 0 {
        1
    } else {
        0
    }))
}

fn split_pair(option: &str, v: &str) -> anyhow::Result<(String, String)> {
    match v.split_once('=') {
        Some((a, b)) if !a.is_empty() && !b.is_empty() => Ok((a.to_string(), b.to_string())),
        _ => bail!("{option} {v}: expected NAME=VALUE"),
    }
}

fn robot(args: RobotArgs) -> anyhow::Result<ExitCode> {
    use ballcover::robot::{self, GeometrySource, RobotSettings};
    let geometry = match args.geometry.as_str() {
        "collision" => GeometrySource::Collision,
        "visual" => GeometrySource::Visual,
        g => bail!("--geometry {g}: expected collision or visual"),
    };
    let mut pipeline = Settings {
        offset: args.offset,
        target: args.cover,
        ..Settings::default()
    };
    args.solver.apply(&mut pipeline)?;
    let mut settings = RobotSettings {
        geometry,
        count: args.count,
        skip_links: args.skip_link.clone(),
        skip_missing: args.skip_missing,
        ros_package_path: std::env::var("ROS_PACKAGE_PATH").ok(),
        cache: args.cache.clone(),
        pipeline,
        ..RobotSettings::default()
    };
    for v in &args.package {
        let (n, d) = split_pair("--package", v)?;
        settings.packages.push((n, PathBuf::from(d)));
    }
    for v in &args.link_count {
        let (n, c) = split_pair("--link-count", v)?;
        settings
            .link_count
            .push((n, ballcover::settings::parse_count(&c)?));
    }
    for v in &args.link_offset {
        let (n, o) = split_pair("--link-offset", v)?;
        settings.link_offset.push((n, robot::parse_length(&o)?));
    }
    stage("reading the URDF");
    let out = robot::Urdf::read(&args.urdf).and_then(|urdf| {
        let bar = progress_bar(urdf.links.len() as u64, "links");
        let result = robot::spherize_with_progress(&urdf, &settings, &|p| {
            let Some(b) = &bar else { return };
            match p {
                robot::RobotProgress::LinkDone(link) => {
                    b.inc(1);
                    b.set_message(format!("{link} done"));
                }
                robot::RobotProgress::CountStep {
                    step,
                    offset,
                    balls,
                    target,
                } => b.set_message(format!(
                    "--count search, step {step}: {balls} balls at {:.3} mm (budget {target})",
                    1e3 * offset
                )),
            }
        })?;
        Ok((urdf, result))
    });
    let out = out.and_then(|(urdf, result)| {
        let written = match &args.output {
            Some(dir) => robot::write::write_outputs(dir, &urdf, &result)?,
            None => Vec::new(),
        };
        Ok((result, written))
    });
    finish_progress();
    let (result, written) = match out {
        Ok(r) => r,
        Err(e) => {
            let internal = match &e {
                robot::RobotError::Pipeline { source, .. } => matches!(
                    **source,
                    ballcover::pipeline::PipelineError::Unverified { .. }
                ),
                _ => false,
            };
            eprintln!("error: {e}");
            return Ok(ExitCode::from(if internal {
                3
            } else if e.is_file_error() {
                2
            } else {
                1
            }));
        }
    };
    if args.json {
        print!("{}", robot::write::balls_json(&result));
    } else {
        print!("{}", robot::write::table(&result));
        for p in &written {
            println!("wrote {}", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

thread_local! {
    /// The bytes' record when the mesh came from standard input (which
    /// cannot be read twice).
    static STDIN_SOURCE: std::cell::RefCell<Option<SourceInfo>> = const { std::cell::RefCell::new(None) };
}

/// Reads the mesh named on the command line (a path or `-`).
fn read_input(input: &InputArgs, settings: &Settings) -> anyhow::Result<TriMesh> {
    stage("reading the mesh");
    if input.mesh.as_os_str() == "-" {
        let Some(format) = input.read.format else {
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
        STDIN_SOURCE.with(|s| *s.borrow_mut() = Some(SourceInfo::of_bytes("<stdin>", &bytes)));
        Ok(mesh::load_bytes(&bytes, format, "<stdin>", settings)?)
    } else {
        Ok(mesh::load(&input.mesh, input.read.format, settings)?)
    }
}

/// The source mesh's record (path, size, content hash) for ball files.
fn source_info(input: &InputArgs) -> anyhow::Result<SourceInfo> {
    if let Some(s) = STDIN_SOURCE.with(|s| s.borrow().clone()) {
        return Ok(s);
    }
    Ok(SourceInfo::of_file(&input.mesh)?)
}

fn settings_for(input: &InputArgs) -> anyhow::Result<Settings> {
    input.read.settings()
}

impl ReadArgs {
    /// The default settings with these reading options.
    fn settings(&self) -> anyhow::Result<Settings> {
        let settings = Settings {
            fix_orientation: self.fix_orientation,
            inside: self.inside,
            scale: self.scale,
            ..Settings::default()
        };
        settings.validate()?;
        Ok(settings)
    }
}

fn check(args: CheckArgs) -> anyhow::Result<ExitCode> {
    let settings = settings_for(&args.input)?;
    let mesh = read_input(&args.input, &settings)?;
    let report = match mesh::ValidMesh::new(mesh, &settings) {
        Ok(valid) => valid.final_report(args.self_intersections),
        Err(invalid) => *invalid.report,
    };
    finish_progress();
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
    stage("checking the mesh");
    let checked = mesh::ValidMesh::new(m, settings);
    stage("Delaunay, labels, poles and the set cover");
    match checked {
        Ok(v) => Ok(Ok(v)),
        Err(invalid) => {
            eprintln!("error: {invalid}");
            Ok(Err(ExitCode::from(1)))
        }
    }
}

/// Says on standard error when the mesh crosses itself: the paper's
/// method assumes a solid bounded by the mesh, and near the crossings
/// inside and outside are ill-defined.
fn warn_if_self_intersecting(mesh: &mesh::ValidMesh) {
    // The winding number is defined across crossings (overlapping shells
    // cross by nature): nothing to warn about there, except why a closed
    // shell did not take the exact path.
    if mesh.inside() == mesh::InsideMethod::Winding {
        if mesh.report().inside_method == Some(mesh::InsideMethod::Exact) {
            let n = mesh.self_intersections().len();
            eprintln!(
                "note: {n} triangles cross other triangles (first: triangle {}): the closed shell \
                 crosses itself, so inside is taken by the generalized winding number (`--inside \
                 exact` forces the paper's ray shooting)",
                mesh.self_intersections()[0]
            );
        }
        return;
    }
    let n = mesh.self_intersections().len();
    if n > 0 {
        eprintln!(
            "warning: {n} triangles cross other triangles (first: triangle {}); inside is ill-defined \
             near them: a ball is centred there only where the rays to all four of its points agree, \
             and where the surface runs inside itself labels can be wrong (compare with \
             `ballcover candidates --check-labels`)",
            mesh.self_intersections()[0]
        );
    }
}

fn candidates(args: CandidatesArgs) -> anyhow::Result<ExitCode> {
    let mut settings = settings_for(&args.input)?;
    settings.offset = args.eps.offset;
    settings.check_labels = args.check_labels;
    settings.validate()?;
    let mesh = match valid_input(&args.input, &settings)? {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    warn_if_offset_too_large(settings.offset, &mesh);
    let c = ballcover::candidates::candidates(&mesh, &settings)?;
    warn_if_self_intersecting(&mesh);
    let s = &c.stats;
    finish_progress();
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
            "  decided by       bounding box {}, convex hull {}, at the point {}, a hit triangle {}, Lemma 2 {}, free Voronoi edges {} (of {} such edges)",
            s.labels.bounding_box, s.labels.convex_hull, s.labels.at_point, s.labels.hit_triangle, s.labels.lemma2, s.labels.free_edges, s.free_edges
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
            if ch.passed {
                writeln!(out, "label check passed (the search's labels are the full labelling's, and the oracle agrees)")?;
            } else {
                writeln!(
                    out,
                    "label check FAILED: {} disagreements with the oracle, {} labels where the pole search differs from the full labelling (exit 1)",
                    ch.disagreements, ch.search_mismatches
                )?;
            }
        }
        let t = &s.timings_ms;
        writeln!(
            out,
            "time (ms)          {:.1} in all: delaunay {:.1} (meanwhile self-intersections and corner tree {:.1}), voronoi cells {:.1}, labels and poles {:.1}, balls {:.1}; check {:.1}",
            t.total, t.delaunay, t.prepare, t.voronoi, t.label, t.candidates, t.check
        )?;
    }
    let disagree = s.label_check.as_ref().is_some_and(|c| !c.passed);
    Ok(ExitCode::from(if disagree { 1 } else { 0 }))
}

/// Standard output, or standard error when standard output carries a
/// file (`-o -`): where the report goes.
fn report_stream(stdout_taken: bool) -> Box<dyn Write> {
    if stdout_taken {
        Box::new(std::io::stderr().lock())
    } else {
        Box::new(std::io::stdout().lock())
    }
}

/// Warns when an offset exceeds the longest bounding-box edge.
fn warn_if_offset_too_large(offset: Offset, mesh: &mesh::ValidMesh) {
    let longest = mesh.report().bbox_longest_edge;
    if offset.exceeds_box(longest) {
        eprintln!(
            "warning: offset {offset} is {}% of the longest bounding-box edge, above 100%: \
             one ball can hold the whole mesh, so the balls say little about its shape",
            display_number(offset.percent(longest))
        );
    }
}

impl ComputeArgs {
    /// Puts the offset, the cover target and the solver options into
    /// `settings`.
    fn apply(&self, settings: &mut Settings) -> anyhow::Result<()> {
        settings.offset = self.eps.offset;
        settings.target = self.cover;
        settings.limits.memory_limit = self.memory_limit;
        self.sampling.apply(settings);
        self.solver.apply(settings)?;
        if self.solver.time_limit.is_some() && self.count.is_none() {
            settings.cover.anytime = true;
            ballcover::cover::set_progress_hook(Some(Box::new(|p| {
                eprintln!(
                    "cover: {} balls, lower bound {} ({:.2} s)",
                    p.count, p.lower_bound, p.elapsed_s
                )
            })));
        }
        Ok(())
    }

    /// The balls at the offset, or (`--count`) at the offset the search
    /// finds; warns about an offset above 100%.
    fn run(
        &self,
        mesh: &mesh::ValidMesh,
        settings: &Settings,
    ) -> anyhow::Result<(
        ballcover::pipeline::Approximation,
        Option<ballcover::pipeline::CountSearch>,
    )> {
        if self.count.is_none() {
            warn_if_offset_too_large(settings.offset, mesh);
        }
        Ok(ballcover::pipeline::compute(mesh, settings, self.count)?)
    }
}

fn demo(args: DemoArgs) -> anyhow::Result<ExitCode> {
    ballcover::export::check_picture_output(&args.output, &[])?;
    let to_stdout = ballcover::export::is_stdout(&args.output);
    let settings = Settings::default();
    let mesh = match mesh::ValidMesh::new(shapes::demo_shape(), &settings) {
        Ok(m) => m,
        Err(invalid) => {
            print_report(&invalid.report, args.json)?;
            return Ok(ExitCode::from(1));
        }
    };
    // The pipeline checks its balls before it returns them; the demo shows
    // that check's verdict, computed again here as a user would.
    let a = ballcover::pipeline::approx(&mesh, &settings)?;
    let m = mesh.mesh();
    let check = ballcover::certify::verify::verify_cover(
        &m.positions,
        &m.triangles,
        &a.balls,
        &ballcover::certify::verify::VerifySettings {
            on_surface_relative: settings.tolerances.on_surface_relative,
            ..Default::default()
        },
    );
    let img = ballcover::export::render(
        mesh.mesh(),
        &a.balls,
        &ballcover::export::RenderOptions::default(),
    )?;
    finish_progress();
    ballcover::export::write_picture(&args.output, &img, &[])?;
    let mut out = report_stream(to_stdout);
    if args.json {
        serde_json::to_writer_pretty(
            &mut out,
            &serde_json::json!({
                "check": mesh.report(),
                "approx": &a.report,
                "coverage": {
                    "points": check.vertices,
                    "uncovered": check.uncovered_vertices,
                    "worst_margin": check.worst_margin,
                },
                "verdict": &check,
                "picture": args.output.display().to_string(),
            }),
        )?;
        writeln!(out)?;
    } else {
        write!(out, "{}", report_text(mesh.report()))?;
        writeln!(out)?;
        write!(out, "{}", approx_text(&a.report, &settings))?;
        writeln!(
            out,
            "verified           {} of {} vertices covered (worst margin {:.3e}), {} of {} centres inside (ray parity){}",
            check.vertices - check.uncovered_vertices,
            check.vertices,
            check.worst_margin,
            check.balls - check.centres_outside - check.centres_undecided,
            check.balls,
            check.failure().map(|w| format!(": INVALID: {w}")).unwrap_or_default()
        )?;
        writeln!(out, "picture            {}", output_name(&args.output))?;
    }
    Ok(ExitCode::from(if check.valid { 0 } else { 1 }))
}

/// How an output path is named in reports (`-` is standard output).
fn output_name(path: &Path) -> String {
    if ballcover::export::is_stdout(path) {
        "standard output".to_string()
    } else {
        path.display().to_string()
    }
}

fn render(args: RenderArgs) -> anyhow::Result<ExitCode> {
    let mut settings = settings_for(&args.input)?;
    args.compute.apply(&mut settings)?;
    settings.quality = None;
    settings.validate()?;
    if args.balls.is_some() && args.compute.count.is_some() {
        bail!("--count computes the balls, so it cannot go with a ball file");
    }
    let mut protect = vec![args.input.mesh.as_path()];
    if let Some(b) = &args.balls {
        protect.push(b.as_path());
    }
    ballcover::export::check_picture_output(&args.output, &protect)?;
    let to_stdout = ballcover::export::is_stdout(&args.output);
    let mesh = match valid_input(&args.input, &settings)? {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    let (balls, computed) = match &args.balls {
        Some(path) => (ballcover::export::read_balls(path)?, None),
        None => {
            let (a, search) = args.compute.run(&mesh, &settings)?;
            warn_if_self_intersecting(&mesh);
            if let Some(e) = &a.report.error {
                finish_progress();
                eprintln!("error: {e} (no picture written)");
                return Ok(ExitCode::from(3));
            }
            (a.balls.clone(), Some((a, search)))
        }
    };
    let up = args.up.resolve(mesh.mesh());
    let opts = ballcover::export::RenderOptions {
        width: args.width,
        height: args.height,
        azimuth: args.azimuth,
        elevation: args.elevation,
        up,
        side_by_side: args.side_by_side,
        ..Default::default()
    };
    let img = ballcover::export::render(mesh.mesh(), &balls, &opts)?;
    finish_progress();
    ballcover::export::write_picture(&args.output, &img, &protect)?;
    let mut out = report_stream(to_stdout);
    if args.json {
        let mut v = serde_json::json!({
            "ball_count": balls.len(),
            "picture": output_name(&args.output),
            "width": args.width,
            "height": args.height,
            "up": up.to_string(),
        });
        if let Some((a, search)) = &computed {
            v["report"] = serde_json::to_value(&a.report)?;
            if let Some(s) = search {
                v["count_search"] = serde_json::to_value(s)?;
            }
        }
        serde_json::to_writer_pretty(&mut out, &v)?;
        writeln!(out)?;
    } else {
        if let Some((a, search)) = &computed {
            if let Some(s) = search {
                writeln!(out, "{}", count_line(s))?;
            }
            writeln!(out, "{}", offset_line(&a.report))?;
        }
        writeln!(
            out,
            "{} balls drawn to {} ({}x{}, up {up})",
            balls.len(),
            output_name(&args.output),
            args.width,
            args.height
        )?;
    }
    Ok(ExitCode::SUCCESS)
}

fn count_line(s: &ballcover::pipeline::CountSearch) -> String {
    format!(
        "sphere count       at most {}: offset {}% found after {} set covers",
        s.target,
        display_number(s.offset_percent),
        s.steps.len()
    )
}

fn offset_line(r: &ballcover::pipeline::ApproxReport) -> String {
    format!(
        "offset             {} ({}% of the longest box edge)",
        display_number(r.eps),
        display_number(r.offset_percent)
    )
}

fn approx(args: ApproxArgs) -> anyhow::Result<ExitCode> {
    let mut settings = settings_for(&args.input)?;
    args.compute.apply(&mut settings)?;
    settings.validate()?;
    let protect = [args.input.mesh.as_path()];
    let format = match &args.output {
        Some(path) => Some(ballcover::export::check_ball_output(
            path, args.to, &protect,
        )?),
        None => None,
    };
    let to_stdout = args
        .output
        .as_deref()
        .is_some_and(ballcover::export::is_stdout);
    let mesh = match valid_input(&args.input, &settings)? {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    let (a, search) = args.compute.run(&mesh, &settings)?;
    warn_if_self_intersecting(&mesh);
    let internal = a.report.error.clone();
    if let (Some(path), Some(format), None) = (&args.output, format, &internal) {
        let mut extra = serde_json::Map::new();
        if format == ballcover::export::Format::Json {
            extra = source_info(&args.input)?.json_fields();
        }
        extra.extend(ballcover::pipeline::ball_file_fields(
            &settings,
            &a.report,
            search.as_ref(),
        ));
        let opts = ballcover::export::ExportOptions {
            link: args.link.clone(),
            extra: Some(serde_json::Value::Object(extra)),
            ..Default::default()
        };
        finish_progress();
        ballcover::export::write_balls_to(path, Some(format), &a.balls, &opts, &protect)?;
    }
    finish_progress();
    let mut out = report_stream(to_stdout);
    if args.json {
        let v = ballcover::pipeline::report_json(&a.report, search.as_ref());
        serde_json::to_writer_pretty(&mut out, &v)?;
        writeln!(out)?;
    } else {
        writeln!(out, "mesh               {}", mesh.report().source)?;
        if let Some(s) = &search {
            writeln!(out, "{}", count_line(s))?;
        }
        out.write_all(approx_text(&a.report, &settings).as_bytes())?;
        if let (Some(path), None) = (&args.output, &internal) {
            writeln!(out, "balls written to   {}", output_name(path))?;
        }
    }
    // The JSON report carries the warnings; when it is itself on stderr
    // (`-o - --json`), a text line there would break it.
    if !(args.json && to_stdout) {
        for w in &a.report.warnings {
            eprintln!("warning: {w}");
        }
    }
    if let Some(e) = internal {
        eprintln!("error: {e}");
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

fn quality_text(q: &ballcover::certify::metrics::Quality) -> String {
    format!(
        "coverage           vertices {:.2}%, surface {:.2}%, solid {:.2}% (sampled)\nsurface gap        max {:.6}, mean {:.6}, p95 {:.6} (uncovered surface samples to the balls)\nprotrusion         max {:.6}, mean {:.6}, p95 {:.6} (beyond the mesh surface, sampled); {}; {:.2}% of the union's surface outside the mesh\nvolume ratio       {:.3} (union of balls / mesh); excess {:.3} (union outside the mesh / mesh)\n",
        100.0 * q.vertex_coverage,
        100.0 * q.surface_coverage,
        100.0 * q.solid_coverage,
        q.max_surface_gap,
        q.mean_surface_gap,
        q.p95_surface_gap,
        q.max_protrusion,
        q.mean_protrusion,
        q.p95_protrusion,
        match q.certified_protrusion {
            Some(c) => format!("at most {c:.6} (certified)"),
            None => "no certified bound (the mesh has a boundary: the solid ends across its holes)"
                .to_string(),
        },
        100.0 * q.protrusion_fraction,
        q.volume_ratio,
        q.excess_volume
    )
}

/// What a limit status means, for the engine that was used.
fn limit_text(status: ballcover::cover::Status, settings: &Settings) -> Option<&'static str> {
    use ballcover::cover::{Engine, Status};
    match status {
        Status::Optimal | Status::Feasible | Status::InternalError => None,
        Status::NodeLimit if settings.cover.engine == Engine::Highs => {
            Some("a node or HiGHS time limit cut a component short (greedy picks there)")
        }
        Status::NodeLimit => Some("the node limit cut a component short (greedy picks there)"),
        Status::TimeLimit => Some("the time limit passed; the rest was finished greedily"),
    }
}

/// How inside was decided, and where the winding number left it open.
fn inside_text(r: &ballcover::pipeline::ApproxReport) -> String {
    match r.inside_method {
        mesh::InsideMethod::Exact => {
            "inside             the paper's exact ray shooting\n".to_string()
        }
        mesh::InsideMethod::Winding => {
            let near = r.candidate_stats.labels.winding_near_level;
            let mut s =
"inside             the generalized winding number (`check` says why: its repairs, or a shell that crosses itself)\n"
                    .to_string();
            if near > 0 {
                s += &format!(
                    "                   {near} Voronoi vertices within the level tolerance of 1/2 \
                     (on the solid's boundary as far as the mesh tells, as across a hole): \
                     labelled outside, so no ball is centred there\n"
                );
            }
            s
        }
    }
}

fn approx_text(r: &ballcover::pipeline::ApproxReport, settings: &Settings) -> String {
    let o = &r.overhead_bounds;
    let b = |x: Option<usize>| x.map_or("-".to_string(), |v| v.to_string());
    let t = &r.timings_ms;
    let mut s = String::new();
    s += &format!("points             {}\n", r.points);
    let sm = &r.sampling;
    if let Some(sp) = sm.spacing {
        s += &format!(
            "sampling           {} vertices + {} points added on edges longer than {}{}\n",
            sm.vertices,
            sm.added,
            ballcover::settings::display_number(sp),
            if sm.coarsened {
                " (the offset, grown to stay within the automatic point budget)"
            } else {
                ""
            }
        );
    }
    s += &inside_text(r);
    s += &offset_line(r);
    s += "\n";
    s += &format!("candidates |B_eps| {}\n", r.candidates);
    if r.target == ballcover::settings::CoverTarget::Surface {
        s += &format!(
            "cover target       surface: every triangle inside one ball ({} candidates added for triangles no pole ball contains)\n",
            r.surface_extra_candidates
        );
    }
    s += &format!(
        "balls |B_f|        {} (pure greedy: {})\n",
        r.balls,
        b(r.greedy_balls)
    );
    if r.cover_balls != r.balls {
        s += &format!(
            "                   the set cover's {}, of which tightening dropped {} (the bounds below are the set cover's)\n",
            r.cover_balls,
            r.cover_balls - r.balls
        );
    }
    s += &format!(
        "lower bound        {} ({}); overhead at most: LP {}, Thm 3 {}, Thm 4 {}\n",
        r.lower_bound,
        if r.optimal {
            "proven optimal"
        } else {
            "not proven optimal"
        },
        b(o.lp),
        b(o.thm3),
        b(o.thm4)
    );
    if let Some(e) = &r.error {
        s += &format!("bounds             NOT TRUSTED: {e}\n");
    }
    if let Some(why) = limit_text(r.status, settings) {
        s += &format!("limit reached      {why}; the cover is valid\n");
    }
    s += &format!(
        "greedy picks       {} ({} balls forced before the first)\n",
        r.greedy_picks, r.forced_before_greedy
    );
    let smaller = |after: f64, before: f64| 100.0 * (1.0 - after / before.max(f64::MIN_POSITIVE));
    if let Some(f) = &r.fit {
        s += &format!(
            "fitted             {} balls moved to better inner poles in {} rounds (outside cap {:.1}% smaller)\n",
            f.moved,
            f.rounds,
            smaller(f.cap_after, f.cap_before)
        );
    }
    if let Some(k) = &r.shrink {
        s += &format!(
            "shrunk             {} balls to their share of the triangles (radii {:.1}% smaller in sum)\n",
            k.shrunk,
            smaller(k.radius_sum_after, k.radius_sum_before)
        );
    }
    if let Some(u) = &r.united {
        s += &format!(
            "shrunk to union    {} balls to the parts no other ball holds, {} dropped (radii {:.1}% smaller in sum)\n",
            u.shrunk,
            u.dropped,
            smaller(u.radius_sum_after, u.radius_sum_before)
        );
    }
    if let Some(q) = &r.quality {
        s += &quality_text(q);
    }
    if let Some(m) = &r.memory {
        s += &format!(
            "memory             estimated peak {} ({} incidence nonzeros estimated, {} actual); limit {}\n",
            ballcover::settings::display_bytes(m.peak_bytes),
            display_number(m.nonzeros.round()),
            r.nonzeros,
            m.limit_bytes
                .map_or("none".to_string(), ballcover::settings::display_bytes)
        );
    }
    s += &format!(
        "time (ms)          delaunay {:.0} (meanwhile self-intersections {:.0}), voronoi {:.0}, labels {:.0}, candidates {:.0}, incidence {:.0}, cover {:.0}, total {:.0}\n",
        t.delaunay, t.prepare, t.voronoi, t.label, t.candidates, t.incidence, t.cover, t.total
    );
    s
}

fn table(args: TableArgs) -> anyhow::Result<ExitCode> {
    let mut settings = settings_for(&args.input)?;
    args.solver.apply(&mut settings)?;
    args.sampling.apply(&mut settings);
    settings.target = args.cover;
    settings.quality = args
        .metrics
        .then(ballcover::certify::metrics::MetricSettings::default);
    settings.validate()?;
    let protect = [args.input.mesh.as_path()];
    if let Some(plot) = &args.plot {
        ballcover::export::check_picture_output(plot, &protect)?;
    }
    let to_stdout = args
        .plot
        .as_deref()
        .is_some_and(ballcover::export::is_stdout);
    let mesh = match valid_input(&args.input, &settings)? {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    for &o in &args.offsets {
        warn_if_offset_too_large(o, &mesh);
    }
    let t = ballcover::pipeline::table(&mesh, &settings, &args.offsets)?;
    warn_if_self_intersecting(&mesh);
    let rows = &t.rows;
    finish_progress();
    if let Some(plot) = &args.plot {
        let points: Vec<ballcover::export::CountRow> = rows
            .iter()
            .map(|r| ballcover::export::CountRow {
                offset_percent: r.offset_percent,
                greedy: r.greedy.map(|g| g as f64),
                hybrid: Some(r.hybrid as f64),
                lower_bound: Some(r.lower_bound as f64),
            })
            .collect();
        ballcover::export::plot_counts(&points, plot, &protect)?;
    }
    let mut out = report_stream(to_stdout);
    if args.json {
        serde_json::to_writer_pretty(&mut out, rows)?;
        writeln!(out)?;
    } else {
        let b = |x: Option<usize>| x.map_or("•".to_string(), |v| v.to_string());
        writeln!(out, "{}: |B_eps| = {}", mesh.report().source, t.candidates)?;
        if args.cover == ballcover::settings::CoverTarget::Surface {
            writeln!(
                out,
                "cover target surface: every triangle inside one ball (|B_eps| before the balls added for triangles no pole ball contains)"
            )?;
        }
        let mut header = format!(
            "{:>10} {:>7} {:>7} {:>6} {:>6} {:>6} {:>7} {:>8} {:>8} {:>6}",
            "Offset",
            "Greedy",
            "Hybrid",
            "LP",
            "Thm 3",
            "Thm 4",
            "LB",
            "optimal",
            "seconds",
            "limit"
        );
        if args.metrics {
            header += &format!(" {:>9} {:>10}", "surface %", "protrusion");
        }
        writeln!(out, "{header}")?;
        let (mut node_limited, mut time_limited) = (false, false);
        for r in rows {
            use ballcover::cover::Status;
            let limit = match r.status {
                Status::NodeLimit => "node",
                Status::TimeLimit => "time",
                _ => "",
            };
            node_limited |= r.status == Status::NodeLimit;
            time_limited |= r.status == Status::TimeLimit;
            let mut line = format!(
                "{:>10} {:>7} {:>7} {:>6} {:>6} {:>6} {:>7} {:>8} {:>8.2} {:>6}",
                format!("{}%", display_number(r.offset_percent)),
                b(r.greedy),
                r.hybrid,
                b(r.lp),
                b(r.thm3),
                b(r.thm4),
                r.lower_bound,
                if r.optimal { "yes" } else { "no" },
                r.seconds,
                limit
            );
            if let Some(q) = &r.quality {
                line += &format!(
                    " {:>9.2} {:>10}",
                    100.0 * q.surface_coverage,
                    display_number(q.max_protrusion)
                );
            }
            writeln!(out, "{line}")?;
        }
        if node_limited {
            let node = if settings.cover.engine == ballcover::cover::Engine::Highs {
                "a node or HiGHS time limit"
            } else {
                "the node limit"
            };
            writeln!(
                out,
                "limit `node`: {node} cut a component short (greedy picks there); the cover is valid, its bounds weaker"
            )?;
        }
        if time_limited {
            writeln!(
                out,
                "limit `time`: the time limit passed and the rest was finished greedily; the cover is valid, its bounds weaker"
            )?;
        }
        if let Some(plot) = &args.plot {
            writeln!(out, "plot written to    {}", output_name(plot))?;
        }
    }
    let mut internal = false;
    for r in rows {
        if let Some(e) = &r.error {
            eprintln!(
                "error: at offset {}%: {e}",
                display_number(r.offset_percent)
            );
            internal = true;
        }
    }
    Ok(ExitCode::from(if internal { 3 } else { 0 }))
}

fn verify(args: VerifyArgs) -> anyhow::Result<ExitCode> {
    let settings = settings_for(&args.input)?;
    let mesh = match valid_input(&args.input, &settings)? {
        Ok(m) => m,
        Err(code) => return Ok(code),
    };
    let file = ballcover::export::read_ball_file(&args.balls)?;
    let balls = &file.balls;
    // Whether the balls were computed from this mesh, when the file says.
    let source_matches = match (&file.info.source, source_info(&args.input)) {
        (Some(recorded), Ok(mine)) => Some(recorded.same_content(&mine)),
        _ => None,
    };
    if let (Some(false), Some(src)) = (source_matches, &file.info.source) {
        eprintln!(
            "warning: `{}` was computed from `{}` ({} bytes, fnv1a64 {}), whose content differs from this mesh",
            args.balls.display(),
            src.path,
            src.bytes,
            src.fnv1a64
        );
    }
    if let Some(n) = file.info.report_ball_count.filter(|&n| n != balls.len()) {
        eprintln!(
            "warning: the report in `{}` says {n} balls, but the file holds {}",
            args.balls.display(),
            balls.len()
        );
    }
    let settings = Settings {
        target: args.cover,
        ..settings
    };
    let m = mesh.mesh();
    let spacing = args
        .spacing
        .map(|o| o.length(mesh.report().bbox_longest_edge))
        .or(file.info.report_spacing);
    let (v, q) = ballcover::pipeline::verify_balls(&mesh, balls, &settings, spacing);
    finish_progress();
    let mut out = std::io::stdout().lock();
    if args.json {
        let mut json = ballcover::pipeline::verify_json(&v, &q);
        json["ball_file"] = serde_json::json!({
            "format": file.format.to_string(),
            "ballcover_version": file.info.ballcover_version,
            "source": file.info.source,
            "source_matches": source_matches,
        });
        serde_json::to_writer_pretty(&mut out, &json)?;
        writeln!(out)?;
    } else {
        let mut from = String::new();
        if let Some(ver) = &file.info.ballcover_version {
            from += &format!(", written by ballcover {ver}");
        }
        if let Some(src) = &file.info.source {
            from += &format!(" from `{}`", src.path);
            from += match source_matches {
                Some(true) => " (same content as this mesh)",
                Some(false) => " (DIFFERENT content from this mesh)",
                None => "",
            };
        }
        writeln!(
            out,
            "ball file          {} ({}{from})",
            args.balls.display(),
            file.format
        )?;
        writeln!(out, "balls              {}", v.balls)?;
        writeln!(
            out,
            "vertices covered   {} of {}",
            v.vertices - v.uncovered_vertices,
            v.vertices
        )?;
        writeln!(out, "worst margin       {:.6e} (distance beyond the nearest ball's surface; <= 0 is covered)", v.worst_margin)?;
        if let Some(p) = v.first_uncovered_vertex {
            writeln!(out, "first uncovered    vertex {p} at {:?}", m.positions[p])?;
        }
        if let Some(n) = v.uncovered_triangles {
            writeln!(
                out,
                "triangles covered  {} of {} (each in one ball by its corners)",
                m.triangles.len() - n,
                m.triangles.len()
            )?;
        }
        writeln!(out, "centres outside    {}", v.centres_outside)?;
        if let Some(i) = v.first_centre_outside {
            writeln!(
                out,
                "first outside      ball {i} centred at {:?}",
                balls[i].center
            )?;
        }
        out.write_all(quality_text(&q).as_bytes())?;
        match v.failure() {
            None => writeln!(out, "verdict            valid cover")?,
            Some(why) => writeln!(out, "verdict            INVALID: {why}")?,
        }
    }
    Ok(ExitCode::from(if v.valid { 0 } else { 1 }))
}

fn verdict_code(report: &CheckReport) -> ExitCode {
    ExitCode::from(if report.accepted { 0 } else { 1 })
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
    if let Some(n) = r.self_intersecting_triangles.filter(|&n| n > 0) {
        let why = if r.inside_method == Some(mesh::InsideMethod::Winding) {
            "inside is taken by the winding number, which is defined across them"
        } else {
            "inside is ill-defined there"
        };
        s += &format!("warning            {n} triangles cross other triangles ({why})\n");
    }
    if r.orientation_fixed {
        s += "orientation        was inward; every triangle flipped (--fix-orientation)\n";
    }
    if r.valid {
        s += "verdict            valid: the mesh meets ballcover's preconditions\n";
    } else {
        s += &format!("defects            {} kind(s), as read\n", r.defects.len());
        for d in &r.defects {
            s += &format!("  {} x{}: {}\n", d.kind, d.count, d.message);
            // A defect of the whole mesh has no place to point to.
            if d.first != mesh::Location::Mesh {
                s += &format!("      first at {}\n", d.first);
            }
        }
    }
    for rep in &r.repairs {
        s += &format!("repair             {}\n", rep.message);
    }
    match (r.accepted, r.inside_method) {
        (true, Some(m)) => {
            let how = match m {
                mesh::InsideMethod::Exact => "inside by the paper's exact ray shooting",
                mesh::InsideMethod::Winding => {
                    "inside by the generalized winding number (the solid is where it is at least 1/2)"
                }
            };
            s += &format!("verdict            accepted: {how}\n");
        }
        _ => {
            s += &format!(
                "verdict            REFUSED: {}\n",
                r.refusal
                    .as_deref()
                    .unwrap_or("the mesh does not meet the preconditions")
            );
        }
    }
    s
}
