//! `ballcover._native`: the compiled half of the Python package.
//!
//! A thin face over the library: NumPy arrays are copied into the
//! library's types, the same library functions as the CLI's are called
//! with the GIL released, and the results come back as NumPy arrays and
//! the library's own JSON reports (parsed into dicts on the Python side).
//! Options arrive as the CLI's texts (`"1%"`, `"surface"`, `"60"`) and go
//! through the library's parsers, so that names, defaults, checks and
//! messages are the CLI's. The public API, its docs and the conversion
//! of array-likes live in `ballcover/__init__.py`; errors are raised as
//! the classes of `ballcover/_errors.py`.

use ballcover::geom::{Ball, Point3};
use ballcover::mesh::{self, TriMesh, ValidMesh};
use ballcover::pipeline::PipelineError;
use ballcover::robot::{self, GeometrySource, RobotError, RobotSettings};
use ballcover::settings::{self, CoverTarget, InsideChoice, Offset, Settings, SolverOptions};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A failure on the way, before it becomes a Python exception (which needs
/// the GIL): the class name in `ballcover._errors`, the message, and
/// attributes to set on the exception (as JSON, parsed on raising).
struct Failure {
    class: &'static str,
    message: String,
    attrs: Vec<(&'static str, serde_json::Value)>,
}

impl Failure {
    fn new(class: &'static str, message: impl Into<String>) -> Self {
        Failure {
            class,
            message: message.into(),
            attrs: Vec::new(),
        }
    }

    fn with(mut self, name: &'static str, value: serde_json::Value) -> Self {
        self.attrs.push((name, value));
        self
    }

    /// The exception, built from the Python class so that it can derive
    /// from two bases (`MeshError(BallcoverError, ValueError)`), which
    /// classes made in Rust cannot.
    fn into_pyerr(self, py: Python<'_>) -> PyErr {
        let build = || -> PyResult<PyErr> {
            let class = py.import("ballcover._errors")?.getattr(self.class)?;
            let exc = class.call1((self.message.clone(),))?;
            let json = py.import("json")?;
            for (name, value) in &self.attrs {
                let v = json.call_method1("loads", (value.to_string(),))?;
                exc.setattr(*name, v)?;
            }
            Ok(PyErr::from_value(exc))
        };
        build().unwrap_or_else(|e| e)
    }
}

fn settings_error(e: settings::SettingsError) -> Failure {
    Failure::new("SettingsError", e.to_string())
}

/// A reader's error: a file's is a `ReadError` (an `OSError`: the CLI's
/// exit 2) with where it happened; arrays that are not a mesh are a
/// `MeshError` (a `ValueError`), since no file is involved.
fn read_error(e: mesh::ReadError) -> Failure {
    if matches!(e, mesh::ReadError::BadArray { .. }) {
        return Failure::new("MeshError", e.to_string());
    }
    let (line, offset) = match e.at() {
        Some(mesh::At::Line(l)) => (Some(l), None),
        Some(mesh::At::Offset(o)) => (None, Some(o)),
        None => (None, None),
    };
    let source = e.source_name().to_string();
    Failure::new("ReadError", e.to_string())
        .with("source", source.into())
        .with("line", line.into())
        .with("offset", offset.into())
}

fn invalid_mesh(e: mesh::InvalidMesh) -> Failure {
    let report = serde_json::to_value(&*e.report).unwrap_or_default();
    Failure::new("MeshError", e.to_string()).with("report", report)
}

fn pipeline_error(e: PipelineError) -> Failure {
    use ballcover::candidates::CandidatesError;
    match e {
        PipelineError::Settings(s) | PipelineError::Candidates(CandidatesError::Settings(s)) => {
            settings_error(s)
        }
        // The solid has no room for a ball centre: the mesh is refused, as
        // the CLI refuses it.
        PipelineError::Candidates(c @ CandidatesError::EmptySolid { .. }) => {
            Failure::new("MeshError", c.to_string())
        }
        // Refused for its size before it started: not a bug.
        e @ PipelineError::MemoryLimit { .. } => Failure::new("MemoryLimitError", e.to_string()),
        // Everything else is a bug (a ball set that failed its own check,
        // a Delaunay failure): the CLI's exit 3.
        other => Failure::new("InternalError", other.to_string()),
    }
}

fn robot_error(e: RobotError) -> Failure {
    let class = match &e {
        RobotError::Pipeline { source, .. }
            if matches!(**source, PipelineError::Unverified { .. }) =>
        {
            "InternalError"
        }
        RobotError::BadOption { .. } => "SettingsError",
        RobotError::Export(_) => "WriteError",
        e if e.is_file_error() => "ReadError",
        _ => "RobotError",
    };
    Failure::new(class, e.to_string())
}

/// The rows of an `(n, 3)` float array, whatever its strides.
fn points(a: &PyReadonlyArray2<'_, f64>, what: &str) -> Result<Vec<Point3>, Failure> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(Failure::new(
            "MeshError",
            format!("{what}: expected shape (n, 3), got {:?}", a.shape()),
        ));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// The rows of an `(m, 3)` index array, whatever its strides.
fn faces(a: &PyReadonlyArray2<'_, i64>) -> Result<Vec<[i64; 3]>, Failure> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(Failure::new(
            "MeshError",
            format!(
                "faces: expected shape (m, 3) (triangles), got {:?}",
                a.shape()
            ),
        ));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

fn parse<T: std::str::FromStr<Err = String>>(text: &str) -> Result<T, Failure> {
    text.parse()
        .map_err(|e: String| Failure::new("SettingsError", e))
}

/// The input settings every function shares (`--fix-orientation`,
/// `--inside`, `--scale`), as the CLI's `settings_for` makes them.
fn input_settings(fix_orientation: bool, inside: &str, scale: f64) -> Result<Settings, Failure> {
    let settings = Settings {
        fix_orientation,
        inside: parse::<InsideChoice>(inside)?,
        scale,
        ..Settings::default()
    };
    settings.validate().map_err(settings_error)?;
    Ok(settings)
}

fn seconds(text: &str) -> Result<f64, Failure> {
    settings::parse_seconds(text).map_err(settings_error)
}

/// `--engine`, `--time-limit`, `--highs-time-limit` into `settings`, with
/// the warning the library gives.
/// `None` for a time limit keeps the library's default (the CLI's).
fn solver(
    settings: &mut Settings,
    engine: &str,
    time_limit: Option<&str>,
    highs_time_limit: Option<&str>,
) -> Result<Option<String>, Failure> {
    let mut options = SolverOptions {
        engine: parse(engine)?,
        highs_time_limit_s: highs_time_limit.map(seconds).transpose()?,
        ..SolverOptions::default()
    };
    if let Some(t) = time_limit {
        options.time_limit_s = seconds(t)?;
    }
    options.apply(settings).map_err(settings_error)
}

/// Runs `work` on `threads` threads of its own (a pool for this call), or
/// on the library's shared pool (one thread per core) when `None`. With
/// `Some(1)`, Python threads that each cover a mesh run side by side
/// instead of queueing on the shared pool.
fn on_threads<T: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> Result<T, Failure> + Send,
) -> Result<T, Failure> {
    match threads {
        None => work(),
        Some(0) => Err(Failure::new(
            "SettingsError",
            "threads must be at least 1 (or None for one per core)",
        )),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Failure::new("InternalError", format!("cannot start {n} threads: {e}")))?
            .install(work),
    }
}

fn valid(mesh: TriMesh, settings: &Settings) -> Result<ValidMesh, Failure> {
    ValidMesh::new(mesh, settings).map_err(invalid_mesh)
}

/// `(n, 3)` and `(n,)` arrays of balls.
fn balls_out<'py>(py: Python<'py>, balls: &[Ball]) -> BallArrays<'py> {
    let centers: Vec<f64> = balls.iter().flat_map(|b| b.center).collect();
    let radii: Vec<f64> = balls.iter().map(|b| b.radius).collect();
    let centers =
        Array2::from_shape_vec((balls.len(), 3), centers).expect("three coordinates per ball");
    (centers.into_pyarray(py), radii.into_pyarray(py))
}

type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// Reads a mesh file as every command does; returns `(vertices, faces)`.
#[pyfunction]
#[pyo3(signature = (path, format, scale))]
fn load<'py>(
    py: Python<'py>,
    path: PathBuf,
    format: Option<&str>,
    scale: f64,
) -> PyResult<MeshArrays<'py>> {
    let run = || -> Result<TriMesh, Failure> {
        let format = format
            .map(|f| {
                f.parse::<mesh::MeshFormat>().map_err(|_| {
                    Failure::new(
                        "SettingsError",
                        format!("unknown mesh format `{f}`: expected obj, stl, ply or off"),
                    )
                })
            })
            .transpose()?;
        let settings = input_settings(false, "auto", scale)?;
        mesh::load(&path, format, &settings).map_err(read_error)
    };
    let m = py.detach(run).map_err(|f| f.into_pyerr(py))?;
    let v: Vec<f64> = m.positions.iter().flatten().copied().collect();
    let f: Vec<i64> = m.triangles.iter().flatten().map(|&i| i as i64).collect();
    let v = Array2::from_shape_vec((m.positions.len(), 3), v).expect("three per vertex");
    let f = Array2::from_shape_vec((m.triangles.len(), 3), f).expect("three per triangle");
    Ok((v.into_pyarray(py), f.into_pyarray(py)))
}

/// The check report (`ballcover check --json`) of arrays, as JSON text.
#[pyfunction]
#[pyo3(signature = (vertices, faces, source, fix_orientation, inside, scale, self_intersections))]
#[allow(clippy::too_many_arguments)]
fn check(
    py: Python<'_>,
    vertices: PyReadonlyArray2<'_, f64>,
    faces: PyReadonlyArray2<'_, i64>,
    source: String,
    fix_orientation: bool,
    inside: &str,
    scale: f64,
    self_intersections: bool,
) -> PyResult<String> {
    let input = (points(&vertices, "vertices"), self::faces(&faces));
    let run = move || -> Result<String, Failure> {
        let (v, f) = (input.0?, input.1?);
        let settings = input_settings(fix_orientation, inside, scale)?;
        let m = mesh::load_arrays(&v, &f, &source, &settings).map_err(read_error)?;
        let report = match ValidMesh::new(m, &settings) {
            Ok(valid) => valid.final_report(self_intersections),
            Err(invalid) => *invalid.report,
        };
        Ok(serde_json::to_string(&report).expect("the report serializes"))
    };
    py.detach(run).map_err(|f| f.into_pyerr(py))
}

/// What `cover` hands back: centres, radii, the report as JSON text, the
/// warnings (an offset above 100%, the report's own).
type CoverOut<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    String,
    Vec<String>,
);

/// `ballcover approx` on arrays.
#[pyfunction]
#[pyo3(signature = (vertices, faces, source, offset, count, cover, engine, time_limit,
                    highs_time_limit, fix_orientation, inside, scale, metrics, threads,
                    spacing, shrink, fit, memory_limit))]
#[allow(clippy::too_many_arguments)]
fn cover<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    source: String,
    offset: Option<&str>,
    count: Option<&str>,
    cover: &str,
    engine: &str,
    time_limit: Option<&str>,
    highs_time_limit: Option<&str>,
    fix_orientation: bool,
    inside: &str,
    scale: f64,
    metrics: bool,
    threads: Option<usize>,
    spacing: Option<&str>,
    shrink: bool,
    fit: bool,
    memory_limit: Option<&str>,
) -> PyResult<CoverOut<'py>> {
    let input = (points(&vertices, "vertices"), self::faces(&faces));
    let run = move || -> Result<(Vec<Ball>, String, Vec<String>), Failure> {
        let (v, f) = (input.0?, input.1?);
        let mut settings = input_settings(fix_orientation, inside, scale)?;
        if let Some(o) = offset {
            settings.offset = o.parse::<Offset>().map_err(settings_error)?;
        }
        settings.target = parse::<CoverTarget>(cover)?;
        if let Some(sp) = spacing {
            settings.spacing = sp
                .parse::<ballcover::settings::Spacing>()
                .map_err(settings_error)?;
        }
        settings.shrink = shrink;
        settings.fit = fit;
        if let Some(m) = memory_limit {
            settings.limits.memory_limit =
                m.parse::<settings::MemoryLimit>().map_err(settings_error)?;
        }
        let count = count
            .map(|c| settings::parse_count(c).map_err(settings_error))
            .transpose()?;
        let mut warnings: Vec<String> =
            solver(&mut settings, engine, time_limit, highs_time_limit)?
                .into_iter()
                .collect();
        if !metrics {
            settings.quality = None;
        }
        settings.validate().map_err(settings_error)?;
        let m = mesh::load_arrays(&v, &f, &source, &settings).map_err(read_error)?;
        let mesh = valid(m, &settings)?;
        let longest = mesh.report().bbox_longest_edge;
        if count.is_none() && settings.offset.exceeds_box(longest) {
            warnings.push(format!(
                "offset {} is {}% of the longest bounding-box edge, above 100%: one ball can hold \
                 the whole mesh, so the balls say little about its shape",
                settings.offset,
                settings::display_number(settings.offset.percent(longest))
            ));
        }
        let (a, search) =
            ballcover::pipeline::compute(&mesh, &settings, count).map_err(pipeline_error)?;
        let report = ballcover::pipeline::report_json(&a.report, search.as_ref());
        if let Some(e) = &a.report.error {
            // The CLI's exit 3: a proven bound contradicts the cover.
            return Err(Failure::new("InternalError", e.clone()).with("report", report));
        }
        warnings.extend(a.report.warnings.iter().cloned());
        Ok((a.balls, report.to_string(), warnings))
    };
    let (balls, report, warnings) = py
        .detach(|| on_threads(threads, run))
        .map_err(|f| f.into_pyerr(py))?;
    let (c, r) = balls_out(py, &balls);
    Ok((c, r, report, warnings))
}

/// `ballcover verify` on arrays: `verify --json`'s fields as JSON text.
#[pyfunction]
#[pyo3(signature = (vertices, faces, centers, radii, source, cover, fix_orientation, inside, scale,
                    spacing))]
#[allow(clippy::too_many_arguments)]
fn verify(
    py: Python<'_>,
    vertices: PyReadonlyArray2<'_, f64>,
    faces: PyReadonlyArray2<'_, i64>,
    centers: PyReadonlyArray2<'_, f64>,
    radii: PyReadonlyArray1<'_, f64>,
    source: String,
    cover: &str,
    fix_orientation: bool,
    inside: &str,
    scale: f64,
    spacing: Option<f64>,
) -> PyResult<String> {
    let c = points(&centers, "centers");
    let radii: Vec<f64> = radii.as_array().iter().copied().collect();
    let input = (points(&vertices, "vertices"), self::faces(&faces));
    let run = move || -> Result<String, Failure> {
        let (v, f, c) = (input.0?, input.1?, c?);
        let balls = balls_in(c, radii)?;
        let mut settings = input_settings(fix_orientation, inside, scale)?;
        settings.target = parse::<CoverTarget>(cover)?;
        let m = mesh::load_arrays(&v, &f, &source, &settings).map_err(read_error)?;
        let mesh = valid(m, &settings)?;
        let (v, q) = ballcover::pipeline::verify_balls(&mesh, &balls, &settings, spacing);
        Ok(ballcover::pipeline::verify_json(&v, &q).to_string())
    };
    py.detach(run).map_err(|f| f.into_pyerr(py))
}

/// Per link: name, centres, radii.
type LinkOut<'py> = (String, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// The links' balls, `balls.json`, the files written, the warnings.
type RobotOut<'py> = (Vec<LinkOut<'py>>, String, Vec<String>, Vec<String>);

/// `ballcover robot`: per-link balls, `balls.json` as text, and the files
/// written (with an output folder).
#[pyfunction]
#[pyo3(signature = (urdf, output, geometry, offset, count, link_count, link_offset,
                    skip_link, skip_missing, package, cover, engine, time_limit,
                    highs_time_limit, threads))]
#[pyo3(name = "robot")]
#[allow(clippy::too_many_arguments)]
fn spherize_robot<'py>(
    py: Python<'py>,
    urdf: PathBuf,
    output: Option<PathBuf>,
    geometry: &str,
    offset: Option<&str>,
    count: Option<&str>,
    link_count: Vec<(String, String)>,
    link_offset: Vec<(String, String)>,
    skip_link: Vec<String>,
    skip_missing: bool,
    package: Vec<(String, PathBuf)>,
    cover: &str,
    engine: &str,
    time_limit: Option<&str>,
    highs_time_limit: Option<&str>,
    threads: Option<usize>,
) -> PyResult<RobotOut<'py>> {
    let run = move || -> Result<(robot::RobotResult, String, Vec<String>, Vec<String>), Failure> {
        let geometry = match geometry {
            "collision" => GeometrySource::Collision,
            "visual" => GeometrySource::Visual,
            g => {
                return Err(Failure::new(
                    "SettingsError",
                    format!("geometry `{g}`: expected `collision` or `visual`"),
                ));
            }
        };
        let mut pipeline = Settings {
            target: parse::<CoverTarget>(cover)?,
            ..Settings::default()
        };
        if let Some(o) = offset {
            pipeline.offset = robot::parse_length(o).map_err(robot_error)?;
        }
        let warnings: Vec<String> = solver(&mut pipeline, engine, time_limit, highs_time_limit)?
            .into_iter()
            .collect();
        let mut settings = RobotSettings {
            geometry,
            count: count
                .map(|c| settings::parse_count(c).map_err(settings_error))
                .transpose()?,
            skip_links: skip_link,
            skip_missing,
            ros_package_path: std::env::var("ROS_PACKAGE_PATH").ok(),
            packages: package,
            pipeline,
            ..RobotSettings::default()
        };
        for (link, c) in link_count {
            let n = settings::parse_count(&c).map_err(settings_error)?;
            settings.link_count.push((link, n));
        }
        for (link, o) in link_offset {
            let len = robot::parse_length(&o).map_err(robot_error)?;
            settings.link_offset.push((link, len));
        }
        let (model, result) = robot::spherize_file(&urdf, &settings).map_err(robot_error)?;
        let written = match &output {
            Some(dir) => robot::write::write_outputs(dir, &model, &result)
                .map_err(robot_error)?
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
            None => Vec::new(),
        };
        let json = robot::write::balls_json(&result);
        Ok((result, json, written, warnings))
    };
    let (result, json, written, warnings) = py
        .detach(|| on_threads(threads, run))
        .map_err(|f| f.into_pyerr(py))?;
    let links = result
        .links
        .iter()
        .map(|l| {
            let (c, r) = balls_out(py, &l.balls);
            (l.name.clone(), c, r)
        })
        .collect();
    Ok((links, json, written, warnings))
}

/// Balls from centres and radii, one radius per centre.
fn balls_in(centers: Vec<Point3>, radii: Vec<f64>) -> Result<Vec<Ball>, Failure> {
    if centers.len() != radii.len() {
        return Err(Failure::new(
            "BallsError",
            format!(
                "centers has {} rows but radii has {} entries: one radius per centre",
                centers.len(),
                radii.len()
            ),
        ));
    }
    Ok(centers
        .into_iter()
        .zip(radii)
        .map(|(center, radius)| Ball { center, radius })
        .collect())
}

fn export_error(e: ballcover::export::ExportError) -> Failure {
    use ballcover::export::ExportError as E;
    let class = match &e {
        E::BadBall { .. } => "BallsError",
        E::UnknownFormat { .. } | E::NoFormat { .. } | E::Option(_) => "SettingsError",
        _ => "WriteError",
    };
    Failure::new(class, e.to_string())
}

/// The CLI's ball writers: `path` whole or not at all (`-`: standard
/// output), in `format` (or the extension's). `extra` is JSON text of fields written after `balls` in a
/// JSON file (the report).
#[pyfunction]
#[pyo3(signature = (path, centers, radii, format, link, subdivisions, extra))]
#[allow(clippy::too_many_arguments)]
fn save(
    py: Python<'_>,
    path: PathBuf,
    centers: PyReadonlyArray2<'_, f64>,
    radii: PyReadonlyArray1<'_, f64>,
    format: Option<&str>,
    link: String,
    subdivisions: u32,
    extra: Option<String>,
) -> PyResult<()> {
    use ballcover::export::{self, ExportOptions, Format};
    let c = points(&centers, "centers");
    let radii: Vec<f64> = radii.as_array().iter().copied().collect();
    let format = format.map(|f| f.parse::<Format>());
    let run = move || -> Result<(), Failure> {
        let c = c.map_err(|f| Failure::new("BallsError", f.message))?;
        let balls = balls_in(c, radii)?;
        let format = format.transpose().map_err(export_error)?;
        let extra = match extra {
            Some(text) => Some(serde_json::from_str(&text).map_err(|e| {
                Failure::new("SettingsError", format!("the report is not JSON: {e}"))
            })?),
            None => None,
        };
        let opts = ExportOptions {
            link,
            extra,
            subdivisions,
            ..ExportOptions::default()
        };
        export::write_balls_to(&path, format, &balls, &opts, &[]).map_err(export_error)
    };
    py.detach(run).map_err(|f| f.into_pyerr(py))
}

/// Centres `(k, 3)` and radii `(k,)`.
type BallArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// The balls of a ball file of any format the CLI reads (json, sph, txt,
/// csv, yaml, urdf).
#[pyfunction]
fn read_balls<'py>(py: Python<'py>, path: PathBuf) -> PyResult<BallArrays<'py>> {
    let balls = py
        .detach(|| ballcover::export::read_balls(&path))
        .map_err(|e| {
            Failure::new("ReadError", e.to_string())
                .with("source", path.display().to_string().into())
                .into_pyerr(py)
        })?;
    Ok(balls_out(py, &balls))
}

/// The library's version, for reports and `ballcover.__version__`.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(cover, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(spherize_robot, m)?)?;
    m.add_function(wrap_pyfunction!(save, m)?)?;
    m.add_function(wrap_pyfunction!(read_balls, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    Ok(())
}
