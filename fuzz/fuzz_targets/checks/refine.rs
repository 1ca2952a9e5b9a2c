//! Refined small closed meshes (issue 14): the pole search's labels equal
//! the full labelling and the independent oracle's, and the pipeline's
//! balls pass its own independent check, on shapes whose refinement makes
//! coplanar, collinear, cocircular and nearly flat configurations.
//!
//! Input: byte 0 = shape (voxels with fill bits from bytes 1..5, a cuboid
//! with sides from bytes 1..4, a uv sphere or cylinder with ring and segment
//! counts from bytes 1..3, an icosphere), byte 5 = refinement (bits 0-1:
//! midpoint splits, bit 2: split edges longer than `1 / (2 + byte 6 % 10)`
//! of the diagonal instead; bit 3: rotate), bytes 7..10 = rotation angle
//! and axis, byte 11 = offset (`0.2% .. 10%`). Meshes over 3,000 vertices
//! or that fail validation are skipped.

use ballcover::candidates::candidates;
use ballcover::mesh::{validate, TriMesh, ValidMesh};
use ballcover::{geom, pipeline, refine, shapes, Settings};

fn shape(data: &[u8]) -> TriMesh {
    let b = |i: usize| data[i] as usize;
    match data[0] % 5 {
        0 => {
            let dims = [1 + b(1) % 3, 1 + b(1) / 3 % 3, 1 + b(1) / 9 % 2];
            let bits = u32::from_le_bytes(data[1..5].try_into().unwrap()) >> 5;
            shapes::voxels(dims, |i, j, k| {
                bits >> (i + dims[0] * (j + dims[1] * k)) & 1 == 1
            })
        }
        1 => shapes::cuboid(
            [0.0; 3],
            [1 + b(1) % 5, 1 + b(2) % 5, 1 + b(3) % 5].map(|x| x as f64),
        ),
        2 => shapes::uv_sphere(1.0, 1 + b(1) % 8, 3 + b(2) % 14),
        3 => shapes::cylinder(1.0, 0.5 + (b(3) % 8) as f64, 3 + b(2) % 14, 1 + b(1) % 5),
        _ => shapes::icosphere(1.0, (b(1) % 2) as u32),
    }
}

/// Turns every point about an axis through the origin by an angle whose
/// sine and cosine are not dyadic.
fn rotate(m: &mut TriMesh, angle: f64, axis: usize) {
    let (s, c) = angle.sin_cos();
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    for p in &mut m.positions {
        let (x, y) = (p[i], p[j]);
        p[i] = c * x - s * y;
        p[j] = s * x + c * y;
    }
}

/// The target's whole check on one input (panics on a failed property);
/// whether the input made a mesh that was checked.
pub fn check(data: &[u8]) -> bool {
    if data.len() < 12 {
        return false;
    }
    let mut m = shape(data);
    if !validate(&m).valid {
        return false;
    }
    let how = data[5];
    if how & 8 != 0 {
        let t = u16::from_le_bytes([data[7], data[8]]);
        rotate(
            &mut m,
            f64::from(t) / 65536.0 * std::f64::consts::TAU,
            data[9] as usize % 3,
        );
    }
    if how & 4 != 0 {
        let (lo, hi) = geom::bounding_box(&m.positions);
        let edge = geom::dist2(lo, hi).sqrt() / (2 + data[6] % 10) as f64;
        m = refine::split_long_edges(&m, edge);
    } else {
        for _ in 0..how % 4 {
            if m.positions.len() > 3000 {
                return false;
            }
            m = refine::midpoint_split(&m);
        }
    }
    if m.positions.len() > 3000 {
        return false;
    }
    let s = Settings {
        check_labels: true,
        offset: format!("{}%", 0.2 + f64::from(data[11] % 50) / 5.0)
            .parse()
            .unwrap(),
        quality: None,
        ..Settings::default()
    };
    let v = ValidMesh::new(m, &s).expect("a refined valid mesh stays valid");
    let c = candidates(&v, &s).expect("candidates of a valid mesh");
    let check = c.stats.label_check.as_ref().expect("asked for");
    assert!(
        check.passed && check.inside_but_oracle_outside == 0,
        "labels: {check:?}"
    );
    if let Err(e) = pipeline::approx(&v, &s) {
        panic!("the pipeline failed on a valid mesh: {e}");
    }
    true
}
