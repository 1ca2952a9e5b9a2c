//! The top-level error: one variant per pipeline stage, each wrapping that
//! stage's typed error. Hitting a time or node limit is not an error: the
//! set-cover result carries it as a status.

use crate::batch::BatchError;
use crate::candidates::CandidatesError;
use crate::cover::CoverError;
use crate::delaunay::DelaunayError;
use crate::export::ExportError;
use crate::mesh::{InvalidMesh, ReadError};
use crate::pipeline::PipelineError;
use crate::robot::RobotError;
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
    /// The Delaunay tetrahedralization failed.
    #[error(transparent)]
    Delaunay(#[from] DelaunayError),
    /// The candidate stage failed.
    #[error(transparent)]
    Candidates(#[from] CandidatesError),
    /// The set-cover instance could not be built.
    #[error(transparent)]
    Cover(#[from] CoverError),
    /// The pipeline failed.
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    /// An output could not be written, or a ball file read.
    #[error(transparent)]
    Export(#[from] ExportError),
    /// A robot (URDF) could not be read or covered.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// A batch could not run (one mesh's failure is its summary row, not
    /// this).
    #[error(transparent)]
    Batch(#[from] BatchError),
}

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
