//! Many meshes in one run (`ballcover batch`): each mesh covered as
//! `approx` covers it, one output per mesh, a summary table, and outputs
//! that are up to date left alone.
//!
//! - **Inputs** ([`inputs`]): mesh files, folders searched recursively, and
//!   list files (`@FILE`, or a `.txt` / `.lst` file: one path per line).
//!   Meshes keep the order of the inputs (a folder's in path order); a mesh
//!   named twice is covered once.
//! - **Outputs**: the mesh's path below the deepest folder that holds every
//!   mesh, under the output folder, with the format's extension
//!   (`organic/bunny.json`); two meshes that would share a name keep their
//!   own extension too (`a.obj.json`, `a.off.json`). Each is written whole
//!   or not at all, with a stamp beside it ([`Stamp`], `.NAME.batch.json`).
//! - **Resume**: a mesh whose stamp names the same settings
//!   ([`BatchSettings::hash`]) and the same mesh content, whose output is
//!   as written and not older than the mesh, is `skipped`: its row is the
//!   one of the run that wrote it. [`BatchSettings::force`] redoes all.
//! - **Failures**: a mesh that cannot be read, is refused, or fails in the
//!   pipeline (a panic included) gets a `failed` row with its error; the
//!   others go on. A failed mesh has no output afterwards (an output an
//!   earlier run wrote for it, known by its stamp, is removed).
//! - **Parallelism**: up to [`BatchSettings::jobs`] meshes at a time, the
//!   largest files first; all their work (the pipeline's own parallel
//!   parts included) runs on one pool of that many threads, so `jobs`
//!   meshes never use more than `jobs` cores. Results do not depend on
//!   `jobs`: rows are in input order and each mesh's balls are those of a
//!   single `approx` run (up to `--time-limit`, which, as in `approx`,
//!   bounds each mesh's set cover by wall time).
//!
//! ```
//! use ballcover::batch::{self, BatchSettings, MeshStatus};
//! let dir = std::env::temp_dir().join(format!("ballcover-doc-batch-{}", std::process::id()));
//! let _ = std::fs::remove_dir_all(&dir);
//! std::fs::create_dir_all(dir.join("in")).unwrap();
//! let cube = ballcover::shapes::cuboid([0.0; 3], [1.0; 3]);
//! let mut obj = String::new();
//! for p in &cube.positions {
//!     obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
//! }
//! for t in &cube.triangles {
//!     obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
//! }
//! std::fs::write(dir.join("in/cube.obj"), obj).unwrap();
//! std::fs::write(dir.join("in/bad.obj"), "f 1 2 3\n").unwrap();
//! let s = BatchSettings { jobs: 1, ..BatchSettings::default() };
//! let r = batch::run(&[dir.join("in")], &dir.join("out"), &s, &|_| {}).unwrap();
//! assert_eq!(r.rows.len(), 2);
//! assert_eq!(r.rows[0].status, MeshStatus::Failed); // bad.obj comes first
//! assert_eq!(r.rows[1].status, MeshStatus::Ok);
//! assert!(dir.join("out/cube.json").is_file() && dir.join("out/summary.csv").is_file());
//! let again = batch::run(&[dir.join("in")], &dir.join("out"), &s, &|_| {}).unwrap();
//! assert_eq!(again.rows[1].status, MeshStatus::Skipped);
//! assert_eq!(again.rows[1].balls, r.rows[1].balls);
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```

pub mod inputs;
mod summary;

pub use inputs::{list_file, MeshJob};
pub use summary::{csv_line, stamp_path, up_to_date, write_summary, Stamp, CSV_COLUMNS};

use crate::export::{self, ExportError, ExportOptions, Format, SourceInfo};
use crate::mesh::{self, InsideMethod, MeshFormat, ValidMesh};
use crate::pipeline::{self, PipelineError};
use crate::settings::{display_number, Settings, SettingsError};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Why a batch could not run at all (one mesh's trouble is its row's
/// error, never this).
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// No input was given.
    #[error("no inputs: give mesh files, folders or list files")]
    NoInputs,
    /// The inputs hold no mesh.
    #[error("no meshes found in {} (folders are searched for .obj, .stl, .ply and .off files)",
            inputs.iter().map(|p| format!("`{}`", p.display())).collect::<Vec<_>>().join(", "))]
    NoMeshes {
        /// The inputs given.
        inputs: Vec<PathBuf>,
    },
    /// A folder or list file could not be read.
    #[error("cannot read `{}`: {error}", path.display())]
    Input {
        /// The folder or list.
        path: PathBuf,
        /// The system's reason.
        error: std::io::Error,
    },
    /// A list file's line that is not a mesh or folder.
    #[error("{}:{line}: {message}", path.display())]
    ListEntry {
        /// The list file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// `-` among the inputs.
    #[error("standard input (`-`) cannot be a batch input: give files, folders or list files")]
    Stdin,
    /// The output folder could not be created.
    #[error("cannot create the output folder `{}`: {error}", path.display())]
    OutputFolder {
        /// The folder.
        path: PathBuf,
        /// The system's reason.
        error: std::io::Error,
    },
    /// Invalid pipeline settings.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// The worker threads could not be started.
    #[error("cannot start {jobs} workers: {message}")]
    Pool {
        /// How many were asked for.
        jobs: usize,
        /// The reason.
        message: String,
    },
    /// `summary.csv` or `summary.jsonl` could not be written.
    #[error("cannot write the summary: {0}")]
    Summary(ExportError),
}

/// Every option of a batch.
#[derive(Clone, Debug)]
pub struct BatchSettings {
    /// The pipeline's settings, the same for every mesh (as `approx` takes
    /// them).
    pub pipeline: Settings,
    /// `--count N`: each mesh at the smallest offset with at most N balls
    /// instead of at `pipeline.offset`.
    pub count: Option<usize>,
    /// Read every mesh as this format instead of by its extension.
    pub mesh_format: Option<MeshFormat>,
    /// The output format. Default JSON (which carries the report, the
    /// settings and the source mesh's hash, as `approx -o` writes it).
    pub format: Format,
    /// Link name of the yaml and urdf formats. Default `base_link`.
    pub link: String,
    /// Meshes at a time, and threads in all; `0` means the number of cores
    /// (`std::thread::available_parallelism`). Default `0`.
    pub jobs: usize,
    /// Redo every mesh, up to date or not. Default `false`.
    pub force: bool,
}

impl Default for BatchSettings {
    fn default() -> Self {
        BatchSettings {
            pipeline: Settings::default(),
            count: None,
            mesh_format: None,
            format: Format::Json,
            link: "base_link".to_string(),
            jobs: 0,
            force: false,
        }
    }
}

impl BatchSettings {
    /// The number of meshes at a time (and threads): `jobs`, or the number
    /// of cores for `0`.
    pub fn jobs(&self) -> usize {
        match self.jobs {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        }
    }

    /// A hash (16 hexadecimal digits) of everything that decides an
    /// output's content: the ballcover version, the pipeline settings, the
    /// count, the formats and the link name (not `jobs`, `force` or the
    /// memory limit, which decide what is done, not what an output holds).
    ///
    /// ```
    /// use ballcover::batch::BatchSettings;
    /// let a = BatchSettings::default();
    /// let b = BatchSettings { jobs: 7, ..BatchSettings::default() };
    /// let c = BatchSettings { count: Some(10), ..BatchSettings::default() };
    /// let mut d = BatchSettings::default();
    /// d.pipeline.limits.memory_limit = "1G".parse().unwrap();
    /// let mut e = BatchSettings::default();
    /// e.pipeline.offset = "2%".parse().unwrap();
    /// assert_eq!(a.hash(), b.hash());
    /// assert_eq!(a.hash(), d.hash());
    /// assert_ne!(a.hash(), c.hash());
    /// assert_ne!(a.hash(), e.hash());
    /// ```
    pub fn hash(&self) -> String {
        // The memory limit decides whether a mesh is done, never what its
        // output holds: a run with another limit reuses the outputs.
        let mut pipeline = self.pipeline.clone();
        pipeline.limits.memory_limit = crate::settings::MemoryLimit::Auto;
        // Settings hold plain numbers, strings and enums: serializing them
        // cannot fail.
        let pipeline = serde_json::to_string(&pipeline).unwrap_or_default();
        let key = format!(
            "ballcover {}\n{pipeline}\ncount {:?}\nmesh format {:?}\nformat {}\nlink {}\n",
            env!("CARGO_PKG_VERSION"),
            self.count,
            self.mesh_format.map(MeshFormat::name),
            self.format,
            self.link
        );
        format!("{:016x}", export::fnv1a64(key.as_bytes()))
    }
}

/// How a mesh of the batch ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshStatus {
    /// Covered, its output written.
    Ok,
    /// Its output was up to date (the row is the run's that wrote it).
    Skipped,
    /// No output: the row's error says why.
    Failed,
}

impl std::fmt::Display for MeshStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            MeshStatus::Ok => "ok",
            MeshStatus::Skipped => "skipped",
            MeshStatus::Failed => "failed",
        })
    }
}

/// Why a mesh failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorKind {
    /// The file could not be read (missing, unknown format, malformed).
    Read,
    /// The mesh does not meet the preconditions (`ballcover check` says
    /// why).
    Invalid,
    /// The pipeline refused the job (settings, sampling, limits).
    Pipeline,
    /// An internal error: the balls failed their own check, a proven bound
    /// exceeded the cover, or the pipeline panicked (a bug).
    Internal,
    /// The output or its stamp could not be written.
    Write,
}

impl std::fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ErrorKind::Read => "read",
            ErrorKind::Invalid => "invalid",
            ErrorKind::Pipeline => "pipeline",
            ErrorKind::Internal => "internal",
            ErrorKind::Write => "write",
        })
    }
}

/// One mesh's line of the summary. The figures are those of the mesh's
/// `approx` report (`None` when it failed).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeshRow {
    /// The mesh's path as found.
    pub mesh: String,
    /// Its output, relative to the output folder (`/`-separated); `None`
    /// when it failed.
    pub output: Option<String>,
    /// How it ended.
    pub status: MeshStatus,
    /// With [`MeshStatus::Failed`]: what kind of failure.
    pub error_kind: Option<ErrorKind>,
    /// Sample points |P|.
    pub points: Option<usize>,
    /// Candidate balls |B_eps|.
    pub candidates: Option<usize>,
    /// Balls chosen |B_f|.
    pub balls: Option<usize>,
    /// Balls of the pure greedy algorithm.
    pub greedy: Option<usize>,
    /// Best proven lower bound on the optimum.
    pub lower_bound: Option<usize>,
    /// Whether |B_f| is proven optimal.
    pub optimal: Option<bool>,
    /// How the set cover ended (`Optimal`, `Feasible`, `NodeLimit`,
    /// `TimeLimit`).
    pub cover_status: Option<String>,
    /// The offset, in percent of the longest bounding-box edge.
    pub offset_percent: Option<f64>,
    /// The offset, in mesh units.
    pub eps: Option<f64>,
    /// Fraction of the vertices in some ball (1 for a valid cover).
    pub vertex_coverage: Option<f64>,
    /// Fraction of the sampled surface in some ball.
    pub surface_coverage: Option<f64>,
    /// Largest sampled distance the balls reach beyond the surface.
    pub max_protrusion: Option<f64>,
    /// Volume of the union of balls over the mesh's.
    pub volume_ratio: Option<f64>,
    /// Wall time of this mesh in this run (the check only, when skipped).
    pub seconds: f64,
    /// With [`MeshStatus::Failed`]: the error, naming the file and where.
    pub error: Option<String>,
    /// What a user should know (self-intersections, bare surface, an
    /// offset above 100%).
    pub warnings: Vec<String>,
}

impl MeshRow {
    fn new(job: &MeshJob) -> MeshRow {
        MeshRow {
            mesh: job.path.display().to_string(),
            output: None,
            status: MeshStatus::Failed,
            error_kind: None,
            points: None,
            candidates: None,
            balls: None,
            greedy: None,
            lower_bound: None,
            optimal: None,
            cover_status: None,
            offset_percent: None,
            eps: None,
            vertex_coverage: None,
            surface_coverage: None,
            max_protrusion: None,
            volume_ratio: None,
            seconds: 0.0,
            error: None,
            warnings: Vec::new(),
        }
    }

    /// The row with every figure of `r`.
    fn with_report(mut self, r: &pipeline::ApproxReport) -> MeshRow {
        self.points = Some(r.points);
        self.candidates = Some(r.candidates);
        self.balls = Some(r.balls);
        self.greedy = r.greedy_balls;
        self.lower_bound = Some(r.lower_bound);
        self.optimal = Some(r.optimal);
        self.cover_status = serde_json::to_value(r.status)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string));
        self.offset_percent = Some(r.offset_percent);
        self.eps = Some(r.eps);
        if let Some(q) = &r.quality {
            self.vertex_coverage = Some(q.vertex_coverage);
            self.surface_coverage = Some(q.surface_coverage);
            self.max_protrusion = Some(q.max_protrusion);
            self.volume_ratio = Some(q.volume_ratio);
        }
        self.warnings.extend(r.warnings.iter().cloned());
        self
    }
}

/// The meshes of a batch and their outputs, before any work.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Every mesh once, in input order.
    pub meshes: Vec<MeshJob>,
    /// Meshes named again after their first place (covered once).
    pub repeated: Vec<PathBuf>,
}

/// Finds the meshes the inputs name and each one's output in `out_dir`,
/// with the extension of `settings.format` (see [`inputs`]).
pub fn plan(
    inputs: &[PathBuf],
    out_dir: &Path,
    settings: &BatchSettings,
) -> Result<Plan, BatchError> {
    let (found, repeated) = inputs::gather(inputs, out_dir)?;
    let names = inputs::output_names(&found, settings.format.extension());
    let meshes = found
        .into_iter()
        .zip(names)
        .map(|(path, output)| MeshJob { path, output })
        .collect();
    Ok(Plan { meshes, repeated })
}

/// What a batch did.
#[derive(Clone, Debug)]
pub struct BatchResult {
    /// One row per mesh, in input order.
    pub rows: Vec<MeshRow>,
    /// Meshes named again after their first place (covered once).
    pub repeated: Vec<PathBuf>,
    /// Meshes at a time.
    pub jobs: usize,
    /// Wall time of the whole batch.
    pub seconds: f64,
    /// `summary.csv` and `summary.jsonl`.
    pub summary: [PathBuf; 2],
}

impl BatchResult {
    /// Rows with this status.
    pub fn count(&self, status: MeshStatus) -> usize {
        self.rows.iter().filter(|r| r.status == status).count()
    }

    /// Whether some mesh failed with an internal error (a bug).
    pub fn internal_error(&self) -> bool {
        self.rows
            .iter()
            .any(|r| r.error_kind == Some(ErrorKind::Internal))
    }
}

/// [`plan`] then [`run_plan`].
pub fn run(
    inputs: &[PathBuf],
    out_dir: &Path,
    settings: &BatchSettings,
    progress: &(dyn Fn(&MeshRow) + Sync),
) -> Result<BatchResult, BatchError> {
    let p = plan(inputs, out_dir, settings)?;
    run_plan(&p, out_dir, settings, progress)
}

/// Covers every mesh of `plan` into `out_dir` (created if missing), then
/// writes the summary there; calls `progress` with each row as its mesh is
/// done (from any thread, in no fixed order).
pub fn run_plan(
    plan: &Plan,
    out_dir: &Path,
    settings: &BatchSettings,
    progress: &(dyn Fn(&MeshRow) + Sync),
) -> Result<BatchResult, BatchError> {
    let t0 = Instant::now();
    settings.pipeline.validate()?;
    std::fs::create_dir_all(out_dir).map_err(|error| BatchError::OutputFolder {
        path: out_dir.to_path_buf(),
        error,
    })?;
    let n = plan.meshes.len();
    let jobs = settings.jobs().clamp(1, n.max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|k| format!("ballcover-batch-{k}"))
        .build()
        .map_err(|e| BatchError::Pool {
            jobs,
            message: e.to_string(),
        })?;
    let hash = settings.hash();
    // Largest files first, so that a large mesh does not start last.
    let size = |j: &MeshJob| std::fs::metadata(&j.path).map_or(0, |m| m.len());
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(size(&plan.meshes[i])), i));
    let next = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<MeshRow>>> = Mutex::new(vec![None; n]);
    // `jobs` feeders, each handing one mesh at a time to the pool: at most
    // `jobs` meshes are in flight, and all their work shares the pool's
    // `jobs` threads.
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = order.get(k) else { break };
                let job = &plan.meshes[i];
                let t = Instant::now();
                let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    pool.install(|| cover_one(job, out_dir, settings, &hash))
                }));
                let row = run.unwrap_or_else(|payload| {
                    let what = payload
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| payload.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "no message".to_string());
                    let out = out_dir.join(&job.output);
                    failed(
                        MeshRow::new(job),
                        (&job.path, &out),
                        ErrorKind::Internal,
                        format!("internal error: the pipeline panicked on this mesh: {what}"),
                        t,
                    )
                });
                progress(&row);
                if let Ok(mut rows) = rows.lock() {
                    rows[i] = Some(row);
                }
            });
        }
    });
    let rows: Vec<MeshRow> = rows
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .zip(&plan.meshes)
        .map(|(r, job)| {
            // Every index is taken by exactly one feeder; a row is missing
            // only if the lock was poisoned, which no code here panics under.
            r.unwrap_or_else(|| {
                let mut row = MeshRow::new(job);
                row.error_kind = Some(ErrorKind::Internal);
                row.error = Some("internal error: the mesh's row was lost".to_string());
                row
            })
        })
        .collect();
    let summary = write_summary(out_dir, &rows).map_err(BatchError::Summary)?;
    Ok(BatchResult {
        rows,
        repeated: plan.repeated.clone(),
        jobs,
        seconds: t0.elapsed().as_secs_f64(),
        summary,
    })
}

/// `row` as failed with `kind` and `error`; an output an earlier run wrote
/// for this mesh (its stamp is there) is removed with the stamp, so that
/// the folder holds no output the mesh no longer gives.
fn failed(
    mut row: MeshRow,
    (mesh, out): (&Path, &Path),
    kind: ErrorKind,
    error: String,
    t: Instant,
) -> MeshRow {
    let stamp = stamp_path(out);
    // The output can be the mesh itself (a mesh inside the output folder
    // named as an input, with its own format as the output's): never
    // removed.
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => inputs::normalized(a) == inputs::normalized(b),
    };
    if stamp.is_file() && !same(mesh, out) {
        let _ = std::fs::remove_file(out);
        let _ = std::fs::remove_file(&stamp);
    }
    row.status = MeshStatus::Failed;
    row.output = None;
    row.error_kind = Some(kind);
    row.error = Some(error);
    row.seconds = t.elapsed().as_secs_f64();
    row
}

/// One mesh, as `approx MESH -o OUT` does it, with the stamp after.
fn cover_one(job: &MeshJob, out_dir: &Path, s: &BatchSettings, hash: &str) -> MeshRow {
    let t = Instant::now();
    let out = out_dir.join(&job.output);
    let row = MeshRow::new(job);
    let fail = |row, kind, e: String| failed(row, (&job.path, &out), kind, e, t);
    let source = match SourceInfo::of_file(&job.path) {
        Ok(src) => src,
        Err(e) => return fail(row, ErrorKind::Read, e.to_string()),
    };
    if !s.force {
        if let Some(prev) = up_to_date(&job.path, &out, &source, hash) {
            return MeshRow {
                mesh: row.mesh,
                output: Some(job.output.clone()),
                status: MeshStatus::Skipped,
                error_kind: None,
                error: None,
                seconds: t.elapsed().as_secs_f64(),
                ..prev
            };
        }
    }
    // The output's place is checked before any work, as `approx` checks
    // it (its folder, and that it is not the mesh itself).
    if let Some(dir) = out.parent() {
        if let Err(e) = std::fs::create_dir_all(dir) {
            let e = format!("cannot create `{}`: {e}", dir.display());
            return fail(row, ErrorKind::Write, e);
        }
    }
    if let Err(e) = export::check_writable(&out, &[&job.path]) {
        return fail(row, ErrorKind::Write, e.to_string());
    }
    let m = match mesh::load(&job.path, s.mesh_format, &s.pipeline) {
        Ok(m) => m,
        Err(e) => return fail(row, ErrorKind::Read, e.to_string()),
    };
    let valid = match ValidMesh::new(m, &s.pipeline) {
        Ok(v) => v,
        Err(invalid) => return fail(row, ErrorKind::Invalid, invalid.to_string()),
    };
    let mut row = row;
    let longest = valid.report().bbox_longest_edge;
    if s.count.is_none() && s.pipeline.offset.exceeds_box(longest) {
        row.warnings.push(format!(
            "offset {} is {}% of the longest bounding-box edge, above 100%: one ball can hold the whole mesh",
            s.pipeline.offset,
            display_number(s.pipeline.offset.percent(longest))
        ));
    }
    let (a, search) = match pipeline::compute(&valid, &s.pipeline, s.count) {
        Ok(r) => r,
        Err(e @ PipelineError::Unverified { .. }) => {
            return fail(row, ErrorKind::Internal, e.to_string())
        }
        Err(e) => return fail(row, ErrorKind::Pipeline, e.to_string()),
    };
    if valid.inside() == InsideMethod::Exact {
        let crossing = valid.self_intersections().len();
        if crossing > 0 {
            row.warnings.push(format!(
                "{crossing} triangles cross other triangles: inside is ill-defined near them"
            ));
        }
    }
    if let Some(e) = &a.report.error {
        return fail(row, ErrorKind::Internal, format!("internal error: {e}"));
    }
    let row = MeshRow {
        output: Some(job.output.clone()),
        status: MeshStatus::Ok,
        ..row.with_report(&a.report)
    };
    let mut extra = match s.format {
        Format::Json => source.json_fields(),
        _ => serde_json::Map::new(),
    };
    extra.extend(pipeline::ball_file_fields(
        &s.pipeline,
        &a.report,
        search.as_ref(),
    ));
    let opts = ExportOptions {
        link: s.link.clone(),
        extra: Some(serde_json::Value::Object(extra)),
        ..ExportOptions::default()
    };
    let written =
        export::write_file(&out, Some(s.format), &a.balls, &opts, &[&job.path]).and_then(|()| {
            let mut output = SourceInfo::of_file(&out)?;
            output.path = job.output.clone();
            let stamp = Stamp {
                ballcover_version: env!("CARGO_PKG_VERSION").to_string(),
                settings_hash: hash.to_string(),
                source,
                output,
                row: row.clone(),
            };
            summary::write_stamp(&out, &stamp)
        });
    match written {
        Ok(()) => MeshRow {
            seconds: t.elapsed().as_secs_f64(),
            ..row
        },
        Err(e) => fail(row, ErrorKind::Write, e.to_string()),
    }
}
