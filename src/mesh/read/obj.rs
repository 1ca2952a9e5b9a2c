//! Wavefront OBJ: `v` and `f` statements; everything else that OBJ defines
//! (texture coordinates, normals, groups, materials, smoothing, curves) is
//! accepted and ignored. Unknown statements are errors, which also catches
//! binary garbage.
//!
//! Faces take `v`, `v/vt`, `v//vn` and `v/vt/vn` items with 1-based or
//! negative (relative to the last vertex so far) indices. Lines ending in
//! `\` continue on the next line; `#` starts a comment.

use super::text::{self, Lines};
use super::weld::Raw;
use super::{At, Ctx, ReadError};

/// Statements that are valid OBJ but say nothing about the surface.
const IGNORED: &[&[u8]] = &[
    b"vt",
    b"vn",
    b"vp",
    b"l",
    b"p",
    b"o",
    b"g",
    b"s",
    b"mg",
    b"usemtl",
    b"mtllib",
    b"usemap",
    b"maplib",
    b"cstype",
    b"deg",
    b"bmat",
    b"step",
    b"curv",
    b"curv2",
    b"surf",
    b"parm",
    b"trim",
    b"hole",
    b"scrv",
    b"sp",
    b"end",
    b"con",
    b"bevel",
    b"c_interp",
    b"d_interp",
    b"lod",
    b"shadow_obj",
    b"trace_obj",
    b"ctech",
    b"stech",
    b"call",
    b"csh",
];

pub(super) fn parse(bytes: &[u8], ctx: &Ctx) -> Result<Raw, ReadError> {
    let bytes = text::strip_bom(bytes);
    let mut raw = Raw::new(true);
    raw.index_base = 1;
    let mut lines = Lines::new(bytes);
    let mut joined: Vec<u8> = Vec::new();
    while let Some((no, line)) = lines.next() {
        if continues(line) {
            // A continued logical line: join its physical lines with spaces.
            joined.clear();
            let mut cur = line;
            loop {
                let t = trim_end(text::strip_comment(cur));
                joined.extend_from_slice(&t[..t.len() - 1]);
                joined.push(b' ');
                match lines.next() {
                    Some((_, l)) if continues(l) => cur = l,
                    Some((_, l)) => {
                        joined.extend_from_slice(l);
                        break;
                    }
                    None => break,
                }
            }
            statement(&joined, no, &mut raw, ctx)?;
        } else {
            statement(line, no, &mut raw, ctx)?;
        }
    }
    Ok(raw)
}

fn trim_end(line: &[u8]) -> &[u8] {
    let end = line
        .iter()
        .rposition(|&b| !text::is_ws(b))
        .map_or(0, |i| i + 1);
    &line[..end]
}

/// A line that ends in `\` (outside a comment) continues on the next.
fn continues(line: &[u8]) -> bool {
    trim_end(text::strip_comment(line)).ends_with(b"\\")
}

#[inline]
fn statement(line: &[u8], no: u64, raw: &mut Raw, ctx: &Ctx) -> Result<(), ReadError> {
    let line = text::strip_comment(line);
    let mut toks = text::tokens(line);
    let Some(key) = toks.next() else {
        return Ok(());
    };
    let at = At::Line(no);
    match key {
        b"v" => {
            let mut p = [0.0f64; 3];
            for (c, slot) in p.iter_mut().enumerate() {
                let Some(tok) = toks.next() else {
                    return Err(ctx.malformed(
                        at,
                        format!("vertex with {c} coordinates"),
                        "`v x y z` with three numbers",
                    ));
                };
                *slot = text::parse_f64(tok)
                    .ok_or_else(|| ctx.bad_number(at, tok, "a vertex coordinate"))?;
            }
            ctx.check_vertices(at, raw.positions.len() as u64 + 1)?;
            raw.positions.push(p);
        }
        b"f" | b"fo" => {
            ctx.check_faces(at, raw.face_start.len() as u64 + 1)?;
            raw.begin_face(no);
            let count = raw.positions.len() as i64;
            for item in toks {
                let v = item.split(|&b| b == b'/').next().unwrap_or(item);
                let idx = text::parse_i64(v).ok_or_else(|| {
                    ctx.bad_number(
                        at,
                        item,
                        "a vertex index such as `3`, `3/1`, `3//2` or `-1`",
                    )
                })?;
                let resolved = if idx > 0 {
                    idx - 1
                } else if idx < 0 {
                    count + idx
                } else {
                    -1
                };
                if resolved < 0 || resolved >= u32::MAX as i64 {
                    return Err(ReadError::IndexOutOfRange {
                        source_name: ctx.src(),
                        at,
                        index: idx,
                        vertices: count as u64,
                        expected: if count == 0 {
                            "a vertex defined before the face".to_string()
                        } else {
                            format!("1..={count} or -{count}..=-1 (OBJ indices start at 1)")
                        },
                    });
                }
                raw.indices.push(resolved as u32);
            }
            let len = raw.current_face_len();
            if len < 3 {
                return Err(ctx.too_few(at, len as u64));
            }
        }
        k if IGNORED.contains(&k) => {}
        k => {
            return Err(ctx.malformed(
                at,
                format!("unknown OBJ statement `{}`", text::show(k)),
                "a statement such as v, vt, vn, f, o, g, s, usemtl or mtllib",
            ))
        }
    }
    Ok(())
}
