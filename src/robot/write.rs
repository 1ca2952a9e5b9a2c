//! The robot outputs: the spherized URDF (the original text with each
//! covered link's collision elements replaced by its spheres), cuRobo's
//! `collision_spheres.yml`, an SRDF fragment, a URDF with one enclosing
//! ball per link (VAMP's `NAME_spherized_1.urdf`), `balls.json`, and the
//! per-link table.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{LinkResult, RobotError, RobotResult, Skip, Urdf};
use crate::export::write_atomic;
use crate::geom::Ball;
use crate::settings::roundtrip_number as num;

/// The files [`write_outputs`] writes, by name.
pub fn output_names(robot: &str) -> [String; 5] {
    [
        format!("{robot}_spherized.urdf"),
        format!("{robot}_spherized_1.urdf"),
        "collision_spheres.yml".to_string(),
        format!("{robot}_spheres.srdf"),
        "balls.json".to_string(),
    ]
}

fn collisions(balls: &[Ball], indent: &str, unit: &str) -> String {
    let mut s = String::new();
    for (i, b) in balls.iter().enumerate() {
        if i > 0 {
            s.push('\n');
            s.push_str(indent);
        }
        let [x, y, z] = b.center;
        let _ = write!(
            s,
            "<collision>\n{indent}{unit}<origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n{indent}{unit}<geometry>\n{indent}{unit}{unit}<sphere radius=\"{}\"/>\n{indent}{unit}</geometry>\n{indent}</collision>",
            num(x),
            num(y),
            num(z),
            num(b.radius)
        );
    }
    s
}

/// The file's indentation step: the first element line nested one level
/// deeper than the line before it that opens an element, less that line's
/// indentation (two spaces, four, a tab...); two spaces for a file with
/// no such lines.
fn indent_unit(text: &str) -> String {
    let mut prev: Option<&str> = None;
    for line in text.lines() {
        let body = line.trim_start();
        if !body.starts_with('<') || body.starts_with("<?") || body.starts_with("<!") {
            continue;
        }
        let ind = &line[..line.len() - body.len()];
        if let Some(p) = prev {
            if ind.len() > p.len() && ind.starts_with(p) {
                return ind[p.len()..].to_string();
            }
        }
        // Only a line that opens an element and leaves it open can hold
        // the next line.
        let opens = !body.starts_with("</") && !body.ends_with("/>") && !body.contains("</");
        prev = opens.then_some(ind);
    }
    "  ".to_string()
}

/// The indentation of the line holding byte `at`.
fn indent_at(text: &str, at: usize) -> String {
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    text[start..at]
        .chars()
        .take_while(|c| c.is_whitespace())
        .collect()
}

/// The URDF text with every covered link's collision elements replaced by
/// one `<collision>` per ball (and, for a link covered from its visual
/// elements, its collision elements likewise); everything else is kept
/// byte for byte.
pub fn spherized_urdf(urdf: &Urdf, result: &RobotResult) -> String {
    let text = &urdf.text;
    let unit = indent_unit(text);
    // (range, replacement), in text order.
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for (link, r) in urdf.links.iter().zip(&result.links) {
        if r.skipped.is_some() || r.source.is_none() {
            continue;
        }
        if let Some(first) = link.collision.first() {
            let indent = indent_at(text, first.range.start);
            edits.push((first.range.clone(), collisions(&r.balls, &indent, &unit)));
            for e in &link.collision[1..] {
                // Remove the element and the whitespace before it.
                let start = text[..e.range.start].trim_end().len();
                edits.push((start..e.range.end, String::new()));
            }
        } else {
            // No collision element: add the spheres before `</link>`.
            let Some(close) = text[link.range.clone()].rfind("</") else {
                continue;
            };
            let at = link.range.start + close;
            let base = indent_at(text, at);
            let indent = format!("{base}{unit}");
            edits.push((
                at..at,
                format!("{unit}{}\n{base}", collisions(&r.balls, &indent, &unit)),
            ));
        }
    }
    edits.sort_by_key(|(r, _)| r.start);
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for (r, s) in edits {
        out.push_str(&text[at..r.start]);
        out.push_str(&s);
        at = r.end;
    }
    out.push_str(&text[at..]);
    out
}

/// The spherized URDF with one enclosing ball per covered link.
pub fn spherized_1_urdf(urdf: &Urdf, result: &RobotResult) -> String {
    let mut one = result.clone();
    for l in &mut one.links {
        l.balls = l.enclosing.map(|e| e.ball).into_iter().collect();
    }
    spherized_urdf(urdf, &one)
}

/// cuRobo's `collision_spheres:` map, one entry per covered link.
pub fn curobo_yaml(result: &RobotResult) -> String {
    let mut s = String::from("collision_spheres:\n");
    for l in covered(result) {
        let _ = writeln!(s, "  {}:", yaml_key(&l.name));
        for b in &l.balls {
            let [x, y, z] = b.center;
            let y_ = crate::export::yaml_num;
            let _ = writeln!(s, "    - center: [{}, {}, {}]", y_(x), y_(y), y_(z));
            let _ = writeln!(s, "      radius: {}", y_(b.radius));
        }
    }
    s
}

fn yaml_key(name: &str) -> String {
    if name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.')
    {
        name.to_string()
    } else {
        format!("\"{}\"", name.replace('\\', "\\\\").replace('"', "\\\""))
    }
}

fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// An SRDF fragment: `<link_sphere_approximation>` per covered link.
pub fn srdf(result: &RobotResult) -> String {
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"{}\">\n",
        xml_attr(&result.robot)
    );
    for l in covered(result) {
        let _ = writeln!(
            s,
            "  <link_sphere_approximation link=\"{}\">",
            xml_attr(&l.name)
        );
        for b in &l.balls {
            let [x, y, z] = b.center;
            let _ = writeln!(
                s,
                "    <sphere center=\"{} {} {}\" radius=\"{}\"/>",
                num(x),
                num(y),
                num(z),
                num(b.radius)
            );
        }
        s.push_str("  </link_sphere_approximation>\n");
    }
    s.push_str("</robot>\n");
    s
}

fn covered(result: &RobotResult) -> impl Iterator<Item = &LinkResult> {
    result
        .links
        .iter()
        .filter(|l| l.skipped.is_none() && !l.balls.is_empty())
}

/// `balls.json`: the result, with the ballcover version.
pub fn balls_json(result: &RobotResult) -> String {
    let mut v = serde_json::to_value(result).unwrap_or(serde_json::Value::Null);
    if let Some(o) = v.as_object_mut() {
        o.insert("ballcover_version".into(), env!("CARGO_PKG_VERSION").into());
    }
    let mut s = serde_json::to_string_pretty(&v).unwrap_or_default();
    s.push('\n');
    s
}

/// Writes every output into `dir` (created if missing). Everything is
/// computed before the first file is written, and each file is written to
/// a temporary file and renamed, so no file is half-written. Returns the
/// paths written.
pub fn write_outputs(
    dir: &Path,
    urdf: &Urdf,
    result: &RobotResult,
) -> Result<Vec<PathBuf>, RobotError> {
    let names = output_names(&result.robot);
    let contents = [
        spherized_urdf(urdf, result),
        spherized_1_urdf(urdf, result),
        curobo_yaml(result),
        srdf(result),
        balls_json(result),
    ];
    std::fs::create_dir_all(dir).map_err(|error| RobotError::Io {
        path: dir.to_path_buf(),
        error,
    })?;
    let paths: Vec<PathBuf> = names.iter().map(|n| dir.join(n)).collect();
    for p in &paths {
        crate::export::check_writable(p, &[&urdf.path])?;
    }
    for (p, c) in paths.iter().zip(&contents) {
        write_atomic(p, &[&urdf.path], |w| {
            w.write_all(c.as_bytes())
                .map_err(|error| crate::export::ExportError::File {
                    path: p.clone(),
                    error,
                })
        })?;
    }
    Ok(paths)
}

/// The per-link table and the total, as text.
pub fn table(result: &RobotResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<24} {:<30} {:>7} {:>6} {:>9} {:>9} {:>10} {:>8}",
        "link", "source", "points", "balls", "offset", "surface", "protrude", "time"
    );
    for l in &result.links {
        let source = match (&l.skipped, l.source) {
            (Some(Skip::Asked), _) => "skipped (--skip-link)".to_string(),
            (Some(Skip::NoGeometry), _) => "no geometry".to_string(),
            (Some(Skip::Missing { .. }), _) => "skipped (missing file)".to_string(),
            (None, Some(src))
                if l.points == 0 && l.balls.len() == 1 && l.files.is_empty() && l.offset == 0.0 =>
            {
                format!("{} sphere", src.name())
            }
            (None, Some(src)) => src.name().to_string(),
            (None, None) => String::new(),
        };
        let source = if l.cached {
            format!("{source}, cached")
        } else {
            source
        };
        let pct = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1}%", 100.0 * v));
        let mm = |v: f64| format!("{:.2}mm", 1e3 * v);
        let _ = writeln!(
            s,
            "{:<24} {:<30} {:>7} {:>6} {:>9} {:>9} {:>10} {:>7.0}ms",
            l.name,
            source,
            l.points,
            l.balls.len(),
            if l.skipped.is_some() {
                "-".into()
            } else {
                mm(l.offset)
            },
            pct(l.surface_coverage),
            l.max_protrusion.map_or("-".to_string(), mm),
            1e3 * l.seconds
        );
    }
    let points: usize = result.links.iter().map(|l| l.points).sum();
    // The total's surface and protrusion are the worst link's: a robot
    // is as well covered as its barest link, and sticks out as far as its
    // furthest ball.
    let worst_surface = result
        .links
        .iter()
        .filter_map(|l| l.surface_coverage.map(|v| (v, &l.name)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let worst_protrusion = result
        .links
        .iter()
        .filter_map(|l| l.max_protrusion.map(|v| (v, &l.name)))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let _ = writeln!(
        s,
        "{:<24} {:<30} {:>7} {:>6} {:>9} {:>9} {:>10} {:>7.0}ms",
        "total",
        match result.links.iter().filter(|l| l.cached).count() {
            0 => format!("{} links", result.links.len()),
            k => format!("{} links, {k} cached", result.links.len()),
        },
        points,
        result.total_balls,
        result
            .count_search
            .as_ref()
            .map_or("".to_string(), |c| format!("{:.2}mm", 1e3 * c.offset)),
        worst_surface.map_or(String::new(), |w| format!("{:.1}%", 100.0 * w.0)),
        worst_protrusion.map_or(String::new(), |w| format!("{:.2}mm", 1e3 * w.0)),
        1e3 * result.seconds
    );
    if let (Some(su), Some(pr)) = (worst_surface, worst_protrusion) {
        let _ = writeln!(
            s,
            "surface and protrusion of the total: the lowest coverage ({}) and the largest protrusion ({}) over the links",
            su.1, pr.1
        );
    }
    if let Some(c) = &result.count_search {
        let _ = writeln!(
            s,
            "--count {}: common offset {:.3} mm in {} steps ({} balls fixed by overrides and spheres)",
            c.target,
            1e3 * c.offset,
            c.steps.len(),
            c.fixed
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indent_unit_follows_the_file() {
        let two = "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"a\">\n    <visual/>\n  </link>\n</robot>\n";
        assert_eq!(indent_unit(two), "  ");
        let four = "<robot name=\"r\">\n    <link name=\"a\"/>\n    <link name=\"b\">\n        <visual/>\n    </link>\n</robot>\n";
        assert_eq!(indent_unit(four), "    ");
        let tab = "<robot name=\"r\">\n<link name=\"a\">\n\t<visual/>\n</link>\n</robot>\n";
        assert_eq!(indent_unit(tab), "\t");
        assert_eq!(
            indent_unit("<robot name=\"r\"><link name=\"a\"/></robot>"),
            "  "
        );
    }

    /// The spheres replacing a link's collision are indented as the rest of
    /// a file indented by four spaces.
    #[test]
    fn spherized_urdf_keeps_a_four_space_indent() {
        let text = "<robot name=\"r\">\n    <link name=\"a\">\n        <collision>\n            <geometry>\n                <box size=\"1 1 1\"/>\n            </geometry>\n        </collision>\n    </link>\n</robot>\n";
        let urdf = Urdf::parse(text, Path::new("r.urdf")).unwrap();
        let ball = Ball {
            center: [0.0; 3],
            radius: 1.0,
        };
        let link = LinkResult {
            name: "a".into(),
            source: Some(super::super::LinkSource::Collision),
            skipped: None,
            files: Vec::new(),
            elements: 1,
            points: 8,
            balls: vec![ball, ball],
            offset: 0.1,
            lower_bound: 1,
            ..LinkResult::default()
        };
        let result = RobotResult {
            robot: "r".into(),
            links: vec![link],
            count_search: None,
            total_balls: 2,
            seconds: 0.0,
        };
        let out = spherized_urdf(&urdf, &result);
        let one = "        <collision>\n            <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n            <geometry>\n                <sphere radius=\"1\"/>\n            </geometry>\n        </collision>\n";
        assert_eq!(
            out,
            format!("<robot name=\"r\">\n    <link name=\"a\">\n{one}{one}    </link>\n</robot>\n")
        );
    }

    /// The total line gives the barest link's surface coverage and the
    /// furthest protrusion, and says whose they are.
    #[test]
    fn total_line_names_the_worst_surface_and_protrusion() {
        let link = |name: &str, surface: f64, protrusion: f64| LinkResult {
            name: name.into(),
            source: Some(super::super::LinkSource::Collision),
            points: 10,
            offset: 0.005,
            surface_coverage: Some(surface),
            max_protrusion: Some(protrusion),
            ..LinkResult::default()
        };
        let result = RobotResult {
            robot: "r".into(),
            links: vec![
                link("a", 0.95, 0.012),
                link("b", 0.99, 0.019),
                link("c", 0.97, 0.004),
            ],
            count_search: None,
            total_balls: 0,
            seconds: 1.0,
        };
        let t = table(&result);
        let total = t.lines().find(|l| l.starts_with("total")).unwrap();
        assert!(
            total.contains("95.0%") && total.contains("19.00mm"),
            "{total}"
        );
        assert!(
            t.contains("the lowest coverage (a) and the largest protrusion (b)"),
            "{t}"
        );
    }
}
