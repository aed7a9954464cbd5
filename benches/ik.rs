//! CCD time per target on a realistic path: a circle of radius 0.07 m centred at (0.40, 0, 0.25) in
//! the robot frame, needle into the material, each target warm-started from the previous solution
//! exactly as tracking does. The throughput line gives targets per second; divide to get µs/target.

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use cutsim::path::{build_path, CutLoop, LoopKind, PathOptions, TargetKind};
use cutsim::robot::{solve, IkOptions, Robot};
use nalgebra::{Point3, Vector3};
use std::hint::black_box;

fn circle_targets(robot: &Robot, normal: Vector3<f64>) -> Vec<(Point3<f64>, Option<Vector3<f64>>)> {
    let centre = Point3::new(0.40, 0.0, 0.25);
    let n = normal.normalize();
    let u = n.cross(&if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() }).normalize();
    let v = n.cross(&u);
    let points = (0..88)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / 88.0;
            centre + (u * t.cos() + v * t.sin()) * 0.07
        })
        .collect();
    let lp = CutLoop { kind: LoopKind::Outer, solid: 0, points };
    let path = build_path(&[lp], &n, &robot.home_pose(), &PathOptions::default());
    path.targets.iter().filter(|t| t.kind == TargetKind::Cut).map(|t| (t.position, t.direction)).collect()
}

fn bench_ik(c: &mut Criterion) {
    let robot = Robot::default();
    let opts = IkOptions::default();
    let mut group = c.benchmark_group("ik");
    for (name, normal) in [("circle_vertical", Vector3::y()), ("circle_tilted", Vector3::new(1.0, 1.0, 1.0))]
    {
        let targets = circle_targets(&robot, normal);
        // Start on the circle, as tracking does after the approach.
        let start = solve(&robot, &robot.home, &targets[0].0, targets[0].1.as_ref(), &opts, None).q;
        group.throughput(Throughput::Elements(targets.len() as u64));
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut q = start;
                for (p, d) in &targets {
                    q = solve(&robot, &q, p, d.as_ref(), &opts, None).q;
                }
                black_box(q)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_ik);
criterion_main!(benches);
