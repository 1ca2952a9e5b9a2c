//! The top-level error: one variant per pipeline stage, each wrapping that
//! stage's typed error.

use crate::mesh::{InvalidMesh, ReadError};
use crate::settings::SettingsError;

/// Any error the library returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Invalid settings.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// The mesh file could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The mesh does not meet the paper's preconditions.
    #[error(transparent)]
    InvalidMesh(#[from] InvalidMesh),
}

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
