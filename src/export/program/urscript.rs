//! URScript for Universal Robots controllers (`<object>.script`): one program (`def … end`)
//! that sets the needle as the TCP and makes the moves one call each. Every straight move is
//! `movel` to the needle tip's literal pose in the base frame, `p[x, y, z, rx, ry, rz]` (metres
//! and a rotation vector), so a reader sees each pose as the controller will; every move outside
//! the material is `movej` to its joints (radians). Every move ends at rest (`r=0`, as the timing
//! assumes) and `t` is its planned duration, within the `a` and `v` given. A positioner is not
//! the UR controller's: its moves call `move_positioner`, which waits for the planned time until
//! a user puts the command of the positioner's own controller in it.

use super::names::{comment_text, program_name};
use super::{fixed, moves, needle, tool_pose, MoveKind, ProgramCell};
use crate::robot::cell::Positioner;
use crate::robot::track::MotionSample;
use nalgebra::Isometry3;

/// Digits after the point of metres, radians and seconds.
const DECIMALS: usize = 10;
const TIME_DECIMALS: usize = 6;

/// The URScript program of the motion `samples`.
pub(crate) fn program(cell: &ProgramCell, samples: &[MotionSample]) -> String {
    let arm = cell.arm;
    let name = program_name(cell.object);
    let mut out = String::new();
    let mut line = |text: &str| {
        out.push_str(text);
        out.push('\n');
    };
    line(&format!("def {name}():"));
    line(&format!(
        "  # {}: the cut planned by cutsim {} for the {} (robot {}).",
        comment_text(cell.object),
        env!("CARGO_PKG_VERSION"),
        comment_text(&arm.name),
        comment_text(&arm.id)
    ));
    for text in [
        "Send it to the controller's port 30002 (URSim's too), or run it as a script in PolyScope.",
        "TCP: the needle tip, z along the needle. movel: the straight moves in the material (cut,",
        "back, plunge, retract) to the tip's pose in the base frame, m and rotation vector; movej: the",
        "moves outside it, joints in rad. Every move ends at rest (r=0); t is its planned duration, s.",
    ] {
        line(&format!("  # {text}"));
    }
    line(&format!("  set_tcp({})", ur_pose(&needle(arm))));
    if cell.positioner != Positioner::None {
        line("  def move_positioner(q7, q8, t):");
        line("    # The positioner's axes q7, q8 (rad; a turntable has q7 only), reached in t s: put the");
        line("    # command of the positioner's controller here. As written it waits for the planned time.");
        line("    sleep(t)");
        line("  end");
    }
    let slowest =
        |f: fn(&crate::robot::DhJoint) -> f64| arm.chain.joints.iter().map(f).fold(f64::INFINITY, f64::min);
    let (joint_accel, joint_speed) = (fixed(slowest(|j| j.accel), 6), fixed(slowest(|j| j.speed), 6));
    let (cut_accel, cut_speed) = (fixed(cell.cut_accel, 6), fixed(cell.cut_speed, 6));
    if let Some(start) = samples.first() {
        line("  # Start at home, at a moderate speed from wherever the arm is.");
        line(&format!("  movej({}, a=0.5, v=0.5, r=0)", joints(start)));
    }
    for m in moves(samples) {
        if m.new_kind {
            line(&format!("  # {}: move {}", m.end.kind, m.end.segment));
        }
        let t = fixed(m.duration, TIME_DECIMALS);
        match m.kind {
            MoveKind::Linear => {
                line(&format!("  movel({}, a={cut_accel}, v={cut_speed}, t={t}, r=0)", tip_pose(cell, m.end)))
            }
            MoveKind::Joint => {
                line(&format!("  movej({}, a={joint_accel}, v={joint_speed}, t={t}, r=0)", joints(m.end)))
            }
            MoveKind::Positioner => {
                let [q7, q8] = m.end.pose.positioner.map(|q| fixed(q, DECIMALS));
                line(&format!("  move_positioner({q7}, {q8}, {t})"));
            }
        }
    }
    line("end");
    out
}

/// `[q1, …, q6]`, radians.
fn joints(sample: &MotionSample) -> String {
    let q: Vec<String> = sample.pose.q.iter().map(|q| fixed(*q, DECIMALS)).collect();
    format!("[{}]", q.join(", "))
}

/// `p[x, y, z, rx, ry, rz]` of the needle tip at `sample`, base frame.
fn tip_pose(cell: &ProgramCell, sample: &MotionSample) -> String {
    ur_pose(&tool_pose(cell.arm, &sample.pose.q))
}

/// `p[x, y, z, rx, ry, rz]` of `pose`: metres and a rotation vector.
fn ur_pose(pose: &Isometry3<f64>) -> String {
    let t = pose.translation.vector;
    let mut r = pose.rotation.scaled_axis();
    // A half turn has two rotation vectors, ±π·axis: the one whose first nonzero part is positive,
    // so that poses on a line read alike.
    let first = r.iter().copied().find(|v| v.abs() > 1e-9).unwrap_or(0.0);
    if (r.norm() - std::f64::consts::PI).abs() < 1e-9 && first < 0.0 {
        r = -r;
    }
    let values: Vec<String> = [t.x, t.y, t.z, r.x, r.y, r.z].iter().map(|v| fixed(*v, DECIMALS)).collect();
    format!("p[{}]", values.join(", "))
}
