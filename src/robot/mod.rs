//! Whole robots: a URDF in, every link covered with balls in its own frame,
//! and the robot outputs (spherized URDF, cuRobo YAML, SRDF, a one-ball
//! URDF, `balls.json`) written by [`write`].
//!
//! Each link's `<collision>` elements (or `<visual>`, by
//! [`GeometrySource::Visual`], and as a fallback for a link without
//! collision) are placed in the link frame (scale, then origin), joined into
//! one mesh (their union: overlap goes to the winding path), and covered by
//! the pipeline. Links run in parallel; results are in URDF link order.

pub mod resolve;
pub mod urdf;
pub mod write;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use crate::candidates::{candidates, Candidates};
use crate::export::{fnv1a64, ExportError};
use crate::geom::enclose::{enclosing_ball, EnclosingBall};
use crate::geom::Ball;
use crate::mesh::{InvalidMesh, ReadError, TriMesh, ValidMesh};
use crate::pipeline::{
    approx, approx_count, cover_candidates, verified, Approximation, PipelineError,
    PipelineTimings, RoundStats,
};
use crate::settings::{Offset, Settings};

pub use resolve::{Resolver, Unresolved};
pub use urdf::{Element, Geometry, Joint, Link, Pose, Urdf};

/// What went wrong with a robot: each names the link, the file tried or the
/// URDF line where it can.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// A `--cache` file is not a `balls.json` ballcover can read.
    #[error("--cache: {} is not a ballcover robot balls.json: {message}", path.display())]
    Cache {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read.
    #[error("cannot read {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's reason.
        error: std::io::Error,
    },
    /// The URDF is not well-formed XML.
    #[error("{}:{line}:{column}: malformed XML: {message}", path.display())]
    Xml {
        /// The URDF.
        path: PathBuf,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The parser's message.
        message: String,
    },
    /// The URDF is XML but not a URDF ballcover can read.
    #[error("{}:{line}: {message}", path.display())]
    Urdf {
        /// The URDF.
        path: PathBuf,
        /// 1-based line.
        line: u32,
        /// What is wrong.
        message: String,
    },
    /// A joint names a link the URDF does not define.
    #[error("{}:{line}: joint `{joint}` has {role} link `{link}`, which the URDF does not define", path.display())]
    UnknownLink {
        /// The URDF.
        path: PathBuf,
        /// 1-based line of the joint.
        line: u32,
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A mesh file does not exist.
    #[error("{}:{line}: link `{link}`: mesh file {} (from `{filename}`) does not exist (--skip-missing skips such links)", urdf.display(), file.display())]
    MissingFile {
        /// The URDF.
        urdf: PathBuf,
        /// 1-based line of the element.
        line: u32,
        /// The link.
        link: String,
        /// The path tried.
        file: PathBuf,
        /// The file name as the URDF gives it.
        filename: String,
    },
    /// A file name could not be turned into a path.
    #[error("{}:{line}: link `{link}`: cannot resolve `{filename}`: {reason}", urdf.display())]
    Unresolved {
        /// The URDF.
        urdf: PathBuf,
        /// 1-based line of the element.
        line: u32,
        /// The link.
        link: String,
        /// The file name as the URDF gives it.
        filename: String,
        /// Why.
        reason: String,
    },
    /// A mesh file could not be read.
    #[error("link `{link}`: {source}")]
    MeshRead {
        /// The link.
        link: String,
        /// The reader's error (with the file and location).
        source: Box<ReadError>,
    },
    /// A COLLADA file could not be read.
    #[error("link `{link}`: cannot read COLLADA file {}: {message}", file.display())]
    Collada {
        /// The link.
        link: String,
        /// The file.
        file: PathBuf,
        /// The reader's message.
        message: String,
    },
    /// A link's solid is refused.
    #[error("link `{link}`: {source}")]
    InvalidMesh {
        /// The link.
        link: String,
        /// The check's verdict.
        source: Box<InvalidMesh>,
    },
    /// The pipeline failed on a link.
    #[error("link `{link}`: {source}")]
    Pipeline {
        /// The link.
        link: String,
        /// The pipeline's error.
        source: Box<PipelineError>,
    },
    /// An option value is wrong (a link that does not exist, a bad length).
    #[error("{option}: {message}")]
    BadOption {
        /// The option.
        option: String,
        /// What is wrong.
        message: String,
    },
    /// An output could not be written.
    #[error(transparent)]
    Export(#[from] ExportError),
}

impl RobotError {
    /// Whether the error is about reading or writing a file (exit 2 in the
    /// CLI), rather than about the robot's content (exit 1).
    pub fn is_file_error(&self) -> bool {
        matches!(
            self,
            RobotError::Io { .. }
                | RobotError::Cache { .. }
                | RobotError::MissingFile { .. }
                | RobotError::Unresolved { .. }
                | RobotError::MeshRead { .. }
                | RobotError::Collada { .. }
                | RobotError::BadOption { .. }
                | RobotError::Export(_)
        )
    }
}

/// Which elements of a link are covered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GeometrySource {
    /// `<collision>` (visual only for a link that has none).
    #[default]
    Collision,
    /// `<visual>` (collision only for a link that has no visual).
    Visual,
}

/// Every option of `ballcover robot`.
#[derive(Clone, Debug, Default)]
pub struct RobotSettings {
    /// Which elements are covered.
    pub geometry: GeometrySource,
    /// `--count N`: a total ball budget for the robot (one common offset in
    /// metres across the links without an override).
    pub count: Option<usize>,
    /// `--link-count LINK=N` overrides.
    pub link_count: Vec<(String, usize)>,
    /// `--link-offset LINK=LEN` overrides.
    pub link_offset: Vec<(String, Offset)>,
    /// `--skip-link LINK`: links left as they are.
    pub skip_links: Vec<String>,
    /// Links whose mesh file is missing are skipped (reported), not an error.
    pub skip_missing: bool,
    /// `--package NAME=DIR`.
    pub packages: Vec<(String, PathBuf)>,
    /// `ROS_PACKAGE_PATH`.
    pub ros_package_path: Option<String>,
    /// The pipeline's settings; its `offset` is each link's offset (a
    /// percentage of the link's box, or metres).
    pub pipeline: Settings,
    /// `--cache DIR`: reuse the links of `DIR/balls.json` whose cache key
    /// (mesh files' hashes, elements, settings, ballcover version) is
    /// unchanged.
    pub cache: Option<PathBuf>,
}

/// Parses an offset for robots: a percentage of a link's box (`1%`) or a
/// length in metres, bare or with a unit (`0.005`, `0.005m`, `5mm`, `0.5cm`).
///
/// ```
/// use ballcover::{robot::parse_length, settings::Offset};
/// assert_eq!(parse_length("5mm").unwrap(), Offset::Absolute(0.005));
/// assert_eq!(parse_length("1%").unwrap(), Offset::Percent(1.0));
/// assert!(parse_length("5 parsecs").is_err());
/// ```
pub fn parse_length(s: &str) -> Result<Offset, RobotError> {
    let t = s.trim();
    let bad = || {
        RobotError::BadOption {
        option: "offset".into(),
        message: format!(
            "`{s}` is not a percentage (1%) or a positive length in metres (0.005, 5mm, 0.5cm, 0.005m)"
        ),
    }
    };
    if t.ends_with('%') {
        return t.parse::<Offset>().map_err(|_| bad());
    }
    let (num, factor) = if let Some(n) = t.strip_suffix("mm") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix("cm") {
        (n, 1e-2)
    } else if let Some(n) = t.strip_suffix('m') {
        (n, 1.0)
    } else {
        (t, 1.0)
    };
    let v: f64 = num.trim().parse().map_err(|_| bad())?;
    let o = Offset::Absolute(v * factor);
    if (v * factor).is_finite() && v > 0.0 {
        Ok(o)
    } else {
        Err(bad())
    }
}

/// Where a link's solid comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinkSource {
    /// Its `<collision>` elements.
    Collision,
    /// Its `<visual>` elements.
    Visual,
    /// Its `<visual>` elements, because it has no collision.
    VisualFallback,
    /// Its `<collision>` elements, because it has no visual.
    CollisionFallback,
}

impl LinkSource {
    /// Short name for tables.
    pub fn name(self) -> &'static str {
        match self {
            LinkSource::Collision => "collision",
            LinkSource::Visual => "visual",
            LinkSource::VisualFallback => "visual (no collision)",
            LinkSource::CollisionFallback => "collision (no visual)",
        }
    }
}

/// A mesh file a link was built from.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct SourceFile {
    /// The path read.
    pub path: PathBuf,
    /// FNV-1a 64 of its bytes (hex).
    pub fnv1a64: String,
}

/// A link's solid in its own frame, ready to cover.
#[derive(Clone, Debug)]
pub struct LinkSolid {
    /// Where the solid comes from.
    pub source: LinkSource,
    /// The union of its elements' meshes (empty for a lone sphere).
    pub mesh: TriMesh,
    /// A link that is one `<sphere>`: that ball, passed through.
    pub sphere: Option<Ball>,
    /// The files read.
    pub files: Vec<SourceFile>,
    /// The number of elements.
    pub elements: usize,
}

/// Why a link has no balls.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Skip {
    /// The link has no collision or visual geometry.
    NoGeometry,
    /// `--skip-link`.
    Asked,
    /// A mesh file is missing (`--skip-missing`).
    Missing {
        /// The path tried.
        file: PathBuf,
    },
}

/// One link's result.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct LinkResult {
    /// The link's name.
    pub name: String,
    /// Where its solid came from (none when skipped).
    pub source: Option<LinkSource>,
    /// Why it has no balls, if so.
    pub skipped: Option<Skip>,
    /// The files read.
    pub files: Vec<SourceFile>,
    /// Number of elements joined.
    pub elements: usize,
    /// Sample points (mesh vertices) covered.
    pub points: usize,
    /// The balls, in the link frame (metres).
    pub balls: Vec<Ball>,
    /// The offset used, in metres.
    pub offset: f64,
    /// The best proven lower bound on the number of balls of the link's set
    /// cover (tightening a surface cover may drop balls whose parts others
    /// hold, and leave fewer: the pipeline's `cover_balls`).
    pub lower_bound: usize,
    /// Sampled surface coverage (fraction), when measured.
    pub surface_coverage: Option<f64>,
    /// Largest protrusion of the balls beyond the surface (metres).
    pub max_protrusion: Option<f64>,
    /// Wall time of this link, seconds (reading and checking its meshes,
    /// and covering it).
    pub seconds: f64,
    /// Reading, placing, joining and checking its meshes, seconds.
    pub prepare_seconds: f64,
    /// The pipeline's time per stage, when the link went through it.
    pub timings_ms: Option<PipelineTimings>,
    /// The set cover's rounds of points, when it was solved so.
    pub rounds: Option<RoundStats>,
    /// The smallest ball (within the bound it carries) that holds all of
    /// `balls`: the link's ball in `NAME_spherized_1.urdf`.
    pub enclosing: Option<EnclosingBall>,
    /// What a rerun with `--cache` compares ([`link_key`]); none for a
    /// skipped link.
    #[serde(default)]
    pub cache_key: Option<String>,
    /// Taken from the cache (`--cache`) rather than computed; `seconds` is
    /// then this run's, the other times those of the run that computed it.
    #[serde(default)]
    pub cached: bool,
}

/// How `--count` split its budget.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RobotCountSearch {
    /// The budget asked for.
    pub target: usize,
    /// Balls of the links outside the search (overrides, spheres).
    pub fixed: usize,
    /// The common offset found, in metres.
    pub offset: f64,
    /// Offsets tried (metres) and the total ball count at each.
    pub steps: Vec<(f64, usize)>,
}

/// A covered robot.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RobotResult {
    /// The robot's name.
    pub robot: String,
    /// Every link, in URDF order.
    pub links: Vec<LinkResult>,
    /// The `--count` search, if any.
    pub count_search: Option<RobotCountSearch>,
    /// Total balls.
    pub total_balls: usize,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// The mesh of one element in the link frame: scaled, then placed by its
/// origin (a mirroring scale flips the triangles).
pub fn element_mesh(geometry: &Geometry, origin: &Pose, file_mesh: Option<TriMesh>) -> TriMesh {
    let (mut m, scale) = match geometry {
        Geometry::Mesh { scale, .. } => (file_mesh.unwrap_or_default(), *scale),
        Geometry::Box { size } => {
            let h = size.map(|s| s / 2.0);
            (crate::shapes::cuboid([-h[0], -h[1], -h[2]], h), [1.0; 3])
        }
        Geometry::Cylinder { radius, length } => (cylinder_mesh(*radius, *length), [1.0; 3]),
        Geometry::Sphere { radius } => (crate::shapes::icosphere(*radius, 2), [1.0; 3]),
        Geometry::Capsule { radius, length } => {
            let mut m = cylinder_mesh(*radius, *length);
            for z in [-length / 2.0, length / 2.0] {
                let mut s = crate::shapes::icosphere(*radius, 2);
                for p in &mut s.positions {
                    p[2] += z;
                }
                append(&mut m, &s);
            }
            (m, [1.0; 3])
        }
    };
    for p in &mut m.positions {
        let s = [p[0] * scale[0], p[1] * scale[1], p[2] * scale[2]];
        *p = origin.apply(s);
    }
    if scale[0] * scale[1] * scale[2] < 0.0 {
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
    }
    m
}

/// A closed cylinder along z centred at the origin, with side rings about
/// as far apart as its segments.
fn cylinder_mesh(radius: f64, length: f64) -> TriMesh {
    const SEGMENTS: usize = 32;
    let step = std::f64::consts::TAU * radius / SEGMENTS as f64;
    let rings = ((length / step).ceil() as usize).clamp(1, 64);
    let mut m = crate::shapes::cylinder(radius, length, SEGMENTS, rings);
    for p in &mut m.positions {
        p[2] -= length / 2.0;
    }
    m
}

fn append(to: &mut TriMesh, m: &TriMesh) {
    let base = to.positions.len() as u32;
    to.positions.extend_from_slice(&m.positions);
    to.triangles
        .extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
}

/// Reads a mesh file: COLLADA through `mesh-loader` (unit, up axis and node
/// transforms applied), everything else through [`crate::mesh::load`].
pub fn read_mesh_file(path: &Path, link: &str, settings: &Settings) -> Result<TriMesh, RobotError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext == "dae" {
        return read_collada(path, link);
    }
    let plain = Settings {
        scale: 1.0,
        ..settings.clone()
    };
    crate::mesh::load(path, None, &plain).map_err(|source| RobotError::MeshRead {
        link: link.to_string(),
        source: Box::new(source),
    })
}

fn read_collada(path: &Path, link: &str) -> Result<TriMesh, RobotError> {
    let err = |message: String| RobotError::Collada {
        link: link.to_string(),
        file: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    let scene = mesh_loader::Loader::default()
        .load_collada_from_slice(&bytes, path)
        .map_err(|e| err(e.to_string()))?;
    // mesh-loader applies the unit and the node transforms; the up axis is
    // ours to apply (Z_UP is the identity).
    let text = String::from_utf8_lossy(&bytes);
    let up = text
        .find("<up_axis>")
        .and_then(|i| text[i + 9..].split('<').next())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "Y_UP".to_string());
    let to_z_up = |p: [f32; 3]| -> [f64; 3] {
        let [x, y, z] = p.map(f64::from);
        match up.as_str() {
            "X_UP" => [-z, y, x],
            "Y_UP" => [x, -z, y],
            _ => [x, y, z],
        }
    };
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for m in &scene.meshes {
        let base = positions.len() as u32;
        positions.extend(m.vertices.iter().map(|&v| to_z_up(v)));
        for f in &m.faces {
            if f.iter().any(|&i| i as usize >= m.vertices.len()) {
                return Err(err(format!(
                    "mesh `{}` has a face index out of range",
                    m.name
                )));
            }
            triangles.push(f.map(|i| i + base));
        }
    }
    if triangles.is_empty() {
        return Err(err("no triangles".into()));
    }
    let mut mesh = TriMesh::from_parts(positions, triangles, &path.display().to_string());
    crate::mesh::merge_close_vertices(&mut mesh, 1e-10);
    Ok(mesh)
}

/// The elements of `link` that are covered, and where they come from;
/// `None` for a link without geometry.
fn link_elements(link: &Link, geometry: GeometrySource) -> Option<(&[Element], LinkSource)> {
    Some(
        match (geometry, link.collision.is_empty(), link.visual.is_empty()) {
            (_, true, true) => return None,
            (GeometrySource::Collision, false, _) => (&link.collision[..], LinkSource::Collision),
            (GeometrySource::Collision, true, false) => {
                (&link.visual[..], LinkSource::VisualFallback)
            }
            (GeometrySource::Visual, _, false) => (&link.visual[..], LinkSource::Visual),
            (GeometrySource::Visual, false, true) => {
                (&link.collision[..], LinkSource::CollisionFallback)
            }
        },
    )
}

/// The radius of a link that is one `<sphere>` (passed through as is).
fn lone_sphere(elements: &[Element]) -> Option<f64> {
    match elements {
        [e] => match e.geometry {
            Geometry::Sphere { radius } => Some(radius),
            _ => None,
        },
        _ => None,
    }
}

/// A link's elements read and joined in the link frame; `Ok(None)` when
/// the link has no geometry, `Err(Skip::Missing)` inside `Ok(Err(..))` when
/// a file is missing and `--skip-missing` is set.
pub fn link_solid(
    urdf: &Urdf,
    link: &Link,
    resolver: &Resolver,
    settings: &RobotSettings,
) -> Result<Result<LinkSolid, Skip>, RobotError> {
    let Some((elements, source)) = link_elements(link, settings.geometry) else {
        return Ok(Err(Skip::NoGeometry));
    };
    if let Some(radius) = lone_sphere(elements) {
        let e = &elements[0];
        return Ok(Ok(LinkSolid {
            source,
            mesh: TriMesh::default(),
            sphere: Some(Ball {
                center: e.origin.xyz,
                radius,
            }),
            files: Vec::new(),
            elements: 1,
        }));
    }
    let mut mesh = TriMesh::default();
    let mut files = Vec::new();
    for e in elements {
        let file_mesh = match &e.geometry {
            Geometry::Mesh { filename, .. } => {
                let file = resolver.resolve(filename).map_err(|u| RobotError::Unresolved {
                    urdf: urdf.path.clone(),
                    line: e.line,
                    link: link.name.clone(),
                    filename: filename.clone(),
                    reason: match u {
                        Unresolved::UnknownPackage(p) => format!(
                            "package `{p}` is not known (give --package {p}=DIR or add its parent folder to ROS_PACKAGE_PATH)"
                        ),
                        Unresolved::Scheme(s) => format!("the scheme `{s}://` is not supported"),
                    },
                })?;
                if !file.is_file() {
                    if settings.skip_missing {
                        return Ok(Err(Skip::Missing { file }));
                    }
                    return Err(RobotError::MissingFile {
                        urdf: urdf.path.clone(),
                        line: e.line,
                        link: link.name.clone(),
                        file,
                        filename: filename.clone(),
                    });
                }
                let bytes = std::fs::read(&file).map_err(|error| RobotError::Io {
                    path: file.clone(),
                    error,
                })?;
                files.push(SourceFile {
                    path: file.clone(),
                    fnv1a64: format!("{:016x}", fnv1a64(&bytes)),
                });
                Some(read_mesh_file(&file, &link.name, &settings.pipeline)?)
            }
            _ => None,
        };
        append(&mut mesh, &element_mesh(&e.geometry, &e.origin, file_mesh));
    }
    let name = format!("link {}", link.name);
    let mut mesh = TriMesh::from_parts(mesh.positions, mesh.triangles, &name);
    crate::mesh::merge_close_vertices(&mut mesh, settings.pipeline.tolerances.merge_relative);
    Ok(Ok(LinkSolid {
        source,
        mesh,
        sphere: None,
        files,
        elements: elements.len(),
    }))
}

/// How one link is to be covered.
// One per link, held while the links are covered: the size is no matter.
#[allow(clippy::large_enum_variant)]
enum Plan {
    Skip(Skip),
    Sphere(LinkSolid),
    Fixed(LinkSolid, ValidMesh, Settings),
    Count(LinkSolid, ValidMesh, usize),
    Budget(LinkSolid, ValidMesh),
    Cached(Box<LinkResult>),
}

/// One link covered: its result, and its candidates when it is in the
/// `--count` budget.
type Covered = Result<(LinkResult, Option<Candidates>), RobotError>;

impl Plan {
    /// The sample points of the link's solid (0 for nothing to cover).
    fn points(&self) -> usize {
        match self {
            Plan::Fixed(_, vm, _) | Plan::Count(_, vm, _) | Plan::Budget(_, vm) => {
                vm.mesh().positions.len()
            }
            Plan::Skip(_) | Plan::Sphere(_) | Plan::Cached(_) => 0,
        }
    }
}

fn check_link_names(urdf: &Urdf, option: &str, names: &[&str]) -> Result<(), RobotError> {
    for n in names {
        if !urdf.links.iter().any(|l| l.name == *n) {
            return Err(RobotError::BadOption {
                option: option.into(),
                message: format!("the URDF has no link `{n}`"),
            });
        }
    }
    Ok(())
}

/// Covers every link of `urdf` (read from `urdf.path`).
pub fn spherize(urdf: &Urdf, settings: &RobotSettings) -> Result<RobotResult, RobotError> {
    spherize_with_progress(urdf, settings, &|_| {})
}

/// What [`spherize_with_progress`] reports as it goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RobotProgress<'a> {
    /// A link is covered (from any thread; in no fixed order).
    LinkDone(&'a str),
    /// A step of the `--count` search over all links: the common offset
    /// tried (metres), the balls it gives over the searched links, and the
    /// number they must not exceed.
    CountStep {
        /// Steps so far, this one included.
        step: usize,
        /// The offset tried.
        offset: f64,
        /// Balls at that offset.
        balls: usize,
        /// The budget of the searched links.
        target: usize,
    },
}

/// [`spherize`], calling `progress` as each link is done and at each step
/// of the `--count` search.
pub fn spherize_with_progress(
    urdf: &Urdf,
    settings: &RobotSettings,
    progress: &(dyn Fn(RobotProgress<'_>) + Sync),
) -> Result<RobotResult, RobotError> {
    let t0 = Instant::now();
    settings
        .pipeline
        .validate()
        .map_err(|e| RobotError::BadOption {
            option: "settings".into(),
            message: e.to_string(),
        })?;
    fn names<'a>(it: impl Iterator<Item = &'a String>) -> Vec<&'a str> {
        it.map(String::as_str).collect()
    }
    check_link_names(
        urdf,
        "--link-count",
        &names(settings.link_count.iter().map(|(n, _)| n)),
    )?;
    check_link_names(
        urdf,
        "--link-offset",
        &names(settings.link_offset.iter().map(|(n, _)| n)),
    )?;
    check_link_names(urdf, "--skip-link", &names(settings.skip_links.iter()))?;
    let resolver = Resolver::new(
        &urdf.path,
        settings.packages.clone(),
        settings.ros_package_path.as_deref(),
    );
    let cache = match &settings.cache {
        Some(dir) => read_cache(dir)?,
        None => CacheFile::default(),
    };
    // Every link's key (cheap: the files are hashed, not parsed). A link in
    // the `--count` budget depends on every link (the budget is shared),
    // so its key holds all of theirs.
    let own: Vec<Option<(String, bool)>> = urdf
        .links
        .par_iter()
        .map(|link| link_key(link, &resolver, settings))
        .collect();
    let group = settings.count.map(|n| {
        let mut all = format!("budget {n}\n");
        for k in &own {
            all.push_str(k.as_ref().map_or("-", |(k, _)| k.as_str()));
            all.push('\n');
        }
        format!("{:016x}", fnv1a64(all.as_bytes()))
    });
    let keys: Vec<Option<String>> = own
        .iter()
        .map(|k| {
            k.as_ref().map(|(k, budget)| match (&group, budget) {
                (Some(g), true) => format!("{:016x}", fnv1a64(format!("{k} {g}").as_bytes())),
                _ => k.clone(),
            })
        })
        .collect();
    let is_budget: Vec<bool> = own
        .iter()
        .map(|k| k.as_ref().is_some_and(|k| k.1))
        .collect();
    let mut reuse: Vec<Option<LinkResult>> = urdf
        .links
        .iter()
        .zip(&keys)
        .map(|(link, key)| {
            let key = key.as_ref()?;
            cache
                .links
                .iter()
                .find(|l| l.name == link.name && l.cache_key.as_ref() == Some(key))
                .cloned()
        })
        .collect();
    // The budget's links are reused together, with the search, or not at
    // all.
    let budget_cached = is_budget.iter().any(|&b| b)
        && cache.count_search.is_some()
        && is_budget
            .iter()
            .zip(&reuse)
            .all(|(&b, r)| !b || r.is_some());
    if !budget_cached {
        for (r, &b) in reuse.iter_mut().zip(&is_budget) {
            if b {
                *r = None;
            }
        }
    }
    let timed: Vec<Result<(Plan, f64), RobotError>> = urdf
        .links
        .par_iter()
        .zip(reuse)
        .map(|(link, reused)| {
            let t = Instant::now();
            let p = match reused {
                Some(mut r) => {
                    r.cached = true;
                    Ok(Plan::Cached(Box::new(r)))
                }
                None => plan(urdf, link, &resolver, settings),
            };
            p.map(|p| (p, t.elapsed().as_secs_f64()))
        })
        .collect();
    let mut plans = Vec::with_capacity(timed.len());
    for r in timed {
        plans.push(r?);
    }
    // The links are taken largest first, each by the next free worker
    // (a queue, not halves of the list), so that a large link does not
    // start last; results go back into URDF order.
    let mut order: Vec<usize> = (0..plans.len()).collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(plans[i].0.points()), i));
    let mut done: Vec<(usize, Covered)> = order
        .into_iter()
        .par_bridge()
        .map(|i| {
            let ((p, prep_s), link) = (&plans[i], &urdf.links[i]);
            let r = cover_plan(link, p, *prep_s, settings);
            progress(RobotProgress::LinkDone(&link.name));
            (i, r)
        })
        .collect();
    done.sort_by_key(|(i, _)| *i);
    let covered: Vec<Covered> = done.into_iter().map(|(_, r)| r).collect();
    let mut results = Vec::with_capacity(covered.len());
    let mut budget = Vec::new();
    for (i, r) in covered.into_iter().enumerate() {
        let (res, cands) = r?;
        if let Some(c) = cands {
            budget.push((i, c));
        }
        results.push(res);
    }
    let mut count_search = None;
    if let Some(n) = settings.count {
        count_search = Some(if budget_cached {
            cache.count_search.clone().expect("checked above")
        } else {
            run_budget(&mut results, &plans, budget, n, urdf, settings, progress)?
        });
    }
    for (r, k) in results.iter_mut().zip(keys) {
        r.cache_key = k;
    }
    for r in &mut results {
        r.enclosing = enclosing_ball(&r.balls);
    }
    let total_balls = results.iter().map(|r| r.balls.len()).sum();
    Ok(RobotResult {
        robot: urdf.name.clone(),
        links: results,
        count_search,
        total_balls,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

fn plan(
    urdf: &Urdf,
    link: &Link,
    resolver: &Resolver,
    settings: &RobotSettings,
) -> Result<Plan, RobotError> {
    if settings.skip_links.contains(&link.name) {
        return Ok(Plan::Skip(Skip::Asked));
    }
    let solid = match link_solid(urdf, link, resolver, settings)? {
        Ok(s) => s,
        Err(skip) => return Ok(Plan::Skip(skip)),
    };
    if solid.sphere.is_some() {
        return Ok(Plan::Sphere(solid));
    }
    let vm = ValidMesh::new(solid.mesh.clone(), &settings.pipeline).map_err(|source| {
        RobotError::InvalidMesh {
            link: link.name.clone(),
            source: Box::new(source),
        }
    })?;
    if let Some((_, n)) = settings.link_count.iter().find(|(l, _)| *l == link.name) {
        return Ok(Plan::Count(solid, vm, *n));
    }
    if let Some((_, o)) = settings.link_offset.iter().find(|(l, _)| *l == link.name) {
        let s = Settings {
            offset: *o,
            ..settings.pipeline.clone()
        };
        return Ok(Plan::Fixed(solid, vm, s));
    }
    if settings.count.is_some() {
        return Ok(Plan::Budget(solid, vm));
    }
    let s = settings.pipeline.clone();
    Ok(Plan::Fixed(solid, vm, s))
}

fn pipeline_err(link: &Link) -> impl Fn(PipelineError) -> RobotError + '_ {
    move |source| RobotError::Pipeline {
        link: link.name.clone(),
        source: Box::new(source),
    }
}

fn result_of(
    link: &Link,
    solid: &LinkSolid,
    a: &Approximation,
    prepare_seconds: f64,
    seconds: f64,
) -> LinkResult {
    let q = a.report.quality.as_ref();
    LinkResult {
        name: link.name.clone(),
        source: Some(solid.source),
        skipped: None,
        files: solid.files.clone(),
        elements: solid.elements,
        points: a.report.points,
        balls: a.balls.clone(),
        offset: a.report.eps,
        lower_bound: a.report.lower_bound,
        surface_coverage: q.map(|q| q.surface_coverage),
        max_protrusion: q.map(|q| q.max_protrusion),
        seconds,
        prepare_seconds,
        timings_ms: Some(a.report.timings_ms.clone()),
        rounds: a.report.rounds.clone(),
        enclosing: None,
        cache_key: None,
        cached: false,
    }
}

fn cover_plan(
    link: &Link,
    plan: &Plan,
    prep_s: f64,
    settings: &RobotSettings,
) -> Result<(LinkResult, Option<Candidates>), RobotError> {
    let t = Instant::now();
    let secs = |t: Instant| prep_s + t.elapsed().as_secs_f64();
    Ok(match plan {
        Plan::Cached(r) => {
            let mut r = (**r).clone();
            r.seconds = prep_s;
            (r, None)
        }
        Plan::Skip(skip) => (
            LinkResult {
                name: link.name.clone(),
                source: None,
                skipped: Some(skip.clone()),
                files: Vec::new(),
                elements: 0,
                points: 0,
                balls: Vec::new(),
                offset: 0.0,
                lower_bound: 0,
                surface_coverage: None,
                max_protrusion: None,
                seconds: prep_s,
                prepare_seconds: prep_s,
                ..LinkResult::default()
            },
            None,
        ),
        Plan::Sphere(solid) => (
            LinkResult {
                name: link.name.clone(),
                source: Some(solid.source),
                skipped: None,
                files: Vec::new(),
                elements: 1,
                points: 0,
                balls: vec![solid.sphere.expect("a sphere plan has its sphere")],
                offset: 0.0,
                lower_bound: 1,
                surface_coverage: Some(1.0),
                max_protrusion: Some(0.0),
                seconds: prep_s,
                prepare_seconds: prep_s,
                ..LinkResult::default()
            },
            None,
        ),
        Plan::Fixed(solid, vm, s) => {
            let a = approx(vm, s).map_err(pipeline_err(link))?;
            (result_of(link, solid, &a, prep_s, secs(t)), None)
        }
        Plan::Count(solid, vm, n) => {
            let (a, _) = approx_count(vm, &settings.pipeline, *n).map_err(pipeline_err(link))?;
            (result_of(link, solid, &a, prep_s, secs(t)), None)
        }
        Plan::Budget(solid, vm) => {
            let c = candidates(vm, &settings.pipeline)
                .map_err(|e| pipeline_err(link)(PipelineError::from(e)))?;
            let mut r = result_of_skeleton(link, solid);
            r.seconds = secs(t);
            r.prepare_seconds = prep_s;
            (r, Some(c))
        }
    })
}

fn result_of_skeleton(link: &Link, solid: &LinkSolid) -> LinkResult {
    LinkResult {
        name: link.name.clone(),
        source: Some(solid.source),
        skipped: None,
        files: solid.files.clone(),
        elements: solid.elements,
        points: 0,
        balls: Vec::new(),
        offset: 0.0,
        lower_bound: 0,
        ..LinkResult::default()
    }
}

/// `--count N`: one common absolute offset for the links in the budget,
/// the smallest (within `count_precision`) whose total is at most what the
/// other links leave of `n`. Each link's poles are computed once.
fn run_budget(
    results: &mut [LinkResult],
    plans: &[(Plan, f64)],
    budget: Vec<(usize, Candidates)>,
    n: usize,
    urdf: &Urdf,
    settings: &RobotSettings,
    progress: &(dyn Fn(RobotProgress<'_>) + Sync),
) -> Result<RobotCountSearch, RobotError> {
    let fixed: usize = results.iter().map(|r| r.balls.len()).sum();
    let target = n.saturating_sub(fixed);
    let meshes: Vec<(&ValidMesh, &Link)> = budget
        .iter()
        .map(|(i, _)| match &plans[*i].0 {
            Plan::Budget(_, vm) => (vm, &urdf.links[*i]),
            _ => unreachable!("only budget plans have candidates"),
        })
        .collect();
    let mut fast = settings.pipeline.clone();
    fast.quality = None;
    fast.cover.greedy_baseline = false;
    fast.cover.lp_bound = false;
    // Drafts, as the single mesh's count search: no small-instance search.
    fast.cover.small_search_node_budget = 0;
    let step = std::cell::Cell::new(0usize);
    let total_at = |eps: f64| -> Result<usize, RobotError> {
        let counts: Vec<Result<usize, RobotError>> = budget
            .par_iter()
            .zip(&meshes)
            .map(|((_, c), (vm, link))| {
                let longest = vm.report().bbox_longest_edge;
                let c = c.with_offset(eps, 100.0 * eps / longest);
                cover_candidates(vm, &c, &fast)
                    .map(|a| a.report.balls)
                    .map_err(pipeline_err(link))
            })
            .collect();
        let balls = counts.into_iter().sum::<Result<usize, RobotError>>()?;
        step.set(step.get() + 1);
        progress(RobotProgress::CountStep {
            step: step.get(),
            offset: eps,
            balls,
            target,
        });
        Ok(balls)
    };
    let mut steps = Vec::new();
    let largest = meshes
        .iter()
        .map(|(vm, _)| {
            let r = vm.report();
            crate::geom::dist2(r.bbox_min, r.bbox_max).sqrt()
        })
        .fold(0.0, f64::max);
    let mut hi = largest.max(1e-9);
    let mut lo = hi * 1e-8;
    if !budget.is_empty() {
        let k = total_at(lo)?;
        steps.push((lo, k));
        if k <= target {
            hi = lo;
        } else {
            let k = total_at(hi)?;
            steps.push((hi, k));
            if k <= target {
                while hi / lo > 1.0 + settings.pipeline.count_precision {
                    let mid = (lo * hi).sqrt();
                    let k = total_at(mid)?;
                    steps.push((mid, k));
                    if k <= target {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
            }
        }
    }
    let eps = hi;
    let finals: Vec<Result<LinkResult, RobotError>> = budget
        .par_iter()
        .zip(&meshes)
        .map(|((i, c), (vm, link))| {
            let t = Instant::now();
            let longest = vm.report().bbox_longest_edge;
            let pct = 100.0 * eps / longest;
            let c = c.with_offset(eps, pct);
            let s = Settings {
                offset: Offset::Absolute(eps),
                ..settings.pipeline.clone()
            };
            let a = cover_candidates(vm, &c, &s)
                .and_then(|a| verified(vm, &s, a))
                .map_err(pipeline_err(link))?;
            let solid = match &plans[*i].0 {
                Plan::Budget(solid, _) => solid,
                _ => unreachable!("only budget plans have candidates"),
            };
            Ok(result_of(
                link,
                solid,
                &a,
                results[*i].prepare_seconds,
                results[*i].seconds + t.elapsed().as_secs_f64(),
            ))
        })
        .collect();
    for ((i, _), r) in budget.iter().zip(finals) {
        results[*i] = r?;
    }
    Ok(RobotCountSearch {
        target: n,
        fixed,
        offset: eps,
        steps,
    })
}

/// What a `--cache` folder's `balls.json` holds that a rerun can reuse.
#[derive(Default)]
struct CacheFile {
    links: Vec<LinkResult>,
    count_search: Option<RobotCountSearch>,
}

/// Reads `dir/balls.json`; none there is an empty cache. A link entry that
/// does not read as one (another version's) is left out: it will not
/// match.
fn read_cache(dir: &Path) -> Result<CacheFile, RobotError> {
    let path = dir.join("balls.json");
    if !path.exists() {
        return Ok(CacheFile::default());
    }
    let text = std::fs::read_to_string(&path).map_err(|error| RobotError::Io {
        path: path.clone(),
        error,
    })?;
    let bad = |message: String| RobotError::Cache {
        path: path.clone(),
        message,
    };
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let links = v
        .get("links")
        .and_then(|l| l.as_array())
        .ok_or_else(|| bad("it has no `links` list".into()))?;
    Ok(CacheFile {
        links: links
            .iter()
            .filter_map(|l| serde_json::from_value(l.clone()).ok())
            .collect(),
        count_search: v
            .get("count_search")
            .and_then(|c| serde_json::from_value(c.clone()).ok()),
    })
}

/// A link's cache key: the FNV-1a 64 hash (hex) of the ballcover version,
/// which elements are covered (with their origins and geometry), each mesh
/// file's resolved path and content hash, the link's own offset or count,
/// and every pipeline setting. With it, whether the link is in the
/// `--count` budget. `None` for a link that is skipped, has no geometry, or
/// names a file that cannot be found (planning it reports why).
pub fn link_key(
    link: &Link,
    resolver: &Resolver,
    settings: &RobotSettings,
) -> Option<(String, bool)> {
    if settings.skip_links.contains(&link.name) {
        return None;
    }
    let (elements, source) = link_elements(link, settings.geometry)?;
    let mut k = format!(
        "ballcover {}\nsource {source:?}\n",
        env!("CARGO_PKG_VERSION")
    );
    for e in elements {
        let _ = writeln!(k, "element {:?} {:?}", e.origin, e.geometry);
        if let Geometry::Mesh { filename, .. } = &e.geometry {
            let file = resolver.resolve(filename).ok()?;
            let bytes = std::fs::read(&file).ok()?;
            let _ = writeln!(k, "file {} {:016x}", file.display(), fnv1a64(&bytes));
        }
    }
    let sphere = lone_sphere(elements).is_some();
    let budget = if let Some((_, n)) = settings.link_count.iter().find(|(l, _)| *l == link.name) {
        let _ = writeln!(k, "count {n}");
        false
    } else if let Some((_, o)) = settings.link_offset.iter().find(|(l, _)| *l == link.name) {
        let _ = writeln!(k, "offset {o:?}");
        false
    } else {
        !sphere && settings.count.is_some()
    };
    k.push_str(&serde_json::to_string(&settings.pipeline).ok()?);
    Some((format!("{:016x}", fnv1a64(k.as_bytes())), budget))
}

/// Reads `path` and covers the robot: [`Urdf::read`] then [`spherize`].
pub fn spherize_file(
    path: &Path,
    settings: &RobotSettings,
) -> Result<(Urdf, RobotResult), RobotError> {
    let urdf = Urdf::read(path)?;
    let r = spherize(&urdf, settings)?;
    Ok((urdf, r))
}
