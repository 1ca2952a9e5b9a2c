//! # ballcover
//!
//! Turns a closed triangle mesh into a near-minimal set of balls that covers
//! it, following "Approximating Boundary-Triangulated Objects with Balls".
//! See `ARCHITECTURE.md` for the stages and how they depend on each other.

#![warn(missing_docs)]

pub mod batch;
pub mod candidates;
pub mod certify;
pub mod cover;
pub mod delaunay;
pub mod error;
pub mod export;
pub mod fit;
pub mod geom;
pub mod label;
pub mod mesh;
pub mod pipeline;
pub mod refine;
pub mod robot;
pub mod sample;
pub mod settings;
pub mod shapes;
pub mod shrink;
pub mod solid;
#[doc(hidden)]
pub mod testdata;

pub use error::{Error, Result};
pub use settings::Settings;
