//! The command line: exit codes, JSON keys, standard input, help.

use ballcover::testdata;
use std::io::Write;

mod common;
use std::process::{Command, Output, Stdio};

fn ballcover(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args(args)
        .output()
        .expect("run ballcover")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exit code")
}

fn data(rel: &str) -> String {
    testdata::mesh_path(rel).to_string_lossy().into_owned()
}

#[test]
fn check_valid_mesh_exits_0_with_json_keys() {
    let o = ballcover(&["check", &data("organic/bunny_closed_1839v.obj"), "--json"]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("only JSON on stdout");
    for key in [
        "vertices",
        "triangles",
        "shells",
        "genus",
        "volume",
        "closed",
        "manifold",
        "oriented",
        "valid",
        "defects",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["vertices"], 1839);
    assert_eq!(v["valid"], true);
    assert_eq!(v["defects"].as_array().unwrap().len(), 0);
}

#[test]
fn check_invalid_mesh_exits_1_and_names_the_defect() {
    let half = data("broken/halftunnel_open.off");
    let o = ballcover(&["check", &half, "--json", "--inside", "exact"]);
    assert_eq!(code(&o), 1);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let d = &v["defects"][0];
    assert_eq!(d["kind"], "boundary_edge");
    assert_eq!(d["count"], 96);
    assert!(d.get("first").is_some());
    assert_eq!(v["accepted"], false);
    assert!(v["refusal"].as_str().unwrap().contains("--inside exact"));
    // By default the same defects, and the mesh is accepted by the winding
    // number, which closes the holes.
    let o = ballcover(&["check", &half, "--json"]);
    assert_eq!(code(&o), 0);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["defects"][0]["kind"], "boundary_edge");
    assert_eq!(
        (v["accepted"].clone(), v["inside_method"].clone()),
        (true.into(), "winding".into())
    );
    let kinds: Vec<&str> = v["repairs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["kind"].as_str().unwrap())
        .collect();
    assert!(kinds.contains(&"holes_closed"), "{kinds:?}");
    let text = ballcover(&["check", &data("multibody/duck_vhacd_5hulls.obj")]);
    assert_eq!(code(&text), 0);
    let s = String::from_utf8_lossy(&text.stdout);
    assert!(s.contains("5 shells: the solid is their union"), "{s}");
    let text = ballcover(&[
        "check",
        &data("multibody/duck_vhacd_5hulls.obj"),
        "--inside",
        "exact",
    ]);
    assert_eq!(code(&text), 1);
    let s = String::from_utf8_lossy(&text.stdout);
    assert!(s.contains("5 separate shells"), "{s}");
}

#[test]
fn unreadable_input_exits_2() {
    let o = ballcover(&["check", "/nonexistent/mesh.obj"]);
    assert_eq!(code(&o), 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/mesh.obj"));
    let o = ballcover(&["check", "mesh.xyz"]);
    assert_eq!(code(&o), 2);
    let o = ballcover(&["check"]);
    assert_eq!(code(&o), 2, "usage error");
    let o = ballcover(&["check", "-"]);
    assert_eq!(code(&o), 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--format"));
}

#[test]
fn standard_input_with_format() {
    let bytes = std::fs::read(data("organic/decimated_knight_502v.off")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args(["check", "-", "--format", "off", "--json"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(&bytes).unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(code(&o), 0);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["vertices"], 502);
}

#[test]
fn inward_mesh_needs_fix_orientation() {
    // The knight with every face reversed.
    let text = std::fs::read_to_string(data("organic/decimated_knight_502v.off")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let header_end = lines.iter().position(|l| l.trim() == "OFF").unwrap();
    let counts: Vec<usize> = lines[header_end + 1]
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let first_face = header_end + 2 + counts[0];
    for l in &mut lines[first_face..first_face + counts[1]] {
        let mut f: Vec<&str> = l.split_whitespace().collect();
        f[1..].reverse();
        *l = f.join(" ");
    }
    let dir = std::env::temp_dir().join(format!("ballcover-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("inward.off");
    std::fs::write(&path, lines.join("\n")).unwrap();
    let p = path.to_string_lossy();
    let o = ballcover(&["check", &p, "--json", "--inside", "exact"]);
    assert_eq!(code(&o), 1);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["defects"][0]["kind"], "inward_orientation");
    let o = ballcover(&["check", &p, "--json"]);
    assert_eq!(code(&o), 0, "auto flips it");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["repairs"][0]["kind"], "inward_flipped");
    assert_eq!(v["inside_method"], "exact");
    let o = ballcover(&[
        "check",
        &p,
        "--fix-orientation",
        "--json",
        "--inside",
        "exact",
    ]);
    assert_eq!(code(&o), 0);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["orientation_fixed"], true);
    assert!(v["volume"].as_f64().unwrap() > 0.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn help_documents_commands_and_exit_codes() {
    let o = ballcover(&["--help"]);
    assert_eq!(code(&o), 0);
    let s = String::from_utf8_lossy(&o.stdout);
    for word in [
        "check",
        "demo",
        "Exit codes",
        "2  the file could not be read",
    ] {
        assert!(s.contains(word), "--help lacks {word:?}:\n{s}");
    }
    let o = ballcover(&["check", "--help"]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("--fix-orientation") && s.contains("--format") && s.contains("--json"));
}

#[test]
fn demo_runs_without_files() {
    let o = ballcover(&["demo", "--json"]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["check"]["valid"], true);
    assert_eq!(v["check"]["genus"], 1);
    assert_eq!(v["coverage"]["uncovered"], 0);
    assert!(v["approx"]["balls"].as_u64().unwrap() > 0);
}

#[test]
fn candidates_json_has_the_statistics() {
    let o = ballcover(&[
        "candidates",
        &data("organic/bunny_closed_453v.obj"),
        "--offset",
        "1%",
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("only JSON on stdout");
    for key in [
        "points",
        "voronoi_vertices",
        "inside_vertices",
        "poleless_points",
        "candidates",
        "lemma2_labels",
        "timings_ms",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["points"], 453);
    assert!(v["candidates"].as_u64().unwrap() > 100);
    let o = ballcover(&[
        "candidates",
        &data("organic/bunny_closed_453v.obj"),
        "--offset",
        "-1%",
    ]);
    assert_eq!(code(&o), 2, "a negative offset is a usage error");
    assert!(String::from_utf8_lossy(&o.stderr).contains("positive"));
    let o = ballcover(&[
        "candidates",
        &data("broken/halftunnel_open.off"),
        "--inside",
        "exact",
    ]);
    assert_eq!(code(&o), 1, "an invalid mesh");
    assert!(String::from_utf8_lossy(&o.stderr).contains("boundary_edge"));
}

#[test]
fn approx_writes_a_ball_file_that_verify_accepts() {
    let dir = std::env::temp_dir().join(format!("ballcover-approx-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("balls.json");
    let mesh = data("organic/bunny_closed_453v.obj");
    let o = ballcover(&[
        "approx",
        &mesh,
        "--offset",
        "2%",
        "-o",
        &out.to_string_lossy(),
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).expect("only JSON on stdout");
    for key in [
        "points",
        "candidates",
        "balls",
        "greedy_balls",
        "greedy_picks",
        "forced_before_greedy",
        "lower_bound",
        "overhead_bounds",
        "optimal",
        "timings_ms",
    ] {
        assert!(report.get(key).is_some(), "missing key {key}");
    }
    for key in ["lp", "thm3", "thm4"] {
        assert!(
            report["overhead_bounds"].get(key).is_some(),
            "missing overhead bound {key}"
        );
    }
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let balls = file["balls"].as_array().unwrap();
    assert_eq!(balls.len() as u64, report["balls"].as_u64().unwrap());
    assert!(balls[0]["center"].as_array().unwrap().len() == 3 && balls[0]["radius"].is_number());
    assert!(file.get("settings").is_some() && file.get("report").is_some());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        leftovers.len(),
        1,
        "no temporary file is left: {leftovers:?}"
    );

    let v = ballcover(&["verify", &mesh, &out.to_string_lossy()]);
    assert_eq!(code(&v), 0, "{}", String::from_utf8_lossy(&v.stdout));
    assert!(String::from_utf8_lossy(&v.stdout).contains("worst margin"));

    // Drop the ball that covers vertex 0 (or shrink all): verify must fail.
    let mut shrunk = file.clone();
    for b in shrunk["balls"].as_array_mut().unwrap() {
        let r = b["radius"].as_f64().unwrap();
        b["radius"] = serde_json::json!(r * 0.5);
    }
    let bad = dir.join("shrunk.json");
    std::fs::write(&bad, shrunk.to_string()).unwrap();
    let v = ballcover(&["verify", &mesh, &bad.to_string_lossy(), "--json"]);
    assert_eq!(code(&v), 1);
    let j: serde_json::Value = serde_json::from_slice(&v.stdout).unwrap();
    assert!(j["coverage"]["uncovered"].as_u64().unwrap() > 0);
    assert!(j["coverage"]["worst_margin"].as_f64().unwrap() > 0.0);

    // A centre moved far outside is caught even if everything stays covered.
    let mut moved = file.clone();
    moved["balls"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({"center": [1e3, 0.0, 0.0], "radius": 1.0}));
    std::fs::write(&bad, moved.to_string()).unwrap();
    let v = ballcover(&["verify", &mesh, &bad.to_string_lossy(), "--json"]);
    assert_eq!(code(&v), 1);
    let j: serde_json::Value = serde_json::from_slice(&v.stdout).unwrap();
    assert_eq!(j["centres_outside"], 1);

    // The input mesh is never overwritten.
    let copy = dir.join("mesh.obj");
    std::fs::copy(&mesh, &copy).unwrap();
    let o = ballcover(&[
        "approx",
        &copy.to_string_lossy(),
        "-o",
        &copy.to_string_lossy(),
    ]);
    assert_eq!(code(&o), 2);
    assert_eq!(std::fs::read(&copy).unwrap(), std::fs::read(&mesh).unwrap());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn table_prints_the_papers_columns() {
    let o = ballcover(&[
        "table",
        &data("organic/bunny_closed_453v.obj"),
        "--offsets",
        "0.1,1,3",
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for r in rows {
        for key in [
            "offset_percent",
            "greedy",
            "hybrid",
            "lp",
            "thm3",
            "thm4",
            "candidates",
            "optimal",
            "seconds",
        ] {
            assert!(r.get(key).is_some(), "missing key {key}");
        }
    }
    let counts: Vec<u64> = rows.iter().map(|r| r["hybrid"].as_u64().unwrap()).collect();
    assert!(
        counts[0] >= counts[1] && counts[1] >= counts[2],
        "larger offsets need no more balls: {counts:?}"
    );
    let text = ballcover(&[
        "table",
        &data("organic/bunny_closed_453v.obj"),
        "--offsets",
        "1",
    ]);
    let s = String::from_utf8_lossy(&text.stdout);
    for col in ["Offset %", "Greedy", "Hybrid", "LP", "Thm 3", "Thm 4"] {
        assert!(s.contains(col), "{s}");
    }
    let bad = ballcover(&[
        "table",
        &data("organic/bunny_closed_453v.obj"),
        "--offsets",
        "1,-2",
    ]);
    assert_eq!(code(&bad), 2);
}

#[test]
fn demo_reports_a_verified_cover() {
    let o = ballcover(&["demo"]);
    assert_eq!(code(&o), 0);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("4320 of 4320 vertices covered"), "{s}");
}

#[test]
fn check_reports_self_intersections_on_request() {
    let o = ballcover(&[
        "check",
        &data("organic/dragon_closed_50000v.obj"),
        "--self-intersections",
        "--json",
    ]);
    assert_eq!(
        code(&o),
        0,
        "self-intersections are a warning, not a defect"
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["self_intersecting_triangles"].as_u64().unwrap() > 0);
    let o = ballcover(&["check", &data("organic/bunny_closed_453v.obj"), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        v["self_intersecting_triangles"].is_null(),
        "not looked for by default"
    );
}

/// Regression: the command line read meshes without the cleaning that
/// `mesh::load` does, so CAD files whose corners carry round-off noise
/// were reported open.
#[test]
fn check_merges_cad_round_off_like_the_library() {
    for f in ["cad/angle_block_g1.stl", "cad/featuretype_g9.stl"] {
        let o = ballcover(&["check", &data(f), "--json"]);
        assert_eq!(code(&o), 0, "{f}: {}", String::from_utf8_lossy(&o.stdout));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(v["merged_vertices"].as_u64().unwrap() > 0, "{f}");
    }
}

/// Every mesh of the data folder gets the same verdict from the command
/// line as from the library test (`tests/verdicts.rs`).
#[test]
fn check_verdicts_over_the_data_folder() {
    for (inside, expect) in [("exact", (42, 12)), ("auto", (50, 4))] {
        let (mut valid, mut invalid) = (0, 0);
        for p in testdata::mesh_files() {
            let o = ballcover(&["check", &p.to_string_lossy(), "-q", "--inside", inside]);
            match code(&o) {
                0 => valid += 1,
                1 => invalid += 1,
                c => panic!(
                    "{}: exit {c}: {}",
                    p.display(),
                    String::from_utf8_lossy(&o.stderr)
                ),
            }
        }
        assert_eq!(
            (valid, invalid),
            expect,
            "--inside {inside}: accepted and refused files over the data folder"
        );
    }
}

#[test]
fn render_and_plot_write_pngs() {
    let dir = std::env::temp_dir().join(format!("ballcover-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = data("organic/bunny_closed_453v.obj");
    let pic = dir.join("bunny.png");
    let o = ballcover(&[
        "render",
        &mesh,
        "-o",
        &pic.to_string_lossy(),
        "--width",
        "320",
        "--height",
        "240",
        "--up",
        "y",
        "--offset",
        "3%",
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&pic).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let plot = dir.join("counts.png");
    let o = ballcover(&[
        "table",
        &mesh,
        "--offsets",
        "1,3",
        "--plot",
        &plot.to_string_lossy(),
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(&std::fs::read(&plot).unwrap()[1..4], b"PNG");
    // A ball file in another format is read back for drawing.
    let sph = dir.join("balls.sph");
    let o = ballcover(&[
        "approx",
        &mesh,
        "--offset",
        "3%",
        "-o",
        &sph.to_string_lossy(),
    ]);
    assert_eq!(code(&o), 0);
    let o = ballcover(&[
        "render",
        &mesh,
        &sph.to_string_lossy(),
        "-o",
        &pic.to_string_lossy(),
        "--width",
        "64",
        "--height",
        "48",
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn self_intersecting_mesh_gets_a_warning() {
    let o = ballcover(&[
        "approx",
        &data("robots/panda_visual/link2.obj"),
        "--offset",
        "1%",
    ]);
    assert_eq!(code(&o), 0);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("triangles cross other triangles"),
        "stderr: {err}"
    );
    // A clean mesh gets none.
    let o = ballcover(&["candidates", &data("organic/bunny_closed_3485v.off")]);
    assert_eq!(code(&o), 0);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("cross other triangles"));
}

/// The optimum of the vertex cover of `rel` at `offset`, found by the
/// independent solver of `tests/common` on the instance the library builds.
fn independent_optimum(rel: &str, offset: &str) -> usize {
    use ballcover::{mesh, Settings};
    let s = Settings {
        offset: offset.parse().unwrap(),
        ..Settings::default()
    };
    let v =
        mesh::ValidMesh::new(mesh::load(&testdata::mesh_path(rel), None, &s).unwrap(), &s).unwrap();
    let c = ballcover::candidates::candidates(&v, &s).unwrap();
    let (inst, _) = ballcover::pipeline::cover_instance(&v, &c, s.target).unwrap();
    common::optimum(&inst, 20).expect("components small enough to solve exhaustively")
}

/// The JSON report of a successful `approx --json`, after checking its
/// bounds against the optimum `opt` found independently: lower bound <= opt
/// <= balls, every overhead bound at least balls - opt, `optimal` only if
/// balls = opt.
fn covered_within_bounds(o: &Output, opt: usize) -> serde_json::Value {
    assert_eq!(code(o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let balls = r["balls"].as_u64().unwrap() as usize;
    let lower = r["lower_bound"].as_u64().unwrap() as usize;
    assert!(lower <= opt && opt <= balls, "optimum {opt}: {r}");
    for key in ["lp", "thm3", "thm4"] {
        if let Some(b) = r["overhead_bounds"][key].as_u64() {
            assert!(balls - b as usize <= opt, "{key}, optimum {opt}: {r}");
        }
    }
    assert_eq!(r["optimal"], balls == lower, "{r}");
    if r["optimal"] == true {
        assert_eq!(balls, opt, "{r}");
    }
    assert!(r["error"].is_null(), "{r}");
    r
}

#[test]
fn solver_options_select_the_engine_or_explain_why_not() {
    let rel = "organic/bunny_closed_453v.obj";
    let mesh = data(rel);
    let opt = independent_optimum(rel, "2%");
    let run = |extra: &[&str]| {
        let mut args = vec!["approx", mesh.as_str(), "--offset", "2%", "--json"];
        args.extend_from_slice(extra);
        ballcover(&args)
    };
    let r = covered_within_bounds(&run(&["--engine", "rust", "--time-limit", "30"]), opt);
    assert_eq!(r["status"], "Optimal", "{r}");

    let unknown = run(&["--engine", "fast"]);
    assert_eq!(code(&unknown), 2);
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("expected `rust` or `highs`"));

    let highs = run(&["--engine", "highs", "--highs-time-limit", "10"]);
    if cfg!(feature = "highs") {
        covered_within_bounds(&highs, opt);
    } else {
        assert_eq!(code(&highs), 2);
        assert!(String::from_utf8_lossy(&highs.stderr).contains("--features highs"));
    }

    // A zero budget is a status in the report, not an error: the cover is
    // still whole, nothing was solved exactly, and the status says why.
    let rel = "robots/panda_collision/link2.stl";
    let opt = independent_optimum(rel, "0.1%");
    let rushed = ballcover(&[
        "approx",
        &data(rel),
        "--offset",
        "0.1%",
        "--time-limit",
        "0",
        "--json",
    ]);
    let r = covered_within_bounds(&rushed, opt);
    assert_eq!(r["status"], "TimeLimit", "{r}");
    let text = ballcover(&[
        "approx",
        &data(rel),
        "--offset",
        "0.1%",
        "--time-limit",
        "0",
    ]);
    assert!(
        String::from_utf8_lossy(&text.stdout).contains("the time limit passed"),
        "{}",
        String::from_utf8_lossy(&text.stdout)
    );

    let negative = run(&["--time-limit=-1"]);
    assert_eq!(code(&negative), 2);
    assert!(String::from_utf8_lossy(&negative.stderr).contains("time_limit"));
}

/// Issue 14: `verify --cover surface` catches a vertex cover that leaves
/// triangles bare, reads the `.sph` that `approx` writes, and `candidates
/// --check-labels` says whether the check passed, on a refined mesh with
/// coplanar vertices (the bunny split at its midpoints).
#[test]
fn verify_surface_and_label_check_on_a_refined_mesh() {
    let dir = std::env::temp_dir().join(format!("ballcover-issue14-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let m = ballcover::refine::midpoint_split(
        &ballcover::mesh::read_path(
            std::path::Path::new(&data("organic/bunny_closed_453v.obj")),
            None,
            &ballcover::Settings::default().limits,
        )
        .unwrap(),
    );
    let mesh = dir.join("bunny_split.off");
    std::fs::write(&mesh, m.to_off()).unwrap();
    let mesh = mesh.to_string_lossy().into_owned();

    let o = ballcover(&["candidates", &mesh, "--check-labels"]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("label check passed"));
    let o = ballcover(&["candidates", &mesh, "--check-labels", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["label_check"]["passed"], true);
    assert_eq!(j["label_check"]["search_mismatches"], 0);

    // A vertex cover at a small offset: every vertex, not every triangle.
    let sph = dir.join("vertices.sph");
    let o = ballcover(&[
        "approx",
        &mesh,
        "--offset",
        "0.5%",
        "-o",
        &sph.to_string_lossy(),
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let v = ballcover(&["verify", &mesh, &sph.to_string_lossy(), "--json"]);
    assert_eq!(code(&v), 0, "{}", String::from_utf8_lossy(&v.stdout));
    let v = ballcover(&[
        "verify",
        &mesh,
        &sph.to_string_lossy(),
        "--cover",
        "surface",
        "--json",
    ]);
    assert_eq!(code(&v), 1);
    let j: serde_json::Value = serde_json::from_slice(&v.stdout).unwrap();
    assert!(j["verdict"]["uncovered_triangles"].as_u64().unwrap() > 0);
    assert_eq!(j["valid"], false);
    let t = ballcover(&[
        "verify",
        &mesh,
        &sph.to_string_lossy(),
        "--cover",
        "surface",
    ]);
    assert!(String::from_utf8_lossy(&t.stdout).contains("INVALID: "));

    // A surface cover passes both.
    let json = dir.join("surface.json");
    let o = ballcover(&[
        "approx",
        &mesh,
        "--offset",
        "2%",
        "--cover",
        "surface",
        "-o",
        &json.to_string_lossy(),
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let v = ballcover(&[
        "verify",
        &mesh,
        &json.to_string_lossy(),
        "--cover",
        "surface",
    ]);
    assert_eq!(code(&v), 0, "{}", String::from_utf8_lossy(&v.stdout));
    std::fs::remove_dir_all(&dir).ok();
}

/// One definition of covered (`Ball::contains`) for the report, `verify`
/// and the pipeline's own check: at an offset of 1e-20 the report said 96.71%
/// of the vertices were covered while `verify` said all (issue 16, item 8),
/// because a pole ball's radius, a square root, can square to just below a
/// generator's squared distance.
#[test]
fn report_and_verify_agree_on_coverage_at_a_tiny_offset() {
    let dir = std::env::temp_dir().join(format!("ballcover-tiny-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("balls.json");
    let mesh = data("robots/panda_collision/link1.stl");
    let o = ballcover(&[
        "approx",
        &mesh,
        "--offset",
        "1e-20",
        "-o",
        &out.to_string_lossy(),
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["quality"]["vertex_coverage"], 1.0);
    let v = ballcover(&["verify", &mesh, &out.to_string_lossy(), "--json"]);
    assert_eq!(code(&v), 0);
    let j: serde_json::Value = serde_json::from_slice(&v.stdout).unwrap();
    assert_eq!(j["coverage"]["uncovered"], 0);
    assert_eq!(j["quality"]["vertex_coverage"], 1.0);
    std::fs::remove_dir_all(&dir).ok();
}
