//! Writes the generated degenerate shapes as OFF files into a folder, for
//! trying them with the CLI: `shapes_off OUT_DIR`.
use ballcover::{refine, shapes};

fn write(m: &ballcover::mesh::TriMesh, path: &std::path::Path) -> std::io::Result<()> {
    std::fs::write(path, m.to_off())?;
    Ok(())
}

fn main() -> std::io::Result<()> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let boxed = shapes::cuboid([0.0; 3], [4.0, 2.0, 1.0]);
    let lattice = shapes::voxels([3, 3, 2], |i, j, k| !(i == 1 && j == 1) || k == 0);
    let all = [
        ("box_grid", refine::split_long_edges(&boxed, 0.25)),
        (
            "box_mid3",
            refine::midpoint_split(&refine::midpoint_split(&refine::midpoint_split(&boxed))),
        ),
        ("uv_sphere", shapes::uv_sphere(1.0, 11, 24)),
        ("cylinder", shapes::cylinder(1.0, 3.0, 24, 12)),
        ("lattice", lattice.clone()),
        (
            "lattice_mid2",
            refine::midpoint_split(&refine::midpoint_split(&lattice)),
        ),
        ("rot_box_mid2", {
            // The box turned by an angle whose sine is not dyadic: flat faces
            // whose midpoints round off the plane.
            let (s, c) = 0.3f64.sin_cos();
            let mut b = boxed.clone();
            for p in &mut b.positions {
                *p = [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
            }
            refine::midpoint_split(&refine::midpoint_split(&b))
        }),
    ];
    for (name, m) in all {
        write(&m, &dir.join(format!("{name}.off")))?;
        println!("{name}: {} vertices", m.positions.len());
    }
    Ok(())
}
