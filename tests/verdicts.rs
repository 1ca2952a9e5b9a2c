//! Every mesh in the shared data folder gets the verdict that its
//! `MANIFEST.md` row predicts, and a failing mesh names its defect.

use ballcover::mesh::{self, DefectKind};
use ballcover::testdata;
use ballcover::Settings;
use std::collections::BTreeMap;
use std::path::Path;

/// What the manifest says of one file.
#[derive(Debug)]
struct Row {
    faces: usize,
    watertight: bool,
    winding: bool,
    nm_edges: usize,
    nm_vertices: usize,
    bodies: usize,
    defects: String,
}

impl Row {
    fn should_pass(&self) -> bool {
        self.faces > 0
            && self.watertight
            && self.winding
            && self.nm_edges == 0
            && self.nm_vertices == 0
            && self.bodies == 1
            && self.defects.trim() == "+"
    }
}

/// `key=N` in the defects column, e.g. `bnd=96`.
fn tagged(defects: &str, key: &str) -> Option<usize> {
    let i = defects.find(&format!("{key}="))?;
    let digits: String = defects[i + key.len() + 1..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

fn manifest() -> BTreeMap<String, Row> {
    let text =
        std::fs::read_to_string(testdata::data_dir().join("MANIFEST.md")).expect("MANIFEST.md");
    let mut rows = BTreeMap::new();
    for line in text.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // | file | set | format | KiB | V | F | watertight | winding | edge-manifold | nm v | bodies | genus | self-isect | vol sign | ...
        if cells.len() < 15 || !cells[1].contains('/') {
            continue;
        }
        let num = |s: &str| s.parse::<usize>().unwrap_or(0);
        let nm_edges = match cells[9] {
            "Y" | "-" => 0,
            s => num(s.trim_start_matches("N(").trim_end_matches(')')),
        };
        rows.insert(
            cells[1].to_string(),
            Row {
                faces: num(cells[6]),
                watertight: cells[7] == "Y",
                winding: cells[8] == "Y",
                nm_edges,
                nm_vertices: num(cells[10]),
                bodies: num(cells[11]),
                defects: cells[14].to_string(),
            },
        );
    }
    rows
}

fn mesh_files(dir: &Path, prefix: &str, out: &mut Vec<String>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("data folder")
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if p.is_dir() {
            mesh_files(&p, &format!("{prefix}{name}/"), out);
        } else if ["obj", "stl", "ply", "off"]
            .iter()
            .any(|e| name.to_lowercase().ends_with(&format!(".{e}")))
        {
            out.push(format!("{prefix}{name}"));
        }
    }
}

/// Files where the manifest's verdict comes from a tool that triangulates
/// polygons as blind fans; ballcover ear-clips them, and the surface is
/// sound. Each has a regression test of its own below.
const FAN_TRIANGULATION_ARTEFACTS: &[&str] = &["broken/wallhole.obj"];

#[test]
fn every_mesh_gets_the_manifest_verdict() {
    let rows = manifest();
    let mut files = Vec::new();
    mesh_files(&testdata::data_dir(), "", &mut files);
    assert!(
        files.len() >= 40,
        "expected the shared mesh set, found {} files",
        files.len()
    );
    let (mut pass, mut fail) = (0, 0);
    let mut problems = Vec::new();
    for f in &files {
        let row = rows
            .get(f)
            .unwrap_or_else(|| panic!("{f} is not in MANIFEST.md"));
        let m = match mesh::load(&testdata::data_dir().join(f), None, &Settings::default()) {
            Ok(m) => m,
            Err(e) => {
                problems.push(format!("{f}: read error {e}"));
                continue;
            }
        };
        let r = mesh::validate(&m);
        let has = |k: DefectKind| r.defect(k).map(|d| d.count);
        if FAN_TRIANGULATION_ARTEFACTS.contains(&f.as_str()) {
            assert!(r.valid, "{f}: {:?}", r.defects);
            pass += 1;
            continue;
        }
        if r.valid != row.should_pass() {
            problems.push(format!(
                "{f}: valid={} but the manifest predicts {}: {:?}",
                r.valid,
                row.should_pass(),
                r.defects
            ));
            continue;
        }
        if r.valid {
            pass += 1;
            continue;
        }
        fail += 1;
        let mut expect = |ok: bool, what: &str| {
            if !ok {
                problems.push(format!(
                    "{f}: expected {what}, got {:?}",
                    r.defects
                        .iter()
                        .map(|d| (d.kind, d.count))
                        .collect::<Vec<_>>()
                ));
            }
        };
        if row.faces == 0 {
            expect(has(DefectKind::NoFaces).is_some(), "no_faces");
        }
        if row.nm_edges > 0 {
            expect(
                has(DefectKind::NonManifoldEdge) == Some(row.nm_edges),
                "non_manifold_edge count",
            );
        }
        if row.nm_vertices > 0 {
            expect(
                has(DefectKind::NonManifoldVertex) == Some(row.nm_vertices),
                "non_manifold_vertex count",
            );
        }
        if row.bodies > 1 {
            expect(r.shells == row.bodies, "shells == bodies");
            expect(has(DefectKind::MultipleShells).is_some(), "multiple_shells");
        }
        if row.faces > 0 && !row.winding {
            expect(
                has(DefectKind::InconsistentWinding).is_some(),
                "inconsistent_winding",
            );
        }
        if let Some(n) = tagged(&row.defects, "bnd") {
            expect(
                has(DefectKind::BoundaryEdge) == Some(n),
                "boundary_edge count",
            );
        }
        if let Some(n) = tagged(&row.defects, "dup") {
            expect(
                has(DefectKind::DuplicateFace) == Some(n),
                "duplicate_face count",
            );
        }
        if row.faces > 0 && !row.watertight {
            expect(
                has(DefectKind::BoundaryEdge).is_some()
                    || has(DefectKind::NonManifoldEdge).is_some(),
                "an open or non-manifold edge",
            );
        }
    }
    eprintln!(
        "verdicts over the data folder: {pass} valid, {fail} invalid, {} files",
        files.len()
    );
    assert!(
        problems.is_empty(),
        "verdicts disagree with MANIFEST.md:\n{}",
        problems.join("\n")
    );
}

#[test]
fn valid_meshes_report_the_manifest_genus() {
    let text = std::fs::read_to_string(testdata::data_dir().join("MANIFEST.md")).unwrap();
    for line in text.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 15 || !cells[1].contains('/') {
            continue;
        }
        let Ok(genus) = cells[12].parse::<i64>() else {
            continue;
        };
        if manifest()[cells[1]].should_pass() {
            let m = mesh::load(
                &testdata::data_dir().join(cells[1]),
                None,
                &Settings::default(),
            )
            .unwrap();
            assert_eq!(mesh::validate(&m).genus, Some(genus), "{}", cells[1]);
        }
    }
}

/// `broken/wallhole.obj` is a box with a groove and a roof, written as
/// 6- to 11-gons with collinear vertices; one 11-gon is non-convex (the
/// groove's notch). A fan from its first vertex covers the notch twice,
/// which is where the manifest's non-manifold edge and duplicate face come
/// from. Ear clipping gives a closed manifold whose area and volume are
/// exactly those of the polygons (computed with Newell's formula).
#[test]
fn wallhole_nonconvex_polygons_triangulate_to_a_sound_surface() {
    let m = mesh::load(
        &testdata::mesh_path("broken/wallhole.obj"),
        None,
        &Settings::default(),
    )
    .unwrap();
    let r = mesh::validate(&m);
    assert!(r.valid && r.closed && r.manifold, "{:?}", r.defects);
    assert_eq!((r.vertices, r.triangles, r.genus), (35, 66, Some(0)));
    assert!(
        (r.surface_area - 721.421_356_237_309_7).abs() < 1e-9,
        "{}",
        r.surface_area
    );
    assert!((r.volume - 3200.0 / 3.0).abs() < 1e-9, "{}", r.volume);
}

/// Binary STL exports from CAD write some corners with round-off noise
/// (`0` next to `2.4e-18`); merging within `merge_relative` closes them.
#[test]
fn cad_stl_round_off_noise_is_merged_and_reported() {
    for (f, used) in [
        ("cad/angle_block_g1.stl", 352),
        ("cad/featuretype_g9.stl", 1722),
    ] {
        let path = testdata::mesh_path(f);
        let m = mesh::load(&path, None, &Settings::default()).unwrap();
        let r = mesh::validate(&m);
        assert!(r.valid, "{f}: {:?}", r.defects);
        assert_eq!(r.vertices, used, "{f}");
        assert!(r.merged_vertices > 0, "{f}: the merge is reported");
        let exact = Settings {
            tolerances: ballcover::settings::Tolerances {
                merge_relative: 0.0,
                ..Default::default()
            },
            ..Settings::default()
        };
        let raw = mesh::validate(&mesh::load(&path, None, &exact).unwrap());
        assert!(
            raw.defect(DefectKind::BoundaryEdge).is_some(),
            "{f}: without merging, cracks remain"
        );
    }
}
