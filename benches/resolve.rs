//! Resolving a self-intersecting part (README "Performance"): two crossing icospheres of 25,600
//! triangles together (the 20,480 of subdivision 5 and the 5,120 of subdivision 4, overlapping by
//! a third of a radius), prepared whole (weld, nesting, detection, the robust rebuild, preparing
//! the union) beside the same two spheres apart, which a clean mesh costs. The robust engine's
//! own phases, import, self-intersection query and rebuild, are timed apart to say what
//! dominates. Two real parts of `tests/fixtures/real/` are prepared whole: the arm link (7,700
//! triangles, leaky) and the gripper base (24,240 triangles: 43 bodies, 207 holes, crossing).

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use manifold_rust::manifold::Manifold;
use manifold_rust::types::{MeshGL64, WindingRule};
use nalgebra::Vector3;

use cutsim::generate::icosphere;
use cutsim::mesh::{self, Mesh};

fn two_spheres(offset: f64) -> Mesh {
    let a = icosphere(5, 1.0);
    let mut b = icosphere(4, 0.8);
    b.positions.iter_mut().for_each(|p| *p += Vector3::new(offset, 0.3, 0.1));
    let n = a.positions.len() as u32;
    let mut mesh = a;
    mesh.positions.extend(b.positions);
    mesh.triangles.extend(b.triangles.iter().map(|t| t.map(|v| v + n)));
    mesh
}

fn gl(mesh: &Mesh) -> MeshGL64 {
    MeshGL64 {
        num_prop: 3,
        vert_properties: mesh.positions.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
        tri_verts: mesh.triangles.iter().flat_map(|t| t.map(u64::from)).collect(),
        ..MeshGL64::default()
    }
}

fn resolve(c: &mut Criterion) {
    let crossing = two_spheres(1.4);
    let apart = two_spheres(4.0);
    let p = mesh::prepare(crossing.clone()).expect("a solid");
    eprintln!(
        "crossing: {} triangles in, {} out, warnings {:?}",
        crossing.triangles.len(),
        p.mesh.triangles.len(),
        p.warnings
    );
    let mut group = c.benchmark_group("resolve/two_spheres_25.6k");
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(8));
    for (label, m) in [("prepare_crossing", &crossing), ("prepare_apart", &apart)] {
        group.bench_function(label, |b| {
            b.iter_batched(|| m.clone(), |m| mesh::prepare(black_box(m)), BatchSize::LargeInput)
        });
    }
    let input = gl(&crossing);
    group.bench_function("engine_import", |b| b.iter(|| Manifold::from_mesh_gl64_robust(black_box(&input))));
    group.bench_function("engine_import_and_query", |b| {
        b.iter(|| Manifold::from_mesh_gl64_robust(black_box(&input)).has_self_intersections())
    });
    let imported = Manifold::from_mesh_gl64_robust(&input);
    group.bench_function("engine_rebuild", |b| {
        b.iter(|| black_box(&imported).rebuild_solid(WindingRule::Nonzero))
    });
    group.finish();

    for (name, file) in
        [("xarm6_link5_7.7k", "xarm6_link5.stl"), ("xarm_gripper_base_24k", "xarm_gripper_base.stl")]
    {
        let part = mesh::read_mesh(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/real").join(file),
            64,
        )
        .expect("the part reads");
        let mut group = c.benchmark_group(format!("resolve/{name}"));
        group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(6));
        group.bench_function("prepare", |b| {
            b.iter_batched(|| part.clone(), |m| mesh::prepare(black_box(m)), BatchSize::LargeInput)
        });
        group.finish();
    }
}

criterion_group!(benches, resolve);
criterion_main!(benches);
