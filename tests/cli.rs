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
    for word in ["check", "demo", "Exit codes", "2  a file could not be read"] {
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
    assert!(v["approx"]["ball_count"].as_u64().unwrap() > 0);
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
        "ball_count",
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
    assert_eq!(balls.len() as u64, report["ball_count"].as_u64().unwrap());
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
        "0.1%,1%,3%",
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
        "1%",
    ]);
    let s = String::from_utf8_lossy(&text.stdout);
    for col in ["Offset", "Greedy", "Hybrid", "LP", "Thm 3", "Thm 4"] {
        assert!(s.contains(col), "{s}");
    }
    let bad = ballcover(&[
        "table",
        &data("organic/bunny_closed_453v.obj"),
        "--offsets",
        "1%,-2%",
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
        "1%,3%",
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
    let link = data("robots/panda_visual/link2.obj");
    // By default a closed shell that crosses itself takes the winding
    // number, and stderr says why.
    let o = ballcover(&["approx", &link, "--offset", "1%"]);
    assert_eq!(code(&o), 0);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("triangles cross other triangles") && err.contains("winding number"),
        "stderr: {err}"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("the generalized winding number"));
    // The exact path on request: warned that labels can be wrong there.
    let o = ballcover(&["approx", &link, "--offset", "1%", "--inside", "exact"]);
    assert_eq!(code(&o), 0);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("triangles cross other triangles") && err.contains("ill-defined"),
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
    let balls = r["ball_count"].as_u64().unwrap() as usize;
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
    assert!(String::from_utf8_lossy(&negative.stderr).contains("must be a positive number"));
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

// ------------------------------------------------------------- issue 16

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ballcover-i16-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs ballcover in `dir`, with `stdin` as standard input.
fn ballcover_in(dir: &std::path::Path, args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run ballcover");
    child.stdin.take().unwrap().write_all(stdin).unwrap();
    child.wait_with_output().unwrap()
}

fn out(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}{}", out(o), err(o)))
}

const SMALL: &str = "organic/bunny_closed_453v.obj";

/// The longest bounding-box edge of a shared mesh, as `check` reports it.
fn longest_edge(rel: &str) -> f64 {
    json(&ballcover(&["check", &data(rel), "--json"]))["bbox_longest_edge"]
        .as_f64()
        .unwrap()
}

/// Item 1: `table --offsets` takes the syntax of `approx --offset` (`1%` is
/// a percentage, `0.02` mesh units), and the default rows are the paper's
/// percentages.
#[test]
fn issue16_1_one_offset_syntax_in_table_and_approx() {
    let mesh = data(SMALL);
    let longest = longest_edge(SMALL);
    let t = ballcover(&["table", &mesh, "--offsets", "1%,0.02", "--json"]);
    assert_eq!(code(&t), 0, "{}", err(&t));
    let rows = json(&t);
    assert_eq!(rows[0]["offset_percent"], 1.0);
    let pct = rows[1]["offset_percent"].as_f64().unwrap();
    assert!(
        (pct - 2.0 / longest).abs() < 1e-12,
        "0.02 is mesh units: {pct}"
    );
    let a = json(&ballcover(&["approx", &mesh, "--offset", "0.02", "--json"]));
    assert_eq!(a["offset_percent"].as_f64().unwrap(), pct);
    assert_eq!(a["ball_count"], rows[1]["hybrid"]);
    // The default rows are the paper's percentages, printed as such.
    let d = ballcover(&["table", &mesh, "--json"]);
    let got: Vec<f64> = json(&d)
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["offset_percent"].as_f64().unwrap())
        .collect();
    assert_eq!(got, [1e-5, 1e-4, 1e-3, 0.01, 0.1, 1.0, 2.0, 3.0]);
    let text = out(&ballcover(&["table", &mesh, "--offsets", "0.00001%,3%"]));
    assert!(text.contains(" 0.00001%") && text.contains(" 3%"), "{text}");
    // The error for a zero offset suggests only forms that table accepts.
    let z = ballcover(&["table", &mesh, "--offsets", "0"]);
    assert_eq!(code(&z), 2);
    assert!(
        err(&z).contains("`1%`") && err(&z).contains("`0.002`"),
        "{}",
        err(&z)
    );
    assert_eq!(code(&ballcover(&["table", &mesh, "--offsets", "0.002"])), 0);
}

/// Item 2: `-o -` writes the balls to standard output (JSON by default,
/// `--to` otherwise) and the report to standard error; a mesh from standard
/// input can go with it.
#[test]
fn issue16_2_dash_o_writes_balls_to_stdout() {
    let d = scratch("stdout");
    let mesh = data(SMALL);
    let o = ballcover_in(&d, &["approx", &mesh, "--offset", "3%", "-o", "-"], b"");
    assert_eq!(code(&o), 0, "{}", err(&o));
    let v = json(&o);
    let n = v["balls"].as_array().unwrap().len();
    assert!(n > 0);
    assert!(err(&o).contains("balls |B_f|") && err(&o).contains("standard output"));
    let csv = ballcover_in(
        &d,
        &["approx", &mesh, "--offset", "3%", "-o", "-", "--to", "csv"],
        b"",
    );
    assert_eq!(code(&csv), 0, "{}", err(&csv));
    assert!(out(&csv).starts_with("x,y,z,r\n"));
    assert_eq!(out(&csv).lines().count(), n + 1);
    // The mesh from standard input, the balls to standard output, the
    // JSON report on standard error.
    let bytes = std::fs::read(&mesh).unwrap();
    let both = ballcover_in(
        &d,
        &[
            "approx", "-", "--format", "obj", "--offset", "3%", "-o", "-", "--json",
        ],
        &bytes,
    );
    assert_eq!(code(&both), 0, "{}", err(&both));
    assert_eq!(json(&both)["balls"].as_array().unwrap().len(), n);
    let report: serde_json::Value = serde_json::from_str(&err(&both)).unwrap();
    assert_eq!(report["ball_count"].as_u64().unwrap() as usize, n);
    // A picture to standard output, the text to standard error.
    let png = ballcover_in(
        &d,
        &[
            "render", &mesh, "-o", "-", "--offset", "3%", "--width", "16", "--height", "12",
        ],
        b"",
    );
    assert_eq!(code(&png), 0, "{}", err(&png));
    assert_eq!(&png.stdout[1..4], b"PNG");
    assert!(
        err(&png).contains("drawn to standard output"),
        "{}",
        err(&png)
    );
    assert!(
        std::fs::read_dir(&d).unwrap().next().is_none(),
        "no file named `-` is written"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Item 3: output paths are checked before any work (an invalid mesh would
/// exit 1 if it were read first), and every cause is printed once.
#[test]
fn issue16_3_output_paths_checked_before_work_and_errors_said_once() {
    let d = scratch("early");
    let invalid = data("broken/halftunnel_open.off");
    let folder = d.to_string_lossy().into_owned();
    for args in [
        vec!["approx", &invalid, "-o", "/nonexistent/d.json"],
        vec!["approx", &invalid, "-o", &folder],
        vec![
            "approx",
            &invalid,
            "-o",
            "/nonexistent/d.sph",
            "--count",
            "5",
        ],
        vec!["table", &invalid, "--plot", "/nonexistent/p.png"],
        vec!["render", &invalid, "-o", "/nonexistent/p.png"],
        vec!["demo", "-o", "/nonexistent/p.png"],
    ] {
        let o = ballcover(&args);
        assert_eq!(code(&o), 2, "{args:?}: {}", err(&o));
        let e = err(&o);
        assert!(
            e.contains("does not exist") || e.contains("is a folder"),
            "{args:?}: {e}"
        );
    }
    // One cause, said once.
    let o = ballcover(&["verify", &data(SMALL), "/nonexistent/b.json"]);
    assert_eq!(code(&o), 2);
    assert_eq!(err(&o).matches("os error 2").count(), 1, "{}", err(&o));
    std::fs::remove_dir_all(&d).ok();
}

/// Item 4: every format `approx` writes that holds balls is read back by
/// `verify` and `render`.
#[test]
fn issue16_4_every_ball_format_reads_back_in_verify_and_render() {
    let d = scratch("formats");
    let mesh = data(SMALL);
    let mut counts = Vec::new();
    for ext in ["json", "sph", "txt", "csv", "yaml", "urdf"] {
        let f = d.join(format!("b.{ext}"));
        let f = f.to_string_lossy();
        let a = ballcover(&["approx", &mesh, "--offset", "3%", "-o", &f, "--json"]);
        assert_eq!(code(&a), 0, "{ext}: {}", err(&a));
        let v = ballcover(&["verify", &mesh, &f, "--json"]);
        assert_eq!(code(&v), 0, "{ext}: {}{}", out(&v), err(&v));
        let j = json(&v);
        assert_eq!(j["ball_count"], json(&a)["ball_count"], "{ext}");
        assert_eq!(j["ball_file"]["format"], ext);
        counts.push(j["ball_count"].as_u64().unwrap());
        let pic = d.join(format!("{ext}.png"));
        let r = ballcover(&[
            "render",
            &mesh,
            &f,
            "-o",
            &pic.to_string_lossy(),
            "--width",
            "32",
            "--height",
            "24",
        ]);
        assert_eq!(code(&r), 0, "{ext}: {}", err(&r));
        assert!(
            out(&r).starts_with(&format!("{} balls drawn", counts[0])),
            "{}",
            out(&r)
        );
    }
    assert!(counts.iter().all(|&c| c == counts[0]), "{counts:?}");
    std::fs::remove_dir_all(&d).ok();
}

/// Item 5: `table --cover`, `render --count/--engine/--json`, and `demo -o`
/// (with the old `--picture` still accepted).
#[test]
fn issue16_5_sibling_commands_share_options() {
    let d = scratch("siblings");
    let mesh = data(SMALL);
    let rows = |cover: &str| {
        let o = ballcover(&[
            "table",
            &mesh,
            "--offsets",
            "2%",
            "--cover",
            cover,
            "--json",
        ]);
        assert_eq!(code(&o), 0, "{}", err(&o));
        json(&o)[0].clone()
    };
    let (v, s) = (rows("vertices"), rows("surface"));
    assert!(
        s["candidates"].as_u64() > v["candidates"].as_u64(),
        "surface rows add balls for bare triangles: {v} {s}"
    );
    let pic = d.join("r.png");
    let pic = pic.to_string_lossy();
    let r = ballcover(&[
        "render", &mesh, "-o", &pic, "--count", "20", "--engine", "rust", "--width", "32",
        "--height", "24", "--json",
    ]);
    assert_eq!(code(&r), 0, "{}", err(&r));
    let j = json(&r);
    assert!(j["ball_count"].as_u64().unwrap() <= 20, "{j}");
    assert_eq!(j["report"]["ball_count"], j["ball_count"]);
    assert_eq!(j["count_search"]["target"], 20);
    for flag in ["-o", "--output", "--picture"] {
        let p = d.join(format!("demo{flag}.png"));
        let o = ballcover(&["demo", flag, &p.to_string_lossy()]);
        assert_eq!(code(&o), 0, "{flag}: {}", err(&o));
        assert_eq!(&std::fs::read(&p).unwrap()[1..4], b"PNG", "{flag}");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Item 6: negative numbers get "must be positive", not clap's "unexpected
/// argument".
#[test]
fn issue16_6_negative_numbers_must_be_positive() {
    let mesh = data(SMALL);
    for args in [
        vec!["approx", &mesh, "--count", "-3"],
        vec!["approx", &mesh, "--count", "0"],
        vec!["approx", &mesh, "--time-limit", "-1"],
        vec!["table", &mesh, "--time-limit", "-1"],
        vec!["table", &mesh, "--offsets", "-1"],
        vec!["table", &mesh, "--offsets", "1%,-2%"],
        vec!["approx", &mesh, "--highs-time-limit", "-1"],
        vec!["render", &mesh, "-o", "x.png", "--count", "-3"],
    ] {
        let o = ballcover(&args);
        assert_eq!(code(&o), 2, "{args:?}");
        let e = err(&o);
        assert!(e.contains("must be a positive"), "{args:?}: {e}");
        assert!(!e.contains("unexpected argument"), "{args:?}: {e}");
    }
}

/// Item 7: offsets above 100% get a warning; offsets print without float
/// noise and without hundreds of digits.
#[test]
fn issue16_7_large_offsets_warn_and_numbers_print_short() {
    let mesh = data(SMALL);
    let big = ballcover(&["approx", &mesh, "--offset", "200%"]);
    assert_eq!(code(&big), 0);
    assert!(err(&big).contains("above 100%"), "{}", err(&big));
    let t = ballcover(&["table", &mesh, "--offsets", "1%,1000000%"]);
    assert_eq!(err(&t).matches("above 100%").count(), 1, "{}", err(&t));
    let fine = ballcover(&["approx", &mesh, "--offset", "100%"]);
    assert!(!err(&fine).contains("above 100%"), "{}", err(&fine));
    // A tiny offset prints in exponent form, and a length in mesh units
    // as a percentage with at most 10 significant digits.
    let tiny = out(&ballcover(&["approx", &mesh, "--offset", "1e-300"]));
    let line = tiny.lines().find(|l| l.starts_with("offset")).unwrap();
    assert!(line.contains("1e-300") && line.len() < 100, "{line}");
    let units = out(&ballcover(&["approx", &mesh, "--offset", "0.03"]));
    let line = units.lines().find(|l| l.starts_with("offset")).unwrap();
    for tok in line.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-')) {
        let digits = tok.chars().filter(|c| c.is_ascii_digit()).count();
        assert!(digits <= 11, "float noise in `{line}`");
    }
    assert!(line.contains("0.03 ("), "{line}");
}

/// Item 9: `--cover surface` says so once; `table` says where the plot
/// went and flags rows cut short by the node or the time limit.
#[test]
fn issue16_9_surface_said_once_and_table_flags_limits() {
    let d = scratch("table-notes");
    let mesh = data(SMALL);
    let a = ballcover(&["approx", &mesh, "--cover", "surface", "--count", "100"]);
    assert_eq!(code(&a), 0, "{}", err(&a));
    assert_eq!(out(&a).matches("cover target").count(), 1, "{}", out(&a));
    let plot = d.join("c.png");
    let plot = plot.to_string_lossy();
    let t = ballcover(&[
        "table",
        &mesh,
        "--cover",
        "surface",
        "--offsets",
        "1%,3%",
        "--plot",
        &plot,
    ]);
    assert_eq!(code(&t), 0, "{}", err(&t));
    assert_eq!(out(&t).matches("cover target").count(), 1, "{}", out(&t));
    assert!(
        out(&t).contains(&format!("plot written to    {plot}")),
        "{}",
        out(&t)
    );
    // The 3485-vertex bunny at 1% hits the node limit of the rust engine.
    let n = ballcover(&[
        "table",
        &data("organic/bunny_closed_3485v.off"),
        "--offsets",
        "0.1%,1%",
    ]);
    let s = out(&n);
    let row = s
        .lines()
        .find(|l| l.trim_start().starts_with("1%"))
        .unwrap();
    assert!(row.trim_end().ends_with("node"), "{s}");
    assert!(s.contains("limit `node`: the node limit cut"), "{s}");
    let row = s
        .lines()
        .find(|l| l.trim_start().starts_with("0.1%"))
        .unwrap();
    assert!(!row.contains("node"), "{s}");
    let rel = "robots/panda_collision/link2.stl";
    let rushed = out(&ballcover(&[
        "table",
        &data(rel),
        "--offsets",
        "0.1%",
        "--time-limit",
        "0",
    ]));
    assert!(rushed.contains("limit `time`"), "{rushed}");
    std::fs::remove_dir_all(&d).ok();
}

/// Item 10: the count is `ball_count` (in a ball file `balls` is the
/// list), and files with the old `report.balls` are still read.
#[test]
fn issue16_10_ball_count_key_and_old_files_still_read() {
    let d = scratch("ball-count");
    let mesh = data(SMALL);
    let f = d.join("b.json");
    let a = ballcover(&[
        "approx",
        &mesh,
        "--offset",
        "3%",
        "-o",
        &f.to_string_lossy(),
        "--json",
    ]);
    let r = json(&a);
    assert!(
        r.get("balls").is_none() && r["ball_count"].as_u64().unwrap() > 0,
        "{r}"
    );
    let mut file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    assert_eq!(file["report"]["ball_count"], r["ball_count"]);
    let v = json(&ballcover(&[
        "verify",
        &mesh,
        &f.to_string_lossy(),
        "--json",
    ]));
    assert_eq!(v["ball_count"], r["ball_count"]);
    assert_eq!(v["verdict"]["ball_count"], r["ball_count"]);
    // An old file: the report's count under `balls`; a wrong one is named.
    let report = file["report"].as_object_mut().unwrap();
    report.remove("ball_count");
    report.insert("balls".into(), 999.into());
    let old = d.join("old.json");
    std::fs::write(&old, file.to_string()).unwrap();
    let v = ballcover(&["verify", &mesh, &old.to_string_lossy()]);
    assert_eq!(code(&v), 0, "{}", err(&v));
    assert!(err(&v).contains("says 999 balls"), "{}", err(&v));
    std::fs::remove_dir_all(&d).ok();
}

/// Item 11: the ball JSON names its source mesh with a content hash and
/// the ballcover version; `verify` says when the mesh differs.
#[test]
fn issue16_11_ball_json_records_source_and_version() {
    let d = scratch("provenance");
    let mesh = data(SMALL);
    let f = d.join("b.json");
    let f = f.to_string_lossy();
    assert_eq!(
        code(&ballcover(&["approx", &mesh, "--offset", "3%", "-o", &f])),
        0
    );
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&*f).unwrap()).unwrap();
    let bytes = std::fs::read(&mesh).unwrap();
    assert_eq!(file["ballcover_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(file["source"]["path"], mesh.as_str());
    assert_eq!(file["source"]["bytes"], bytes.len());
    assert_eq!(
        file["source"]["fnv1a64"],
        format!("{:016x}", ballcover::export::fnv1a64(&bytes))
    );
    assert!(file["settings"]["offset"].is_object() && file["report"].is_object());
    let same = ballcover(&["verify", &mesh, &f]);
    assert!(
        out(&same).contains("same content as this mesh"),
        "{}",
        out(&same)
    );
    assert!(!err(&same).contains("differs"));
    // The same mesh with a comment added: another file, so another hash.
    let copy = d.join("m.obj");
    let mut changed = bytes.clone();
    changed.extend_from_slice(b"# edited\n");
    std::fs::write(&copy, changed).unwrap();
    let other = ballcover(&["verify", &copy.to_string_lossy(), &f]);
    assert_eq!(code(&other), 0);
    assert!(
        err(&other).contains("differs from this mesh"),
        "{}",
        err(&other)
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Item 12: each command's help ends with its own exit codes; the
/// top-level help names verify's exit 1; `render --width` is the width.
#[test]
fn issue16_12_each_help_ends_with_its_own_exit_codes() {
    let mut endings = std::collections::BTreeSet::new();
    for (cmd, codes) in [
        ("check", &[0, 1, 2][..]),
        ("candidates", &[0, 1, 2]),
        ("approx", &[0, 1, 2, 3]),
        ("table", &[0, 1, 2, 3]),
        ("verify", &[0, 1, 2]),
        ("render", &[0, 1, 2, 3]),
        ("demo", &[0, 1, 2, 3]),
    ] {
        let h = out(&ballcover(&[cmd, "--help"]));
        let tail = &h[h
            .rfind("Exit codes:")
            .unwrap_or_else(|| panic!("{cmd}: {h}"))..];
        for c in 0..4 {
            let has = tail.lines().any(|l| l.starts_with(&format!("  {c}  ")));
            assert_eq!(has, codes.contains(&c), "{cmd} exit {c}:\n{tail}");
        }
        endings.insert(tail.to_string());
    }
    assert_eq!(endings.len(), 7, "each command has its own text");
    let top = out(&ballcover(&["--help"]));
    assert!(
        top.contains("for `verify`,\n     also: a vertex or triangle is uncovered"),
        "{top}"
    );
    let r = out(&ballcover(&["render", "--help"]));
    assert!(
        r.contains("Image width in pixels") && !r.contains("width and height"),
        "{r}"
    );
}

/// Item 13: without HiGHS the notice says "node limit", the hint names the
/// checkout install, and `--highs-time-limit` is refused.
#[test]
fn issue16_13_builds_without_highs_say_so() {
    let mesh = data("organic/bunny_closed_3485v.off");
    let a = out(&ballcover(&["approx", &mesh, "--offset", "1%"]));
    assert!(a.contains("the node limit cut a component short"), "{a}");
    assert!(!a.contains("HiGHS"), "{a}");
    if cfg!(feature = "highs") {
        return;
    }
    for args in [
        vec!["approx", mesh.as_str(), "--engine", "highs"],
        vec!["approx", mesh.as_str(), "--highs-time-limit", "3"],
        vec!["table", mesh.as_str(), "--highs-time-limit", "3"],
    ] {
        let o = ballcover(&args);
        assert_eq!(code(&o), 2, "{args:?}");
        assert!(
            err(&o).contains("cargo install --path . --features highs"),
            "{args:?}: {}",
            err(&o)
        );
    }
}

/// Item 14: pictures are PNG only (refused before any work), and `--up
/// auto`, the default, stands the y-up dragon and the z-up bunny upright.
#[test]
fn issue16_14_render_is_png_only_and_picks_the_up_axis() {
    let d = scratch("render");
    let jpg = d.join("pic.jpg");
    let o = ballcover(&[
        "render",
        &data("broken/halftunnel_open.off"),
        "-o",
        &jpg.to_string_lossy(),
    ]);
    assert_eq!(code(&o), 2);
    assert!(err(&o).contains("PNG only"), "{}", err(&o));
    assert!(!jpg.exists());
    let o = ballcover(&["table", &data(SMALL), "--plot", &jpg.to_string_lossy()]);
    assert_eq!(code(&o), 2);
    assert!(err(&o).contains("PNG only"), "{}", err(&o));
    // One ball is enough to test the view.
    let ball = d.join("one.txt");
    std::fs::write(&ball, "0 0 0 0.001\n").unwrap();
    for (rel, up) in [
        ("organic/dragon_closed_50000v.obj", "y"),
        ("organic/bunny_closed_34834v.obj", "z"),
        ("organic/bunny_closed_3485v.off", "y"),
        ("organic/decimated_knight_502v.off", "y"),
    ] {
        let pic = d.join("up.png");
        let o = ballcover(&[
            "render",
            &data(rel),
            &ball.to_string_lossy(),
            "-o",
            &pic.to_string_lossy(),
            "--width",
            "16",
            "--height",
            "12",
            "--json",
        ]);
        assert_eq!(code(&o), 0, "{rel}: {}", err(&o));
        assert_eq!(json(&o)["up"], up, "{rel}");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Item 15: an empty file is "no faces", without a location, and not a
/// manifold.
#[test]
fn issue16_15_empty_file_has_no_faces() {
    let d = scratch("empty");
    let f = d.join("empty.obj");
    std::fs::write(&f, "").unwrap();
    let f = f.to_string_lossy();
    let c = ballcover(&["check", &f]);
    assert_eq!(code(&c), 1);
    let s = out(&c);
    assert!(
        s.contains("manifold no") && !s.contains("manifold yes"),
        "{s}"
    );
    assert!(s.contains("no faces") && !s.contains("whole mesh"), "{s}");
    assert_eq!(
        json(&ballcover(&["check", &f, "--json"]))["manifold"],
        false
    );
    let a = ballcover(&["approx", &f]);
    assert_eq!(code(&a), 1);
    assert!(
        err(&a).contains("no faces") && !err(&a).contains("whole mesh"),
        "{}",
        err(&a)
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Item 16: a folder given as the mesh is named a folder.
#[test]
fn issue16_16_a_folder_is_called_a_folder() {
    let d = scratch("folder");
    for args in [
        vec!["approx", "."],
        vec!["check", "."],
        vec!["verify", ".", "b.json"],
    ] {
        let o = ballcover_in(&d, &args, b"");
        assert_eq!(code(&o), 2, "{args:?}");
        assert!(err(&o).contains("is a folder"), "{args:?}: {}", err(&o));
        assert!(!err(&o).contains("extension"), "{}", err(&o));
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Item 17: `table` measures the quality of its balls only with
/// `--metrics`.
#[test]
fn issue16_17_table_computes_metrics_only_on_request() {
    let mesh = data(SMALL);
    let plain = json(&ballcover(&["table", &mesh, "--offsets", "1%", "--json"]));
    assert!(plain[0].get("quality").is_none(), "{plain}");
    let text = out(&ballcover(&["table", &mesh, "--offsets", "1%"]));
    assert!(!text.contains("surface %"), "{text}");
    let with = json(&ballcover(&[
        "table",
        &mesh,
        "--offsets",
        "1%",
        "--metrics",
        "--json",
    ]));
    assert_eq!(with[0]["quality"]["vertex_coverage"], 1.0, "{with}");
    let text = out(&ballcover(&[
        "table",
        &mesh,
        "--offsets",
        "1%",
        "--metrics",
    ]));
    assert!(text.contains("surface %"), "{text}");
}

/// The README's command list names exactly the options of each command's
/// `--help` (the input options `--format`, `--fix-orientation`, `--inside`
/// and `--scale`, which every command that reads a mesh takes, are listed
/// once, for `check`).
#[test]
fn readme_command_list_matches_help() {
    use std::collections::{BTreeMap, BTreeSet};
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = readme.find("## Commands").unwrap();
    let block = &readme[start..];
    let block = &block[block.find("```").unwrap() + 3..];
    let block = &block[..block.find("```").unwrap()];
    let mut listed: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut cmd = String::new();
    for line in block.lines() {
        if let Some(rest) = line.trim_start().strip_prefix("ballcover ") {
            cmd = rest.split_whitespace().next().unwrap().to_string();
        }
        let opts = line
            .split(|c: char| c.is_whitespace() || "[]|".contains(c))
            .filter(|w| w.starts_with("--") || (w.len() == 2 && w.starts_with('-')))
            .map(str::to_string);
        listed.entry(cmd.clone()).or_default().extend(opts);
    }
    assert!(listed.len() >= 7, "{listed:?}");
    for (cmd, opts) in &listed {
        if cmd.starts_with("--") {
            continue;
        }
        let h = out(&ballcover(&[cmd, "--help"]));
        // Each option line of the help: its long name, and its short one.
        let mut short = BTreeMap::new();
        let mut help = BTreeSet::new();
        // Option lines start near the margin; wrapped text is indented far.
        let option_lines = h
            .lines()
            .filter(|l| l.len() - l.trim_start().len() <= 6)
            .map(str::trim_start)
            .filter(|l| l.starts_with('-'));
        for l in option_lines {
            let words: Vec<&str> = l
                .split(|c: char| c.is_whitespace() || c == ',')
                .filter(|w| !w.is_empty())
                .take_while(|w| w.starts_with('-'))
                .collect();
            let long = words
                .iter()
                .find(|w| w.starts_with("--"))
                .unwrap()
                .to_string();
            if let Some(s) = words.iter().find(|w| !w.starts_with("--")) {
                short.insert(s.to_string(), long.clone());
            }
            help.insert(long);
        }
        for common in ["--help", "--quiet"] {
            help.remove(common);
        }
        if cmd != "check" {
            for input in ["--format", "--fix-orientation", "--inside", "--scale"] {
                help.remove(input);
            }
        }
        let opts: BTreeSet<String> = opts
            .iter()
            .map(|o| short.get(o).cloned().unwrap_or_else(|| o.clone()))
            .collect();
        assert_eq!(opts, help, "README vs `ballcover {cmd} --help`");
    }
}
