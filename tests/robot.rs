//! Whole robots (issue 17): the shared Panda and SO-ARM101, and generated
//! URDFs for the corner cases. The placement of every link's mesh in its
//! frame is computed here, from the URDF text, independently of
//! `ballcover::robot`.

use std::path::{Path, PathBuf};
use std::process::Command;

use ballcover::geom::Ball;
use ballcover::robot::{self, RobotError, RobotResult, RobotSettings, Urdf};
use ballcover::settings::Offset;
use ballcover::{mesh, shapes, testdata, Settings};

fn robots_dir() -> PathBuf {
    let d = testdata::data_dir().join("../robots");
    assert!(
        d.join("MANIFEST.md").is_file(),
        "shared robots not found at {}",
        d.display()
    );
    d
}

fn package() -> (String, PathBuf) {
    (
        "example-robot-data".to_string(),
        robots_dir().join("example-robot-data"),
    )
}

fn settings(offset: Offset) -> RobotSettings {
    RobotSettings {
        packages: vec![package()],
        pipeline: Settings {
            offset,
            ..Settings::default()
        },
        ..RobotSettings::default()
    }
}

/// A fresh temporary folder for one test.
fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ballcover-robot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

// ---- an independent placement: a few lines of URDF reading ----

fn numbers(s: Option<&str>, default: [f64; 3]) -> [f64; 3] {
    match s {
        None => default,
        Some(s) => {
            let v: Vec<f64> = s.split_whitespace().map(|t| t.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        }
    }
}

/// `R p + t` with `R = Rz(yaw) Ry(pitch) Rx(roll)`, applied one axis at a time.
fn place(p: [f64; 3], xyz: [f64; 3], rpy: [f64; 3]) -> [f64; 3] {
    let rot = |p: [f64; 3], axis: usize, a: f64| {
        let (s, c) = a.sin_cos();
        let (i, j) = [(1, 2), (2, 0), (0, 1)][axis];
        let mut q = p;
        q[i] = c * p[i] - s * p[j];
        q[j] = s * p[i] + c * p[j];
        q
    };
    let q = rot(rot(rot(p, 0, rpy[0]), 1, rpy[1]), 2, rpy[2]);
    [q[0] + xyz[0], q[1] + xyz[1], q[2] + xyz[2]]
}

/// Every vertex of every collision mesh of every link, placed in its link
/// frame, read from the URDF text with roxmltree and `mesh::load`.
fn placed_vertices(urdf: &Path, packages: &[(String, PathBuf)]) -> Vec<(String, Vec<[f64; 3]>)> {
    let text = std::fs::read_to_string(urdf).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mut out = Vec::new();
    for link in doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("link"))
    {
        let mut pts = Vec::new();
        for c in link.children().filter(|n| n.has_tag_name("collision")) {
            let origin = c.children().find(|n| n.has_tag_name("origin"));
            let xyz = numbers(origin.and_then(|o| o.attribute("xyz")), [0.0; 3]);
            let rpy = numbers(origin.and_then(|o| o.attribute("rpy")), [0.0; 3]);
            let g = c.children().find(|n| n.has_tag_name("geometry")).unwrap();
            if let Some(b) = g.children().find(|n| n.has_tag_name("box")) {
                let size = numbers(b.attribute("size"), [0.0; 3]);
                for i in 0..8 {
                    let c: [f64; 3] = std::array::from_fn(|k| {
                        size[k] / 2.0 * if i >> k & 1 == 0 { -1.0 } else { 1.0 }
                    });
                    pts.push(place(c, xyz, rpy));
                }
            }
            let Some(m) = g.children().find(|n| n.has_tag_name("mesh")) else {
                continue;
            };
            let scale = numbers(m.attribute("scale"), [1.0; 3]);
            let f = m.attribute("filename").unwrap();
            let path = match f.strip_prefix("package://") {
                Some(rest) => {
                    let (name, tail) = rest.split_once('/').unwrap();
                    let dir = &packages.iter().find(|(n, _)| n == name).unwrap().1;
                    dir.join(tail)
                }
                None => urdf.parent().unwrap().join(f),
            };
            let mesh = mesh::load(&path, None, &Settings::default()).unwrap();
            for p in mesh.positions {
                let s = [p[0] * scale[0], p[1] * scale[1], p[2] * scale[2]];
                pts.push(place(s, xyz, rpy));
            }
        }
        out.push((link.attribute("name").unwrap().to_string(), pts));
    }
    out
}

fn covered(p: [f64; 3], balls: &[Ball]) -> bool {
    balls.iter().any(|b| {
        let d2: f64 = (0..3).map(|k| (p[k] - b.center[k]).powi(2)).sum();
        d2.sqrt() <= b.radius * (1.0 + 1e-9) + 1e-12
    })
}

fn assert_covers(result: &RobotResult, placed: &[(String, Vec<[f64; 3]>)]) {
    for (name, pts) in placed {
        let l = result.links.iter().find(|l| &l.name == name).unwrap();
        if pts.is_empty() {
            continue;
        }
        assert!(!l.balls.is_empty(), "link {name} has no balls");
        for p in pts {
            assert!(
                covered(*p, &l.balls),
                "link {name}: vertex {p:?} not covered"
            );
        }
    }
}

fn joints(text: &str) -> Vec<(String, String, String)> {
    let doc = roxmltree::Document::parse(text).unwrap();
    doc.root_element()
        .children()
        .filter(|n| n.has_tag_name("joint"))
        .map(|j| {
            let link = |t: &str| {
                j.children()
                    .find(|n| n.has_tag_name(t))
                    .unwrap()
                    .attribute("link")
                    .unwrap()
                    .to_string()
            };
            (
                j.attribute("name").unwrap().to_string(),
                link("parent"),
                link("child"),
            )
        })
        .collect()
}

/// Checks the written outputs against the result and the input URDF.
fn check_outputs(dir: &Path, urdf: &Urdf, result: &RobotResult) {
    let names = robot::write::output_names(&result.robot);
    let spherized = std::fs::read_to_string(dir.join(&names[0])).unwrap();
    assert_eq!(joints(&spherized), joints(&urdf.text));
    let again = Urdf::parse(&spherized, &urdf.path).unwrap();
    for (l, r) in again.links.iter().zip(&result.links) {
        assert_eq!(l.name, r.name);
        if r.skipped.is_none() && !r.balls.is_empty() {
            assert_eq!(l.collision.len(), r.balls.len(), "link {}", l.name);
            assert!(l
                .collision
                .iter()
                .all(|e| matches!(e.geometry, robot::Geometry::Sphere { .. })));
        }
    }
    let one = Urdf::parse(
        &std::fs::read_to_string(dir.join(&names[1])).unwrap(),
        &urdf.path,
    )
    .unwrap();
    for (l, r) in one.links.iter().zip(&result.links) {
        if !r.balls.is_empty() {
            assert_eq!(l.collision.len(), 1, "link {}", l.name);
            let robot::Geometry::Sphere { radius } = l.collision[0].geometry else {
                panic!("not a sphere")
            };
            // The one ball holds every ball of the link, as written.
            let c = l.collision[0].origin.xyz;
            let reach = |c: [f64; 3]| {
                r.balls
                    .iter()
                    .map(|b| {
                        let d: f64 = (0..3)
                            .map(|k| (b.center[k] - c[k]).powi(2))
                            .sum::<f64>()
                            .sqrt();
                        d + b.radius
                    })
                    .fold(0.0, f64::max)
            };
            assert!(
                reach(c) <= radius,
                "link {}: {} > {radius}",
                l.name,
                reach(c)
            );
            // No larger than the ball about the middle of the balls' box,
            // and within Jung's factor of half the widest pair.
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for b in &r.balls {
                for k in 0..3 {
                    lo[k] = lo[k].min(b.center[k] - b.radius);
                    hi[k] = hi[k].max(b.center[k] + b.radius);
                }
            }
            let mid = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
            assert!(radius <= reach(mid) * (1.0 + 1e-9), "link {}", l.name);
            let mut widest: f64 = r.balls.iter().map(|b| b.radius).fold(0.0, f64::max);
            for a in &r.balls {
                for b in &r.balls {
                    let d: f64 = (0..3)
                        .map(|k| (a.center[k] - b.center[k]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    widest = widest.max(0.5 * (d + a.radius + b.radius));
                }
            }
            assert!(radius <= 1.2248 * 1.002 * widest, "link {}", l.name);
        }
    }
    let yaml = std::fs::read_to_string(dir.join(&names[2])).unwrap();
    let entries: Vec<&str> = yaml
        .lines()
        .filter(|l| l.starts_with("  ") && !l.starts_with("   ") && l.ends_with(':'))
        .collect();
    let covered_links = result.links.iter().filter(|l| !l.balls.is_empty()).count();
    assert!(yaml.starts_with("collision_spheres:\n"));
    assert_eq!(entries.len(), covered_links, "{yaml}");
    let total_centres = yaml.matches("- center: [").count();
    assert_eq!(total_centres, result.total_balls);
    let srdf = std::fs::read_to_string(dir.join(&names[3])).unwrap();
    let doc = roxmltree::Document::parse(&srdf).unwrap();
    assert_eq!(
        doc.descendants()
            .filter(|n| n.has_tag_name("link_sphere_approximation"))
            .count(),
        covered_links
    );
    assert_eq!(
        doc.descendants()
            .filter(|n| n.has_tag_name("sphere"))
            .count(),
        result.total_balls
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(&names[4])).unwrap()).unwrap();
    assert_eq!(json["links"].as_array().unwrap().len(), result.links.len());
}

#[test]
fn panda_collision_meshes_covered_in_link_frames() {
    let urdf_path =
        robots_dir().join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    let s = settings(Offset::Absolute(0.005));
    let (urdf, result) = robot::spherize_file(&urdf_path, &s).unwrap();
    assert_eq!(result.links.len(), 13);
    assert_covers(&result, &placed_vertices(&urdf_path, &s.packages));
    let covered = result.links.iter().filter(|l| !l.balls.is_empty()).count();
    assert_eq!(covered, 11);
    for l in result.links.iter().filter(|l| !l.balls.is_empty()) {
        assert_eq!(l.offset, 0.005);
        assert!(l.lower_bound <= l.balls.len());
        let boxes = l.name.ends_with("finger");
        assert_eq!(l.files.len(), if boxes { 0 } else { 1 }, "{}", l.name);
        assert_eq!(l.elements, if boxes { 4 } else { 1 }, "{}", l.name);
    }
    let dir = temp("panda");
    robot::write::write_outputs(&dir, &urdf, &result).unwrap();
    check_outputs(&dir, &urdf, &result);
    // Deterministic.
    let (_, again) = robot::spherize_file(&urdf_path, &s).unwrap();
    assert_eq!(
        robot::write::curobo_yaml(&again),
        robot::write::curobo_yaml(&result)
    );
}

#[test]
fn panda_count_budget_is_met() {
    let urdf_path =
        robots_dir().join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    let s = RobotSettings {
        count: Some(100),
        ..settings(Offset::Percent(1.0))
    };
    let urdf = robot::Urdf::read(&urdf_path).unwrap();
    // Every step of the search is reported as it is made, in order.
    let events = std::sync::Mutex::new(Vec::new());
    let result = robot::spherize_with_progress(&urdf, &s, &|p| {
        if let robot::RobotProgress::CountStep {
            step,
            offset,
            balls,
            ..
        } = p
        {
            events.lock().unwrap().push((step, offset, balls));
        }
    })
    .unwrap();
    let events = events.into_inner().unwrap();
    let steps = &result.count_search.as_ref().unwrap().steps;
    assert!(steps.len() >= 3, "{steps:?}");
    assert_eq!(events.len(), steps.len());
    for (k, ((step, offset, balls), (o, b))) in events.iter().zip(steps).enumerate() {
        assert_eq!((*step, *offset, *balls), (k + 1, *o, *b));
    }
    assert!(result.total_balls <= 100, "{}", result.total_balls);
    assert!(result.total_balls >= 80, "{}", result.total_balls);
    let search = result.count_search.as_ref().unwrap();
    for l in result.links.iter().filter(|l| !l.balls.is_empty()) {
        assert_eq!(l.offset, search.offset);
    }
    assert_covers(&result, &placed_vertices(&urdf_path, &s.packages));
}

#[test]
fn so_arm101_covered_in_link_frames() {
    let urdf_path =
        robots_dir().join("example-robot-data/robots/so_arm_description/urdf/so101.urdf");
    let s = settings(Offset::Absolute(0.01));
    let (urdf, result) = robot::spherize_file(&urdf_path, &s).unwrap();
    assert_covers(&result, &placed_vertices(&urdf_path, &s.packages));
    // base_link has four collision meshes, one solid.
    let base = &result.links[0];
    assert_eq!(base.name, "base_link");
    assert_eq!(base.elements, 4);
    let dir = temp("so101");
    robot::write::write_outputs(&dir, &urdf, &result).unwrap();
    check_outputs(&dir, &urdf, &result);
}

// ---- generated robots ----

const HEAD: &str =
    "<?xml version=\"1.0\"?>\n<!-- a comment that must survive -->\n<robot name=\"gen\">\n";

fn write_robot(dir: &Path, body: &str) -> PathBuf {
    let p = dir.join("gen.urdf");
    std::fs::write(&p, format!("{HEAD}{body}</robot>\n")).unwrap();
    p
}

/// An asymmetric solid (an L of two boxes) as an OFF file.
fn write_l_mesh(dir: &Path, name: &str, unit: f64) -> PathBuf {
    let a = shapes::cuboid([0.0, 0.0, 0.0], [3.0 * unit, unit, unit]);
    let mut m = a.clone();
    let b = shapes::cuboid([0.0, 0.0, 0.0], [unit, 2.0 * unit, 0.5 * unit]);
    let base = m.positions.len() as u32;
    m.positions.extend(b.positions);
    m.triangles
        .extend(b.triangles.iter().map(|t| t.map(|i| i + base)));
    let p = dir.join(name);
    std::fs::write(&p, m.to_off()).unwrap();
    p
}

fn gen_settings() -> RobotSettings {
    RobotSettings {
        pipeline: Settings {
            offset: Offset::Percent(2.0),
            ..Settings::default()
        },
        ..RobotSettings::default()
    }
}

fn spherize_dir(dir: &Path, body: &str) -> (Urdf, RobotResult, PathBuf) {
    let p = write_robot(dir, body);
    let (urdf, r) = robot::spherize_file(&p, &gen_settings()).unwrap();
    (urdf, r, p)
}

#[test]
fn mirrored_mesh_in_mm_with_rpy_origin() {
    let dir = temp("mirror");
    write_l_mesh(&dir, "l.off", 100.0);
    let body = "  <link name=\"a\">\n    <collision>\n      <origin xyz=\"0.1 0.2 0.3\" rpy=\"0.3 -0.7 1.2\"/>\n      <geometry><mesh filename=\"l.off\" scale=\"-0.001 0.001 0.001\"/></geometry>\n    </collision>\n  </link>\n  <link name=\"b\">\n    <collision>\n      <geometry><mesh filename=\"l.off\" scale=\"0.001 0.001 0.001\"/></geometry>\n    </collision>\n  </link>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n";
    let (urdf, r, p) = spherize_dir(&dir, body);
    let placed = placed_vertices(&p, &[]);
    assert_covers(&r, &placed);
    for l in &r.links {
        // In metres: the L is 0.3 m long, so no ball is larger.
        assert!(l.balls.iter().all(|b| b.radius < 0.3), "{:?}", l.balls);
    }
    // The mirrored L: every centre is in the mirrored solid, x in [-0.3, 0]
    // before the origin; check through the inverse placement of b's
    // centres mirrored (b is the unmirrored L at the identity).
    for b in &r.links[1].balls {
        assert!(b.center[0] >= -1e-9 && b.center[0] <= 0.3 + 1e-9);
    }
    let out = temp("mirror-out");
    robot::write::write_outputs(&out, &urdf, &r).unwrap();
    check_outputs(&out, &urdf, &r);
    let text = std::fs::read_to_string(out.join("gen_spherized.urdf")).unwrap();
    assert!(text.contains("<!-- a comment that must survive -->"));
    assert!(!text.contains("l.off"));
}

#[test]
fn mirrored_link_balls_are_the_mirror_of_the_plain_ones() {
    let dir = temp("mirror2");
    write_l_mesh(&dir, "l.off", 1.0);
    let body = "  <link name=\"plain\"><collision><geometry><mesh filename=\"l.off\"/></geometry></collision></link>\n  <link name=\"mirror\"><collision><geometry><mesh filename=\"l.off\" scale=\"1 -1 1\"/></geometry></collision></link>\n";
    let (_, r, _) = spherize_dir(&dir, body);
    assert_eq!(r.links[0].balls.len(), r.links[1].balls.len());
    for b in &r.links[1].balls {
        assert!(
            b.center[1] <= 1e-9,
            "a mirrored centre is at y = {}",
            b.center[1]
        );
    }
}

#[test]
fn every_primitive() {
    let dir = temp("prims");
    let body = "  <link name=\"box\"><collision><origin xyz=\"1 0 0\" rpy=\"0 0 0.5\"/><geometry><box size=\"0.2 0.1 0.4\"/></geometry></collision></link>\n  <link name=\"cyl\"><collision><origin rpy=\"1.5707963 0 0\"/><geometry><cylinder radius=\"0.05\" length=\"0.3\"/></geometry></collision></link>\n  <link name=\"ball\"><collision><origin xyz=\"0 0 0.1\"/><geometry><sphere radius=\"0.07\"/></geometry></collision></link>\n  <link name=\"cap\"><collision><geometry><capsule radius=\"0.05\" length=\"0.2\"/></geometry></collision></link>\n  <link name=\"empty\"/>\n";
    let (urdf, r, _) = spherize_dir(&dir, body);
    let by = |n: &str| r.links.iter().find(|l| l.name == n).unwrap();
    // The box's corners, placed independently.
    for i in 0..8 {
        let c = [
            if i & 1 == 0 { -0.1 } else { 0.1 },
            if i & 2 == 0 { -0.05 } else { 0.05 },
            if i & 4 == 0 { -0.2 } else { 0.2 },
        ];
        let p = place(c, [1.0, 0.0, 0.0], [0.0, 0.0, 0.5]);
        assert!(covered(p, &by("box").balls), "box corner {p:?}");
    }
    // The cylinder along y after the roll: its cap centres at y = +-0.15.
    for y in [-0.15, 0.15] {
        assert!(covered([0.0, y, 0.0], &by("cyl").balls));
        assert!(covered([0.05, y, 0.0], &by("cyl").balls));
    }
    let ball = by("ball");
    assert_eq!(
        ball.balls,
        vec![Ball {
            center: [0.0, 0.0, 0.1],
            radius: 0.07
        }]
    );
    for z in [-0.15, 0.15] {
        assert!(covered([0.0, 0.0, z], &by("cap").balls), "capsule tip {z}");
    }
    assert!(by("empty").balls.is_empty());
    assert_eq!(by("empty").skipped, Some(robot::Skip::NoGeometry));
    let out = temp("prims-out");
    robot::write::write_outputs(&out, &urdf, &r).unwrap();
    check_outputs(&out, &urdf, &r);
}

#[test]
fn link_with_two_collision_elements_is_one_solid() {
    let dir = temp("two");
    let body = "  <link name=\"two\">\n    <collision><origin xyz=\"-0.5 0 0\"/><geometry><box size=\"0.2 0.2 0.2\"/></geometry></collision>\n    <collision><origin xyz=\"0.5 0 0\"/><geometry><box size=\"0.2 0.2 0.2\"/></geometry></collision>\n    <visual><geometry><box size=\"1 1 1\"/></geometry></visual>\n  </link>\n";
    let (urdf, r, _) = spherize_dir(&dir, body);
    let l = &r.links[0];
    assert_eq!(l.elements, 2);
    assert!(l.balls.len() >= 2);
    for x in [-0.6, -0.4, 0.4, 0.6] {
        assert!(covered([x, 0.1, 0.1], &l.balls));
    }
    // No ball reaches the empty middle: centres stay in the two boxes.
    for b in &l.balls {
        assert!(b.center[0].abs() >= 0.4 - 1e-9, "{b:?}");
    }
    let out = temp("two-out");
    robot::write::write_outputs(&out, &urdf, &r).unwrap();
    check_outputs(&out, &urdf, &r);
    let text = std::fs::read_to_string(out.join("gen_spherized.urdf")).unwrap();
    assert!(text.contains("<visual><geometry><box size=\"1 1 1\"/></geometry></visual>"));
}

#[test]
fn visual_fallback_and_visual_geometry() {
    let dir = temp("visual");
    let body = "  <link name=\"v\"><visual><geometry><box size=\"0.1 0.1 0.1\"/></geometry></visual></link>\n";
    let (urdf, r, p) = spherize_dir(&dir, body);
    assert_eq!(r.links[0].source, Some(robot::LinkSource::VisualFallback));
    let out = temp("visual-out");
    robot::write::write_outputs(&out, &urdf, &r).unwrap();
    check_outputs(&out, &urdf, &r);
    let s = RobotSettings {
        geometry: robot::GeometrySource::Visual,
        ..gen_settings()
    };
    let (_, r) = robot::spherize_file(&p, &s).unwrap();
    assert_eq!(r.links[0].source, Some(robot::LinkSource::Visual));
}

fn error_of(dir: &Path, body: &str, s: &RobotSettings) -> RobotError {
    let p = write_robot(dir, body);
    robot::spherize_file(&p, s).unwrap_err()
}

#[test]
fn missing_mesh_names_link_and_path_or_is_skipped() {
    let dir = temp("missing");
    let body = "  <link name=\"arm\">\n    <collision><geometry><mesh filename=\"meshes/nope.stl\"/></geometry></collision>\n  </link>\n";
    let e = error_of(&dir, body, &gen_settings()).to_string();
    assert!(e.contains("link `arm`"), "{e}");
    assert!(
        e.contains(&dir.join("meshes/nope.stl").display().to_string()),
        "{e}"
    );
    assert!(e.contains(":5:"), "line of the collision element: {e}");
    let s = RobotSettings {
        skip_missing: true,
        ..gen_settings()
    };
    let p = write_robot(&dir, body);
    let (_, r) = robot::spherize_file(&p, &s).unwrap();
    assert!(matches!(
        r.links[0].skipped,
        Some(robot::Skip::Missing { .. })
    ));
}

#[test]
fn unknown_package_names_it() {
    let dir = temp("pkg");
    let body = "  <link name=\"arm\"><collision><geometry><mesh filename=\"package://nosuchpkg/m.stl\"/></geometry></collision></link>\n";
    let e = error_of(&dir, body, &gen_settings()).to_string();
    assert!(
        e.contains("nosuchpkg") && e.contains("link `arm`") && e.contains("--package"),
        "{e}"
    );
}

#[test]
fn malformed_xml_gives_line() {
    let dir = temp("xml");
    let e = error_of(&dir, "  <link name=\"a\">\n  </lnk>\n", &gen_settings());
    assert!(matches!(e, RobotError::Xml { line: 5, .. }), "{e}");
    assert!(e.to_string().contains("gen.urdf:5:"), "{e}");
}

#[test]
fn joint_to_missing_link_is_an_error() {
    let dir = temp("joint");
    let body = "  <link name=\"a\"/>\n  <joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"ghost\"/></joint>\n";
    let e = error_of(&dir, body, &gen_settings()).to_string();
    assert!(
        e.contains("j1") && e.contains("ghost") && e.contains(":5:"),
        "{e}"
    );
}

#[test]
fn overrides_and_skip() {
    let dir = temp("over");
    let body = "  <link name=\"a\"><collision><geometry><cylinder radius=\"0.05\" length=\"0.5\"/></geometry></collision></link>\n  <link name=\"b\"><collision><geometry><cylinder radius=\"0.05\" length=\"0.5\"/></geometry></collision></link>\n  <link name=\"c\"><collision><geometry><box size=\"0.1 0.1 0.1\"/></geometry></collision></link>\n";
    let p = write_robot(&dir, body);
    let s = RobotSettings {
        link_count: vec![("a".into(), 3)],
        link_offset: vec![("b".into(), robot::parse_length("5mm").unwrap())],
        skip_links: vec!["c".into()],
        ..gen_settings()
    };
    let (_, r) = robot::spherize_file(&p, &s).unwrap();
    assert!(r.links[0].balls.len() <= 3);
    assert_eq!(r.links[1].offset, 0.005);
    assert_eq!(r.links[2].skipped, Some(robot::Skip::Asked));
    let bad = RobotSettings {
        skip_links: vec!["zzz".into()],
        ..gen_settings()
    };
    let e = robot::spherize_file(&p, &bad).unwrap_err().to_string();
    assert!(e.contains("zzz"), "{e}");
}

#[test]
fn cli_writes_nothing_on_error_and_outputs_on_success() {
    let dir = temp("cli");
    let body = "  <link name=\"ok\"><collision><geometry><box size=\"0.1 0.1 0.1\"/></geometry></collision></link>\n  <link name=\"arm\"><collision><geometry><mesh filename=\"gone.stl\"/></geometry></collision></link>\n";
    let p = write_robot(&dir, body);
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args(["robot", p.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("link `arm`"));
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
    let o = Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args([
            "robot",
            p.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--skip-missing",
            "--offset",
            "5mm",
            "--json",
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["links"][0]["offset"], 0.005);
    assert!(out.join("collision_spheres.yml").is_file());
    let o = Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args([
            "robot",
            dir.join("gen.urdf").to_str().unwrap(),
            "--offset",
            "5 parsecs",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn parse_lengths() {
    assert_eq!(
        robot::parse_length("0.5cm").unwrap(),
        Offset::Absolute(0.005)
    );
    assert_eq!(
        robot::parse_length("0.005m").unwrap(),
        Offset::Absolute(0.005)
    );
    assert_eq!(
        robot::parse_length("0.005").unwrap(),
        Offset::Absolute(0.005)
    );
    assert!(robot::parse_length("-1mm").is_err());
    assert!(robot::parse_length("0").is_err());
}

#[test]
fn panda_visual_collada_meshes() {
    let urdf_path =
        robots_dir().join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    let keep = ["panda_hand", "panda_leftfinger", "panda_rightfinger"];
    let urdf = Urdf::read(&urdf_path).unwrap();
    let s = RobotSettings {
        geometry: robot::GeometrySource::Visual,
        skip_links: urdf
            .links
            .iter()
            .map(|l| l.name.clone())
            .filter(|n| !keep.contains(&n.as_str()))
            .collect(),
        ..settings(Offset::Absolute(0.005))
    };
    let result = robot::spherize(&urdf, &s).unwrap();
    let visual = robots_dir().join("example-robot-data/robots/panda_description/meshes/visual");
    for (name, file) in [
        ("panda_hand", "hand.dae"),
        ("panda_leftfinger", "finger.dae"),
    ] {
        let l = result.links.iter().find(|l| l.name == name).unwrap();
        assert_eq!(l.source, Some(robot::LinkSource::Visual));
        // The Panda's visual elements have no origin and the files are in
        // metres, Z_UP: mesh-loader's vertices are the link-frame vertices.
        let scene = mesh_loader::Loader::default()
            .load_collada(visual.join(file))
            .unwrap();
        let mut n = 0;
        for m in &scene.meshes {
            for v in &m.vertices {
                let p = v.map(f64::from);
                n += 1;
                // f32 vertices: a margin of their rounding.
                let grown: Vec<Ball> = l
                    .balls
                    .iter()
                    .map(|b| Ball {
                        center: b.center,
                        radius: b.radius + 1e-6,
                    })
                    .collect();
                assert!(covered(p, &grown), "{name}: {p:?}");
            }
        }
        assert!(n > 100, "{name}: {n} vertices");
    }
}

#[test]
fn unreadable_mesh_names_link_and_file() {
    let dir = temp("garbage");
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    std::fs::write(dir.join("bad.dae"), "<COLLADA><oops").unwrap();
    for (file, link) in [("bad.obj", "objlink"), ("bad.dae", "daelink")] {
        let body = format!(
            "  <link name=\"{link}\"><collision><geometry><mesh filename=\"{file}\"/></geometry></collision></link>\n"
        );
        let e = error_of(&dir, &body, &gen_settings());
        let text = e.to_string();
        assert!(text.contains(&format!("link `{link}`")), "{text}");
        assert!(text.contains(file), "{text}");
        assert!(e.is_file_error());
        // The top-level error carries it.
        let top: ballcover::Error = e.into();
        assert!(top.to_string().contains(link));
    }
}

// ---- --cache ----

fn panda_path() -> PathBuf {
    robots_dir().join("example-robot-data/robots/panda_description/urdf/panda.urdf")
}

fn read_outputs(dir: &Path, robot: &str) -> Vec<String> {
    robot::write::output_names(robot)[..4]
        .iter()
        .map(|n| std::fs::read_to_string(dir.join(n)).unwrap())
        .collect()
}

#[test]
fn cache_reuses_unchanged_links_only() {
    let s = settings(Offset::Absolute(0.005));
    let urdf = Urdf::read(&panda_path()).unwrap();
    let first = robot::spherize(&urdf, &s).unwrap();
    let dir = temp("cache-first");
    robot::write::write_outputs(&dir, &urdf, &first).unwrap();
    assert!(first.links.iter().all(|l| !l.cached));
    // A second run from the first's folder takes every covered link from
    // it, and writes the same files.
    let cached = RobotSettings {
        cache: Some(dir.clone()),
        ..s.clone()
    };
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let second = robot::spherize_with_progress(&urdf, &cached, &|_| {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(calls.into_inner(), urdf.links.len());
    for (a, b) in first.links.iter().zip(&second.links) {
        assert_eq!(b.cached, a.source.is_some(), "link {}", a.name);
        assert_eq!(a.balls, b.balls);
        assert_eq!(a.cache_key, b.cache_key);
    }
    let dir2 = temp("cache-second");
    robot::write::write_outputs(&dir2, &urdf, &second).unwrap();
    assert_eq!(read_outputs(&dir, "panda"), read_outputs(&dir2, "panda"));
    // A new offset for one link recomputes that link alone.
    let one = RobotSettings {
        link_offset: vec![("panda_link3".into(), Offset::Absolute(0.004))],
        ..cached.clone()
    };
    let third = robot::spherize(&urdf, &one).unwrap();
    for l in third.links.iter().filter(|l| l.source.is_some()) {
        assert_eq!(l.cached, l.name != "panda_link3", "link {}", l.name);
    }
    let l3 = third
        .links
        .iter()
        .find(|l| l.name == "panda_link3")
        .unwrap();
    assert_eq!(l3.offset, 0.004);
    // So does a changed mesh file: a copy of the robot whose link1 mesh
    // differs by one byte of its header.
    let copy = temp("cache-copy");
    let text = urdf.text.replace(
        "package://example-robot-data/robots/panda_description/meshes/collision/link1.stl",
        "link1.stl",
    );
    assert_ne!(
        text, urdf.text,
        "the Panda's link1 collision mesh name changed"
    );
    let stl =
        robots_dir().join("example-robot-data/robots/panda_description/meshes/collision/link1.stl");
    let mut bytes = std::fs::read(&stl).unwrap();
    bytes[0] ^= 1;
    std::fs::write(copy.join("link1.stl"), &bytes).unwrap();
    std::fs::write(copy.join("panda.urdf"), &text).unwrap();
    let moved = Urdf::read(&copy.join("panda.urdf")).unwrap();
    let fourth = robot::spherize(&moved, &cached).unwrap();
    for l in fourth.links.iter().filter(|l| l.source.is_some()) {
        assert_eq!(l.cached, l.name != "panda_link1", "link {}", l.name);
    }
}

#[test]
fn cache_reuses_a_count_budget_whole_or_not_at_all() {
    let s = RobotSettings {
        count: Some(100),
        ..settings(Offset::Percent(1.0))
    };
    let urdf = Urdf::read(&panda_path()).unwrap();
    let first = robot::spherize(&urdf, &s).unwrap();
    let dir = temp("cache-budget");
    robot::write::write_outputs(&dir, &urdf, &first).unwrap();
    let cached = RobotSettings {
        cache: Some(dir.clone()),
        ..s.clone()
    };
    let second = robot::spherize(&urdf, &cached).unwrap();
    assert!(second
        .links
        .iter()
        .filter(|l| l.source.is_some())
        .all(|l| l.cached));
    assert_eq!(
        robot::write::curobo_yaml(&first),
        robot::write::curobo_yaml(&second)
    );
    let (a, b) = (first.count_search.unwrap(), second.count_search.unwrap());
    assert_eq!((a.offset, a.steps.len()), (b.offset, b.steps.len()));
    // One link taken out of the budget changes the others' share: the
    // budget is searched again, and only that override is new.
    let changed = RobotSettings {
        link_count: vec![("panda_hand".into(), 3)],
        ..cached
    };
    let third = robot::spherize(&urdf, &changed).unwrap();
    assert!(third.links.iter().all(|l| !l.cached));
    assert!(third.total_balls <= 100);
}

#[test]
fn unreadable_cache_is_an_error_naming_it() {
    let dir = temp("cache-bad");
    std::fs::write(dir.join("balls.json"), "{ not json").unwrap();
    let s = RobotSettings {
        cache: Some(dir.clone()),
        ..settings(Offset::Absolute(0.005))
    };
    let e = robot::spherize_file(&panda_path(), &s).unwrap_err();
    assert!(matches!(e, RobotError::Cache { .. }), "{e}");
    assert!(e.to_string().contains("balls.json"), "{e}");
    assert!(e.is_file_error());
}
