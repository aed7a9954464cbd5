//! RAPID for ABB controllers (`<object>.mod`): one module with the needle as `tooldata`, the
//! object's frame as the `wobjdata` its targets are given in, and `main` making the moves one
//! instruction each, every target a literal, in order. Literals rather than a `CONST` array
//! walked by a loop: each line is one move a reader can find, touch up or step through in
//! RobotStudio, and an error names its line. The shipped objects need at most a few hundred
//! moves (the motion's dense samples are the controller's interpolation), far below the 5,000
//! lines a module at which RoboDK splits a program, so one module holds every program here.
//!
//! A straight move is `MoveL` to the needle tip's `robtarget` (mm, quaternion `[w, x, y, z]`,
//! confdata of the planned branch, the positioner's axes as `eax_a`, `eax_b` in degrees); a
//! move outside the material is `MoveAbsJ` to its joints (degrees); every move ends at rest
//! (`fine`, as the timing assumes) and `\T` is its planned duration. Confdata: cf1, cf4, cf6 the
//! quadrant `floor(q / 90°)` of axes 1, 4 and 6; cfx = 4·rear + 2·behind + flip, where rear is
//! the wrist centre behind axis 1, behind is the wrist centre behind the lower arm (the line
//! from axis 2 to axis 3, seen in the arm's plane) and flip is axis 5 negative. `ConfL \On`
//! makes the controller keep that configuration, so it takes the planned branch.

use nalgebra::{Isometry3, Point3, Vector3};

use super::names::{comment_text, program_name};
use super::{fixed, moves, needle, tool_pose, MoveKind, ProgramCell};
use crate::robot::cell::Positioner;
use crate::robot::track::MotionSample;
use crate::robot::{Joints, Robot};

/// Digits after the point: positions in mm, quaternions, angles in degrees, times in s.
const MM_DECIMALS: usize = 6;
const QUATERNION_DECIMALS: usize = 9;
const DEGREE_DECIMALS: usize = 6;
const TIME_DECIMALS: usize = 6;

/// An external axis that is not there.
pub(crate) const NO_AXIS: &str = "9E+09";

/// Mass of the needle and its holder, kg, and its centre of gravity halfway along the needle:
/// tooldata needs a positive load; a user sets the real tool's.
const TOOL_MASS_KG: f64 = 0.1;

/// The RAPID module of the motion `samples`.
pub(crate) fn program(cell: &ProgramCell, samples: &[MotionSample]) -> String {
    let arm = cell.arm;
    let name = program_name(cell.object);
    let wobj = cell.placement.isometry();
    let mut out = String::new();
    let mut line = |text: &str| {
        out.push_str(text);
        out.push('\n');
    };
    line(&format!("MODULE {name}"));
    for text in header(cell) {
        line(&format!("  ! {text}"));
    }
    // The tool's centre of gravity: the needle's middle.
    let tool = needle(arm);
    let middle = (tool * Point3::new(0.0, 0.0, -arm.tool.length / 2.0)).coords * 1e3;
    let middle = middle.map(|v| fixed(v, MM_DECIMALS));
    line(&format!(
        "  PERS tooldata tNeedle := [TRUE, {}, [{TOOL_MASS_KG}, [{}, {}, {}], [1, 0, 0, 0], 0, 0, 0]];",
        pose(&tool),
        middle.x,
        middle.y,
        middle.z
    ));
    line(&format!(
        "  PERS wobjdata wObject := [FALSE, TRUE, \"\", {}, [[0, 0, 0], [1, 0, 0, 0]]];",
        pose(&wobj)
    ));
    line(&format!("  CONST speeddata vCut := [{}, 500, 5000, 1000];", fixed(cell.cut_speed * 1e3, 3)));
    line("  PROC main()");
    line("    ConfJ \\On;");
    line("    ConfL \\On;");
    if let Some(start) = samples.first() {
        line("    ! Start at home, at a moderate speed from wherever the arm is.");
        line(&format!(
            "    MoveAbsJ {} \\NoEOffs, v100, fine, tNeedle \\WObj:=wObject;",
            jointtarget(cell, start)
        ));
    }
    for m in moves(samples) {
        if m.new_kind {
            line(&format!("    ! {}: move {}", m.end.kind, m.end.segment));
        }
        let time = fixed(m.duration, TIME_DECIMALS);
        match m.kind {
            MoveKind::Linear => line(&format!(
                "    MoveL {}, vCut \\T:={time}, fine, tNeedle \\WObj:=wObject;",
                robtarget(cell, &wobj, m.end)
            )),
            MoveKind::Joint | MoveKind::Positioner => line(&format!(
                "    MoveAbsJ {} \\NoEOffs, v1000 \\T:={time}, fine, tNeedle \\WObj:=wObject;",
                jointtarget(cell, m.end)
            )),
        }
    }
    line("  ENDPROC");
    line("ENDMODULE");
    out
}

/// The module's opening comment lines.
fn header(cell: &ProgramCell) -> Vec<String> {
    let mut lines = vec![
        format!(
            "{}: the cut planned by cutsim {} for the {} (robot {}).",
            comment_text(cell.object),
            env!("CARGO_PKG_VERSION"),
            comment_text(&cell.arm.name),
            comment_text(&cell.arm.id)
        ),
        "Load it in RobotStudio or on the controller and run main.".into(),
        "Tool tNeedle: TCP at the needle tip, z along the needle. Work object wObject: the".into(),
        "object's frame (its volume centroid, turned by the placement's yaw), in the base frame.".into(),
        "MoveL: the straight moves in the material (cut, back, plunge, retract) at vCut;".into(),
        "MoveAbsJ: the moves outside it. Every move ends at rest (fine); \\T is its planned".into(),
        "duration in s. Confdata is the planned branch's (ConfL \\On keeps it).".into(),
    ];
    match cell.positioner {
        Positioner::None => {}
        Positioner::Turntable { .. } => lines.push(
            "eax_a: the turntable's turn, degrees (not coordinated: wObject is the object at turn 0).".into(),
        ),
        Positioner::TiltTurn { .. } => lines.push(
            "eax_a, eax_b: the positioner's tilt and turn, degrees (not coordinated: wObject is the object at 0, 0)."
                .into(),
        ),
    }
    lines
}

/// `[[x, y, z], [q1, q2, q3, q4]]` of `pose`, mm, the quaternion with `q1 = w ≥ 0`.
fn pose(pose: &Isometry3<f64>) -> String {
    format!("[{}]", pose_fields(pose))
}

/// `[x, y, z], [q1, q2, q3, q4]`: [`pose`] without its brackets.
fn pose_fields(pose: &Isometry3<f64>) -> String {
    let t = pose.translation.vector * 1e3;
    let q = pose.rotation.into_inner();
    let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
    let qs = [q.w, q.i, q.j, q.k].map(|v| fixed(sign * v, QUATERNION_DECIMALS));
    format!(
        "[{}, {}, {}], [{}]",
        fixed(t.x, MM_DECIMALS),
        fixed(t.y, MM_DECIMALS),
        fixed(t.z, MM_DECIMALS),
        qs.join(", ")
    )
}

/// The positioner's axes as RAPID's six external axes, degrees, `9E+09` where there is none.
fn external_axes(cell: &ProgramCell, sample: &MotionSample) -> String {
    let used = match cell.positioner {
        Positioner::None => 0,
        Positioner::Turntable { .. } => 1,
        Positioner::TiltTurn { .. } => 2,
    };
    let axes: Vec<String> = (0..6)
        .map(|i| {
            if i < used {
                fixed(sample.pose.positioner[i].to_degrees(), DEGREE_DECIMALS)
            } else {
                NO_AXIS.to_owned()
            }
        })
        .collect();
    format!("[{}]", axes.join(", "))
}

/// `[[j1, …, j6], [eax_a, …, eax_f]]`, degrees.
fn jointtarget(cell: &ProgramCell, sample: &MotionSample) -> String {
    let joints: Vec<String> = sample.pose.q.iter().map(|q| fixed(q.to_degrees(), DEGREE_DECIMALS)).collect();
    format!("[[{}], {}]", joints.join(", "), external_axes(cell, sample))
}

/// `[[x, y, z], [q1, q2, q3, q4], [cf1, cf4, cf6, cfx], [eax_a, …, eax_f]]` of the needle tip at
/// `sample`, in the work object `wobj`.
fn robtarget(cell: &ProgramCell, wobj: &Isometry3<f64>, sample: &MotionSample) -> String {
    let tip = wobj.inverse() * tool_pose(cell.arm, &sample.pose.q);
    let conf = confdata(cell.arm, &sample.pose.q).map(|c| c.to_string());
    format!("[{}, [{}], {}]", pose_fields(&tip), conf.join(", "), external_axes(cell, sample))
}

/// ABB's configuration `[cf1, cf4, cf6, cfx]` of the joints `q` of a spherical-wrist arm (see the
/// module's opening).
pub(crate) fn confdata(arm: &Robot, q: &Joints) -> [i32; 4] {
    let quadrant = |q: f64| (q.to_degrees() / 90.0).floor() as i32;
    [quadrant(q[0]), quadrant(q[3]), quadrant(q[5]), cfx(arm, q)]
}

/// cfx of `q`: 4·rear + 2·behind + flip.
fn cfx(arm: &Robot, q: &Joints) -> i32 {
    let frames = arm.chain.forward(q);
    let at = |i: usize| frames.frames[i].translation.vector;
    let (shoulder, elbow, wrist) = (at(1), at(2), at(4));
    let forward = Vector3::new(q[0].cos(), q[0].sin(), 0.0);
    let rear = wrist.dot(&forward) < 0.0;
    // In the arm's plane (forward, up): the lower arm u and the wrist centre v from axis 2.
    let (u, v) = (elbow - shoulder, wrist - shoulder);
    let behind = u.dot(&forward) * v.z - u.z * v.dot(&forward) > 0.0;
    let flip = q[4] < 0.0;
    4 * i32::from(rear) + 2 * i32::from(behind) + i32::from(flip)
}
