//! Which meshes a batch covers, in which order, and where each one's
//! output goes.
//!
//! An input is a mesh file, a folder (searched recursively for the
//! extensions the reader knows, hidden entries and the output folder
//! skipped, sorted by path), or a list file: `@FILE` always, and any file
//! ending in `.txt` or `.lst`. A list holds one path per line, relative to
//! the list's own folder; blank lines and lines starting with `#` are
//! skipped; an entry may be a mesh or a folder, not another list.

use super::BatchError;
use crate::mesh::MeshFormat;
use std::path::{Component, Path, PathBuf};

/// One mesh of a batch: where it is and where its output goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshJob {
    /// The path as found (a command-line input, a folder joined with what
    /// was found in it, a list's folder joined with the entry).
    pub path: PathBuf,
    /// The output's path relative to the output folder, `/`-separated.
    pub output: String,
}

/// Whether a command-line input names a list file, and which: `@FILE`, or
/// a path ending in `.txt` or `.lst` (any case).
///
/// ```
/// use ballcover::batch::list_file;
/// use std::path::Path;
/// assert_eq!(list_file(Path::new("@meshes")), Some(Path::new("meshes").to_path_buf()));
/// assert_eq!(list_file(Path::new("todo.LST")), Some(Path::new("todo.LST").to_path_buf()));
/// assert_eq!(list_file(Path::new("bunny.obj")), None);
/// ```
pub fn list_file(input: &Path) -> Option<PathBuf> {
    let s = input.to_string_lossy();
    if let Some(rest) = s.strip_prefix('@') {
        return Some(PathBuf::from(rest));
    }
    let ext = input.extension()?.to_str()?.to_ascii_lowercase();
    (ext == "txt" || ext == "lst").then(|| input.to_path_buf())
}

/// Whether a file name has an extension the mesh reader knows.
fn is_mesh_name(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .and_then(MeshFormat::from_extension)
        .is_some()
}

/// `p` made absolute and with `.` and `..` taken out by its text alone (no
/// link is followed, so a missing file gets a name too).
pub(crate) fn normalized(p: &Path) -> PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// Every mesh under `dir`, sorted by path; `skip` (the output folder) and
/// entries whose name starts with `.` are left out.
fn search(dir: &Path, skip: &Path, out: &mut Vec<PathBuf>) -> Result<(), BatchError> {
    let io = |error| BatchError::Input {
        path: dir.to_path_buf(),
        error,
    };
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .map_err(io)?;
    // Sorted by name so that the order (and the summary's) does not depend
    // on the file system's.
    entries.sort();
    for p in entries {
        let hidden = p
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if hidden || normalized(&p) == skip {
            continue;
        }
        if p.is_dir() {
            search(&p, skip, out)?;
        } else if is_mesh_name(&p) {
            out.push(p);
        }
    }
    Ok(())
}

/// The entries of a list file, each joined to the list's folder.
fn read_list(list: &Path) -> Result<Vec<PathBuf>, BatchError> {
    let text = std::fs::read_to_string(list).map_err(|error| BatchError::Input {
        path: list.to_path_buf(),
        error,
    })?;
    let base = list.parent().unwrap_or(Path::new(""));
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let entry = base.join(t);
        if list_file(Path::new(t)).is_some() {
            return Err(BatchError::ListEntry {
                path: list.to_path_buf(),
                line: k + 1,
                message: format!("`{t}` is a list file; a list names meshes and folders only"),
            });
        }
        out.push(entry);
    }
    Ok(out)
}

/// The meshes the inputs name, in input order, each once (a mesh named
/// twice keeps its first place; the second is reported in `repeated`).
/// A named file that does not exist is kept: its row says so.
pub(crate) fn gather(
    inputs: &[PathBuf],
    out_dir: &Path,
) -> Result<(Vec<PathBuf>, Vec<PathBuf>), BatchError> {
    if inputs.is_empty() {
        return Err(BatchError::NoInputs);
    }
    let skip = normalized(out_dir);
    let mut found = Vec::new();
    let add = |p: &Path, found: &mut Vec<PathBuf>| -> Result<(), BatchError> {
        if p.as_os_str() == "-" {
            return Err(BatchError::Stdin);
        }
        if p.is_dir() {
            search(p, &skip, found)
        } else {
            found.push(p.to_path_buf());
            Ok(())
        }
    };
    for input in inputs {
        match list_file(input) {
            Some(list) => {
                for entry in read_list(&list)? {
                    add(&entry, &mut found)?;
                }
            }
            None => add(input, &mut found)?,
        }
    }
    let mut seen = std::collections::HashSet::new();
    let (mut unique, mut repeated) = (Vec::new(), Vec::new());
    for p in found {
        if seen.insert(normalized(&p)) {
            unique.push(p);
        } else {
            repeated.push(p);
        }
    }
    if unique.is_empty() {
        return Err(BatchError::NoMeshes {
            inputs: inputs.to_vec(),
        });
    }
    Ok((unique, repeated))
}

/// Names that the batch writes itself at the top of the output folder.
pub(crate) const RESERVED: [&str; 2] = ["summary.csv", "summary.jsonl"];

/// Each mesh's output, relative to the output folder: its path below the
/// deepest folder that holds every mesh, with the extension `ext` for the
/// mesh's own. Meshes that would share an output (`a.obj` and `a.off` in
/// one folder), and one that would be a summary file, keep their own
/// extension before `ext` (`a.obj.json`), so every output is unique.
pub(crate) fn output_names(meshes: &[PathBuf], ext: &str) -> Vec<String> {
    let abs: Vec<PathBuf> = meshes.iter().map(|p| normalized(p)).collect();
    let mut base: Option<PathBuf> = None;
    for a in &abs {
        let parent = a.parent().unwrap_or(Path::new("/")).to_path_buf();
        base = Some(match base {
            None => parent,
            Some(b) => common_prefix(&b, &parent),
        });
    }
    let base = base.unwrap_or_default();
    let rel: Vec<Vec<String>> = abs
        .iter()
        .map(|a| {
            a.strip_prefix(&base)
                .unwrap_or(a)
                .components()
                .filter_map(|c| match c {
                    Component::Normal(s) => Some(s.to_string_lossy().into_owned()),
                    _ => None,
                })
                .collect()
        })
        .collect();
    let plain = |r: &[String]| -> String {
        let mut r = r.to_vec();
        if let Some(last) = r.last_mut() {
            let p = Path::new(last.as_str());
            let stem = match p.extension() {
                Some(_) => p
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                None => last.clone(),
            };
            *last = format!("{stem}.{ext}");
        }
        r.join("/")
    };
    let names: Vec<String> = rel.iter().map(|r| plain(r)).collect();
    let mut count = std::collections::HashMap::new();
    for n in &names {
        *count.entry(n.clone()).or_insert(0usize) += 1;
    }
    names
        .iter()
        .zip(&rel)
        .map(|(n, r)| {
            if count[n] > 1 || RESERVED.contains(&n.as_str()) {
                format!("{}.{ext}", r.join("/"))
            } else {
                n.clone()
            }
        })
        .collect()
}

fn common_prefix(a: &Path, b: &Path) -> PathBuf {
    a.components()
        .zip(b.components())
        .take_while(|(x, y)| x == y)
        .map(|(x, _)| x.as_os_str())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_mirror_the_folders_and_stay_unique() {
        let m = [
            PathBuf::from("/d/x/a.obj"),
            PathBuf::from("/d/y/a.obj"),
            PathBuf::from("/d/y/b.obj"),
            PathBuf::from("/d/y/b.off"),
            PathBuf::from("/d/summary.stl"),
        ];
        let n = output_names(&m, "csv");
        assert_eq!(
            n,
            [
                "x/a.csv",
                "y/a.csv",
                "y/b.obj.csv",
                "y/b.off.csv",
                "summary.stl.csv"
            ]
        );
        assert_eq!(output_names(&m[..1], "json"), ["a.json"]);
    }

    #[test]
    fn normalizing_is_by_text() {
        assert_eq!(normalized(Path::new("/a/./b/../c")), PathBuf::from("/a/c"));
    }
}
