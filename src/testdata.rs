//! Locating the shared test meshes, for tests and benchmarks.
//!
//! The meshes live outside the repository (some carry licences that forbid
//! copying them in). By default they are read from `../shared/data/meshes`
//! relative to the crate root; the environment variable
//! [`DATA_ENV`] (`BALLCOVER_DATA`) points elsewhere.

use std::path::PathBuf;

/// Name of the environment variable that overrides the data folder.
pub const DATA_ENV: &str = "BALLCOVER_DATA";

/// The folder that holds the shared meshes (the one with `MANIFEST.md`).
///
/// # Panics
/// When the folder does not exist, with a message that says how to set
/// [`DATA_ENV`]: tests that need real meshes must fail, never pass silently.
pub fn data_dir() -> PathBuf {
    let dir = match std::env::var_os(DATA_ENV) {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/meshes"),
    };
    if !dir.join("MANIFEST.md").is_file() {
        panic!(
            "test meshes not found: {} has no MANIFEST.md. Set {DATA_ENV}=/path/to/shared/data/meshes \
             (the folder with MANIFEST.md) to run the tests that read real meshes.",
            dir.display()
        );
    }
    dir
}

/// Path of one shared mesh, e.g. `mesh_path("organic/bunny_closed_34834v.obj")`.
///
/// # Panics
/// As [`data_dir`], and when the file is missing.
pub fn mesh_path(relative: &str) -> PathBuf {
    let p = data_dir().join(relative);
    assert!(
        p.is_file(),
        "test mesh {} is missing from the data folder",
        p.display()
    );
    p
}

/// Every mesh file (`.obj`, `.stl`, `.ply`, `.off`) under the data folder,
/// sorted, as paths.
///
/// # Panics
/// As [`data_dir`].
pub fn mesh_files() -> Vec<PathBuf> {
    let mut dirs = vec![data_dir()];
    let mut files = Vec::new();
    while let Some(d) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().and_then(|x| x.to_str()).is_some_and(|x| {
                ["obj", "stl", "ply", "off"].contains(&x.to_ascii_lowercase().as_str())
            }) {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// Fewer closed meshes than this in the data folder means files went
/// missing or stopped loading: [`closed_meshes`] panics rather than let the
/// tests that loop over it pass on fewer.
pub const MIN_CLOSED_MESHES: usize = 40;

/// Folders of the data folder whose meshes are meant to fail `check` (or to
/// fail reading): their rejects are expected.
pub const REJECT_FOLDERS: [&str; 2] = ["broken", "multibody"];

/// Every mesh of the data folder that meets the paper's preconditions as
/// read (the closed ones, on the exact path), with its name relative to
/// the folder, in file order.
///
/// # Panics
/// As [`data_dir`]; when a mesh outside [`REJECT_FOLDERS`] cannot be read or
/// fails `check` (naming the file and the error), and when fewer than
/// [`MIN_CLOSED_MESHES`] pass: a reader or checker regression must fail the
/// tests, not shrink what they loop over.
pub fn closed_meshes() -> Vec<(String, crate::mesh::ValidMesh)> {
    let s = crate::Settings::default();
    let dir = data_dir();
    let mut out = Vec::new();
    for p in mesh_files() {
        let name = p.strip_prefix(&dir).unwrap_or(&p).display().to_string();
        let expected_reject = REJECT_FOLDERS
            .iter()
            .any(|f| p.strip_prefix(dir.join(f)).is_ok());
        let checked = crate::mesh::load(&p, None, &s)
            .map_err(|e| e.to_string())
            .and_then(|m| crate::mesh::ValidMesh::new(m, &s).map_err(|e| e.to_string()))
            .and_then(|v| {
                if v.report().valid {
                    Ok(v)
                } else {
                    Err("not a valid closed manifold as read (taken by the winding number)".into())
                }
            });
        match checked {
            Ok(v) => out.push((name, v)),
            Err(e) if !expected_reject => {
                panic!("test mesh {name} (outside {REJECT_FOLDERS:?}) is rejected: {e}")
            }
            Err(_) => {}
        }
    }
    assert!(
        out.len() >= MIN_CLOSED_MESHES,
        "only {} closed meshes under {} (at least {MIN_CLOSED_MESHES} expected)",
        out.len(),
        dir.display()
    );
    out
}
