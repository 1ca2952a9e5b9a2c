//! Bad input from the command line: every broken mesh of the data folder,
//! generated garbage, and invalid settings get a specific message and a
//! documented exit code, never a panic.

use ballcover::testdata;
use std::process::{Command, Output};

fn ballcover(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ballcover"))
        .args(args)
        .output()
        .expect("run ballcover")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited, not killed by a signal")
}

fn no_panic(o: &Output) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn broken_meshes_exit_1_with_their_defect() {
    // `--inside exact` refuses what the paper's method does not take, naming
    // the defect; by default only the meshes without faces are refused.
    let dir = testdata::data_dir().join("broken");
    let expect = [
        ("cow_nonmanifold_edge.off", "non_manifold_edge", true),
        ("cow_nonmanifold_vertex.obj", "non_manifold_vertex", true),
        ("empty.obj", "no_faces", false),
        ("empty.ply", "no_faces", false),
        ("empty.stl", "no_faces", false),
        ("halftunnel_open.off", "boundary_edge", true),
        ("not_convex.obj", "non_manifold_edge", true),
        ("points_only.obj", "no_faces", false),
        ("soup.stl", "boundary_edge", true),
        ("teapot_open.stl", "boundary_edge", true),
    ];
    for (file, defect, accepted) in expect {
        let path = dir.join(file).to_string_lossy().into_owned();
        for (cmd, extra) in [
            ("check", &["--inside", "exact"][..]),
            ("approx", &["--inside", "exact"][..]),
            ("candidates", &["--inside", "exact"][..]),
            ("check", &[][..]),
        ] {
            let mut args = vec![cmd, path.as_str()];
            args.extend_from_slice(extra);
            let o = ballcover(&args);
            no_panic(&o);
            let want = if extra.is_empty() && accepted { 0 } else { 1 };
            assert_eq!(
                code(&o),
                want,
                "{args:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let all = format!(
                "{}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            );
            assert!(
                all.contains(defect),
                "{args:?} should name {defect}:\n{all}"
            );
            if want == 0 {
                assert!(
                    all.contains("accepted: inside by the generalized winding number"),
                    "{all}"
                );
            }
        }
    }
    let multi = testdata::data_dir().join("multibody/multibody_2bodies.stl");
    let o = ballcover(&["approx", &multi.to_string_lossy(), "--inside", "exact"]);
    assert_eq!(code(&o), 1);
    assert!(String::from_utf8_lossy(&o.stderr).contains("separate shells"));
    let o = ballcover(&["approx", &multi.to_string_lossy()]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn unreadable_files_exit_2_and_name_the_place() {
    let dir = std::env::temp_dir().join(format!("ballcover-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases: [(&str, &[u8], &str); 6] = [
        ("garbage.obj", b"\x00\x01\x02 binary garbage\xff\xfe", "line 1"),
        ("truncated.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n\x00\x00", "only 2 bytes"),
        ("huge.ply", b"ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n", "1000000000000"),
        ("index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "line 4"),
        ("nan.off", b"OFF\n3 1 0\n0 0 0\n1 nope 0\n0 1 0\n3 0 1 2\n", "line 4"),
        ("badheader.stl", b"this is not an stl file at all", "stl"),
    ];
    for (name, bytes, needle) in cases {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        let o = ballcover(&["check", &p.to_string_lossy()]);
        no_panic(&o);
        assert_eq!(code(&o), 2, "{name}");
        let err = String::from_utf8_lossy(&o.stderr).to_lowercase();
        assert!(
            err.contains(name) && err.contains(&needle.to_lowercase()),
            "{name}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn non_finite_coordinates_are_a_located_defect() {
    let dir = std::env::temp_dir().join(format!("ballcover-nan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("nan.obj");
    std::fs::write(
        &p,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 nan\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let o = ballcover(&["check", &p.to_string_lossy()]);
    assert_eq!(code(&o), 1);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("non_finite_coordinate") && s.contains("vertex 3"),
        "{s}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn invalid_settings_exit_2_with_a_message() {
    let mesh = testdata::mesh_path("organic/bunny_closed_453v.obj")
        .to_string_lossy()
        .into_owned();
    for (args, needle) in [
        (vec!["approx", &mesh, "--offset", "-1%"], "positive"),
        (vec!["approx", &mesh, "--offset", "0"], "positive"),
        (vec!["approx", &mesh, "--offset", "nan"], "positive"),
        (vec!["approx", &mesh, "--offset", "abc"], "positive"),
        (vec!["approx", &mesh, "--count", "0"], "at least 1"),
        (vec!["approx", &mesh, "--count", "-3"], "-3"),
        (vec!["approx", &mesh, "--cover", "everything"], "surface"),
        (vec!["check", &mesh, "--format", "xyz"], "xyz"),
        (vec!["table", &mesh, "--offsets", "1,0"], "positive"),
        (vec!["frobnicate"], "frobnicate"),
    ] {
        let o = ballcover(&args);
        no_panic(&o);
        assert_eq!(code(&o), 2, "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
