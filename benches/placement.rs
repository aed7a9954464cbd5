//! Placement search time per object (target: ≤ 1 s on 2 cores for 100–400 cut targets): the bunny
//! and the teapot scaled to 0.15 m with the targets of their volume-halving cut, at the default
//! settings (needle along the desired direction, no turntable). The share each search reaches is
//! printed once before timing.

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};

use cutsim::cut::{cut_mesh, DEFAULT_ON_PLANE_EPSILON};
use cutsim::path::DEFAULT_SPACING;
use cutsim::placement::{canonical_targets, search_placement, NeedleTarget, PlacementOptions, SearchObject};
use cutsim::plane::{find_halving_plane, PlaneMethod};
use cutsim::robot::cell::Positioner;
use cutsim::robot::Robot;
use cutsim::Placement;

/// A shipped object at 0.15 m and the cut targets of its halving plane, canonical frame.
fn object(name: &str) -> (SearchObject, Vec<NeedleTarget>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("objects/{name}.obj"));
    let prepared = cutsim::mesh::load(&path).expect("shipped objects load");
    let search = find_halving_plane(&prepared.mesh, &prepared.mass, PlaneMethod::Exact, 1);
    let cut = cut_mesh(&prepared, &search.plane, DEFAULT_ON_PLANE_EPSILON).expect("shipped objects cut");
    let base = Placement::new(&prepared, 0.15, Robot::default().object_centre);
    let targets = canonical_targets(&base, &cut, &search.plane.normal, DEFAULT_SPACING);
    (SearchObject::from_prepared(&prepared, base, &search.plane).expect("closed"), targets)
}

fn bench_search(c: &mut Criterion) {
    let robot = Robot::default();
    let opts = PlacementOptions::default();
    let mut group = c.benchmark_group("placement");
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(8));
    for name in ["bunny", "teapot"] {
        let (object, targets) = object(name);
        let choice =
            search_placement(&robot, &object, &targets, &opts, &Positioner::None, None).expect("placeable");
        eprintln!(
            "placement/{name}: {} targets, share {:.1} % (worst {:.1} %) at {:?} yaw {:.1}°, {} + {} evaluations",
            targets.len(),
            choice.share_pct,
            choice.worst_pct,
            choice.placement.centre.coords.as_slice(),
            choice.placement.yaw.to_degrees(),
            choice.candidates_evaluated,
            choice.coarse_evaluated
        );
        group.bench_function(name, |b| {
            b.iter(|| search_placement(&robot, black_box(&object), &targets, &opts, &Positioner::None, None))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_search);
criterion_main!(benches);
