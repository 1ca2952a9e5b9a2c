//! The winding-number solid (issue 15) on small soups over a lattice (so
//! that rays through vertices and edges, coplanar faces, duplicate and
//! reversed faces, holes and non-manifold edges are frequent): the fast
//! winding number (`solid::WindingNumber`) and the oracle's
//! (`certify::inside`, rule `Winding`) against brute force at query points
//! on a half-lattice, away from the surface; and on a soup that is
//! accepted, the pipeline returns balls that pass its own check, or says
//! the solid is empty.
//!
//! Input: byte 0 = vertex count (4..=12), then 3 bytes per vertex
//! (coordinates `b % 5`), then byte = triangle count (1..=20) and 3 bytes
//! per triangle (indices `b % n`), then 3 bytes per query point (each
//! coordinate `(b % 13) / 2 - 1`, on the lattice and half-way between).

use ballcover::certify::inside::{winding_brute_force, InsideOracle, InsideRule};
use ballcover::mesh::{TriMesh, ValidMesh};
use ballcover::solid::WindingNumber;
use ballcover::{pipeline, Settings};

/// Vertices, triangles and query points.
type Soup = (Vec<[f64; 3]>, Vec<[u32; 3]>, Vec<[f64; 3]>);

fn build(data: &[u8]) -> Option<Soup> {
    let (&nb, rest) = data.split_first()?;
    let n = 4 + (nb % 9) as usize;
    if rest.len() < 3 * n + 1 {
        return None;
    }
    let (vb, rest) = rest.split_at(3 * n);
    let positions: Vec<[f64; 3]> = vb
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]].map(|b| (b % 5) as f64))
        .collect();
    let (&tb, rest) = rest.split_first()?;
    let nt = 1 + (tb % 20) as usize;
    if rest.len() < 3 * nt {
        return None;
    }
    let (tbytes, qb) = rest.split_at(3 * nt);
    let triangles: Vec<[u32; 3]> = tbytes
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]].map(|b| (b as usize % n) as u32))
        .collect();
    let queries = qb
        .chunks_exact(3)
        .take(64)
        .map(|c| [c[0], c[1], c[2]].map(|b| (b % 13) as f64 / 2.0 - 1.0))
        .collect();
    Some((positions, triangles, queries))
}

pub fn check(data: &[u8]) {
    let Some((positions, triangles, queries)) = build(data) else {
        return;
    };
    let fast = WindingNumber::new(&positions, &triangles);
    let oracle = InsideOracle::with_rule(&positions, &triangles, InsideRule::Winding);
    for &q in &queries {
        let w = fast.winding(q);
        assert!(w.is_finite(), "winding {w} at {q:?}");
        // Brute force is reliable away from the surface only.
        if oracle.distance(q) < 1e-3 {
            continue;
        }
        let b = winding_brute_force(&positions, &triangles, q);
        assert!(
            (w - b).abs() < 1e-6,
            "fast {w} brute {b} at {q:?}\n{positions:?}\n{triangles:?}"
        );
        if let Some(o) = oracle.winding(q) {
            assert!(
                (o - b).abs() < 1e-6,
                "oracle {o} brute {b} at {q:?}\n{positions:?}\n{triangles:?}"
            );
        }
    }
    // The pipeline on what is accepted: balls that pass its own check
    // (every centre in the solid), or a clear refusal, never an
    // internal error.
    let used: std::collections::BTreeSet<u32> = triangles.iter().flatten().copied().collect();
    if used.len() != positions.len() {
        return; // TriMesh wants every vertex referenced and welded
    }
    let mut distinct = positions.clone();
    distinct.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    distinct.dedup();
    if distinct.len() != positions.len() {
        return;
    }
    let m = TriMesh::from_parts(positions, triangles, "fuzz");
    let s = Settings {
        quality: None,
        offset: "5%".parse().expect("offset"),
        ..Settings::default()
    };
    if let Ok(v) = ValidMesh::new(m, &s) {
        match pipeline::approx(&v, &s) {
            Ok(a) => assert!(!a.balls.is_empty()),
            Err(e) => {
                let e = e.to_string();
                assert!(
                    e.contains("solid is empty") || e.contains("Delaunay"),
                    "{e}"
                );
            }
        }
    }
}
