//! A ROS `trajectory_msgs/JointTrajectory` as YAML (`<object>.trajectory.yaml`), the form
//! `ros2 topic echo` prints and `ros2 topic pub --yaml-file` and YAML loaders read. It holds every
//! sample of the motion (`motion.csv`) with the arm's joints by their ROS names and the
//! positioner's axes as extra joints (`positioner_turn`; `positioner_tilt` and `positioner_turn`),
//! positions in rad at their planned `time_from_start`. Velocities and accelerations are those of
//! the quadratic through each sample and its neighbours (what a controller's spline through the
//! points has there); at the end of every move, which ends at rest, both are 0.

use std::fmt::Write as _;

use super::names::comment_text;
use super::{push_fixed, ProgramCell};
use crate::robot::cell::Positioner;
use crate::robot::timing::AXES;
use crate::robot::track::MotionSample;

/// Digits after the point of positions (rad: 1e-9 rad moves a tip 0.6 m out by 0.6 nm),
/// velocities and accelerations.
pub(crate) const POSITION_DECIMALS: usize = 9;
const RATE_DECIMALS: usize = 6;

/// The names of the positioner's axes as trajectory joints, q7 first.
pub(crate) fn positioner_joints(positioner: &Positioner) -> &'static [&'static str] {
    match positioner {
        Positioner::None => &[],
        Positioner::Turntable { .. } => &["positioner_turn"],
        Positioner::TiltTurn { .. } => &["positioner_tilt", "positioner_turn"],
    }
}

/// The trajectory of the motion `samples`.
pub(crate) fn trajectory(cell: &ProgramCell, samples: &[MotionSample]) -> String {
    let arm = cell.arm;
    let extra = positioner_joints(&cell.positioner);
    let axes = arm.joint_names.len() + extra.len();
    let mut out = String::with_capacity(samples.len() * axes * 40 + 1024);
    let _ = writeln!(
        out,
        "# {}: the cut planned by cutsim {} for the {} (robot {}), every sample of its motion.",
        comment_text(cell.object),
        env!("CARGO_PKG_VERSION"),
        comment_text(&arm.name),
        comment_text(&arm.id)
    );
    out.push_str(
        "# Publish it to a joint trajectory controller (ROS 2 Kilted or later):\n\
         #   ros2 topic pub --once /joint_trajectory_controller/joint_trajectory \\\n\
         #     trajectory_msgs/msg/JointTrajectory --yaml-file THIS_FILE\n\
         # Positions rad, velocities rad/s, accelerations rad/s^2; every move ends at rest.\n",
    );
    out.push_str("header:\n  stamp: {sec: 0, nanosec: 0}\n  frame_id: ''\n");
    let names: Vec<&str> = arm.joint_names.iter().map(String::as_str).chain(extra.iter().copied()).collect();
    let _ = writeln!(out, "joint_names: [{}]", names.join(", "));
    out.push_str("points:\n");
    let list = |out: &mut String, key: &str, values: &[f64], decimals: usize| {
        out.push_str(key);
        for (i, v) in values.iter().enumerate() {
            out.push_str(if i == 0 { "[" } else { ", " });
            push_fixed(out, *v, decimals);
        }
        out.push_str("]\n");
    };
    for (k, sample) in samples.iter().enumerate() {
        let (velocity, acceleration) = rates(samples, k);
        list(&mut out, "- positions: ", &sample.pose.axes()[..axes], POSITION_DECIMALS);
        list(&mut out, "  velocities: ", &velocity[..axes], RATE_DECIMALS);
        list(&mut out, "  accelerations: ", &acceleration[..axes], RATE_DECIMALS);
        let nanos = (sample.time_s * 1e9).round() as u64;
        let _ = writeln!(
            out,
            "  time_from_start: {{sec: {}, nanosec: {}}}",
            nanos / 1_000_000_000,
            nanos % 1_000_000_000
        );
    }
    out
}

/// Velocity and acceleration of every axis at sample `k`: of the quadratic through samples
/// `k − 1`, `k`, `k + 1`; 0 at the first sample and at the end of a move.
fn rates(samples: &[MotionSample], k: usize) -> ([f64; AXES], [f64; AXES]) {
    let rest = ([0.0; AXES], [0.0; AXES]);
    let (Some(before), Some(after)) = (k.checked_sub(1).map(|i| &samples[i]), samples.get(k + 1)) else {
        return rest;
    };
    let here = &samples[k];
    let (h0, h1) = (here.time_s - before.time_s, after.time_s - here.time_s);
    if after.segment != here.segment || h0 <= 0.0 || h1 <= 0.0 {
        return rest;
    }
    let (p0, p1, p2) = (before.pose.axes(), here.pose.axes(), after.pose.axes());
    let mut velocity = [0.0; AXES];
    let mut acceleration = [0.0; AXES];
    for j in 0..AXES {
        let (d0, d1) = ((p1[j] - p0[j]) / h0, (p2[j] - p1[j]) / h1);
        velocity[j] = (d1 * h0 + d0 * h1) / (h0 + h1);
        acceleration[j] = 2.0 * (d1 - d0) / (h0 + h1);
    }
    (velocity, acceleration)
}
