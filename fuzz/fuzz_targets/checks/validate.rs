//! `mesh::validate` and `ValidMesh::new` on small meshes over a few
//! vertices with small integer coordinates (so that zero-area triangles,
//! coplanar faces, duplicate faces and non-manifold edges are frequent).
//!
//! Input: byte 0 = flags (bit 0: `fix_orientation`, bit 1: negate the first
//! x coordinate, a `-0.0` that must weld with `0.0`),
//! byte 1 = vertex count (4..=10), then 3 bytes per vertex (coordinates
//! `b % 4`), then 3 bytes per triangle (indices `b % n`), at most 16.

use ballcover::mesh::{validate, DefectKind, Location, TriMesh, ValidMesh};
use ballcover::Settings;

fn check_location(loc: &Location, mesh: &TriMesh) {
    let (n, t) = (mesh.positions.len(), mesh.triangles.len());
    match *loc {
        Location::Face { triangle, face, .. } => {
            assert!(triangle < t, "defect at triangle {triangle} of {t}");
            if let Some(f) = face {
                assert!(f < mesh.provenance.stored_faces);
            }
        }
        Location::Vertex { vertex, .. } => assert!(vertex < n, "defect at vertex {vertex} of {n}"),
        Location::Edge { a, b, .. } => assert!(a < n && b < n, "defect at edge {a}-{b} of {n}"),
        _ => {}
    }
}

fn build(data: &[u8]) -> Option<(TriMesh, bool)> {
    if data.len() < 2 {
        return None;
    }
    let flags = data[0];
    let n = 4 + (data[1] % 7) as usize;
    let rest = &data[2..];
    if rest.len() < 3 * n {
        return None;
    }
    let (vbytes, tbytes) = rest.split_at(3 * n);
    let mut raw: Vec<[f64; 3]> = vbytes
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]].map(|b| (b % 4) as f64))
        .collect();
    if flags & 2 != 0 {
        // Occasionally a negative zero: equal to 0.0 for welding.
        raw[0][0] = -raw[0][0];
    }
    let tris_raw: Vec<[u32; 3]> = tbytes
        .chunks_exact(3)
        .take(16)
        .map(|c| [c[0], c[1], c[2]].map(|b| (b as usize % n) as u32))
        .collect();
    // Weld and drop unreferenced vertices, as the readers do, so that the
    // mesh meets TriMesh's invariants.
    let mut group = vec![u32::MAX; n];
    let mut positions = Vec::new();
    let mut triangles = Vec::with_capacity(tris_raw.len());
    for t in &tris_raw {
        let mut out = [0u32; 3];
        for (k, &i) in t.iter().enumerate() {
            let i = i as usize;
            // An earlier record with the same position?
            let j = (0..=i).find(|&j| raw[j] == raw[i]).unwrap();
            if group[j] == u32::MAX {
                group[j] = positions.len() as u32;
                positions.push(raw[j]);
            }
            out[k] = group[j];
        }
        triangles.push(out);
    }
    Some((
        TriMesh::from_parts(positions, triangles, "fuzz"),
        flags & 1 != 0,
    ))
}

/// The target's whole check on one input (panics on a failed property).
pub fn check(data: &[u8]) {
    let Some((mesh, fix)) = build(data) else {
        return;
    };
    let r = validate(&mesh);
    assert_eq!(
        r.valid,
        r.defects.is_empty(),
        "valid vs defects: {:?}",
        r.defects
    );
    assert_eq!(r.triangles, mesh.triangles.len());
    assert_eq!(r.vertices, mesh.positions.len());
    for (i, d) in r.defects.iter().enumerate() {
        assert!(d.count > 0, "defect with count 0: {d:?}");
        if i > 0 {
            assert!(
                r.defects[i - 1].kind < d.kind,
                "defects not in kind order: {:?}",
                r.defects
            );
        }
        check_location(&d.first, &mesh);
        assert!(!d.message.is_empty());
    }
    if let Some(g) = r.genus {
        assert!(g >= 0, "negative genus {g}");
    }
    if r.valid {
        assert!(r.closed && r.manifold && r.oriented, "{r:?}");
        assert!(r.volume > 0.0, "valid with volume {}", r.volume);
        assert_eq!(r.shells, 1);
        assert!(r.genus.is_some_and(|g| g >= 0));
        // Euler: V - E + F = 2 - 2g for a closed manifold single shell.
        let chi = r.vertices as i64 - r.edges as i64 + r.triangles as i64;
        assert_eq!(chi, 2 - 2 * r.genus.unwrap(), "{r:?}");
    }
    if r.closed && r.manifold && r.defect(DefectKind::RepeatedVertex).is_none() {
        assert_eq!(2 * r.edges, 3 * r.triangles, "closed manifold: E = 3F/2");
    }
    let settings = Settings {
        fix_orientation: fix,
        ..Settings::default()
    };
    match ValidMesh::new(mesh.clone(), &settings) {
        Ok(v) => {
            let vr = v.report();
            assert!(vr.accepted && vr.inside_method == Some(v.inside()));
            assert!(vr.refusal.is_none());
            if r.valid || (fix && r.only_inward()) {
                // The paper's preconditions: the exact path, no repair
                // beyond the flip asked for.
                assert!(vr.valid && vr.defects.is_empty());
                assert_eq!(v.inside(), ballcover::mesh::InsideMethod::Exact);
                assert_eq!(vr.orientation_fixed, !r.valid);
                assert!(vr.volume > 0.0);
            } else {
                // Taken with repairs or by the winding number; the file's
                // defects are still reported.
                assert_eq!(vr.defects, r.defects);
                assert!(!vr.valid);
                assert!(
                    !vr.repairs.is_empty() || v.inside() == ballcover::mesh::InsideMethod::Winding,
                    "accepted an invalid mesh without a repair: {r:?}"
                );
            }
            let m = v.mesh();
            assert!(m
                .triangles
                .iter()
                .flatten()
                .all(|&i| (i as usize) < m.positions.len()));
            let si = v.self_intersections();
            assert!(si.windows(2).all(|w| w[0] < w[1]));
            assert!(si.iter().all(|&t| (t as usize) < m.triangles.len()));
            assert!(
                vr.self_intersecting_triangles.is_none(),
                "check does not look for them"
            );
        }
        Err(e) => {
            assert!(
                !(r.valid || (fix && r.only_inward())),
                "rejected a valid mesh: {r:?}"
            );
            assert!(!e.report.valid && !e.report.accepted && e.report.refusal.is_some());
            let _ = e.to_string();
        }
    }
}
