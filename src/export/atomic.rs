//! Whole-or-nothing file writing: a temporary file in the same directory,
//! flushed and synced, then renamed over the target.

use super::ExportError;
use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The path with links and `..` resolved: the path itself when it exists,
/// else its resolved directory joined with its file name, else the path as
/// given made absolute.
fn resolve(path: &Path) -> PathBuf {
    if let Ok(p) = fs::canonicalize(path) {
        return p;
    }
    let dir = parent_dir(path);
    if let (Ok(d), Some(name)) = (fs::canonicalize(dir), path.file_name()) {
        return d.join(name);
    }
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// The directory a path's file lives in (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The resolved target of `path` after the checks that need no writing:
/// not one of `protect`, not a folder, in a folder that exists.
pub(crate) fn checked_target(path: &Path, protect: &[&Path]) -> Result<PathBuf, ExportError> {
    let target = resolve(path);
    for p in protect {
        if resolve(p) == target {
            return Err(ExportError::Protected {
                path: path.to_path_buf(),
            });
        }
    }
    if target.is_dir() {
        return Err(ExportError::IsFolder {
            path: path.to_path_buf(),
        });
    }
    let dir = parent_dir(&target);
    if !dir.is_dir() {
        return Err(ExportError::NoFolder {
            path: path.to_path_buf(),
            folder: parent_dir(path).to_path_buf(),
        });
    }
    Ok(target)
}

/// Checks, before any work, that [`write_atomic`] can write `path`: it is
/// not one of `protect`, not a folder, its folder exists, and a file can be
/// created there (a temporary file is created and removed again). An
/// existing file at `path` is fine: it is replaced (whole) when written.
///
/// ```
/// use ballcover::export::check_writable;
/// let ok = std::env::temp_dir().join("ballcover-doc-check.json");
/// assert!(check_writable(&ok, &[]).is_ok());
/// let err = check_writable(std::path::Path::new("/nonexistent/d.json"), &[]).unwrap_err();
/// assert!(err.to_string().contains("does not exist"));
/// assert!(check_writable(&std::env::temp_dir(), &[]).is_err());
/// ```
pub fn check_writable(path: &Path, protect: &[&Path]) -> Result<(), ExportError> {
    let target = checked_target(path, protect)?;
    let dir = parent_dir(&target);
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_string());
    loop {
        let k = COUNTER.fetch_add(1, Ordering::Relaxed);
        let probe = dir.join(format!(".{name}.probe-{}-{k}", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&probe) {
            Ok(f) => {
                drop(f);
                let _ = fs::remove_file(&probe);
                return Ok(());
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(error) => {
                return Err(ExportError::File {
                    path: path.to_path_buf(),
                    error,
                })
            }
        }
    }
}

/// Removes the temporary file unless disarmed.
struct TempGuard {
    path: Option<PathBuf>,
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        if let Some(p) = self.path.take() {
            let _ = fs::remove_file(p);
        }
    }
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes a file whole or not at all: `fill` writes the content into a
/// temporary file next to `path` (named `.NAME.tmp-PID-K`), which is then
/// flushed, synced and renamed onto `path`. On any error the temporary
/// file is removed and an existing `path` is left as it was.
///
/// Errors with [`ExportError::Protected`] when `path` resolves to one of
/// `protect` (for example the input mesh), before anything is written.
///
/// ```
/// let dir = std::env::temp_dir();
/// let out = dir.join(format!("ballcover-doc-atomic-{}.txt", std::process::id()));
/// ballcover::export::write_atomic(&out, &[], |w| Ok(w.write_all(b"hello\n")?)).unwrap();
/// assert_eq!(std::fs::read(&out).unwrap(), b"hello\n");
/// // Writing onto a protected path fails.
/// assert!(ballcover::export::write_atomic(&out, &[&out], |_| Ok(())).is_err());
/// std::fs::remove_file(&out).unwrap();
/// ```
pub fn write_atomic<F>(path: &Path, protect: &[&Path], fill: F) -> Result<(), ExportError>
where
    F: FnOnce(&mut dyn Write) -> Result<(), ExportError>,
{
    let target = checked_target(path, protect)?;
    let file_err = |p: &Path| {
        let p = p.to_path_buf();
        move |error| ExportError::File { path: p, error }
    };
    let dir = parent_dir(&target).to_path_buf();
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_string());
    let (file, tmp) = loop {
        let k = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{name}.tmp-{}-{k}", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => break (f, tmp),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(file_err(path)(e)),
        }
    };
    let mut guard = TempGuard {
        path: Some(tmp.clone()),
    };
    let mut w = BufWriter::new(file);
    fill(&mut w)?;
    let file: File = w.into_inner().map_err(|e| file_err(path)(e.into_error()))?;
    file.sync_all().map_err(file_err(path))?;
    drop(file);
    fs::rename(&tmp, &target).map_err(file_err(path))?;
    guard.path = None;
    Ok(())
}
