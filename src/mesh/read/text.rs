//! Byte-level helpers shared by the text readers: lines, tokens, numbers.

/// ASCII whitespace as the text formats use it (space, tab, CR, LF, VT, FF).
#[inline]
pub(super) fn is_ws(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

/// Strips a UTF-8 byte-order mark.
pub(super) fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}

/// Lines of a byte buffer, split at `\n`, each without its `\r\n` or `\n`,
/// with their 1-based numbers.
pub(super) struct Lines<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: u64,
}

impl<'a> Lines<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Lines {
            bytes,
            pos: 0,
            line: 0,
        }
    }

    /// Byte offset of the start of the next line.
    pub fn offset(&self) -> usize {
        self.pos
    }

    /// Number of the last line returned (0 before the first).
    pub fn line(&self) -> u64 {
        self.line
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (u64, &'a [u8]);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let (mut line, advance) = match rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&rest[..i], i + 1),
            None => (rest, rest.len()),
        };
        if let Some(l) = line.strip_suffix(b"\r") {
            line = l;
        }
        self.pos += advance;
        self.line += 1;
        Some((self.line, line))
    }
}

/// The part of a line before a `#` comment.
#[inline]
pub(super) fn strip_comment(line: &[u8]) -> &[u8] {
    match line.iter().position(|&b| b == b'#') {
        Some(i) => &line[..i],
        None => line,
    }
}

/// Whitespace-separated tokens of a line.
#[derive(Clone)]
pub(super) struct Tokens<'a> {
    rest: &'a [u8],
}

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a [u8];

    #[inline]
    fn next(&mut self) -> Option<&'a [u8]> {
        let start = self.rest.iter().position(|&b| !is_ws(b))?;
        let rest = &self.rest[start..];
        let end = rest.iter().position(|&b| is_ws(b)).unwrap_or(rest.len());
        self.rest = &rest[end..];
        Some(&rest[..end])
    }
}

#[inline]
pub(super) fn tokens(line: &[u8]) -> Tokens<'_> {
    Tokens { rest: line }
}

/// Parses a decimal floating-point number with correct rounding (the
/// standard library's parser); accepts `inf`, `infinity` and `nan` in any
/// case, which validation then reports.
#[inline]
pub(super) fn parse_f64(tok: &[u8]) -> Option<f64> {
    std::str::from_utf8(tok).ok()?.parse::<f64>().ok()
}

/// Parses a decimal integer with an optional sign; `None` on overflow or
/// any other character.
#[inline]
pub(super) fn parse_i64(tok: &[u8]) -> Option<i64> {
    let (neg, digits) = match tok.first()? {
        b'-' => (true, &tok[1..]),
        b'+' => (false, &tok[1..]),
        _ => (false, tok),
    };
    if digits.is_empty() {
        return None;
    }
    let mut v: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        v = v.checked_mul(10)?.checked_sub((d - b'0') as i64)?;
    }
    if neg {
        Some(v)
    } else {
        v.checked_neg()
    }
}

/// A token for an error message: at most 40 characters, control and
/// non-UTF-8 bytes escaped.
pub(super) fn show(tok: &[u8]) -> String {
    let cut = &tok[..tok.len().min(40)];
    let mut s: String = cut.escape_ascii().to_string();
    if tok.len() > 40 {
        s.push('…');
    }
    s
}

/// True when the first bytes look like text (no control bytes other than
/// tab, CR, LF, VT, FF).
pub(super) fn looks_text(bytes: &[u8]) -> bool {
    bytes
        .iter()
        .take(1024)
        .all(|&b| (b >= 0x20 || is_ws(b)) && b != 0x7f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers() {
        assert_eq!(parse_i64(b"12"), Some(12));
        assert_eq!(parse_i64(b"-3"), Some(-3));
        assert_eq!(parse_i64(b"+3"), Some(3));
        assert_eq!(parse_i64(b"-9223372036854775808"), Some(i64::MIN));
        assert_eq!(parse_i64(b"9223372036854775808"), None);
        assert_eq!(parse_i64(b"-"), None);
        assert_eq!(parse_i64(b"1a"), None);
    }

    #[test]
    fn lines_and_tokens() {
        let l: Vec<_> = Lines::new(b"a b\r\n\nc").collect();
        assert_eq!(l, vec![(1, &b"a b"[..]), (2, &b""[..]), (3, &b"c"[..])]);
        let t: Vec<_> = tokens(b"  x\t y  ").collect();
        assert_eq!(t, vec![&b"x"[..], &b"y"[..]]);
    }
}
