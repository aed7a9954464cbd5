//! Speed targets of the load, plane and cut stages (README "Performance"): the exact plane search
//! against the thesis' Box complex on the same meshes in the same run, loading a 1.3M-triangle
//! OBJ, and split + caps on the bunny and a 1.3M-triangle icosphere.

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

use cutsim::cut::{cut_mesh, DEFAULT_ON_PLANE_EPSILON};
use cutsim::generate::{bumpy_sphere, icosphere};
use cutsim::mesh::{self, PreparedMesh};
use cutsim::plane::{find_halving_plane, PlaneMethod};

fn prepared(mesh: &mesh::Mesh) -> PreparedMesh {
    mesh::prepare(mesh.clone()).expect("generated meshes are closed")
}

fn plane_search(c: &mut Criterion) {
    let mut group = c.benchmark_group("plane");
    group.warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4));
    for (label, target) in [("20k", 18_000), ("1.3M", 1_200_000)] {
        let p = prepared(&bumpy_sphere(target, 7));
        if target > 100_000 {
            group.sample_size(10);
        }
        // Box evaluates by a full clipping pass (the thesis' cost), exact through the tree: the
        // evaluation counts show how much of the time ratio is the search itself.
        let [exact, boxed] =
            [PlaneMethod::Exact, PlaneMethod::Box].map(|m| find_halving_plane(&p.mesh, &p.mass, m, 1));
        for (method, once) in [(PlaneMethod::Exact, &exact), (PlaneMethod::Box, &boxed)] {
            eprintln!(
                "plane/{method}/{label}: {} triangles, RE_V {:e} %, {} evaluations (exact {}, box {})",
                p.mesh.triangles.len(),
                once.relative_error * 100.0,
                once.evaluations,
                exact.evaluations,
                boxed.evaluations
            );
            group.bench_function(BenchmarkId::new(method.name(), label), |b| {
                b.iter(|| find_halving_plane(black_box(&p.mesh), &p.mass, method, 1))
            });
        }
    }
    group.finish();
}

fn load(c: &mut Criterion) {
    let mesh = bumpy_sphere(1_200_000, 7);
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("bumpy.obj");
    mesh::save_obj(&mesh, "benchmark input", &path).expect("writable temp dir");
    let mut group = c.benchmark_group("load");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    group.bench_function("obj_1.3M", |b| b.iter(|| mesh::load(black_box(&path)).expect("loads")));
    group.finish();
}

fn cut(c: &mut Criterion) {
    let mut group = c.benchmark_group("cut");
    group.warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4));
    let bunny = mesh::load(std::path::Path::new("objects/bunny.obj")).expect("objects/bunny.obj");
    let sphere = prepared(&icosphere(8, 1.0));
    for (label, p) in [("bunny", &bunny), ("icosphere_1.3M", &sphere)] {
        if p.mesh.triangles.len() > 100_000 {
            group.sample_size(10);
        }
        let plane = find_halving_plane(&p.mesh, &p.mass, PlaneMethod::Exact, 1).plane;
        eprintln!("cut/{label}: {} triangles, plane {plane:?}", p.mesh.triangles.len());
        group.bench_function(label, |b| {
            b.iter(|| cut_mesh(black_box(p), &plane, DEFAULT_ON_PLANE_EPSILON).expect("cuts"))
        });
    }
    group.finish();
}

criterion_group!(benches, plane_search, load, cut);
criterion_main!(benches);
