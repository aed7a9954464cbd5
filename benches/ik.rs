//! CCD time per target on a realistic path: a circle of radius 0.07 m centred at (0.40, 0, 0.25) in
//! the robot frame, needle into the material, each target warm-started from the previous solution
//! exactly as tracking does. The throughput line gives targets per second; divide to get µs/target.
//!
//! `analytic_8_branches` times the closed form for needle targets (all 8 poses of each of 256
//! seeded targets), `analytic_pose_8_branches` the full-pose variant, and `opw_8_branches`
//! rs-opw-kinematics' `inverse` on the same flange poses, the alternative it was measured against.
//!
//! `feasibility/*` use the bunny scaled to 0.15 m at the default object centre, with targets at
//! seeded triangle centroids and the needle along the inward normal: all 8 poses with their first
//! reasons per target, the exact collision check of one feasible pose, and the swept check of a
//! move between two feasible poses of successive targets.

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use cutsim::path::{build_path, CutLoop, LoopKind, PathOptions, TargetKind};
use cutsim::rng::SplitMix64;
use cutsim::robot::feasibility::{collision_reason, sweep_intervals, sweep_radii};
use cutsim::robot::{solve, swept_collision, target_poses, Collider, IkOptions, Joints, Robot, SweepOptions};
use nalgebra::{Point3, Vector3};
use rs_opw_kinematics::kinematic_traits::Kinematics;
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;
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

/// Seeded joint vectors inside every range: their poses are reachable targets.
fn seeded_joints(n: usize) -> Vec<Joints> {
    let mut rng = SplitMix64::new(8);
    let robot = Robot::default();
    (0..n)
        .map(|_| {
            std::array::from_fn(|i| {
                rng.range(robot.chain.joints[i].range.min, robot.chain.joints[i].range.max)
            })
        })
        .collect()
}

fn bench_analytic(c: &mut Criterion) {
    let robot = Robot::default();
    let joints = seeded_joints(256);
    let needles: Vec<_> = joints
        .iter()
        .map(|q| {
            let f = robot.chain.forward(q);
            (f.tool_tip(&robot.tool), f.tool_axis(&robot.tool), q[5])
        })
        .collect();
    let flanges: Vec<_> = joints.iter().map(|q| robot.chain.flange(q)).collect();
    let opw = OPWKinematics::new(Parameters::irb120_3_58());
    let opw_poses: Vec<_> = joints.iter().map(|q| opw.forward(q)).collect();
    let mut group = c.benchmark_group("ik");
    group.throughput(Throughput::Elements(joints.len() as u64));
    group.bench_function("analytic_8_branches", |b| {
        b.iter(|| {
            for (tip, axis, q6) in &needles {
                black_box(robot.solve_needle(tip, axis, *q6));
            }
        })
    });
    group.bench_function("analytic_pose_8_branches", |b| {
        b.iter(|| {
            for f in &flanges {
                black_box(robot.solve_pose(f));
            }
        })
    });
    group.bench_function("opw_8_branches", |b| {
        b.iter(|| {
            for p in &opw_poses {
                black_box(opw.inverse(p));
            }
        })
    });
    group.finish();
}

/// A tip position with the needle direction into the material.
type NeedleTarget = (Point3<f64>, Vector3<f64>);

/// The bunny at the default centre, 0.15 m across, and `n` seeded surface targets on it.
fn bunny_targets(n: usize) -> (Collider, Vec<NeedleTarget>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("objects/bunny.obj");
    let mesh = cutsim::mesh::load(&path).expect("bunny loads").mesh;
    let (lo, hi) = cutsim::mesh::bounding_box(&mesh.positions);
    let scale = 0.15 / (hi - lo).max();
    let centre = Robot::default().object_centre;
    let mid = nalgebra::center(&lo, &hi);
    let v: Vec<Point3<f64>> = mesh.positions.iter().map(|p| centre + (p - mid) * scale).collect();
    let collider = Collider::new(&v, &mesh.triangles).expect("closed bunny");
    let mut rng = SplitMix64::new(5);
    let targets = (0..n)
        .map(|_| {
            let [a, b, c] = mesh.triangles[(rng.next_u64() % mesh.triangles.len() as u64) as usize]
                .map(|i| v[i as usize]);
            let inward = -(b - a).cross(&(c - a)).normalize();
            (Point3::from((a.coords + b.coords + c.coords) / 3.0), inward)
        })
        .collect();
    (collider, targets)
}

fn bench_feasibility(c: &mut Criterion) {
    let robot = Robot::default();
    let (collider, targets) = bunny_targets(200);
    let opts = Default::default();
    let feasible: Vec<Joints> = targets
        .iter()
        .filter_map(|(p, d)| {
            target_poses(&robot, Some(&collider), p, d, 0.0, &opts).into_iter().find_map(Result::ok)
        })
        .collect();
    let radii = sweep_radii(&robot);
    let sweep = SweepOptions::default();
    let samples: usize =
        feasible.windows(2).map(|w| sweep_intervals(&radii, &w[0], &w[1], sweep.max_step) + 1).sum();
    eprintln!(
        "{} of {} targets have a feasible pose; moves between them: {:.0} samples on average",
        feasible.len(),
        targets.len(),
        samples as f64 / (feasible.len().max(2) - 1) as f64
    );
    let mut group = c.benchmark_group("feasibility");
    group.throughput(Throughput::Elements(targets.len() as u64));
    group.bench_function("target_8_branches", |b| {
        b.iter(|| {
            for (p, d) in &targets {
                let _ = black_box(target_poses(&robot, Some(&collider), p, d, 0.0, &opts));
            }
        })
    });
    group.throughput(Throughput::Elements(feasible.len() as u64));
    group.bench_function("pose_check", |b| {
        b.iter(|| {
            for q in &feasible {
                black_box(collision_reason(&robot, Some(&collider), &robot.chain.forward(q), 0.0));
            }
        })
    });
    group.throughput(Throughput::Elements(feasible.len() as u64 - 1));
    group.bench_function("sweep", |b| {
        b.iter(|| {
            for w in feasible.windows(2) {
                black_box(swept_collision(&robot, Some(&collider), &w[0], &w[1], &sweep));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench_ik, bench_analytic, bench_feasibility);
criterion_main!(benches);
