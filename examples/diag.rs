fn main() {
    for f in [
        "organic/bunny_closed_34834v.obj",
        "organic/dragon_closed_50000v.obj",
        "cad/adis16480_g24.stl",
    ] {
        let m = ballcover::mesh::load(
            &std::path::Path::new("../shared/data/meshes").join(f),
            None,
            &ballcover::Settings::default(),
        )
        .unwrap();
        let mut l: Vec<f64> = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.positions[i as usize]);
                ballcover::geom::dist2(a, b)
                    .max(ballcover::geom::dist2(b, c))
                    .max(ballcover::geom::dist2(c, a))
                    .sqrt()
            })
            .collect();
        l.sort_by(f64::total_cmp);
        let max = l[l.len() - 1];
        let mut hist = [0usize; 10];
        for &x in &l {
            let mut k = 0;
            while k + 1 < 10 && x <= max / 2f64.powi(k as i32 + 1) {
                k += 1;
            }
            hist[k] += 1;
        }
        println!(
            "{f}: max {max:.4} median {:.4} p99 {:.4} classes {hist:?}",
            l[l.len() / 2],
            l[l.len() * 99 / 100]
        );
    }
}
