//! Small mesh helpers shared by the winding-number tests: shells joined
//! into one mesh, a mesh moved and scaled, and a seeded generator.

use ballcover::geom::Point3;
use ballcover::mesh::TriMesh;

/// A deterministic generator (SplitMix64) of numbers in `[0, 1)`.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `b`'s triangles appended to `a`'s (a second shell).
pub fn join(a: &TriMesh, b: &TriMesh) -> TriMesh {
    let n = a.positions.len() as u32;
    let mut positions = a.positions.clone();
    positions.extend_from_slice(&b.positions);
    let mut tris = a.triangles.clone();
    tris.extend(b.triangles.iter().map(|t| t.map(|i| i + n)));
    TriMesh::from_parts(positions, tris, "joined")
}

/// Every position scaled by `scale` (per axis; a negative factor mirrors)
/// and then moved by `by`.
pub fn moved(m: &TriMesh, by: Point3, scale: [f64; 3]) -> TriMesh {
    let mut m = m.clone();
    for p in &mut m.positions {
        for k in 0..3 {
            p[k] = p[k] * scale[k] + by[k];
        }
    }
    m
}
