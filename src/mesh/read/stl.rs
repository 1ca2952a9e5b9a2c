//! STL, binary and ASCII, told apart by content: a file is binary exactly
//! when its size is 84 + 50·n for the triangle count n in bytes 80..84
//! (checked first, since many binary files start with `solid` too);
//! otherwise it is ASCII if it starts with `solid` and looks like text.

use super::text::{self, Lines};
use super::weld::Raw;
use super::{At, Ctx, ReadError};

pub(super) fn parse(bytes: &[u8], ctx: &Ctx) -> Result<Raw, ReadError> {
    let len = bytes.len() as u64;
    let declared = (len >= 84).then(|| {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        (n, 84 + 50 * n)
    });
    if let Some((n, expected)) = declared {
        if expected == len {
            return binary(bytes, n, ctx);
        }
    }
    let body = text::strip_bom(bytes);
    let start = body.iter().position(|&b| !text::is_ws(b)).unwrap_or(0);
    let solid = body[start..]
        .get(..5)
        .is_some_and(|k| k.eq_ignore_ascii_case(b"solid"));
    if solid && text::looks_text(body) {
        return ascii(body, ctx);
    }
    match declared {
        Some((n, expected)) => Err(ReadError::SizeMismatch {
            source_name: ctx.src(),
            triangles: n,
            expected,
            actual: len,
        }),
        None => Err(ctx.eof(
            At::Offset(len),
            format!(
                "an ASCII STL starting with `solid`, or a binary STL with an 84-byte header \
                 (the file has {len} bytes)"
            ),
        )),
    }
}

fn binary(bytes: &[u8], n: u64, ctx: &Ctx) -> Result<Raw, ReadError> {
    let at = At::Offset(80);
    ctx.check_faces(at, n)?;
    ctx.check_vertices(at, 3 * n)?;
    let mut raw = Raw::new(false);
    let n = n as usize; // bounded by the file size, checked above
    raw.positions.reserve_exact(3 * n);
    raw.indices.reserve_exact(3 * n);
    raw.face_start.reserve_exact(n);
    raw.face_at.reserve_exact(n);
    let f32_at =
        |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    for t in 0..n {
        let rec = 84 + 50 * t;
        raw.begin_face(rec as u64);
        for v in 0..3 {
            let o = rec + 12 + 12 * v;
            raw.indices.push(raw.positions.len() as u32);
            raw.positions
                .push([f32_at(o) as f64, f32_at(o + 4) as f64, f32_at(o + 8) as f64]);
        }
    }
    Ok(raw)
}

#[derive(PartialEq)]
enum State {
    /// Before `solid` or after `endsolid`.
    Outside,
    /// Inside `solid`, between facets.
    Solid,
    /// After `facet normal ...`.
    Facet,
    /// After `outer loop`.
    Loop,
    /// After `endloop`.
    LoopDone,
}

fn ascii(bytes: &[u8], ctx: &Ctx) -> Result<Raw, ReadError> {
    let mut raw = Raw::new(true);
    let mut state = State::Outside;
    let mut lines = Lines::new(bytes);
    let mut last_line = 0;
    for (no, line) in &mut lines {
        last_line = no;
        let mut toks = text::tokens(line);
        let Some(key) = toks.next() else { continue };
        let at = At::Line(no);
        let is = |k: &[u8]| key.eq_ignore_ascii_case(k);
        let unexpected = |expected: &str| {
            ctx.malformed(
                at,
                format!("unexpected `{}` in ASCII STL", text::show(key)),
                expected.to_string(),
            )
        };
        match state {
            State::Outside if is(b"solid") => state = State::Solid,
            State::Outside => return Err(unexpected("`solid`")),
            State::Solid if is(b"facet") => {
                ctx.check_faces(at, raw.face_start.len() as u64 + 1)?;
                raw.begin_face(no);
                state = State::Facet;
            }
            State::Solid if is(b"endsolid") => state = State::Outside,
            State::Solid => return Err(unexpected("`facet normal nx ny nz` or `endsolid`")),
            State::Facet if is(b"outer") => state = State::Loop,
            State::Facet => return Err(unexpected("`outer loop`")),
            State::Loop if is(b"vertex") => {
                let mut p = [0.0f64; 3];
                for (c, slot) in p.iter_mut().enumerate() {
                    let Some(tok) = toks.next() else {
                        return Err(ctx.malformed(
                            at,
                            format!("vertex with {c} coordinates"),
                            "`vertex x y z` with three numbers",
                        ));
                    };
                    *slot = text::parse_f64(tok)
                        .ok_or_else(|| ctx.bad_number(at, tok, "a vertex coordinate"))?;
                }
                ctx.check_vertices(at, raw.positions.len() as u64 + 1)?;
                raw.indices.push(raw.positions.len() as u32);
                raw.positions.push(p);
            }
            State::Loop if is(b"endloop") => {
                let count = raw.current_face_len();
                if count < 3 {
                    let f = raw.face_start.len() - 1;
                    return Err(ctx.too_few(raw.at(f), count as u64));
                }
                state = State::LoopDone;
            }
            State::Loop => return Err(unexpected("`vertex x y z` or `endloop`")),
            State::LoopDone if is(b"endfacet") => state = State::Solid,
            State::LoopDone => return Err(unexpected("`endfacet`")),
        }
    }
    let expected = match state {
        State::Outside => return Ok(raw),
        State::Solid => "`facet` or `endsolid`",
        State::Facet => "`outer loop`",
        State::Loop => "`vertex x y z` or `endloop`",
        State::LoopDone => "`endfacet`",
    };
    Err(ctx.eof(At::Line(last_line.max(1)), expected))
}
