//! OFF (Object File Format), ASCII. The header keyword is `OFF` with the
//! optional prefixes `ST`, `C`, `N`, `4` (homogeneous coordinates) and `n`
//! (dimension on the next token, which must be 3); the counts
//! `vertices faces [edges]` follow on the same line or the next one.
//! Each vertex is a line whose first 3 (or 4) numbers are its coordinates
//! (normals, colours and texture coordinates after them are ignored); each
//! face is a line `k i1 ... ik` optionally followed by a colour. `#` starts
//! a comment; blank lines are skipped.

use super::text::{self, Lines};
use super::weld::Raw;
use super::{At, Ctx, MeshFormat, ReadError};

const HEADER: &str =
    "`OFF` (or COFF, NOFF, CNOFF, STOFF, 4OFF, nOFF) then `vertices faces [edges]`";

/// Lines with content: comments stripped, blank lines skipped.
struct Content<'a> {
    lines: Lines<'a>,
}

impl<'a> Content<'a> {
    fn next(&mut self) -> Option<(u64, &'a [u8])> {
        for (no, line) in &mut self.lines {
            let line = text::strip_comment(line);
            if text::tokens(line).next().is_some() {
                return Some((no, line));
            }
        }
        None
    }

    fn last_line(&self) -> At {
        At::Line(self.lines.line().max(1))
    }
}

pub(super) fn parse(bytes: &[u8], ctx: &Ctx) -> Result<Raw, ReadError> {
    let bytes = text::strip_bom(bytes);
    let mut lines = Content {
        lines: Lines::new(bytes),
    };
    let bad = |at, problem: String| ctx.bad_header(MeshFormat::Off, at, problem, HEADER);

    // Header keyword.
    let Some((no, line)) = lines.next() else {
        return Ok(Raw::new(true)); // only comments
    };
    let at = At::Line(no);
    let mut toks = text::tokens(line);
    let key = toks.next().unwrap_or_default();
    let Some(prefix) = key.strip_suffix(b"OFF") else {
        return Err(bad(at, format!("first keyword `{}`", text::show(key))));
    };
    let mut homogeneous = false;
    let mut rest = prefix;
    rest = rest.strip_prefix(b"ST").unwrap_or(rest);
    rest = rest.strip_prefix(b"C").unwrap_or(rest);
    rest = rest.strip_prefix(b"N").unwrap_or(rest);
    if let Some(r) = rest.strip_prefix(b"4") {
        homogeneous = true;
        rest = r;
    }
    let mut header: Vec<(u64, &[u8])> = toks.map(|t| (no, t)).collect();
    if rest == b"n" {
        if header.is_empty() {
            let Some((no2, line2)) = lines.next() else {
                return Err(ctx.eof(lines.last_line(), "the dimension after `nOFF`"));
            };
            header.extend(text::tokens(line2).map(|t| (no2, t)));
        }
        let (dno, dim) = header.remove(0);
        let d = if homogeneous { b"4" as &[u8] } else { b"3" };
        if dim != d {
            return Err(bad(
                At::Line(dno),
                format!(
                    "dimension `{}`; only 3D meshes are supported",
                    text::show(dim)
                ),
            ));
        }
    } else if !rest.is_empty() {
        return Err(bad(at, format!("first keyword `{}`", text::show(key))));
    }
    if header
        .first()
        .is_some_and(|(_, t)| t.eq_ignore_ascii_case(b"BINARY"))
    {
        return Err(bad(at, "binary OFF is not supported".to_string()));
    }

    // Counts, on the header line or the next content line.
    if header.is_empty() {
        let Some((no2, line2)) = lines.next() else {
            return Err(ctx.eof(lines.last_line(), "the counts `vertices faces [edges]`"));
        };
        header.extend(text::tokens(line2).map(|t| (no2, t)));
    }
    if header.len() < 2 {
        let (l, _) = header[0];
        return Err(bad(
            At::Line(l),
            "only one count; need the vertex and face counts".to_string(),
        ));
    }
    let count = |i: usize| -> Result<(u64, At), ReadError> {
        let (l, t) = header[i];
        let at = At::Line(l);
        match text::parse_i64(t) {
            Some(v) if v >= 0 => Ok((v as u64, at)),
            _ => Err(ctx.bad_number(at, t, "a non-negative count")),
        }
    };
    let (nv, vat) = count(0)?;
    let (nf, fat) = count(1)?;
    ctx.check_vertices(vat, nv)?;
    ctx.check_faces(fat, nf)?;

    // Never reserve more than the rest of the file could hold
    // (a vertex line takes at least 6 bytes, a face line at least 8).
    let left = bytes.len() - lines.lines.offset();
    let mut raw = Raw::new(true);
    raw.positions.reserve((nv as usize).min(left / 6));
    raw.face_start.reserve((nf as usize).min(left / 8));
    raw.face_at.reserve((nf as usize).min(left / 8));

    let ncoords = if homogeneous { 4 } else { 3 };
    for v in 0..nv {
        let Some((no, line)) = lines.next() else {
            return Err(ctx.eof(
                lines.last_line(),
                format!("vertex {} of {nv} (0-based {v})", v + 1),
            ));
        };
        let at = At::Line(no);
        let mut p = [0.0f64; 4];
        let mut toks = text::tokens(line);
        for (c, slot) in p.iter_mut().take(ncoords).enumerate() {
            let Some(tok) = toks.next() else {
                return Err(ctx.malformed(
                    at,
                    format!("vertex with {c} coordinates"),
                    format!("a vertex line with {ncoords} coordinates"),
                ));
            };
            *slot = text::parse_f64(tok)
                .ok_or_else(|| ctx.bad_number(at, tok, "a vertex coordinate"))?;
        }
        if homogeneous {
            raw.positions.push([p[0] / p[3], p[1] / p[3], p[2] / p[3]]);
        } else {
            raw.positions.push([p[0], p[1], p[2]]);
        }
    }
    for f in 0..nf {
        let Some((no, line)) = lines.next() else {
            return Err(ctx.eof(
                lines.last_line(),
                format!("face {} of {nf} (0-based {f})", f + 1),
            ));
        };
        let at = At::Line(no);
        let mut toks = text::tokens(line);
        let first = toks.next().unwrap_or_default();
        let k = match text::parse_i64(first) {
            Some(k) if k >= 0 => k as u64,
            _ => return Err(ctx.bad_number(at, first, "the face's vertex count")),
        };
        if k < 3 {
            return Err(ctx.too_few(at, k));
        }
        raw.begin_face(no);
        for j in 0..k {
            let Some(tok) = toks.next() else {
                return Err(ctx.malformed(
                    at,
                    format!("face declares {k} vertices but has {j} indices"),
                    format!("{k} vertex indices after the count"),
                ));
            };
            match text::parse_i64(tok) {
                Some(i) if (0..u32::MAX as i64).contains(&i) => raw.indices.push(i as u32),
                Some(i) => {
                    return Err(ReadError::IndexOutOfRange {
                        source_name: ctx.src(),
                        at,
                        index: i,
                        vertices: nv,
                        expected: format!("0..={} (OFF indices start at 0)", nv as i64 - 1),
                    })
                }
                None => return Err(ctx.bad_number(at, tok, "a vertex index")),
            }
        }
    }
    Ok(raw)
}
