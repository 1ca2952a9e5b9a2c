//! Any real mesh in (issue 15): what the winding-number path accepts, what
//! it repairs and reports, what it still refuses, and that every accepted
//! mesh gives a verified cover with every centre in the solid.

#[path = "common/meshes.rs"]
#[allow(dead_code)]
mod meshes;
use ballcover::certify::inside::winding_brute_force;
use ballcover::certify::inside::{InsideOracle, InsideRule, Verdict};
use ballcover::mesh::{self, InsideMethod, RepairKind, TriMesh, ValidMesh};
use ballcover::settings::InsideChoice;
use ballcover::{pipeline, shapes, testdata, Settings};
use meshes::*;

fn quick() -> Settings {
    Settings {
        quality: None,
        ..Settings::default()
    }
}

/// Covers `m` on the winding path and checks, independently of the
/// pipeline's own final check, that every centre has a brute-force winding
/// number of at least 1/2 (or lies on the surface) and every vertex is
/// covered. Returns the mesh as accepted and the balls.
fn cover_checked(name: &str, m: TriMesh, s: &Settings) -> (ValidMesh, Vec<ballcover::geom::Ball>) {
    let v = ValidMesh::new(m, s).unwrap_or_else(|e| panic!("{name}: refused: {e}"));
    let a = pipeline::approx(&v, s).unwrap_or_else(|e| panic!("{name}: {e}"));
    let m = v.mesh();
    let oracle = InsideOracle::new(&m.positions, &m.triangles);
    let near = s.tolerances.on_surface_relative * oracle.diagonal();
    for (i, b) in a.balls.iter().enumerate() {
        if oracle.distance(b.center) <= near {
            continue;
        }
        let w = winding_brute_force(&m.positions, &m.triangles, b.center);
        assert!(w >= 0.5, "{name}: ball {i} centred at winding number {w}");
    }
    for (i, p) in m.positions.iter().enumerate() {
        assert!(
            a.balls.iter().any(|b| b.contains(*p)),
            "{name}: vertex {i} bare"
        );
    }
    (v, a.balls)
}

fn has(v: &ValidMesh, kind: RepairKind) -> bool {
    v.report().repairs.iter().any(|r| r.kind == kind)
}

#[test]
fn overlapping_spheres_are_covered_as_their_union() {
    let a = shapes::icosphere(1.0, 3);
    let m = join(&a, &moved(&a, [1.2, 0.3, 0.1], [1.0; 3]));
    let (v, balls) = cover_checked("two spheres", m, &quick());
    assert_eq!(v.inside(), InsideMethod::Winding);
    assert!(has(&v, RepairKind::ShellsMerged));
    // Every vertex of one sphere inside the other is covered too, and some
    // centre lies in the overlap, where parity would call it outside.
    let m = v.mesh();
    let parity = InsideOracle::new(&m.positions, &m.triangles);
    let union = InsideOracle::with_rule(&m.positions, &m.triangles, InsideRule::Winding);
    let in_overlap = balls
        .iter()
        .filter(|b| parity.classify(b.center) == Verdict::Outside)
        .filter(|b| union.classify(b.center) == Verdict::Inside)
        .count();
    assert!(
        in_overlap > 0,
        "no centre in the overlap of {} balls",
        balls.len()
    );
}

#[test]
fn a_sphere_with_a_punched_hole_is_closed_by_the_winding_number() {
    let s = shapes::icosphere(1.0, 3);
    let tris: Vec<[u32; 3]> = s.triangles.iter().copied().skip(4).collect();
    let m = TriMesh::from_parts(s.positions.clone(), tris, "punched");
    let (v, _) = cover_checked("punched", m, &quick());
    assert!(has(&v, RepairKind::HolesClosed));
    assert_eq!(
        v.report()
            .defect(mesh::DefectKind::BoundaryEdge)
            .map(|d| d.count),
        Some(6)
    );
}

#[test]
fn duplicate_faces_and_a_non_manifold_edge_are_accepted() {
    let mut t = shapes::torus(2.0, 0.5, 24, 12);
    let f = t.triangles[7];
    t.triangles.push(f); // a duplicate face: three faces on each of its edges
    let (v, _) = cover_checked("torus + duplicate", t.clone(), &quick());
    // Dropping the copy leaves a valid torus: the exact path.
    assert!(has(&v, RepairKind::DuplicatesRemoved));
    assert_eq!(v.inside(), InsideMethod::Exact);
    assert!(!v.report().valid);
    // A fin on an edge: a non-manifold edge that stays.
    let n = t.positions.len() as u32;
    let [a, b] = [f[0], f[1]];
    let (pa, pb) = (t.positions[a as usize], t.positions[b as usize]);
    t.positions
        .push([(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0, 3.0]);
    t.triangles.push([a, b, n]);
    t.triangles.push([b, a, n]);
    let (v, _) = cover_checked("torus + fin", t, &quick());
    assert_eq!(v.inside(), InsideMethod::Winding);
    assert!(has(&v, RepairKind::NonManifoldEdges));
}

#[test]
fn a_mirrored_shell_is_flipped_and_reported() {
    let a = shapes::icosphere(1.0, 2);
    let b = moved(&a, [3.0, 0.0, 0.0], [-1.0, 1.0, 1.0]); // faces inward
    let (v, _) = cover_checked("mirrored", join(&a, &b), &quick());
    assert!(has(&v, RepairKind::ShellsFlipped));
    // Alone, a mirrored closed shell is an inward surface: flipped, exact.
    let (v, _) = cover_checked("mirrored alone", b.clone(), &quick());
    assert_eq!(v.inside(), InsideMethod::Exact);
    assert!(has(&v, RepairKind::InwardFlipped));
    // `--inside exact` refuses it without --fix-orientation, as before.
    let exact = Settings {
        inside: InsideChoice::Exact,
        ..quick()
    };
    assert!(ValidMesh::new(b.clone(), &exact).is_err());
    let fix = Settings {
        fix_orientation: true,
        ..exact
    };
    assert!(ValidMesh::new(b, &fix).unwrap().report().orientation_fixed);
}

#[test]
fn a_cavity_keeps_its_orientation() {
    // A hollow ball: the inner shell faces into the wall; flipping it would
    // fill the cavity.
    let outer = shapes::icosphere(2.0, 3);
    let inner = moved(&shapes::icosphere(1.0, 2), [0.0; 3], [-1.0, 1.0, 1.0]);
    let (v, balls) = cover_checked("hollow", join(&outer, &inner), &quick());
    assert!(!has(&v, RepairKind::ShellsFlipped));
    for b in &balls {
        let r = ballcover::geom::norm(b.center);
        assert!(r >= 1.0 - 1e-9, "a centre in the cavity: {b:?}");
    }
}

#[test]
fn a_flat_sheet_and_an_empty_solid_are_refused() {
    // All vertices in one plane.
    let flat = TriMesh::from_parts(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ],
        vec![[0, 1, 2], [1, 3, 2]],
        "flat",
    );
    let e = ValidMesh::new(flat, &quick()).unwrap_err().to_string();
    assert!(e.contains("one plane"), "{e}");
    // Two sheets facing away from each other: the winding number stays
    // below 1/2 everywhere. Never balls.
    let sheets = TriMesh::from_parts(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 5.0],
            [1.0, 0.0, 5.0],
            [0.0, 1.0, 5.2],
        ],
        vec![[0, 1, 2], [3, 5, 4]],
        "sheets",
    );
    let v = ValidMesh::new(sheets, &quick()).expect("accepted: the solid is found empty later");
    let e = pipeline::approx(&v, &quick()).unwrap_err().to_string();
    assert!(e.contains("solid is empty"), "{e}");
    // No faces, non-finite coordinates.
    let none = TriMesh::from_parts(vec![[0.0; 3]], vec![], "none");
    assert!(ValidMesh::new(none, &quick())
        .unwrap_err()
        .to_string()
        .contains("no_faces"));
    let mut nan = shapes::cuboid([0.0; 3], [1.0; 3]);
    nan.positions[0][1] = f64::NAN;
    let e = ValidMesh::new(nan, &quick()).unwrap_err().to_string();
    assert!(e.contains("non_finite"), "{e}");
}

#[test]
fn exact_and_winding_paths_agree_on_a_valid_mesh() {
    let m = mesh::load(
        &testdata::mesh_path("organic/bunny_closed_3485v.off"),
        None,
        &quick(),
    )
    .unwrap();
    let count = |choice| {
        let s = Settings {
            inside: choice,
            ..quick()
        };
        let v = ValidMesh::new(m.clone(), &s).unwrap();
        pipeline::approx(&v, &s).unwrap().report.balls
    };
    let (e, w) = (count(InsideChoice::Exact), count(InsideChoice::Winding));
    assert!(e.abs_diff(w) <= e / 50, "exact {e}, winding {w}");
}

/// Every mesh of both shared folders: accepted with a verified cover, or
/// refused with a message; the counts are the acceptance figure.
#[test]
fn every_shared_mesh_is_covered_or_refused_clearly() {
    let s = quick();
    let mut files = testdata::mesh_files();
    let robots = testdata::data_dir().join("../robots");
    let mut dirs = vec![robots];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("stl")) {
                files.push(p);
            }
        }
    }
    files.sort();
    let (mut accepted, mut refused) = (0, Vec::new());
    for p in &files {
        let name = p.display().to_string();
        let m = match mesh::load(p, None, &s) {
            Ok(m) => m,
            Err(e) => {
                refused.push(format!("{name}: {e}"));
                continue;
            }
        };
        match ValidMesh::new(m, &s) {
            Ok(v) => match pipeline::approx(&v, &s) {
                Ok(_) => accepted += 1,
                Err(e) => {
                    let e = e.to_string();
                    assert!(e.contains("solid is empty"), "{name}: {e}");
                    refused.push(format!("{name}: {e}"));
                }
            },
            Err(e) => refused.push(format!("{name}: {e}")),
        }
    }
    eprintln!("{accepted} of {} accepted; refused:", files.len());
    for r in &refused {
        eprintln!("  {}", r.lines().next().unwrap_or(""));
    }
    // The refusals are the files without faces (the three empty ones and
    // the points-only OBJ).
    assert!(
        refused
            .iter()
            .all(|r| r.contains("no_faces") || r.contains("no faces")),
        "{refused:#?}"
    );
    assert_eq!(refused.len(), 4, "{refused:#?}");
    assert!(accepted >= 70, "{accepted}");
}

fn ballcover(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args(args)
        .output()
        .expect("run ballcover")
}

fn so101(file: &str) -> String {
    testdata::data_dir()
        .join("../robots/example-robot-data/robots/so_arm_description/meshes/so101")
        .join(file)
        .to_string_lossy()
        .into_owned()
}

/// From the command line: a two-shell robot part is covered, the ball file
/// verifies against the winding-number oracle, a ball moved outside fails,
/// and the label check passes on the winding path.
#[test]
fn cli_covers_and_verifies_a_two_shell_part() {
    let jaw = so101("moving_jaw_so101_v1.stl");
    let dir = std::env::temp_dir().join(format!("ballcover-anymesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("jaw.json");
    let o = ballcover(&["approx", &jaw, "-o", &out.to_string_lossy(), "-q"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("the generalized winding number"), "{text}");
    let o = ballcover(&["verify", &jaw, &out.to_string_lossy(), "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // One ball moved far outside: its centre is outside the solid.
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    v["balls"][0]["center"] = serde_json::json!([1e3, 1e3, 1e3]);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, serde_json::to_vec(&v).unwrap()).unwrap();
    let o = ballcover(&["verify", &jaw, &bad.to_string_lossy(), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(r.to_string().contains("centre"), "{r}");
    let o = ballcover(&["candidates", &jaw, "--check-labels", "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["label_check"]["passed"], true, "{r}");
    assert!(r["label_check"]["compared"].as_u64().unwrap() > 10_000);
    assert!(r["labels"]["winding"].as_u64().unwrap() > 0);
    std::fs::remove_dir_all(&dir).ok();
}

/// `--scale` multiplies coordinates on reading; every output is in the
/// scaled units (a mesh in millimetres becomes metres).
#[test]
fn scale_converts_millimetres() {
    let finger = testdata::mesh_path("robots/robotiq_2f85/inner_finger_mm.obj")
        .to_string_lossy()
        .into_owned();
    let edge = |args: &[&str]| -> f64 {
        let mut a = vec!["check", finger.as_str(), "--json"];
        a.extend_from_slice(args);
        let o = ballcover(&a);
        assert_eq!(o.status.code(), Some(0));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["bbox_longest_edge"].as_f64().unwrap()
    };
    let (mm, m) = (edge(&[]), edge(&["--scale", "0.001"]));
    assert!((m - mm * 0.001).abs() < 1e-12 * mm, "{mm} {m}");
    let o = ballcover(&["approx", &finger, "--scale", "0.001", "--json", "-q"]);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["eps"].as_f64().unwrap() < 0.01 * m * 1.000_001);
    for bad in ["0", "-1", "nan", "inf"] {
        let o = ballcover(&["check", &finger, "--scale", bad]);
        assert_eq!(o.status.code(), Some(2), "--scale {bad}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("scale"),
            "--scale {bad}"
        );
    }
}

/// Regression (fuzz find `winding/found_self_intersecting_shell_after_repairs`):
/// a closed manifold shell that passes through itself took the paper's
/// exact ray shooting under `--inside auto`, whose labels are wrong where
/// the surface runs inside itself, and the final check refused a ball
/// centred outside. Such a shell now takes the winding number, found by
/// the self-intersection search that runs beside Delaunay.
#[test]
fn a_self_intersecting_closed_shell_takes_the_winding_number() {
    // A cube with a corner pushed through a face (too few points for a
    // cover: the decision only).
    let mut folded = shapes::cuboid([0.0; 3], [1.0; 3]);
    folded.positions[7] = [-0.5, 0.6, 0.7];
    let v = ValidMesh::new(folded, &quick()).unwrap();
    assert_eq!(v.report().inside_method, Some(InsideMethod::Exact));
    assert_eq!(v.inside(), InsideMethod::Winding);
    // Spindle tori: the tube wider than the ring, one closed manifold shell
    // that overlaps itself around the axis.
    for (name, m) in [
        ("spindle torus", shapes::torus(0.6, 1.0, 32, 16)),
        ("fine spindle torus", shapes::torus(0.9, 1.0, 64, 32)),
    ] {
        let (v, balls) = cover_checked(name, m.clone(), &quick());
        assert!(v.report().valid, "{name}: valid as given");
        assert_eq!(v.inside(), InsideMethod::Winding, "{name}");
        let r = v.final_report(false);
        assert_eq!(r.inside_method, Some(InsideMethod::Winding), "{name}");
        assert!(r.self_intersecting_triangles.unwrap() > 0, "{name}");
        assert!(!balls.is_empty());
        // `--inside exact` is a request: the exact path, as before.
        let exact = Settings {
            inside: InsideChoice::Exact,
            ..quick()
        };
        let e = ValidMesh::new(m, &exact).unwrap();
        assert_eq!(e.inside(), InsideMethod::Exact, "{name}");
        assert_eq!(
            e.final_report(false).inside_method,
            Some(InsideMethod::Exact)
        );
    }
    // A shell that does not cross itself keeps the exact path.
    let ring = ValidMesh::new(shapes::torus(2.0, 0.5, 24, 12), &quick()).unwrap();
    assert_eq!(ring.inside(), InsideMethod::Exact);
    assert_eq!(ring.final_report(true).self_intersecting_triangles, Some(0));
}
