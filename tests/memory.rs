//! The up-front memory estimate (issue 19, "Never killed by the kernel"):
//! its nonzeros against the incidence actually built on shared meshes, and
//! a job above `--memory-limit` refused with the estimate, the limit and an
//! offset that does fit.

use std::process::{Command, Output};

use ballcover::mesh::{self, ValidMesh};
use ballcover::pipeline::{self, PipelineError};
use ballcover::settings::MemoryLimit;
use ballcover::{testdata, Settings};

fn ballcover(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args(args)
        .output()
        .expect("runs the binary")
}

fn load(rel: &str, s: &Settings) -> ValidMesh {
    let m = mesh::load(&testdata::mesh_path(rel), None, s).unwrap();
    ValidMesh::new(m, s).unwrap()
}

#[test]
fn the_estimated_nonzeros_are_close_to_the_incidence_built() {
    let mut compared = 0;
    for rel in [
        "organic/bunny_closed_3485v.off",
        "genus/fertility_g4.off",
        "organic/spot_2930v.obj",
    ] {
        for offset in ["1%", "3%"] {
            let s = Settings {
                offset: offset.parse().unwrap(),
                quality: None,
                ..Settings::default()
            };
            let a = pipeline::approx(&load(rel, &s), &s).unwrap();
            let m = a.report.memory.as_ref().expect("one set cover: estimated");
            let actual = a.report.nonzeros as f64;
            assert!(actual > 0.0);
            let ratio = m.nonzeros / actual;
            assert!(
                (0.9..=1.1).contains(&ratio),
                "{rel} at {offset}: estimated {} nonzeros, built {actual}",
                m.nonzeros
            );
            assert!(m.peak_bytes >= m.resident_bytes);
            assert!(m.limit_bytes.is_some(), "this machine has /proc/meminfo");
            compared += 1;
        }
    }
    assert_eq!(compared, 6);
}

#[test]
fn a_tiny_limit_refuses_a_real_mesh_and_says_what_fits() {
    let s = Settings {
        offset: "3%".parse().unwrap(),
        quality: None,
        ..Settings::default()
    };
    let mesh = load("organic/bunny_closed_3485v.off", &s);
    let tiny = Settings {
        limits: ballcover::settings::Limits {
            memory_limit: MemoryLimit::Bytes(1 << 20),
            ..s.limits.clone()
        },
        ..s.clone()
    };
    match pipeline::approx(&mesh, &tiny) {
        Err(e @ PipelineError::MemoryLimit { .. }) => {
            let t = e.to_string();
            assert!(t.contains("memory limit of 1 MiB"), "{t}");
            assert!(t.contains("estimated"), "{t}");
            assert!(t.contains("What would fit"), "{t}");
        }
        other => panic!("not refused: {:?}", other.map(|a| a.report.balls)),
    }
    // Off: no limit.
    let off = Settings {
        limits: ballcover::settings::Limits {
            memory_limit: MemoryLimit::Off,
            ..s.limits.clone()
        },
        ..s
    };
    let a = pipeline::approx(&mesh, &off).unwrap();
    assert_eq!(a.report.memory.as_ref().unwrap().limit_bytes, None);
}

#[test]
fn the_cli_refuses_above_the_limit_and_the_offset_it_names_fits() {
    let bunny = testdata::mesh_path("organic/bunny_closed_34834v.obj");
    let bunny = bunny.to_str().unwrap();
    // Unlimited, to know the estimate at 3%.
    let o = ballcover(&[
        "approx",
        bunny,
        "--offset",
        "3%",
        "--memory-limit",
        "off",
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let peak = r["memory"]["peak_bytes"].as_f64().unwrap();
    let resident = r["memory"]["resident_bytes"].as_f64().unwrap();
    assert!(peak > resident);
    // A limit half-way between what is held and the estimate.
    let limit = format!("{}", ((resident + peak) / 2.0) as u64);
    let o = ballcover(&["approx", bunny, "--offset", "3%", "--memory-limit", &limit]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("refused before the set cover"), "{err}");
    assert!(err.contains("--memory-limit"), "{err}");
    let at = err
        .find("an offset of at most ")
        .expect("an offset that fits")
        + 21;
    let fit: f64 = err[at..].split('%').next().unwrap().parse().unwrap();
    assert!(fit > 0.0 && fit < 3.0, "{fit}");
    // A little below it, the same limit lets the job run.
    let offset = format!("{}%", fit * 0.9);
    let o = ballcover(&[
        "approx",
        bunny,
        "--offset",
        &offset,
        "--memory-limit",
        &limit,
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Bad sizes are refused as usage errors.
    let o = ballcover(&["approx", bunny, "--memory-limit", "8X"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn batch_reports_each_refused_mesh_and_goes_on() {
    let dir = std::env::temp_dir().join(format!("ballcover-memory-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("out");
    let meshes = [
        testdata::mesh_path("robots/ur5e_collision/wrist3.obj"),
        testdata::mesh_path("cad/joint_g2.obj"),
    ];
    let o = ballcover(&[
        "batch",
        "-q",
        meshes[0].to_str().unwrap(),
        meshes[1].to_str().unwrap(),
        "--memory-limit",
        "1M",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let text = std::fs::read_to_string(out.join("summary.jsonl")).unwrap();
    let rows: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert_eq!(r["status"], "failed");
        assert_eq!(r["error_kind"], "pipeline");
        assert!(r["error"]
            .as_str()
            .unwrap()
            .contains("memory limit of 1 MiB"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
