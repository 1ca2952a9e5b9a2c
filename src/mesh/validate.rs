//! Checking the paper's preconditions on a [`TriMesh`].

use super::{Location, TriMesh};

/// The kinds of defect the checker reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DefectKind {
    /// The mesh has no triangles.
    NoFaces,
}

/// One kind of defect, how often it occurs and where it first occurs.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Defect {
    /// What is wrong.
    pub kind: DefectKind,
    /// How many instances.
    pub count: usize,
    /// The first instance.
    pub first: Location,
}

/// What `ballcover check` reports.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CheckReport {
    /// Every defect found.
    pub defects: Vec<Defect>,
}

/// Checks the paper's preconditions.
pub fn validate(mesh: &TriMesh) -> CheckReport {
    let mut defects = Vec::new();
    if mesh.triangles.is_empty() {
        defects.push(Defect {
            kind: DefectKind::NoFaces,
            count: 1,
            first: Location::Mesh,
        });
    }
    CheckReport { defects }
}
