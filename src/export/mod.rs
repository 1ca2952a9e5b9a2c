//! Output of the balls: writers per file format, readers for the formats we
//! read back, atomic file writing, and pictures (a ray caster for the mesh
//! with its balls and a line plot of ball counts).
//!
//! Every writer takes any [`std::io::Write`]; [`write_file`] writes a whole
//! file or nothing (a temporary file in the same directory, then a rename)
//! and refuses to overwrite a protected path such as the input mesh.
//!
//! Numbers are written so that they read back to the same `f64` (Rust's
//! shortest round-trip formatting), so [`read_json`] and [`read_sph`] give
//! back bit-identical balls.
//!
//! ```
//! use ballcover::export::{write, read_json, ExportOptions, Format};
//! use ballcover::geom::Ball;
//! let balls = vec![Ball { center: [0.1, 0.2, 0.3], radius: 0.5 }];
//! let mut out = Vec::new();
//! write(&mut out, Format::Json, &balls, &ExportOptions::default()).unwrap();
//! assert_eq!(read_json(&out[..]).unwrap(), balls);
//! ```

mod atomic;
mod meshes;
mod plot;
mod provenance;
mod render;
mod text;

use crate::geom::Ball;
use std::io::Write;
use std::path::{Path, PathBuf};

pub use atomic::check_writable;
pub use atomic::write_atomic;
pub use meshes::{ball_mesh, write_glb, write_gltf, write_obj, write_ply, BallMesh, PlyEncoding};
pub use plot::{plot_counts, render_counts, CountRow};
pub use provenance::{fnv1a64, SourceInfo};
pub use render::{render, write_png, Image, RenderOptions, Up};
pub use text::yaml_num;
pub use text::{
    read_ball_file, read_balls, read_json, read_sph, read_txt, read_urdf, read_yaml, write_csv,
    write_json, write_sph, write_txt, write_urdf, write_yaml, BallFile, BallFileInfo,
};

/// An output format for the balls.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// `{"balls": [{"center": [x, y, z], "radius": r}, ...]}` plus extra top-level fields.
    Json,
    /// One `x y z r` line per ball.
    Txt,
    /// A header `x,y,z,r`, then one `x,y,z,r` line per ball.
    Csv,
    /// SphereTree `.sph` (Bradshaw and O'Sullivan's toolkit, read by foam and VAMP).
    Sph,
    /// cuRobo-style collision spheres: `collision_spheres:` / link / list of center, radius.
    Yaml,
    /// A URDF `<robot>` with one `<link>` holding one `<collision>` sphere per ball.
    Urdf,
    /// A mesh of the balls (icospheres), PLY.
    Ply,
    /// A mesh of the balls (icospheres), Wavefront OBJ.
    Obj,
    /// A mesh of the balls, glTF 2.0 JSON with the buffer embedded as base64.
    Gltf,
    /// A mesh of the balls, binary glTF 2.0 container.
    Glb,
}

impl Format {
    /// Every format, in a fixed order.
    pub const ALL: [Format; 10] = [
        Format::Json,
        Format::Txt,
        Format::Csv,
        Format::Sph,
        Format::Yaml,
        Format::Urdf,
        Format::Ply,
        Format::Obj,
        Format::Gltf,
        Format::Glb,
    ];

    /// The format of a file name extension (without the dot, any case):
    /// `json`, `txt`/`xyzr`, `csv`, `sph`, `yaml`/`yml`, `urdf`, `ply`,
    /// `obj`, `gltf`, `glb`.
    pub fn from_extension(ext: &str) -> Option<Format> {
        Some(match ext.to_ascii_lowercase().as_str() {
            "json" => Format::Json,
            "txt" | "xyzr" => Format::Txt,
            "csv" => Format::Csv,
            "sph" => Format::Sph,
            "yaml" | "yml" => Format::Yaml,
            "urdf" => Format::Urdf,
            "ply" => Format::Ply,
            "obj" => Format::Obj,
            "gltf" => Format::Gltf,
            "glb" => Format::Glb,
            _ => return None,
        })
    }

    /// The format named by a path's extension.
    pub fn from_path(path: &Path) -> Option<Format> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(Format::from_extension)
    }

    /// The usual extension (and the name accepted by [`str::parse`]).
    pub fn extension(self) -> &'static str {
        match self {
            Format::Json => "json",
            Format::Txt => "txt",
            Format::Csv => "csv",
            Format::Sph => "sph",
            Format::Yaml => "yaml",
            Format::Urdf => "urdf",
            Format::Ply => "ply",
            Format::Obj => "obj",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
        }
    }

    /// Whether the format is binary (bytes, not text).
    pub fn is_binary(self) -> bool {
        matches!(self, Format::Glb)
    }
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.extension())
    }
}

impl std::str::FromStr for Format {
    type Err = ExportError;

    fn from_str(s: &str) -> Result<Format, ExportError> {
        Format::from_extension(s.trim_start_matches('.')).ok_or_else(|| {
            ExportError::UnknownFormat {
                given: s.to_string(),
            }
        })
    }
}

/// Options of the writers.
#[derive(Clone, Debug)]
pub struct ExportOptions {
    /// Link name for YAML and URDF (and the robot name of URDF, the mesh
    /// name of glTF). Default `base_link`.
    pub link: String,
    /// Extra top-level JSON fields (settings, report): an object whose keys
    /// are written after `balls` (a key `balls` in it is ignored).
    pub extra: Option<serde_json::Value>,
    /// Subdivision level of the icospheres of PLY, OBJ and glTF (0 gives 20
    /// triangles per ball, each level four times more). Default 2.
    pub subdivisions: u32,
    /// PLY binary (default) or ASCII.
    pub ply: PlyEncoding,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            link: "base_link".to_string(),
            extra: None,
            subdivisions: 2,
            ply: PlyEncoding::BinaryLittleEndian,
        }
    }
}

/// Errors of the writers, readers and pictures.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// A format name or extension that is not known.
    #[error("unknown output format `{given}` (known: json, txt, csv, sph, yaml, urdf, ply, obj, gltf, glb)")]
    UnknownFormat {
        /// What was given.
        given: String,
    },
    /// The output path has no extension that names a format.
    #[error("cannot tell the output format from `{path}`: give a format or use an extension such as .json")]
    NoFormat {
        /// The path.
        path: PathBuf,
    },
    /// A ball with a non-finite coordinate or a negative or non-finite radius.
    #[error("ball {index} is not writable: centre {center:?}, radius {radius}")]
    BadBall {
        /// Index of the ball.
        index: usize,
        /// Its centre.
        center: [f64; 3],
        /// Its radius.
        radius: f64,
    },
    /// The output path is one of the protected paths (an input).
    #[error("refusing to overwrite `{path}`: it is an input file")]
    Protected {
        /// The output path.
        path: PathBuf,
    },
    /// The output path is a folder.
    #[error("cannot write `{path}`: it is a folder; give a file name")]
    IsFolder {
        /// The output path.
        path: PathBuf,
    },
    /// The folder of the output path does not exist.
    #[error("cannot write `{path}`: the folder `{folder}` does not exist")]
    NoFolder {
        /// The output path.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
    /// A picture path whose extension is not `.png`.
    #[error("cannot write `{path}`: pictures are written as PNG only, so the name must end in `.png` (or be `-` for standard output)")]
    NotPng {
        /// The picture path.
        path: PathBuf,
    },
    /// An option out of range.
    #[error("invalid option: {0}")]
    Option(String),
    /// An input/output error while writing to a stream.
    #[error("write failed: {0}")]
    Io(#[from] std::io::Error),
    /// An input/output error on a named file. The error is part of the
    /// message, not a separate `source()`, so that a printed chain names
    /// it once.
    #[error("`{path}`: {error}")]
    File {
        /// The file.
        path: PathBuf,
        /// The error.
        error: std::io::Error,
    },
    /// JSON that does not hold a ball list.
    #[error("not a ball list: {0}")]
    Json(#[from] serde_json::Error),
    /// A ball file that could not be read, with the file's name.
    #[error("`{path}`: {error}")]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong (its text is part of this message).
        error: Box<ExportError>,
    },
    /// A text ball file (`.sph`, `.txt`, `.csv`) that does not parse.
    #[error("line {line}: {message}")]
    Parse {
        /// Line number, from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The PNG encoder failed.
    #[error("PNG encoding failed: {0}")]
    Png(#[from] png::EncodingError),
}

/// Checks that every ball can be written: finite centre, finite radius >= 0.
pub fn check_balls(balls: &[Ball]) -> Result<(), ExportError> {
    for (index, b) in balls.iter().enumerate() {
        if !(b.center.iter().all(|c| c.is_finite()) && b.radius.is_finite() && b.radius >= 0.0) {
            return Err(ExportError::BadBall {
                index,
                center: b.center,
                radius: b.radius,
            });
        }
    }
    Ok(())
}

/// Writes `balls` in `format` to `w`.
pub fn write(
    w: &mut dyn Write,
    format: Format,
    balls: &[Ball],
    opts: &ExportOptions,
) -> Result<(), ExportError> {
    check_balls(balls)?;
    match format {
        Format::Json => write_json(&mut *w, balls, opts.extra.as_ref()),
        Format::Txt => write_txt(&mut *w, balls),
        Format::Csv => write_csv(&mut *w, balls),
        Format::Sph => write_sph(&mut *w, balls),
        Format::Yaml => write_yaml(&mut *w, balls, &opts.link),
        Format::Urdf => write_urdf(&mut *w, balls, &opts.link),
        Format::Ply => write_ply(&mut *w, balls, opts.subdivisions, opts.ply),
        Format::Obj => write_obj(&mut *w, balls, opts.subdivisions),
        Format::Gltf => write_gltf(&mut *w, balls, opts.subdivisions, &opts.link),
        Format::Glb => write_glb(&mut *w, balls, opts.subdivisions, &opts.link),
    }
}

/// Writes `balls` to the file `path`, whole or not at all, in `format` (or
/// the format of the extension when `None`). Errors with
/// [`ExportError::Protected`] when `path` is (after resolving links) one of
/// `protect`, such as the input mesh.
pub fn write_file(
    path: &Path,
    format: Option<Format>,
    balls: &[Ball],
    opts: &ExportOptions,
    protect: &[&Path],
) -> Result<(), ExportError> {
    let format = match format {
        Some(f) => f,
        None => Format::from_path(path).ok_or_else(|| ExportError::NoFormat {
            path: path.to_path_buf(),
        })?,
    };
    check_balls(balls)?;
    write_atomic(path, protect, |w| write(w, format, balls, opts))
}

/// Whether an output path means standard output (`-`).
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The format balls are written in to `path`: `format` when given, else
/// the extension's; `-` (standard output) without a format is JSON.
///
/// ```
/// use ballcover::export::{output_format, Format};
/// use std::path::Path;
/// assert_eq!(output_format(Path::new("-"), None).unwrap(), Format::Json);
/// assert_eq!(output_format(Path::new("-"), Some(Format::Sph)).unwrap(), Format::Sph);
/// assert_eq!(output_format(Path::new("b.csv"), None).unwrap(), Format::Csv);
/// assert!(output_format(Path::new("b"), None).is_err());
/// ```
pub fn output_format(path: &Path, format: Option<Format>) -> Result<Format, ExportError> {
    match format {
        Some(f) => Ok(f),
        None if is_stdout(path) => Ok(Format::Json),
        None => Format::from_path(path).ok_or_else(|| ExportError::NoFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Checks, before any work, that balls can be written to `path` (a file,
/// or `-` for standard output) in `format` (or the extension's): the format
/// is known and the file writable ([`check_writable`]). Returns the format.
pub fn check_ball_output(
    path: &Path,
    format: Option<Format>,
    protect: &[&Path],
) -> Result<Format, ExportError> {
    if !is_stdout(path) {
        check_writable(path, protect)?;
    }
    output_format(path, format)
}

/// Writes `balls` to `path`, whole or not at all ([`write_file`]), or to
/// standard output when `path` is `-`; the format as [`output_format`] says.
pub fn write_balls_to(
    path: &Path,
    format: Option<Format>,
    balls: &[Ball],
    opts: &ExportOptions,
    protect: &[&Path],
) -> Result<(), ExportError> {
    let f = output_format(path, format)?;
    if is_stdout(path) {
        check_balls(balls)?;
        let mut buf = Vec::new();
        write(&mut buf, f, balls, opts)?;
        let mut out = std::io::stdout().lock();
        out.write_all(&buf)?;
        out.flush()?;
        Ok(())
    } else {
        write_file(path, Some(f), balls, opts, protect)
    }
}

/// Checks that `path` can take a picture: `-` (standard output), or a name
/// ending in `.png` (any case) that is writable ([`check_writable`]).
/// Other extensions are refused: pictures are PNG only.
///
/// ```
/// use ballcover::export::check_picture_output;
/// use std::path::Path;
/// assert!(check_picture_output(Path::new("-"), &[]).is_ok());
/// let err = check_picture_output(Path::new("pic.jpg"), &[]).unwrap_err();
/// assert!(err.to_string().contains("PNG only"));
/// ```
pub fn check_picture_output(path: &Path, protect: &[&Path]) -> Result<(), ExportError> {
    if is_stdout(path) {
        return Ok(());
    }
    check_png_name(path)?;
    check_writable(path, protect)
}

/// [`ExportError::NotPng`] unless `path` ends in `.png` (any case).
pub(crate) fn check_png_name(path: &Path) -> Result<(), ExportError> {
    let png = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if png {
        Ok(())
    } else {
        Err(ExportError::NotPng {
            path: path.to_path_buf(),
        })
    }
}

/// Writes `image` as PNG to `path` ([`write_png`]) or, for `-`, to standard
/// output.
pub fn write_picture(path: &Path, image: &Image, protect: &[&Path]) -> Result<(), ExportError> {
    if is_stdout(path) {
        let mut buf = Vec::new();
        image.encode_png(&mut buf)?;
        let mut out = std::io::stdout().lock();
        out.write_all(&buf)?;
        out.flush()?;
        Ok(())
    } else {
        write_png(path, image, protect)
    }
}
