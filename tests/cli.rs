//! The command line: exit codes, JSON keys, standard input, help.

use ballcover::testdata;
use std::io::Write;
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
    let o = ballcover(&["check", &data("broken/halftunnel_open.off"), "--json"]);
    assert_eq!(code(&o), 1);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let d = &v["defects"][0];
    assert_eq!(d["kind"], "boundary_edge");
    assert_eq!(d["count"], 96);
    assert!(d.get("first").is_some());
    let text = ballcover(&["check", &data("multibody/duck_vhacd_5hulls.obj")]);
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
    let o = ballcover(&["check", &p, "--json"]);
    assert_eq!(code(&o), 1);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["defects"][0]["kind"], "inward_orientation");
    let o = ballcover(&["check", &p, "--fix-orientation", "--json"]);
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
    assert_eq!(v["valid"], true);
    assert_eq!(v["genus"], 1);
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
    let o = ballcover(&["candidates", &data("broken/halftunnel_open.off")]);
    assert_eq!(code(&o), 1, "an invalid mesh");
    assert!(String::from_utf8_lossy(&o.stderr).contains("boundary_edge"));
}
