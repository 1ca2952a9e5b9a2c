//! Mesh readers: OBJ, STL (ASCII and binary), PLY (ASCII and binary, both
//! endiannesses) and OFF, into a welded [`TriMesh`].
//!
//! Every reader is hand-written over the raw bytes, so that each error names
//! the file and the place (a 1-based line for text, a byte offset for binary
//! data), and so that no input can make a reader panic, hang or allocate
//! more than a small multiple of the file size: declared counts are checked
//! against [`Limits`] and against what the remaining bytes could hold before
//! anything is allocated from them.
//!
//! Each reader produces the file's vertex records and polygon faces; the
//! shared back end then welds vertices with bit-identical positions (`-0.0`
//! equals `0.0`; NaN and infinite coordinates are kept for validation to
//! report), drops unreferenced vertices, keeps first-appearance order and
//! triangulates polygons by ear clipping with exact predicates.
//!
//! ```
//! use ballcover::mesh::{read_bytes, MeshFormat};
//! use ballcover::settings::Limits;
//! let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
//! let mesh = read_bytes(obj, MeshFormat::Obj, "square.obj", &Limits::default()).unwrap();
//! assert_eq!(mesh.positions.len(), 4);
//! assert_eq!(mesh.triangles.len(), 2);
//! assert_eq!(mesh.provenance.face_line, vec![5]);
//! ```

mod obj;
mod off;
mod ply;
mod stl;
mod text;
mod triangulate;
pub(crate) mod weld;

use super::TriMesh;
use crate::settings::Limits;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshFormat {
    /// Wavefront OBJ.
    Obj,
    /// STL, ASCII or binary (told apart by content).
    Stl,
    /// PLY, ASCII or binary little/big endian.
    Ply,
    /// OFF (Object File Format), ASCII.
    Off,
}

impl MeshFormat {
    /// Every supported format.
    pub const ALL: [MeshFormat; 4] = [
        MeshFormat::Obj,
        MeshFormat::Stl,
        MeshFormat::Ply,
        MeshFormat::Off,
    ];

    /// The format's lower-case name, as accepted by `--format`.
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Obj => "obj",
            MeshFormat::Stl => "stl",
            MeshFormat::Ply => "ply",
            MeshFormat::Off => "off",
        }
    }

    /// The format for a file extension (without or with the leading dot),
    /// ignoring case; `None` for an unknown extension.
    ///
    /// ```
    /// use ballcover::mesh::MeshFormat;
    /// assert_eq!(MeshFormat::from_extension("STL"), Some(MeshFormat::Stl));
    /// assert_eq!(MeshFormat::from_extension(".obj"), Some(MeshFormat::Obj));
    /// assert_eq!(MeshFormat::from_extension("gltf"), None);
    /// ```
    pub fn from_extension(ext: &str) -> Option<MeshFormat> {
        let ext = ext.strip_prefix('.').unwrap_or(ext);
        MeshFormat::ALL
            .into_iter()
            .find(|f| ext.eq_ignore_ascii_case(f.name()))
    }
}

impl fmt::Display for MeshFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A format name that is not one of `obj`, `stl`, `ply`, `off`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown mesh format `{0}`; expected one of obj, stl, ply, off")]
pub struct UnknownFormatName(pub String);

impl FromStr for MeshFormat {
    type Err = UnknownFormatName;

    /// Parses `obj`, `stl`, `ply` or `off`, ignoring case.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        MeshFormat::ALL
            .into_iter()
            .find(|f| s.eq_ignore_ascii_case(f.name()))
            .ok_or_else(|| UnknownFormatName(s.to_string()))
    }
}

/// Where in a file a [`ReadError`] happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum At {
    /// A 1-based line of a text file (or of a PLY header).
    Line(u64),
    /// A 0-based byte offset into binary data.
    Offset(u64),
}

impl fmt::Display for At {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            At::Line(l) => write!(f, "line {l}"),
            At::Offset(o) => write!(f, "byte offset {o}"),
        }
    }
}

/// Why a mesh file could not be read. Every variant names the source and,
/// where there is one, the place in it ([`At`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("{source_name}: cannot read: {error}")]
    Io {
        /// Display name of the file.
        source_name: String,
        /// The underlying error.
        error: std::io::Error,
    },
    /// The path is a folder, not a mesh file.
    #[error(
        "{source_name}: is a folder, not a mesh file; give one mesh file (OBJ, STL, PLY or OFF)"
    )]
    IsFolder {
        /// Display name of the folder.
        source_name: String,
    },
    /// No format was given and the extension does not name one.
    #[error(
        "{source_name}: cannot tell the mesh format from {}; \
         known extensions are .obj .stl .ply .off; pass --format obj|stl|ply|off",
        match .extension { Some(e) => format!("the extension `.{e}`"), None => "a name without an extension".to_string() }
    )]
    UnknownFormat {
        /// Display name of the file.
        source_name: String,
        /// The file's extension, if it has one.
        extension: Option<String>,
    },
    /// The file is larger than `limits.max_file_bytes`.
    #[error("{source_name}: the file has {size} bytes, more than the limit of {limit} bytes (limits.max_file_bytes)")]
    FileTooLarge {
        /// Display name of the file.
        source_name: String,
        /// Size of the file in bytes.
        size: u64,
        /// The limit in bytes.
        limit: u64,
    },
    /// The file's header is not one of the format's.
    #[error("{source_name}: {at}: bad {format} header: {problem}; expected {expected}")]
    BadHeader {
        /// Display name of the file.
        source_name: String,
        /// Format being read.
        format: MeshFormat,
        /// Where.
        at: At,
        /// What is wrong.
        problem: String,
        /// What was expected.
        expected: String,
    },
    /// The file ends before the data it declares or needs.
    #[error("{source_name}: {at}: unexpected end of file; expected {expected}")]
    UnexpectedEof {
        /// Display name of the file.
        source_name: String,
        /// Where the file ends (or the record that is cut short).
        at: At,
        /// What was expected.
        expected: String,
    },
    /// A token or binary value that should be a number is not one (or is
    /// not a valid number of the needed kind).
    #[error("{source_name}: {at}: bad number `{token}`; expected {expected}")]
    BadNumber {
        /// Display name of the file.
        source_name: String,
        /// Where.
        at: At,
        /// The offending text (shortened, escaped).
        token: String,
        /// What was expected.
        expected: String,
    },
    /// A face refers to a vertex that does not exist.
    #[error("{source_name}: {at}: vertex index {index} is out of range; the file has {vertices} vertices, so expected {expected}")]
    IndexOutOfRange {
        /// Display name of the file.
        source_name: String,
        /// Where the face is.
        at: At,
        /// The index as written in the file.
        index: i64,
        /// Number of vertex records in the file (at that point, for OBJ
        /// relative indices).
        vertices: u64,
        /// The valid range, in the file's convention.
        expected: String,
    },
    /// A face with fewer than 3 vertices.
    #[error("{source_name}: {at}: face with {count} vertices; expected at least 3")]
    TooFewVertices {
        /// Display name of the file.
        source_name: String,
        /// Where the face is.
        at: At,
        /// Number of vertices of the face.
        count: u64,
    },
    /// A declared or actual count of vertices or faces exceeds the limit.
    #[error(
        "{source_name}: {at}: {count} {what} is more than the limit of {limit} (limits.max_{what})"
    )]
    CountExceedsLimit {
        /// Display name of the file.
        source_name: String,
        /// Where the count is declared (or reached).
        at: At,
        /// `vertices` or `faces`.
        what: &'static str,
        /// The count.
        count: u64,
        /// The limit.
        limit: u64,
    },
    /// A header declares more records than the rest of the file could hold.
    #[error("{source_name}: {at}: the header declares {count} {what}, which need at least {needed} bytes, but only {available} bytes follow the header; expected a complete file")]
    CountExceedsData {
        /// Display name of the file.
        source_name: String,
        /// Where the count is declared.
        at: At,
        /// What is counted.
        what: String,
        /// The declared count.
        count: u64,
        /// Lower bound on the bytes those records need (from the first
        /// element up to this one).
        needed: u128,
        /// Bytes after the header.
        available: u64,
    },
    /// A binary file whose size does not match its header (for binary STL:
    /// 84 + 50 bytes per triangle).
    #[error("{source_name}: byte offset 80: binary STL header declares {triangles} triangles, which need 84 + 50 × {triangles} = {expected} bytes, but the file has {actual} bytes (truncated or not an STL file)")]
    SizeMismatch {
        /// Display name of the file.
        source_name: String,
        /// Triangle count in the header.
        triangles: u64,
        /// Expected file size in bytes.
        expected: u64,
        /// Actual file size in bytes.
        actual: u64,
    },
    /// A PLY property with a type this reader does not support.
    #[error("{source_name}: {at}: PLY property `{property}` has unsupported type `{type_name}`; expected one of char, uchar, short, ushort, int, uint, float, double (or int8, uint8, int16, uint16, int32, uint32, float32, float64)")]
    UnsupportedPlyType {
        /// Display name of the file.
        source_name: String,
        /// Header line of the property.
        at: At,
        /// Name of the property.
        property: String,
        /// The type as written.
        type_name: String,
    },
    /// Vertex and face arrays handed over in memory ([`read_arrays`]) that
    /// are not a mesh: a face index out of range, more rows than the limits.
    #[error("{source_name}: {problem}")]
    BadArray {
        /// Display name of the arrays' source.
        source_name: String,
        /// What is wrong, with the row and column.
        problem: String,
    },
    /// Any other syntax error: an unknown statement, a misplaced keyword.
    #[error("{source_name}: {at}: {problem}; expected {expected}")]
    Malformed {
        /// Display name of the file.
        source_name: String,
        /// Where.
        at: At,
        /// What is wrong.
        problem: String,
        /// What was expected.
        expected: String,
    },
}

impl ReadError {
    /// Display name of the source the error is about.
    pub fn source_name(&self) -> &str {
        match self {
            ReadError::Io { source_name, .. }
            | ReadError::IsFolder { source_name }
            | ReadError::UnknownFormat { source_name, .. }
            | ReadError::FileTooLarge { source_name, .. }
            | ReadError::BadHeader { source_name, .. }
            | ReadError::UnexpectedEof { source_name, .. }
            | ReadError::BadNumber { source_name, .. }
            | ReadError::IndexOutOfRange { source_name, .. }
            | ReadError::TooFewVertices { source_name, .. }
            | ReadError::CountExceedsLimit { source_name, .. }
            | ReadError::CountExceedsData { source_name, .. }
            | ReadError::SizeMismatch { source_name, .. }
            | ReadError::UnsupportedPlyType { source_name, .. }
            | ReadError::BadArray { source_name, .. }
            | ReadError::Malformed { source_name, .. } => source_name,
        }
    }

    /// Where in the file the error is, when it is at one place.
    pub fn at(&self) -> Option<At> {
        match self {
            ReadError::BadHeader { at, .. }
            | ReadError::UnexpectedEof { at, .. }
            | ReadError::BadNumber { at, .. }
            | ReadError::IndexOutOfRange { at, .. }
            | ReadError::TooFewVertices { at, .. }
            | ReadError::CountExceedsLimit { at, .. }
            | ReadError::CountExceedsData { at, .. }
            | ReadError::UnsupportedPlyType { at, .. }
            | ReadError::Malformed { at, .. } => Some(*at),
            ReadError::SizeMismatch { .. } => Some(At::Offset(80)),
            ReadError::Io { .. }
            | ReadError::IsFolder { .. }
            | ReadError::UnknownFormat { .. }
            | ReadError::BadArray { .. }
            | ReadError::FileTooLarge { .. } => None,
        }
    }
}

/// Reads a mesh from a file; the format comes from `format` or else from the
/// file's extension (case-insensitive `.obj`, `.stl`, `.ply`, `.off`). The
/// file size is checked against `limits.max_file_bytes` before reading.
pub fn read_path(
    path: &Path,
    format: Option<MeshFormat>,
    limits: &Limits,
) -> Result<TriMesh, ReadError> {
    let source_name = path.display().to_string();
    if path.is_dir() {
        return Err(ReadError::IsFolder { source_name });
    }
    let format = match format {
        Some(f) => f,
        None => {
            let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
            match ext.as_deref().and_then(MeshFormat::from_extension) {
                Some(f) => f,
                None => {
                    return Err(ReadError::UnknownFormat {
                        source_name,
                        extension: ext,
                    })
                }
            }
        }
    };
    let io = |error| ReadError::Io {
        source_name: source_name.clone(),
        error,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > limits.max_file_bytes {
        return Err(ReadError::FileTooLarge {
            source_name,
            size,
            limit: limits.max_file_bytes,
        });
    }
    let bytes = std::fs::read(path).map_err(io)?;
    read_bytes(&bytes, format, &source_name, limits)
}

/// Reads a mesh from bytes in a known format; `source_name` names the
/// source in messages. Used for standard input too.
pub fn read_bytes(
    bytes: &[u8],
    format: MeshFormat,
    source_name: &str,
    limits: &Limits,
) -> Result<TriMesh, ReadError> {
    if bytes.len() as u64 > limits.max_file_bytes {
        return Err(ReadError::FileTooLarge {
            source_name: source_name.to_string(),
            size: bytes.len() as u64,
            limit: limits.max_file_bytes,
        });
    }
    let ctx = Ctx {
        source_name,
        max_vertices: limits.max_vertices.min(u32::MAX as u64 - 1),
        max_faces: limits.max_faces.min(u32::MAX as u64 - 1),
    };
    let raw = if bytes.iter().all(|&b| text::is_ws(b)) {
        // An empty or whitespace-only file of any format: no vertices, no faces.
        weld::Raw::new(true)
    } else {
        match format {
            MeshFormat::Obj => obj::parse(bytes, &ctx)?,
            MeshFormat::Stl => stl::parse(bytes, &ctx)?,
            MeshFormat::Ply => ply::parse(bytes, &ctx)?,
            MeshFormat::Off => off::parse(bytes, &ctx)?,
        }
    };
    weld::finish(raw, Some(format), &ctx)
}

/// Reads a mesh from arrays in memory: vertex positions and triangles as
/// indices into them (0-based), as NumPy users hold a mesh. The result is
/// what a file with these records would give: bit-identical positions
/// welded, unreferenced vertices dropped, the provenance's vertex and face
/// records being the rows of the arrays. Indices are checked here, so that
/// a bad row is an error naming it rather than a panic later; NaN and
/// infinite coordinates are kept for validation to report, as from a file.
///
/// ```
/// use ballcover::mesh::read_arrays;
/// use ballcover::settings::Limits;
/// let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]];
/// let f = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 4]];
/// let m = read_arrays(&v, &f, "<arrays>", &Limits::default()).unwrap();
/// assert_eq!((m.positions.len(), m.triangles[3]), (4, [1, 2, 3]));
/// let e = read_arrays(&v, &[[0, 1, 5]], "<arrays>", &Limits::default()).unwrap_err();
/// assert!(e.to_string().contains("faces[0, 2] = 5 is out of range"), "{e}");
/// ```
pub fn read_arrays(
    positions: &[[f64; 3]],
    faces: &[[i64; 3]],
    source_name: &str,
    limits: &Limits,
) -> Result<TriMesh, ReadError> {
    let bad = |problem: String| ReadError::BadArray {
        source_name: source_name.to_string(),
        problem,
    };
    // The same caps as the readers: indices and face numbers fit in `u32`.
    let max_vertices = limits.max_vertices.min(u32::MAX as u64 - 1);
    let max_faces = limits.max_faces.min(u32::MAX as u64 - 1);
    for (what, count, limit) in [
        ("vertices", positions.len() as u64, max_vertices),
        ("faces", faces.len() as u64, max_faces),
    ] {
        if count > limit {
            return Err(bad(format!(
                "{count} {what} is more than the limit of {limit} (limits.max_{what})"
            )));
        }
    }
    let n = positions.len() as i64;
    let mut raw = weld::Raw::new(false);
    raw.positions = positions.to_vec();
    raw.indices.reserve(3 * faces.len());
    for (row, face) in faces.iter().enumerate() {
        raw.begin_face(row as u64);
        for (column, &i) in face.iter().enumerate() {
            if !(0..n).contains(&i) {
                let expected = if n == 0 {
                    "no index at all (there are no vertices)".to_string()
                } else {
                    format!("0..={}", n - 1)
                };
                return Err(bad(format!(
                    "faces[{row}, {column}] = {i} is out of range: there are {n} vertices, so expected {expected}"
                )));
            }
            raw.indices.push(i as u32);
        }
    }
    let ctx = Ctx {
        source_name,
        max_vertices,
        max_faces,
    };
    weld::finish(raw, None, &ctx)
}

/// What every reader needs: the source name for messages and the limits.
pub(crate) struct Ctx<'a> {
    pub source_name: &'a str,
    /// `limits.max_vertices`, capped so that indices fit in `u32`.
    pub max_vertices: u64,
    /// `limits.max_faces`, capped so that face numbers fit in `u32`.
    pub max_faces: u64,
}

impl Ctx<'_> {
    pub fn src(&self) -> String {
        self.source_name.to_string()
    }

    pub fn eof(&self, at: At, expected: impl Into<String>) -> ReadError {
        ReadError::UnexpectedEof {
            source_name: self.src(),
            at,
            expected: expected.into(),
        }
    }

    pub fn bad_number(&self, at: At, token: &[u8], expected: impl Into<String>) -> ReadError {
        ReadError::BadNumber {
            source_name: self.src(),
            at,
            token: text::show(token),
            expected: expected.into(),
        }
    }

    pub fn malformed(
        &self,
        at: At,
        problem: impl Into<String>,
        expected: impl Into<String>,
    ) -> ReadError {
        ReadError::Malformed {
            source_name: self.src(),
            at,
            problem: problem.into(),
            expected: expected.into(),
        }
    }

    pub fn bad_header(
        &self,
        format: MeshFormat,
        at: At,
        problem: impl Into<String>,
        expected: impl Into<String>,
    ) -> ReadError {
        ReadError::BadHeader {
            source_name: self.src(),
            format,
            at,
            problem: problem.into(),
            expected: expected.into(),
        }
    }

    pub fn too_few(&self, at: At, count: u64) -> ReadError {
        ReadError::TooFewVertices {
            source_name: self.src(),
            at,
            count,
        }
    }

    /// Checks a vertex count (declared, or reached while reading).
    pub fn check_vertices(&self, at: At, count: u64) -> Result<(), ReadError> {
        if count > self.max_vertices {
            return Err(ReadError::CountExceedsLimit {
                source_name: self.src(),
                at,
                what: "vertices",
                count,
                limit: self.max_vertices,
            });
        }
        Ok(())
    }

    /// Checks a face count (declared, or reached while reading).
    pub fn check_faces(&self, at: At, count: u64) -> Result<(), ReadError> {
        if count > self.max_faces {
            return Err(ReadError::CountExceedsLimit {
                source_name: self.src(),
                at,
                what: "faces",
                count,
                limit: self.max_faces,
            });
        }
        Ok(())
    }
}
