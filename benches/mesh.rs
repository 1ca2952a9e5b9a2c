//! Reading and validating real meshes (the Foundation issue's goal: the
//! 34,834-vertex bunny read and checked in under 0.2 s). `read+check` is
//! what `ballcover check` does: read, clean, validate, and on a valid mesh
//! look for self-intersections. The other rows split it up.

use ballcover::mesh;
use ballcover::testdata;
use ballcover::Settings;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn read_and_check(c: &mut Criterion) {
    let mut group = c.benchmark_group("mesh");
    group.sample_size(20);
    let s = Settings::default();
    for name in [
        "organic/bunny_closed_34834v.obj",
        "organic/dragon_closed_50000v.obj",
    ] {
        let path = testdata::mesh_path(name);
        group.bench_function(format!("read+check {name}"), |b| {
            b.iter(|| {
                let m = mesh::load(&path, None, &s).expect("readable");
                let v = mesh::ValidMesh::new(m, &s).expect("valid");
                black_box(v.report().triangles)
            })
        });
        group.bench_function(format!("read {name}"), |b| {
            b.iter(|| {
                black_box(
                    mesh::load(&path, None, &s)
                        .expect("readable")
                        .triangles
                        .len(),
                )
            })
        });
        let m = mesh::load(&path, None, &s).unwrap();
        group.bench_function(format!("validate {name}"), |b| {
            b.iter(|| black_box(mesh::validate(&m)))
        });
        group.bench_function(format!("self-intersections {name}"), |b| {
            b.iter(|| black_box(mesh::self_intersecting_triangles(&m)))
        });
    }
    group.finish();
}

criterion_group!(benches, read_and_check);
criterion_main!(benches);
