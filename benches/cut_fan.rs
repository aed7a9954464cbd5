//! The cut around high-valence vertices: a closed cone whose base is a fan of N triangles around
//! one centre vertex (and whose side is a fan around the apex), halved by its exact plane, from
//! 10k to 1M triangles. Its time must grow like N, not N² (README "Performance").

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

use cutsim::cut::{cut_mesh, DEFAULT_ON_PLANE_EPSILON};
use cutsim::generate::hostile::fan_cone;
use cutsim::mesh;
use cutsim::plane::{find_halving_plane, PlaneMethod};

fn cut_fans(c: &mut Criterion) {
    let mut group = c.benchmark_group("cut_fan");
    group.warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3)).sample_size(10);
    for triangles in [10_000u32, 100_000, 1_000_000] {
        let prepared = mesh::prepare(fan_cone(triangles / 2)).expect("the cone is closed");
        let plane = find_halving_plane(&prepared.mesh, &prepared.mass, PlaneMethod::Exact, 1).plane;
        group.bench_function(BenchmarkId::from_parameter(triangles), |b| {
            b.iter(|| cut_mesh(black_box(&prepared), &plane, DEFAULT_ON_PLANE_EPSILON).expect("cuts"))
        });
    }
    group.finish();
}

criterion_group!(benches, cut_fans);
criterion_main!(benches);
