//! PLY: `ascii`, `binary_little_endian` and `binary_big_endian`.
//!
//! The `vertex` element must have scalar `x`, `y`, `z` properties of any
//! numeric type; the `face` element must have a list property
//! `vertex_indices` (or `vertex_index`) with any count and index types.
//! Every other property and element is skipped, in all three encodings.
//!
//! Before anything is allocated from a declared count, the counts are
//! checked against the limits and against the smallest number of bytes the
//! declared records could take; list lengths read from the data are checked
//! against the bytes that remain. So a header that claims 10^12 vertices
//! fails at once, naming its header line.

use super::text::{self, Lines};
use super::weld::Raw;
use super::{At, Ctx, MeshFormat, ReadError};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Ty {
    fn parse(name: &[u8]) -> Option<Ty> {
        Some(match name {
            b"char" | b"int8" => Ty::I8,
            b"uchar" | b"uint8" => Ty::U8,
            b"short" | b"int16" => Ty::I16,
            b"ushort" | b"uint16" => Ty::U16,
            b"int" | b"int32" => Ty::I32,
            b"uint" | b"uint32" => Ty::U32,
            b"float" | b"float32" => Ty::F32,
            b"double" | b"float64" => Ty::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Ty::I8 | Ty::U8 => 1,
            Ty::I16 | Ty::U16 => 2,
            Ty::I32 | Ty::U32 | Ty::F32 => 4,
            Ty::F64 => 8,
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Scalar(Ty),
    List(Ty, Ty),
}

/// What a property means to this reader.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Role {
    Coord(usize),
    Indices,
    Skip,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    line: u64,
    props: Vec<(String, Kind, Role)>,
}

impl Element {
    /// Smallest number of bytes one record can take.
    fn min_bytes(&self, ascii: bool) -> u64 {
        if ascii {
            2 * self.props.len() as u64
        } else {
            self.props
                .iter()
                .map(|(_, k, _)| match k {
                    Kind::Scalar(t) | Kind::List(t, _) => t.size() as u64,
                })
                .sum()
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

const HEADER: &str =
    "a PLY header: `ply`, `format ascii|binary_little_endian|binary_big_endian 1.0`, \
                      `element`, `property` and `comment` lines, then `end_header`";

pub(super) fn parse(bytes: &[u8], ctx: &Ctx) -> Result<Raw, ReadError> {
    let bad =
        |l: u64, problem: String| ctx.bad_header(MeshFormat::Ply, At::Line(l), problem, HEADER);
    let mut lines = Lines::new(bytes);
    match lines.next() {
        Some((_, l)) if trim(l) == b"ply" => {}
        Some((_, l)) => return Err(bad(1, format!("first line `{}`", text::show(l)))),
        None => return Ok(Raw::new(true)),
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut ended = false;
    for (no, line) in &mut lines {
        let mut toks = text::tokens(line);
        let Some(key) = toks.next() else { continue };
        match key {
            b"comment" | b"obj_info" => {}
            b"format" => {
                encoding = Some(match toks.next().unwrap_or_default() {
                    b"ascii" => Encoding::Ascii,
                    b"binary_little_endian" => Encoding::Little,
                    b"binary_big_endian" => Encoding::Big,
                    other => return Err(bad(no, format!("format `{}`", text::show(other)))),
                });
            }
            b"element" => {
                let (Some(name), Some(count)) = (toks.next(), toks.next()) else {
                    return Err(bad(no, "`element` without a name and a count".to_string()));
                };
                let count = match text::parse_i64(count) {
                    Some(c) if c >= 0 => c as u64,
                    _ => {
                        return Err(ctx.bad_number(
                            At::Line(no),
                            count,
                            "a non-negative element count",
                        ))
                    }
                };
                elements.push(Element {
                    name: String::from_utf8_lossy(name).into_owned(),
                    count,
                    line: no,
                    props: Vec::new(),
                });
            }
            b"property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(bad(no, "`property` before any `element`".to_string()));
                };
                let parts: Vec<&[u8]> = toks.collect();
                let ty = |name: &[u8], prop: &[u8]| {
                    Ty::parse(name).ok_or_else(|| ReadError::UnsupportedPlyType {
                        source_name: ctx.src(),
                        at: At::Line(no),
                        property: text::show(prop),
                        type_name: text::show(name),
                    })
                };
                let (name, kind) = match parts.as_slice() {
                    [b"list", ct, it, name] => (*name, Kind::List(ty(ct, name)?, ty(it, name)?)),
                    [t, name] if *t != b"list" => (*name, Kind::Scalar(ty(t, name)?)),
                    _ => return Err(bad(no, format!("property line `{}`", text::show(line)))),
                };
                let role = match (element.name.as_str(), name, kind) {
                    ("vertex", b"x", _) => Role::Coord(0),
                    ("vertex", b"y", _) => Role::Coord(1),
                    ("vertex", b"z", _) => Role::Coord(2),
                    ("face", b"vertex_indices" | b"vertex_index", Kind::List(..)) => Role::Indices,
                    _ => Role::Skip,
                };
                if let (Role::Coord(_), Kind::List(..)) = (role, kind) {
                    return Err(bad(
                        no,
                        format!("vertex property `{}` is a list", text::show(name)),
                    ));
                }
                if element
                    .props
                    .iter()
                    .any(|(_, _, r)| *r == role && role != Role::Skip)
                {
                    return Err(bad(
                        no,
                        format!("property `{}` appears twice", text::show(name)),
                    ));
                }
                element
                    .props
                    .push((String::from_utf8_lossy(name).into_owned(), kind, role));
            }
            b"end_header" => {
                ended = true;
                break;
            }
            other => return Err(bad(no, format!("header keyword `{}`", text::show(other)))),
        }
    }
    if !ended {
        return Err(ctx.eof(At::Line(lines.line().max(1)), "`end_header`"));
    }
    let Some(encoding) = encoding else {
        return Err(bad(1, "no `format` line".to_string()));
    };
    let header_lines = lines.line();
    let data_start = lines.offset();
    let available = (bytes.len() - data_start) as u64;

    // Check the declared counts before allocating anything from them.
    let mut needed: u128 = 0;
    for e in &elements {
        match e.name.as_str() {
            "vertex" => {
                for axis in 0..3 {
                    if !e.props.iter().any(|(_, _, r)| *r == Role::Coord(axis)) {
                        return Err(bad(
                            e.line,
                            format!(
                                "the vertex element has no `{}` property",
                                ["x", "y", "z"][axis]
                            ),
                        ));
                    }
                }
                ctx.check_vertices(At::Line(e.line), e.count)?;
            }
            "face" => {
                if !e.props.iter().any(|(_, _, r)| *r == Role::Indices) {
                    return Err(bad(
                        e.line,
                        "the face element has no `vertex_indices` (or `vertex_index`) list"
                            .to_string(),
                    ));
                }
                ctx.check_faces(At::Line(e.line), e.count)?;
            }
            _ => {}
        }
        needed += e.count as u128 * e.min_bytes(encoding == Encoding::Ascii) as u128;
        let slack = if encoding == Encoding::Ascii { 1 } else { 0 };
        if needed > available as u128 + slack {
            return Err(ReadError::CountExceedsData {
                source_name: ctx.src(),
                at: At::Line(e.line),
                what: format!("`{}` records", e.name),
                count: e.count,
                needed,
                available,
            });
        }
    }
    if elements.iter().filter(|e| e.name == "vertex").count() > 1
        || elements.iter().filter(|e| e.name == "face").count() > 1
    {
        return Err(bad(
            header_lines,
            "more than one vertex or face element".to_string(),
        ));
    }

    let mut raw = Raw::new(encoding == Encoding::Ascii);
    match encoding {
        Encoding::Ascii => ascii(bytes, data_start, header_lines, &elements, &mut raw, ctx)?,
        _ => binary(
            bytes,
            data_start,
            encoding == Encoding::Big,
            &elements,
            &mut raw,
            ctx,
        )?,
    }
    Ok(raw)
}

fn trim(line: &[u8]) -> &[u8] {
    let end = line
        .iter()
        .rposition(|&b| !text::is_ws(b))
        .map_or(0, |i| i + 1);
    &line[..end]
}

/// Binary data: a cursor with bounds checks.
struct Bin<'a> {
    b: &'a [u8],
    pos: usize,
    big: bool,
}

impl Bin<'_> {
    fn left(&self) -> usize {
        self.b.len() - self.pos
    }

    #[inline]
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let s = self.b.get(self.pos..self.pos + N)?;
        self.pos += N;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        if self.big {
            a.reverse();
        }
        Some(a)
    }

    /// A value of any type, as f64 (exact for every integer type).
    #[inline]
    fn value(&mut self, ty: Ty) -> Option<f64> {
        Some(match ty {
            Ty::I8 => i8::from_le_bytes(self.take()?) as f64,
            Ty::U8 => u8::from_le_bytes(self.take()?) as f64,
            Ty::I16 => i16::from_le_bytes(self.take()?) as f64,
            Ty::U16 => u16::from_le_bytes(self.take()?) as f64,
            Ty::I32 => i32::from_le_bytes(self.take()?) as f64,
            Ty::U32 => u32::from_le_bytes(self.take()?) as f64,
            Ty::F32 => f32::from_le_bytes(self.take()?) as f64,
            Ty::F64 => f64::from_le_bytes(self.take()?),
        })
    }

    fn skip(&mut self, n: u64) -> bool {
        if n > self.left() as u64 {
            return false;
        }
        self.pos += n as usize;
        true
    }
}

/// An integral value (list count or index) from a value of any type.
fn integral(v: f64) -> Option<i64> {
    (v.fract() == 0.0 && v.abs() < 9.0e15).then_some(v as i64)
}

fn binary(
    bytes: &[u8],
    start: usize,
    big: bool,
    elements: &[Element],
    raw: &mut Raw,
    ctx: &Ctx,
) -> Result<(), ReadError> {
    let mut r = Bin {
        b: bytes,
        pos: start,
        big,
    };
    for e in elements {
        let role_of_element = e.name.as_str();
        let fixed = e.props.iter().all(|(_, k, _)| matches!(k, Kind::Scalar(_)));
        if role_of_element != "vertex" && role_of_element != "face" && fixed {
            // Skip a fixed-size element at once (its size was checked).
            let size = e.min_bytes(false) * e.count;
            if !r.skip(size) {
                return Err(ctx.eof(
                    At::Offset(bytes.len() as u64),
                    format!("{} `{}` records", e.count, e.name),
                ));
            }
            continue;
        }
        if role_of_element == "vertex" {
            raw.positions.reserve_exact(e.count as usize);
        } else if role_of_element == "face" {
            raw.face_start.reserve_exact(e.count as usize);
            raw.face_at.reserve_exact(e.count as usize);
        }
        for rec in 0..e.count {
            let rec_at = r.pos as u64;
            let mut p = [0.0f64; 3];
            for (name, kind, role) in &e.props {
                let here = r.pos as u64;
                let eof = || {
                    ctx.eof(
                        At::Offset(bytes.len() as u64),
                        format!(
                            "property `{name}` of `{}` record {rec} of {} (record at byte offset {rec_at})",
                            e.name, e.count
                        ),
                    )
                };
                match (*kind, *role) {
                    (Kind::Scalar(t), Role::Coord(c)) => p[c] = r.value(t).ok_or_else(eof)?,
                    (Kind::Scalar(t), _) => {
                        if !r.skip(t.size() as u64) {
                            return Err(eof());
                        }
                    }
                    (Kind::List(ct, it), role) => {
                        let raw_count = r.value(ct).ok_or_else(eof)?;
                        let k = match integral(raw_count) {
                            Some(k) if k >= 0 => k as u64,
                            _ => {
                                return Err(ctx.bad_number(
                                    At::Offset(here),
                                    raw_count.to_string().as_bytes(),
                                    format!("a non-negative list length for `{name}`"),
                                ))
                            }
                        };
                        if k.saturating_mul(it.size() as u64) > r.left() as u64 {
                            return Err(eof());
                        }
                        if role != Role::Indices {
                            r.skip(k * it.size() as u64);
                            continue;
                        }
                        if k < 3 {
                            return Err(ctx.too_few(At::Offset(rec_at), k));
                        }
                        raw.begin_face(rec_at);
                        for _ in 0..k {
                            let at = r.pos as u64;
                            let v = r.value(it).ok_or_else(eof)?;
                            match integral(v) {
                                Some(i) if (0..u32::MAX as i64).contains(&i) => {
                                    raw.indices.push(i as u32)
                                }
                                Some(i) => {
                                    return Err(ReadError::IndexOutOfRange {
                                        source_name: ctx.src(),
                                        at: At::Offset(at),
                                        index: i,
                                        vertices: raw.positions.len() as u64,
                                        expected: "a non-negative index (PLY indices start at 0)"
                                            .to_string(),
                                    })
                                }
                                None => {
                                    return Err(ctx.bad_number(
                                        At::Offset(at),
                                        v.to_string().as_bytes(),
                                        "an integral vertex index",
                                    ))
                                }
                            }
                        }
                    }
                }
            }
            if role_of_element == "vertex" {
                raw.positions.push(p);
            }
        }
    }
    Ok(())
}

/// ASCII data: whitespace-separated tokens with their line numbers.
struct AsciiToks<'a> {
    b: &'a [u8],
    pos: usize,
    line: u64,
}

impl<'a> AsciiToks<'a> {
    #[inline]
    fn next(&mut self) -> Option<(&'a [u8], u64)> {
        while self.pos < self.b.len() && text::is_ws(self.b[self.pos]) {
            if self.b[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        if self.pos >= self.b.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < self.b.len() && !text::is_ws(self.b[self.pos]) {
            self.pos += 1;
        }
        Some((&self.b[start..self.pos], self.line))
    }
}

fn ascii<'a>(
    bytes: &'a [u8],
    start: usize,
    header_lines: u64,
    elements: &[Element],
    raw: &mut Raw,
    ctx: &Ctx,
) -> Result<(), ReadError> {
    let mut t = AsciiToks {
        b: bytes,
        pos: start,
        line: header_lines + 1,
    };
    for e in elements {
        if e.props.is_empty() {
            continue;
        }
        if e.name == "vertex" {
            raw.positions.reserve_exact(e.count as usize);
        } else if e.name == "face" {
            raw.face_start.reserve_exact(e.count as usize);
            raw.face_at.reserve_exact(e.count as usize);
        }
        for rec in 0..e.count {
            let mut p = [0.0f64; 3];
            for (name, kind, role) in &e.props {
                let next = |t: &mut AsciiToks<'a>| {
                    t.next().ok_or_else(|| {
                        ctx.eof(
                            At::Line(t.line),
                            format!(
                                "property `{name}` of `{}` record {rec} of {}",
                                e.name, e.count
                            ),
                        )
                    })
                };
                match (*kind, *role) {
                    (Kind::Scalar(_), Role::Coord(c)) => {
                        let (tok, l) = next(&mut t)?;
                        p[c] = text::parse_f64(tok).ok_or_else(|| {
                            ctx.bad_number(At::Line(l), tok, format!("vertex coordinate `{name}`"))
                        })?;
                    }
                    (Kind::Scalar(_), _) => {
                        next(&mut t)?;
                    }
                    (Kind::List(..), role) => {
                        let (tok, l) = next(&mut t)?;
                        let k = match text::parse_i64(tok) {
                            Some(k) if k >= 0 => k as u64,
                            _ => {
                                return Err(ctx.bad_number(
                                    At::Line(l),
                                    tok,
                                    format!("a non-negative list length for `{name}`"),
                                ))
                            }
                        };
                        if role == Role::Indices {
                            if k < 3 {
                                return Err(ctx.too_few(At::Line(l), k));
                            }
                            raw.begin_face(l);
                        }
                        for _ in 0..k {
                            let (tok, l) = next(&mut t)?;
                            if role != Role::Indices {
                                continue;
                            }
                            match text::parse_i64(tok) {
                                Some(i) if (0..u32::MAX as i64).contains(&i) => {
                                    raw.indices.push(i as u32)
                                }
                                Some(i) => {
                                    return Err(ReadError::IndexOutOfRange {
                                        source_name: ctx.src(),
                                        at: At::Line(l),
                                        index: i,
                                        vertices: raw.positions.len() as u64,
                                        expected: "a non-negative index (PLY indices start at 0)"
                                            .to_string(),
                                    })
                                }
                                None => {
                                    return Err(ctx.bad_number(At::Line(l), tok, "a vertex index"))
                                }
                            }
                        }
                    }
                }
            }
            if e.name == "vertex" {
                raw.positions.push(p);
            }
        }
    }
    Ok(())
}
