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

/// The real meshes the repository ships, 0.3k–41k triangles (the gripper base as rebuilt): the
/// exact search against Box summed over all of them, so the ratio of the two medians is the
/// target's figure. On meshes this small the tree's build and fixed costs weigh most.
const SMALL_REAL: [&str; 7] = [
    "objects/bunny.obj",
    "objects/teapot.obj",
    "tests/fixtures/real/ant.ply",
    "tests/fixtures/real/racecar_chassis.stl",
    "tests/fixtures/real/xarm6_link5.stl",
    "tests/fixtures/real/kiva_pod_lowres.stl",
    "tests/fixtures/real/xarm_gripper_base.stl",
];

fn plane_small_real(c: &mut Criterion) {
    let meshes: Vec<PreparedMesh> =
        SMALL_REAL.iter().map(|f| mesh::load(std::path::Path::new(f)).expect("a shipped mesh")).collect();
    let mut group = c.benchmark_group("plane_small_real");
    group.warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(6));
    for method in [PlaneMethod::Exact, PlaneMethod::Box] {
        group.bench_function(BenchmarkId::new(method.name(), "sum_of_7"), |b| {
            b.iter(|| {
                for p in &meshes {
                    black_box(find_halving_plane(black_box(&p.mesh), &p.mass, method, 1));
                }
            })
        });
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

criterion_group!(benches, plane_search, plane_small_real, load, cut);
criterion_main!(benches);
