//! The load phases' worst cases (README "Performance"), each beside its benign twin in the same
//! run: welding 200k vertices whose keys all collide in FxHash against the same grid with random
//! heights, the 1.92M-triangle box whose faces are axis-aligned grids against the same box turned,
//! and 1000 concentric spheres and 1000 tilted plates (every shell's box overlapping many others).

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use nalgebra::Rotation3;

use cutsim::generate::hostile;
use cutsim::mesh::{self, Mesh};

fn bench_pairs(c: &mut Criterion, group: &str, cases: &[(&str, Mesh)]) {
    let mut group = c.benchmark_group(group);
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(8));
    for (label, m) in cases {
        let p = mesh::prepare(m.clone()).expect("the hostile meshes are solids");
        eprintln!("{label}: {} triangles, {} shells, warnings {:?}", m.triangles.len(), p.shells, p.warnings);
        group.bench_function(BenchmarkId::from_parameter(label), |b| {
            b.iter_batched(|| m.clone(), |m| mesh::prepare(black_box(m)), BatchSize::LargeInput)
        });
    }
    group.finish();
}

fn weld_keys(c: &mut Criterion) {
    let cases =
        [("random", hostile::height_field(448, false)), ("fx_colliding", hostile::height_field(448, true))];
    bench_pairs(c, "prepare/weld_200k", &cases);
}

fn grid_faces(c: &mut Criterion) {
    let cases = [
        ("turned", hostile::grid_box(400, &hostile::skew())),
        ("axis_aligned", hostile::grid_box(400, &Rotation3::identity())),
    ];
    bench_pairs(c, "prepare/grid_box_1.92M", &cases);
}

fn many_shells(c: &mut Criterion) {
    let cases = [
        ("concentric_1000", hostile::concentric_shells(1000)),
        ("tilted_plates_1000", hostile::tilted_plates(1000)),
    ];
    bench_pairs(c, "prepare/shells", &cases);
}

criterion_group!(benches, weld_keys, grid_faces, many_shells);
criterion_main!(benches);
