//! Shared property check of the four reader targets (and of
//! `tests/regressions.rs`).

use ballcover::mesh::{read_bytes, MeshFormat};
use ballcover::settings::{Limits, MemoryLimit};
use std::collections::HashSet;

/// Small limits, so that a declared count cannot make a run slow.
pub const LIMITS: Limits = Limits {
    max_vertices: 4096,
    max_faces: 8192,
    max_file_bytes: 1 << 20,
    max_sample_points: 1 << 16,
    auto_sample_points: 1 << 12,
    memory_limit: MemoryLimit::Auto,
};

fn canonical_bits(x: f64) -> u64 {
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

/// Reads `data` as `format`; Ok or Err, never a panic, and on Ok the
/// invariants of a welded [`ballcover::mesh::TriMesh`] hold.
pub fn check(data: &[u8], format: MeshFormat) {
    let mesh = match read_bytes(data, format, "fuzz", &LIMITS) {
        Ok(m) => m,
        Err(e) => {
            // Every error must render (names the source).
            let msg = e.to_string();
            assert!(msg.starts_with("fuzz"), "{msg}");
            return;
        }
    };
    let n = mesh.positions.len();
    let p = &mesh.provenance;
    assert_eq!(p.vertex_record.len(), n, "vertex_record length");
    assert_eq!(
        p.triangle_face.len(),
        mesh.triangles.len(),
        "triangle_face length"
    );
    assert!(n as u64 <= LIMITS.max_vertices);
    assert!(
        n <= p.stored_vertices,
        "{n} welded > {} stored",
        p.stored_vertices
    );
    assert!(p.stored_faces as u64 <= LIMITS.max_faces);
    let mut used = vec![false; n];
    for t in &mesh.triangles {
        for &i in t {
            assert!((i as usize) < n, "index {i} >= {n}");
            used[i as usize] = true;
        }
    }
    assert!(used.iter().all(|&u| u), "unreferenced vertex after welding");
    for &r in &p.vertex_record {
        assert!((r as usize) < p.stored_vertices, "vertex record {r}");
    }
    assert!(
        p.vertex_record.windows(2).all(|w| w[0] < w[1]),
        "vertices not in first-appearance order"
    );
    for &f in &p.triangle_face {
        assert!((f as usize) < p.stored_faces, "face record {f}");
    }
    assert!(p.triangle_face.windows(2).all(|w| w[0] <= w[1]));
    assert!(p.face_line.is_empty() || p.face_line.len() == p.stored_faces);
    let mut seen = HashSet::new();
    for q in &mesh.positions {
        let key = q.map(canonical_bits);
        assert!(seen.insert(key), "two equal positions {q:?}");
    }
}
