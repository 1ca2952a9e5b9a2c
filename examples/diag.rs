fn main() {
    let m = ballcover::mesh::load(
        std::path::Path::new("../shared/data/meshes/broken/wallhole.obj"),
        None,
        &ballcover::Settings::default(),
    )
    .unwrap();
    let o = ballcover::certify::inside::InsideOracle::new(&m.positions, &m.triangles);
    for p in [[5.0, 2.5, 0.0], [5.0, 2.5, -0.1], [5.0, 2.5, 0.1]] {
        println!("{p:?}: dist {} class {:?}", o.distance(p), o.classify(p));
    }
}
