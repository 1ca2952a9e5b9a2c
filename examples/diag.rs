use ballcover::certify::inside::{InsideOracle, Verdict};
use ballcover::delaunay::Delaunay;
use ballcover::label::Labeller;
use ballcover::mesh;
use ballcover::Settings;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let m = mesh::load(std::path::Path::new(&path), None, &Settings::default()).unwrap();
    let x = mesh::self_intersecting_triangles(&m);
    let dt = Delaunay::new(&m.positions).unwrap();
    let lab = Labeller::new(&m.positions, &m.triangles, 1e-6).with_self_intersections(&x);
    let oracle = InsideOracle::new(&m.positions, &m.triangles);
    let mut s = Default::default();
    let (mut a, mut b, mut flagged) = (0, 0, 0);
    for t in 0..dt.num_finite_tets() {
        let u = dt.circumcenter(t);
        let vs = dt.tet_vertices(t);
        let p = *vs.iter().min().unwrap();
        let ours = lab.side(u, p, &mut s);
        let v = oracle.classify(u);
        if (v == Verdict::Inside) != ours.inside {
            if ours.inside {
                a += 1
            } else {
                b += 1
            }
            if ours.near_self_intersection {
                flagged += 1
            } else {
                println!(
                    "unflagged: tet {t} u {u:?} ours {ours:?} oracle {v:?} dist {:.3e}",
                    oracle.distance(u)
                );
            }
        }
    }
    println!("ours inside/oracle outside {a}, ours outside/oracle inside {b}, flagged {flagged}");
}
