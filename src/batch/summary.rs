//! The summary of a batch (`summary.csv`, `summary.jsonl`) and the stamp
//! that makes an output resumable.

use super::MeshRow;
use crate::export::{write_atomic, ExportError, SourceInfo};
use crate::settings::roundtrip_number;
use std::path::{Path, PathBuf};

/// The columns of `summary.csv`, in order (the JSON lines carry the same
/// keys, with `warnings` as a list).
pub const CSV_COLUMNS: [&str; 20] = [
    "mesh",
    "output",
    "status",
    "error_kind",
    "points",
    "candidates",
    "balls",
    "greedy",
    "lower_bound",
    "optimal",
    "cover_status",
    "offset_percent",
    "eps",
    "vertex_coverage",
    "surface_coverage",
    "max_protrusion",
    "volume_ratio",
    "seconds",
    "error",
    "warnings",
];

/// A CSV field: quoted (with doubled quotes) when it holds a comma, a
/// quote or a line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn opt<T: ToString>(v: &Option<T>) -> String {
    v.as_ref().map_or(String::new(), |x| x.to_string())
}

fn num(v: Option<f64>) -> String {
    v.map_or(String::new(), roundtrip_number)
}

/// `text` on one line: its lines, trimmed, joined by ` | `.
fn one_line(text: &str) -> String {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" | ")
}

/// One row of `summary.csv` (without the line break; a multi-line error
/// is joined into one line by ` | `).
pub fn csv_line(r: &MeshRow) -> String {
    let cells = [
        r.mesh.clone(),
        opt(&r.output),
        r.status.to_string(),
        opt(&r.error_kind.map(|k| k.to_string())),
        opt(&r.points),
        opt(&r.candidates),
        opt(&r.balls),
        opt(&r.greedy),
        opt(&r.lower_bound),
        opt(&r.optimal),
        opt(&r.cover_status),
        num(r.offset_percent),
        num(r.eps),
        num(r.vertex_coverage),
        num(r.surface_coverage),
        num(r.max_protrusion),
        num(r.volume_ratio),
        format!("{:.3}", r.seconds),
        // One line per row, for tools that read CSV by lines; the JSON
        // lines keep the text as it was.
        r.error.as_deref().map_or(String::new(), one_line),
        r.warnings.join(" | "),
    ];
    cells.iter().map(|c| field(c)).collect::<Vec<_>>().join(",")
}

/// Writes `summary.csv` and `summary.jsonl` into `dir`, each whole or not
/// at all, rows in the order given. Returns the two paths.
pub fn write_summary(dir: &Path, rows: &[MeshRow]) -> Result<[PathBuf; 2], ExportError> {
    let csv = dir.join("summary.csv");
    write_atomic(&csv, &[], |w| {
        writeln!(w, "{}", CSV_COLUMNS.join(","))?;
        for r in rows {
            writeln!(w, "{}", csv_line(r))?;
        }
        Ok(())
    })?;
    let jsonl = dir.join("summary.jsonl");
    write_atomic(&jsonl, &[], |w| {
        for r in rows {
            serde_json::to_writer(&mut *w, r)?;
            writeln!(w)?;
        }
        Ok(())
    })?;
    Ok([csv, jsonl])
}

/// What a batch records next to each output it wrote (`.NAME.batch.json`
/// in the output's folder): enough to tell later that the output is still
/// the one these settings make from this mesh, and the row to report then.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stamp {
    /// The ballcover version that wrote the output.
    pub ballcover_version: String,
    /// [`super::BatchSettings::hash`] of the settings it was written with.
    pub settings_hash: String,
    /// The mesh file it was computed from (path, size, content hash).
    pub source: SourceInfo,
    /// The output file's size and content hash, as written.
    pub output: SourceInfo,
    /// The mesh's row of that run.
    pub row: MeshRow,
}

/// Where the stamp of the output `out` lives.
pub fn stamp_path(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!(".{name}.batch.json"))
}

/// Writes the stamp of `out` (after `out` itself, so a stamp never names an
/// output that is not all there).
pub fn write_stamp(out: &Path, stamp: &Stamp) -> Result<(), ExportError> {
    write_atomic(&stamp_path(out), &[], |w| {
        serde_json::to_writer_pretty(&mut *w, stamp)?;
        writeln!(w)?;
        Ok(())
    })
}

/// The earlier run's row when `out` is up to date: its stamp names the
/// same settings hash and the same mesh content (size and FNV-1a hash) as
/// now, the output is as that run wrote it (size and hash), and it is not
/// older than the mesh file.
pub fn up_to_date(
    mesh: &Path,
    out: &Path,
    source: &SourceInfo,
    settings_hash: &str,
) -> Option<MeshRow> {
    let text = std::fs::read_to_string(stamp_path(out)).ok()?;
    let stamp: Stamp = serde_json::from_str(&text).ok()?;
    if stamp.settings_hash != settings_hash
        || stamp.ballcover_version != env!("CARGO_PKG_VERSION")
        || !stamp.source.same_content(source)
    {
        return None;
    }
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if modified(out)? < modified(mesh)? {
        return None;
    }
    let bytes = std::fs::read(out).ok()?;
    let now = SourceInfo::of_bytes(&stamp.output.path, &bytes);
    if !stamp.output.same_content(&now) {
        return None;
    }
    Some(stamp.row)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_are_quoted_when_needed() {
        assert_eq!(field("plain"), "plain");
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"x\"\nnext"), "\"say \"\"x\"\"\nnext\"");
        assert_eq!(one_line("a: b\n  c, d\n"), "a: b | c, d");
    }

    #[test]
    fn the_stamp_sits_beside_its_output() {
        assert_eq!(
            stamp_path(Path::new("out/organic/bunny.json")),
            PathBuf::from("out/organic/.bunny.json.batch.json")
        );
    }
}
