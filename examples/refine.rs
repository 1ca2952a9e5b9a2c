//! Writes a refined mesh as OFF, for trying the pipeline on degenerate
//! input: `refine MESH split K OUT.off` splits every triangle into four `K`
//! times; `refine MESH edge F OUT.off` splits edges until none is longer
//! than the fraction `F` of the bounding-box diagonal.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, input, how, value, out] = args.as_slice() else {
        return Err("usage: refine MESH split|edge K|F OUT.off".into());
    };
    let mut mesh = ballcover::mesh::read_path(
        std::path::Path::new(input),
        None,
        &ballcover::Settings::default().limits,
    )?;
    match how.as_str() {
        "split" => {
            for _ in 0..value.parse::<u32>()? {
                mesh = ballcover::refine::midpoint_split(&mesh);
            }
        }
        "edge" => {
            let (lo, hi) = ballcover::geom::bounding_box(&mesh.positions);
            let diag = ballcover::geom::dist2(lo, hi).sqrt();
            mesh = ballcover::refine::split_long_edges(&mesh, value.parse::<f64>()? * diag);
        }
        _ => return Err(format!("unknown refinement `{how}`: split or edge").into()),
    }
    std::fs::write(out, mesh.to_off())?;
    Ok(())
}
