//! `Labeller::side_brute_force` against the independent ray-parity oracle
//! `certify::inside::InsideOracle` on voxel shapes (integer lattice, so
//! everything is coplanar, collinear and cospherical), at query points on
//! the half-integer lattice. Shapes that fail validation are skipped; a
//! query is compared only when the oracle decides and is farther than 1e-9
//! from the surface.
//!
//! Input: byte 0 = dims (nx, ny, nz in 1..=3, from bits), bytes 1..5 = fill
//! bits (cell `i + nx*(j + ny*k)`), then 4 bytes per query: 3 coordinates
//! `b % (2*dim + 5) / 2 - 1` and the sample vertex `b % n`.

use ballcover::certify::inside::{InsideOracle, Verdict};
use ballcover::label::Labeller;
use ballcover::mesh::validate;
use ballcover::settings::Tolerances;
use ballcover::shapes::voxels;

/// The target's whole check on one input (panics on a failed property).
pub fn check(data: &[u8]) {
    if data.len() < 5 {
        return;
    }
    let dims = [
        1 + (data[0] % 3) as usize,
        1 + (data[0] / 3 % 3) as usize,
        1 + (data[0] / 9 % 3) as usize,
    ];
    let bits = u32::from_le_bytes(data[1..5].try_into().unwrap());
    let mesh = voxels(dims, |i, j, k| {
        bits >> (i + dims[0] * (j + dims[1] * k)) & 1 == 1
    });
    if !validate(&mesh).valid {
        return;
    }
    let slack = Tolerances::default().critical_slack;
    let lab = Labeller::new(&mesh.positions, &mesh.triangles, slack);
    let oracle = InsideOracle::new(&mesh.positions, &mesh.triangles);
    let n = mesh.positions.len();
    for q in data[5..].chunks_exact(4).take(32) {
        let u = [0, 1, 2].map(|k| (q[k] % (2 * dims[k] as u8 + 5)) as f64 / 2.0 - 1.0);
        let p = (q[3] as usize % n) as u32;
        if oracle.distance(u) <= 1e-9 {
            continue;
        }
        let want = match oracle.classify(u) {
            Verdict::Inside => true,
            Verdict::Outside => false,
            Verdict::Undecided => continue,
        };
        let got = lab.side_brute_force(u, p);
        assert_eq!(
            got.inside, want,
            "u {u:?} via vertex {p} {:?}: labeller {got:?}, oracle inside={want}; dims {dims:?} bits {bits:#x}",
            mesh.positions[p as usize]
        );
    }
}
