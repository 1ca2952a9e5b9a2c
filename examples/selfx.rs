fn main() {
    for path in std::env::args().skip(1) {
        let m = ballcover::mesh::load(
            std::path::Path::new(&path),
            None,
            &ballcover::Settings::default(),
        )
        .unwrap();
        let t = std::time::Instant::now();
        let x = ballcover::mesh::self_intersecting_triangles(&m);
        println!(
            "{path}: {} self-intersecting triangles ({:.1} ms)",
            x.len(),
            t.elapsed().as_secs_f64() * 1e3
        );
    }
}
