//! Where a ball file came from: the source mesh (its path, size and a
//! content hash) and the ballcover version, recorded in the JSON ball file
//! so that a reader can tell whether the balls belong to a mesh.

use super::ExportError;
use std::path::Path;

/// The 64-bit FNV-1a hash of `bytes`: a simple, stable content hash (not a
/// cryptographic one) for telling whether a mesh file changed.
///
/// ```
/// use ballcover::export::fnv1a64;
/// assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
/// assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
/// ```
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The source mesh of a ball file, as recorded in its `source` field.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SourceInfo {
    /// The path as given on the command line (`<stdin>` for standard input).
    pub path: String,
    /// Size of the file in bytes.
    pub bytes: u64,
    /// [`fnv1a64`] of the file's bytes, as 16 hexadecimal digits.
    pub fnv1a64: String,
}

impl SourceInfo {
    /// The record of `bytes` read from `path`.
    ///
    /// ```
    /// let s = ballcover::export::SourceInfo::of_bytes("m.obj", b"a");
    /// assert_eq!(s.fnv1a64, "af63dc4c8601ec8c");
    /// assert_eq!(s.bytes, 1);
    /// ```
    pub fn of_bytes(path: &str, bytes: &[u8]) -> SourceInfo {
        SourceInfo {
            path: path.to_string(),
            bytes: bytes.len() as u64,
            fnv1a64: format!("{:016x}", fnv1a64(bytes)),
        }
    }

    /// The record of the file at `path` (read again, whole).
    pub fn of_file(path: &Path) -> Result<SourceInfo, ExportError> {
        let bytes = std::fs::read(path).map_err(|error| ExportError::File {
            path: path.to_path_buf(),
            error,
        })?;
        Ok(SourceInfo::of_bytes(&path.display().to_string(), &bytes))
    }

    /// Whether `other` records the same content (size and hash; the path
    /// may differ).
    pub fn same_content(&self, other: &SourceInfo) -> bool {
        self.bytes == other.bytes && self.fnv1a64 == other.fnv1a64
    }

    /// The top-level fields a JSON ball file gets for provenance:
    /// `ballcover_version` and `source`.
    pub fn json_fields(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut m = serde_json::Map::new();
        m.insert(
            "ballcover_version".to_string(),
            env!("CARGO_PKG_VERSION").into(),
        );
        m.insert(
            "source".to_string(),
            serde_json::to_value(self).unwrap_or(serde_json::Value::Null),
        );
        m
    }
}
