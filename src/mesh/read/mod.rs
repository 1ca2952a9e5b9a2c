//! Mesh readers: OBJ, STL (ASCII and binary), PLY (ASCII and binary, both
//! endiannesses) and OFF, into a welded [`TriMesh`].

use super::TriMesh;
use crate::settings::Limits;
use std::path::Path;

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

/// Why a mesh file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("{source_name}: cannot read: {error}")]
    Io {
        /// Display name of the file.
        source_name: String,
        /// The underlying error.
        error: std::io::Error,
    },
}

/// Reads a mesh from a file; the format comes from `format` or else from the
/// file's extension.
pub fn read_path(
    _path: &Path,
    _format: Option<MeshFormat>,
    _limits: &Limits,
) -> Result<TriMesh, ReadError> {
    todo!("readers")
}

/// Reads a mesh from bytes in a known format; `source_name` names the
/// source in messages.
pub fn read_bytes(
    _bytes: &[u8],
    _format: MeshFormat,
    _source_name: &str,
    _limits: &Limits,
) -> Result<TriMesh, ReadError> {
    todo!("readers")
}
