//! Text formats of the balls: JSON, plain text, CSV, SphereTree `.sph`,
//! cuRobo YAML and URDF; a reader for each.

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
pub fn yaml_num(x: f64) -> String {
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
        "# {} collision spheres written by ballcover {}",
        balls.len(),
        env!("CARGO_PKG_VERSION")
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
        "<!-- {} collision spheres written by ballcover {} -->",
        balls.len(),
        env!("CARGO_PKG_VERSION")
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
struct BallList {
    balls: Vec<Ball>,
}

#[derive(serde::Deserialize)]
#[serde(untagged)]
enum BallJson {
    Object(BallList),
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

/// Reads cuRobo-style collision spheres (what [`write_yaml`] writes): under
/// `collision_spheres:`, each link's list of `- center: [x, y, z]` /
/// `radius: r` items (either key first; `"center"` quoted too). The
/// spheres of every link are returned, in file order.
///
/// ```
/// use ballcover::export::{read_yaml, write_yaml};
/// use ballcover::geom::Ball;
/// let balls = vec![Ball { center: [0.1, -2.0, 3e-9], radius: 0.5 }];
/// let mut out = Vec::new();
/// write_yaml(&mut out, &balls, "link0").unwrap();
/// assert_eq!(read_yaml(&out[..]).unwrap(), balls);
/// ```
pub fn read_yaml<R: Read>(r: R) -> Result<Vec<Ball>, ExportError> {
    let parse_err = |line, message: String| ExportError::Parse { line, message };
    let mut balls = Vec::new();
    let mut seen_key = false;
    // The item being read: its first line, centre and radius.
    let mut item: Option<(usize, Option<[f64; 3]>, Option<f64>)> = None;
    let finish = |item: Option<(usize, Option<[f64; 3]>, Option<f64>)>,
                  balls: &mut Vec<Ball>|
     -> Result<(), ExportError> {
        match item {
            None => Ok(()),
            Some((_, Some(center), Some(radius))) => {
                balls.push(Ball { center, radius });
                Ok(())
            }
            Some((line, _, _)) => Err(ExportError::Parse {
                line,
                message: "a sphere needs both `center: [x, y, z]` and `radius: r`".to_string(),
            }),
        }
    };
    for (i, line) in BufReader::new(r).lines().enumerate() {
        let n = i + 1;
        let line = line?;
        let text = match line.find(" #") {
            Some(k) => &line[..k],
            None => &line,
        };
        let mut t = text.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        if t == "collision_spheres:" {
            seen_key = true;
            continue;
        }
        if let Some(rest) = t.strip_prefix("- ") {
            finish(item.take(), &mut balls)?;
            item = Some((n, None, None));
            t = rest.trim();
        }
        let Some((key, value)) = t.split_once(':') else {
            return Err(parse_err(n, format!("expected `key: value`, found `{t}`")));
        };
        let key = key.trim().trim_matches('"').trim_matches('\'');
        let value = value.trim();
        match (key, item.as_mut()) {
            ("center", Some(it)) => {
                let inner = value
                    .strip_prefix('[')
                    .and_then(|v| v.strip_suffix(']'))
                    .ok_or_else(|| parse_err(n, "expected `center: [x, y, z]`".to_string()))?;
                let v: Vec<f64> = inner
                    .split(',')
                    .map(|x| parse_f64(x.trim(), n))
                    .collect::<Result<_, _>>()?;
                let [x, y, z] = v[..] else {
                    return Err(parse_err(
                        n,
                        format!("a centre has 3 numbers, found {}", v.len()),
                    ));
                };
                it.1 = Some([x, y, z]);
            }
            ("radius", Some(it)) => it.2 = Some(parse_f64(value, n)?),
            (_, Some(_)) if key != "center" && key != "radius" => {}
            _ => {
                // A link name (`link:` or `link: []`) between the lists.
                finish(item.take(), &mut balls)?;
            }
        }
    }
    finish(item.take(), &mut balls)?;
    if !seen_key {
        return Err(parse_err(
            1,
            "no `collision_spheres:` key: not a cuRobo collision-sphere file".to_string(),
        ));
    }
    check_balls(&balls)?;
    Ok(balls)
}

/// The value of attribute `name` in the XML tag text `tag`, if present.
fn xml_attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let mut rest = tag;
    while let Some(k) = rest.find(name) {
        let before_ok = k > 0 && rest.as_bytes()[k - 1].is_ascii_whitespace();
        let after = rest[k + name.len()..].trim_start();
        if before_ok {
            if let Some(v) = after.strip_prefix('=') {
                let v = v.trim_start();
                let quote = v.chars().next()?;
                if quote == '"' || quote == '\'' {
                    let body = &v[1..];
                    return body.find(quote).map(|e| &body[..e]);
                }
            }
        }
        rest = &rest[k + name.len()..];
    }
    None
}

/// Reads the spheres of a URDF (what [`write_urdf`] writes): every
/// `<collision>` whose geometry is a `<sphere radius="r"/>`, centred at its
/// `<origin xyz="x y z"/>` (default the origin). Only a one-link URDF can
/// be read: the spheres of several links would need the joints between
/// them. A collision of another shape is an error.
///
/// ```
/// use ballcover::export::{read_urdf, write_urdf};
/// use ballcover::geom::Ball;
/// let balls = vec![Ball { center: [0.1, -2.0, 3e-9], radius: 0.5 }];
/// let mut out = Vec::new();
/// write_urdf(&mut out, &balls, "link0").unwrap();
/// assert_eq!(read_urdf(&out[..]).unwrap(), balls);
/// ```
pub fn read_urdf<R: Read>(mut r: R) -> Result<Vec<Ball>, ExportError> {
    let mut text = String::new();
    r.read_to_string(&mut text)?;
    let line_of = |pos: usize| text[..pos].matches('\n').count() + 1;
    let parse_err = |pos: usize, message: String| ExportError::Parse {
        line: line_of(pos),
        message,
    };
    let links = text.match_indices("<link").filter(|(k, _)| {
        matches!(text.as_bytes().get(k + 5), Some(c) if c.is_ascii_whitespace() || *c == b'>' || *c == b'/')
    });
    if let Some((k, _)) = links.clone().nth(1) {
        return Err(parse_err(
            k,
            "a URDF with several links: only one link's spheres can be read (they would need the joints)".to_string(),
        ));
    }
    let mut balls = Vec::new();
    let mut pos = 0;
    while let Some(k) = text[pos..].find("<collision") {
        let start = pos + k;
        let end = match text[start..].find("</collision>") {
            Some(e) => start + e,
            None => {
                return Err(parse_err(
                    start,
                    "`<collision>` without `</collision>`".to_string(),
                ))
            }
        };
        let block = &text[start..end];
        let tag = |name: &str| {
            block.find(name).map(|b| {
                let t = &block[b..];
                (b, &t[..t.find('>').unwrap_or(t.len())])
            })
        };
        let Some((sb, sphere)) = tag("<sphere") else {
            return Err(parse_err(
                start,
                "a collision that is not a sphere: only sphere collisions are balls".to_string(),
            ));
        };
        let radius = xml_attr(sphere, "radius")
            .ok_or_else(|| parse_err(start + sb, "`<sphere>` without `radius`".to_string()))?;
        let radius = parse_f64(radius.trim(), line_of(start + sb))?;
        let mut center = [0.0; 3];
        if let Some((ob, origin)) = tag("<origin") {
            if let Some(xyz) = xml_attr(origin, "xyz") {
                let v: Vec<f64> = xyz
                    .split_whitespace()
                    .map(|x| parse_f64(x, line_of(start + ob)))
                    .collect::<Result<_, _>>()?;
                let [x, y, z] = v[..] else {
                    return Err(parse_err(
                        start + ob,
                        format!("`xyz` has 3 numbers, found {}", v.len()),
                    ));
                };
                center = [x, y, z];
            }
        }
        balls.push(Ball { center, radius });
        pos = end;
    }
    check_balls(&balls)?;
    Ok(balls)
}

/// Reads a ball file in any format [`write`](super::write) writes that
/// holds balls rather than a mesh of them: `.json`, `.sph`, `.txt`/`.xyzr`,
/// `.csv`, `.yaml`/`.yml`, `.urdf` (by the extension).
pub fn read_balls(path: &Path) -> Result<Vec<Ball>, ExportError> {
    Ok(read_ball_file(path)?.balls)
}

/// What a ballcover JSON ball file says about where its balls came from
/// (absent from other formats and from files of other tools).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BallFileInfo {
    /// The ballcover version that wrote it (`ballcover_version`).
    pub ballcover_version: Option<String>,
    /// The mesh it was computed from (`source`).
    pub source: Option<super::SourceInfo>,
    /// The ball count of its report (`report.ball_count`, or `report.balls`
    /// in files written before the count was renamed).
    pub report_ball_count: Option<usize>,
    /// The spacing the surface was sampled at (`report.sampling.spacing`),
    /// which `verify --cover surface` cuts the triangles by.
    pub report_spacing: Option<f64>,
}

/// A ball file as read back: the balls, the format, and what a ballcover
/// JSON file records about them.
#[derive(Clone, Debug, PartialEq)]
pub struct BallFile {
    /// The balls, in file order.
    pub balls: Vec<Ball>,
    /// The format read.
    pub format: Format,
    /// Provenance (JSON files only; empty otherwise).
    pub info: BallFileInfo,
}

/// Reads a ball file as [`read_balls`] does, with what a JSON file records
/// about its origin ([`BallFileInfo`]).
pub fn read_ball_file(path: &Path) -> Result<BallFile, ExportError> {
    let format = Format::from_path(path).ok_or_else(|| ExportError::NoFormat {
        path: path.to_path_buf(),
    })?;
    let open = || {
        std::fs::File::open(path).map_err(|error| ExportError::File {
            path: path.to_path_buf(),
            error,
        })
    };
    let in_file = |e: ExportError| match e {
        e @ (ExportError::File { .. } | ExportError::InFile { .. }) => e,
        e => ExportError::InFile {
            path: path.to_path_buf(),
            error: Box::new(e),
        },
    };
    let mut info = BallFileInfo::default();
    let balls = match format {
        Format::Json => {
            let v: serde_json::Value = serde_json::from_reader(BufReader::new(open()?))
                .map_err(|e| in_file(e.into()))?;
            info.ballcover_version = v
                .get("ballcover_version")
                .and_then(|x| x.as_str())
                .map(str::to_string);
            info.source = v
                .get("source")
                .and_then(|x| serde_json::from_value(x.clone()).ok());
            info.report_ball_count = v.get("report").and_then(|r| {
                r.get("ball_count")
                    .or_else(|| r.get("balls"))
                    .and_then(|n| n.as_u64())
                    .map(|n| n as usize)
            });
            info.report_spacing = v
                .pointer("/report/sampling/spacing")
                .and_then(|x| x.as_f64());
            let balls = match serde_json::from_value::<BallJson>(v).map_err(|e| in_file(e.into()))? {
                BallJson::Object(f) => f.balls,
                BallJson::List(b) => b,
            };
            check_balls(&balls).map_err(in_file)?;
            balls
        }
        Format::Sph => read_sph(open()?).map_err(in_file)?,
        Format::Txt | Format::Csv => read_txt(open()?).map_err(in_file)?,
        Format::Yaml => read_yaml(open()?).map_err(in_file)?,
        Format::Urdf => read_urdf(open()?).map_err(in_file)?,
        other => {
            return Err(ExportError::Option(format!(
                "`{}`: balls cannot be read back from {other} files, which hold a mesh of the balls (read json, sph, txt, csv, yaml or urdf)",
                path.display()
            )))
        }
    };
    Ok(BallFile {
        balls,
        format,
        info,
    })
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
