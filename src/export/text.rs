//! Text formats of the balls: JSON, plain text, CSV, SphereTree `.sph`,
//! cuRobo YAML and URDF; readers for JSON, `.sph` and text/CSV.

use super::{check_balls, ExportError, Format};
use crate::geom::Ball;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;

/// Shortest text that reads back to the same `f64` (always with a `.` or an
/// exponent, so that readers see a float).
pub(crate) fn num(x: f64) -> String {
    format!("{x:?}")
}

/// A float that YAML 1.1 readers (PyYAML) take as a float: a `.` in the
/// mantissa and a sign in the exponent (`1.0e-7`, `1.5e+300`).
fn yaml_num(x: f64) -> String {
    let s = num(x);
    match s.split_once('e') {
        None => s,
        Some((m, e)) => {
            let m = if m.contains('.') {
                m.to_string()
            } else {
                format!("{m}.0")
            };
            let e = if e.starts_with('-') {
                e.to_string()
            } else {
                format!("+{e}")
            };
            format!("{m}e{e}")
        }
    }
}

/// JSON text of a float (serde_json's shortest round-trip form).
fn json_num(x: f64) -> String {
    serde_json::to_string(&x).unwrap_or_else(|_| num(x))
}

/// Writes `{"balls": [{"center": [x, y, z], "radius": r}, ...], ...extra}`,
/// one ball per line. `extra` must be a JSON object (or `None`); its keys
/// follow `balls` (a key `balls` in it is skipped).
pub fn write_json<W: Write>(
    mut w: W,
    balls: &[Ball],
    extra: Option<&serde_json::Value>,
) -> Result<(), ExportError> {
    check_balls(balls)?;
    let extra = match extra {
        None | Some(serde_json::Value::Null) => None,
        Some(serde_json::Value::Object(m)) => Some(m),
        Some(_) => {
            return Err(ExportError::Option(
                "the extra JSON fields must be an object".to_string(),
            ))
        }
    };
    write!(w, "{{\n  \"balls\": [")?;
    for (i, b) in balls.iter().enumerate() {
        let sep = if i == 0 { "" } else { "," };
        write!(
            w,
            "{sep}\n    {{\"center\": [{}, {}, {}], \"radius\": {}}}",
            json_num(b.center[0]),
            json_num(b.center[1]),
            json_num(b.center[2]),
            json_num(b.radius)
        )?;
    }
    write!(w, "{}]", if balls.is_empty() { "" } else { "\n  " })?;
    if let Some(m) = extra {
        for (k, v) in m.iter().filter(|(k, _)| k.as_str() != "balls") {
            let value = serde_json::to_string_pretty(v)?.replace('\n', "\n  ");
            write!(w, ",\n  {}: {}", serde_json::to_string(k)?, value)?;
        }
    }
    writeln!(w, "\n}}")?;
    Ok(())
}

/// Writes one `x y z r` line per ball.
pub fn write_txt<W: Write>(mut w: W, balls: &[Ball]) -> Result<(), ExportError> {
    check_balls(balls)?;
    for b in balls {
        writeln!(
            w,
            "{} {} {} {}",
            num(b.center[0]),
            num(b.center[1]),
            num(b.center[2]),
            num(b.radius)
        )?;
    }
    Ok(())
}

/// Writes a header `x,y,z,r`, then one `x,y,z,r` line per ball.
pub fn write_csv<W: Write>(mut w: W, balls: &[Ball]) -> Result<(), ExportError> {
    check_balls(balls)?;
    writeln!(w, "x,y,z,r")?;
    for b in balls {
        writeln!(
            w,
            "{},{},{},{}",
            num(b.center[0]),
            num(b.center[1]),
            num(b.center[2]),
            num(b.radius)
        )?;
    }
    Ok(())
}

/// A ball around every ball: centred at the mean centre.
fn enclosing(balls: &[Ball]) -> Ball {
    let n = balls.len() as f64;
    let mut c = [0.0; 3];
    for b in balls {
        for (ck, bk) in c.iter_mut().zip(b.center) {
            *ck += bk / n;
        }
    }
    let r = balls
        .iter()
        .map(|b| crate::geom::dist2(b.center, c).sqrt() + b.radius)
        .fold(0.0, f64::max);
    Ball {
        center: c,
        radius: r,
    }
}

/// Writes a SphereTree `.sph` file as the toolkit's own flat-set writer
/// does: a complete tree of 2 levels with branching factor N, that is a
/// first line `2 N`, the root (a ball around every ball), then the N balls,
/// each line `x y z r error` (error 0). Readers of the format (the toolkit,
/// foam, VAMP) read level `k` as `N^k` lines, so the balls are level 1.
/// With no balls the root is an unused slot (negative radius).
pub fn write_sph<W: Write>(mut w: W, balls: &[Ball]) -> Result<(), ExportError> {
    check_balls(balls)?;
    writeln!(w, "2 {}", balls.len())?;
    if balls.is_empty() {
        writeln!(w, "0.0 0.0 0.0 -1.0 0.0")?;
        return Ok(());
    }
    let root = enclosing(balls);
    for b in std::iter::once(&root).chain(balls) {
        writeln!(
            w,
            "{} {} {} {} 0.0",
            num(b.center[0]),
            num(b.center[1]),
            num(b.center[2]),
            num(b.radius)
        )?;
    }
    Ok(())
}

/// Whether a link name can be written unquoted in YAML.
fn yaml_plain(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphanumeric() || c == '_')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/'))
        && !matches!(
            s.to_ascii_lowercase().as_str(),
            "true" | "false" | "yes" | "no" | "on" | "off" | "null" | "y" | "n"
        )
}

fn check_link(link: &str) -> Result<(), ExportError> {
    if link.is_empty() || link.chars().any(|c| c.is_control()) {
        return Err(ExportError::Option(format!(
            "the link name `{link}` must be non-empty and have no control characters"
        )));
    }
    Ok(())
}

/// Writes cuRobo-style collision spheres:
///
/// ```text
/// collision_spheres:
///   LINK:
///     - center: [x, y, z]
///       radius: r
/// ```
pub fn write_yaml<W: Write>(mut w: W, balls: &[Ball], link: &str) -> Result<(), ExportError> {
    check_balls(balls)?;
    check_link(link)?;
    let name = if yaml_plain(link) {
        link.to_string()
    } else {
        serde_json::to_string(link)?
    };
    writeln!(
        w,
        "# {} collision spheres written by ballcover",
        balls.len()
    )?;
    writeln!(w, "collision_spheres:")?;
    if balls.is_empty() {
        writeln!(w, "  {name}: []")?;
        return Ok(());
    }
    writeln!(w, "  {name}:")?;
    for b in balls {
        writeln!(
            w,
            "    - center: [{}, {}, {}]\n      radius: {}",
            yaml_num(b.center[0]),
            yaml_num(b.center[1]),
            yaml_num(b.center[2]),
            yaml_num(b.radius)
        )?;
    }
    Ok(())
}

/// `s` escaped for an XML attribute value.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Writes a URDF `<robot>` named `link` with one `<link name="link">` that
/// holds one `<collision>` sphere per ball.
pub fn write_urdf<W: Write>(mut w: W, balls: &[Ball], link: &str) -> Result<(), ExportError> {
    check_balls(balls)?;
    check_link(link)?;
    let name = xml_escape(link);
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<!-- {} collision spheres written by ballcover -->",
        balls.len()
    )?;
    writeln!(w, "<robot name=\"{name}\">")?;
    writeln!(w, "  <link name=\"{name}\">")?;
    for b in balls {
        writeln!(w, "    <collision>")?;
        writeln!(
            w,
            "      <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>",
            num(b.center[0]),
            num(b.center[1]),
            num(b.center[2])
        )?;
        writeln!(w, "      <geometry>")?;
        writeln!(w, "        <sphere radius=\"{}\"/>", num(b.radius))?;
        writeln!(w, "      </geometry>")?;
        writeln!(w, "    </collision>")?;
    }
    writeln!(w, "  </link>")?;
    writeln!(w, "</robot>")?;
    Ok(())
}

#[derive(serde::Deserialize)]
struct BallFile {
    balls: Vec<Ball>,
}

#[derive(serde::Deserialize)]
#[serde(untagged)]
enum BallJson {
    Object(BallFile),
    List(Vec<Ball>),
}

/// Reads balls from JSON: an object with a `balls` list (other keys are
/// ignored) or a bare list of `{"center": [x, y, z], "radius": r}`.
pub fn read_json<R: Read>(r: R) -> Result<Vec<Ball>, ExportError> {
    let balls = match serde_json::from_reader(BufReader::new(r))? {
        BallJson::Object(f) => f.balls,
        BallJson::List(b) => b,
    };
    check_balls(&balls)?;
    Ok(balls)
}

fn parse_f64(tok: &str, line: usize) -> Result<f64, ExportError> {
    tok.parse::<f64>().map_err(|_| ExportError::Parse {
        line,
        message: format!("`{tok}` is not a number"),
    })
}

/// Reads a SphereTree `.sph` file and returns the balls of its deepest
/// level, in order, without the unused slots (negative radius).
pub fn read_sph<R: Read>(r: R) -> Result<Vec<Ball>, ExportError> {
    let mut lines = BufReader::new(r)
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| l.as_ref().map_or(true, |s| !s.trim().is_empty()));
    let parse_err = |line, message: &str| ExportError::Parse {
        line,
        message: message.to_string(),
    };
    let (n, header) = lines
        .next()
        .ok_or_else(|| parse_err(1, "empty file: expected `levels branching`"))?;
    let header = header?;
    let nums: Vec<&str> = header.split_whitespace().collect();
    let (levels, degree) = match nums.as_slice() {
        [l, d, ..] => match (l.parse::<u64>(), d.parse::<u64>()) {
            (Ok(l), Ok(d)) if l >= 1 => (l, d),
            _ => return Err(parse_err(n, "expected `levels branching` (levels >= 1)")),
        },
        _ => return Err(parse_err(n, "expected `levels branching`")),
    };
    let mut deepest = Vec::new();
    let mut count: u64 = 1;
    for level in 0..levels {
        deepest.clear();
        for _ in 0..count {
            let (n, line) = lines.next().ok_or_else(|| ExportError::Parse {
                line: n,
                message: format!("the file ends inside level {level}"),
            })?;
            let line = line?;
            let toks: Vec<&str> = line.split_whitespace().collect();
            if toks.len() < 4 {
                return Err(parse_err(n, "expected `x y z r [error]`"));
            }
            let v: Vec<f64> = toks[..4]
                .iter()
                .map(|t| parse_f64(t, n))
                .collect::<Result<_, _>>()?;
            if v[3] >= 0.0 {
                deepest.push(Ball {
                    center: [v[0], v[1], v[2]],
                    radius: v[3],
                });
            }
        }
        count = count.saturating_mul(degree);
    }
    check_balls(&deepest)?;
    Ok(deepest)
}

/// Reads plain text or CSV balls: one `x y z r` (or `x,y,z,r`) line per
/// ball; blank lines, `#` comments and a header line `x,y,z,r` are skipped.
pub fn read_txt<R: Read>(r: R) -> Result<Vec<Ball>, ExportError> {
    let mut balls = Vec::new();
    for (i, line) in BufReader::new(r).lines().enumerate() {
        let line = line?;
        let s = line.trim();
        if s.is_empty() || s.starts_with('#') {
            continue;
        }
        let toks: Vec<&str> = s
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
            .collect();
        if balls.is_empty() && toks.first().is_some_and(|t| t.eq_ignore_ascii_case("x")) {
            continue;
        }
        if toks.len() != 4 {
            return Err(ExportError::Parse {
                line: i + 1,
                message: format!("expected 4 numbers `x y z r`, found {}", toks.len()),
            });
        }
        let v: Vec<f64> = toks
            .iter()
            .map(|t| parse_f64(t, i + 1))
            .collect::<Result<_, _>>()?;
        balls.push(Ball {
            center: [v[0], v[1], v[2]],
            radius: v[3],
        });
    }
    check_balls(&balls)?;
    Ok(balls)
}

/// Reads a ball file by its extension: `.json`, `.sph`, `.txt`/`.xyzr` or `.csv`.
pub fn read_balls(path: &Path) -> Result<Vec<Ball>, ExportError> {
    let format = Format::from_path(path).ok_or_else(|| ExportError::NoFormat {
        path: path.to_path_buf(),
    })?;
    let file = std::fs::File::open(path).map_err(|source| ExportError::File {
        path: path.to_path_buf(),
        source,
    })?;
    match format {
        Format::Json => read_json(file),
        Format::Sph => read_sph(file),
        Format::Txt | Format::Csv => read_txt(file),
        other => Err(ExportError::Option(format!(
            "balls cannot be read back from {other} files (only json, sph, txt, csv)"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_numbers_are_floats_for_pyyaml() {
        assert_eq!(yaml_num(1.0), "1.0");
        assert_eq!(yaml_num(1e-7), "1.0e-7");
        assert_eq!(yaml_num(1.5e300), "1.5e+300");
        assert_eq!(yaml_num(-0.25), "-0.25");
        for x in [1e-7, 1.5e300, 0.1, -3.25e-12] {
            assert_eq!(yaml_num(x).parse::<f64>().unwrap(), x);
        }
    }
}
