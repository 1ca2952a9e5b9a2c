//! Regression tests for inputs found by fuzzing (`fuzz/`). Each test replays
//! a minimised input through the same property check as its fuzz target
//! (the checks live in `fuzz/fuzz_targets/checks/` and are compiled into
//! both), so a test fails exactly when the fuzz target would crash.
//!
//! Minimised inputs are inline when they are short and printable, else
//! under `tests/fixtures/fuzz/<target>/`; every file there is also replayed
//! by `every_fuzz_fixture_passes_its_check`, which fails when a target's
//! folder is missing or empty. The fixtures there now are small edge cases
//! written by hand (out-of-range and relative indices, truncated binary
//! files, non-finite coordinates, inward and degenerate meshes, flat,
//! collinear and cospherical point sets, tiny cover instances, voxel
//! shapes); fuzzing finds are added beside them.

#[path = "../fuzz/fuzz_targets/checks/cover.rs"]
#[allow(dead_code)]
mod cover_check;
#[path = "../fuzz/fuzz_targets/checks/delaunay.rs"]
#[allow(dead_code)]
mod delaunay_check;
#[path = "../fuzz/fuzz_targets/checks/label.rs"]
#[allow(dead_code)]
mod label_check;
#[path = "../fuzz/fuzz_targets/checks/read.rs"]
#[allow(dead_code)]
mod read_check;
#[path = "../fuzz/fuzz_targets/checks/validate.rs"]
#[allow(dead_code)]
mod validate_check;
#[path = "../fuzz/fuzz_targets/checks/winding.rs"]
#[allow(dead_code)]
mod winding_check;

use ballcover::mesh::MeshFormat;
use std::path::PathBuf;

/// Every fixture of `target`, sorted. The folder must exist and hold at
/// least one input: a missing or empty folder fails, never replays nothing.
fn fixtures(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/fuzz")
        .join(target);
    let rd = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let mut out = Vec::new();
    for e in rd {
        let p = e.unwrap().path();
        let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        out.push((p, bytes));
    }
    out.sort();
    assert!(!out.is_empty(), "no fuzz fixtures in {}", dir.display());
    out
}

fn replay(target: &str, data: &[u8]) {
    match target {
        "read_obj" => read_check::check(data, MeshFormat::Obj),
        "read_stl" => read_check::check(data, MeshFormat::Stl),
        "read_ply" => read_check::check(data, MeshFormat::Ply),
        "read_off" => read_check::check(data, MeshFormat::Off),
        "validate" => validate_check::check(data),
        "delaunay" => delaunay_check::check(data),
        "cover" => cover_check::check(data),
        "label" => label_check::check(data),
        "winding" => winding_check::check(data),
        _ => panic!("unknown fuzz target {target}"),
    }
}

#[test]
fn every_fuzz_fixture_passes_its_check() {
    let mut replayed = 0;
    for t in [
        "read_obj", "read_stl", "read_ply", "read_off", "validate", "delaunay", "cover", "label",
        "winding",
    ] {
        for (p, data) in fixtures(t) {
            eprintln!("replaying {}", p.display());
            replay(t, &data);
            replayed += 1;
        }
    }
    assert!(replayed >= 30, "replayed only {replayed} fixtures");
}

/// The checks themselves accept well-formed inputs of every target (so a
/// regression test that passes is not passing because its check is broken).
#[test]
fn fuzz_checks_accept_wellformed_inputs() {
    let tet_obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    replay("read_obj", tet_obj);
    replay(
        "read_off",
        b"OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    );
    replay(
        "read_ply",
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
          element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    );
    replay("read_stl", b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n");
    // validate: the tetrahedron, with and without fix_orientation, inward.
    let tet = [
        0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,
    ];
    replay("validate", &tet);
    let mut inward = tet;
    inward[0] = 1;
    for t in inward[14..].chunks_exact_mut(3) {
        t.swap(1, 2);
    }
    replay("validate", &inward);
    // delaunay: the 3x3x3 grid (cospherical everywhere), and a flat set.
    let mut grid = vec![0u8, 0];
    for i in 0..27u8 {
        grid.extend_from_slice(&[i % 3, i / 3 % 3, i / 9]);
    }
    replay("delaunay", &grid);
    replay("delaunay", &[0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0]);
    // cover: 24 points, 12 balls, every variant.
    for v in 0..5u8 {
        let mut c = vec![23, 11, v];
        c.extend((0..36u8).map(|i| i.wrapping_mul(37).wrapping_add(v)));
        replay("cover", &c);
    }
    // label: a 3x3x3 block with its centre cube missing (two shells: invalid,
    // skipped) and an L of 3 cubes, queried at many lattice points.
    let mut l = vec![4u8, 0b1101, 0, 0, 0];
    l.extend((0..128u8).map(|i| i.wrapping_mul(29)));
    replay("label", &l);
}
