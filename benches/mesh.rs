//! Reading and validating real meshes (the Foundation issue's goal: the
//! 34,834-vertex bunny read and checked in under 0.2 s).

use ballcover::mesh;
use ballcover::testdata;
use ballcover::Settings;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn read_and_check(c: &mut Criterion) {
    let mut group = c.benchmark_group("read+check");
    group.sample_size(20);
    for name in [
        "organic/bunny_closed_34834v.obj",
        "organic/dragon_closed_50000v.obj",
    ] {
        let path = testdata::mesh_path(name);
        group.bench_function(name, |b| {
            b.iter(|| {
                let m = mesh::load(&path, None, &Settings::default()).expect("readable");
                let r = mesh::validate(&m);
                assert!(r.valid);
                black_box(r)
            })
        });
        let m = mesh::load(&path, None, &Settings::default()).unwrap();
        group.bench_function(format!("{name} (check only)"), |b| {
            b.iter(|| black_box(mesh::validate(&m)))
        });
    }
    group.finish();
}

criterion_group!(benches, read_and_check);
criterion_main!(benches);
