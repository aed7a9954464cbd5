//! Programs a robot cell runs, written from the executed motion (`--program`): RAPID for ABB
//! arms ([`rapid`]), URScript for UR arms ([`urscript`]), a ROS `JointTrajectory` for any arm
//! ([`ros`]). The motion is a chain of moves from rest to rest; a program gives each its end and
//! its planned duration: a straight move as a linear move to the needle tip's pose (the needle is
//! the tool: TCP at the tip, z along it), a joint move as its end joints, a positioner's turn as
//! its axes. The trajectory carries every sample. Nothing from the input is pasted into a program
//! as is: names come from [`names`], and the tests read each program back with [`read`] and
//! [`replay`] it against the plan.

pub(crate) mod names;
pub(crate) mod rapid;
pub mod read;
pub mod replay;
pub(crate) mod ros;
pub(crate) mod urscript;

use std::path::Path;

use anyhow::Result;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::files::write_replacing;
use crate::robot::cell::{Placement, Positioner};
use crate::robot::track::MotionSample;
use crate::robot::{Joints, Robot};

/// A program language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Language {
    /// ABB RAPID, `<object>.mod`.
    Rapid,
    /// Universal Robots' URScript, `<object>.script`.
    UrScript,
    /// A ROS `trajectory_msgs/JointTrajectory` as YAML, `<object>.trajectory.yaml`.
    Ros,
}

impl Language {
    /// The name `--program` takes.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Rapid => "rapid",
            Self::UrScript => "urscript",
            Self::Ros => "ros",
        }
    }

    /// What follows the object's stem in the file's name.
    pub fn suffix(self) -> &'static str {
        match self {
            Self::Rapid => ".mod",
            Self::UrScript => ".script",
            Self::Ros => ".trajectory.yaml",
        }
    }

    /// The language `--program auto` writes for `arm`: RAPID for an ABB arm, URScript for a
    /// Universal Robots arm, a ROS trajectory for any other.
    pub fn native(arm: &Robot) -> Self {
        match arm.vendor.as_deref() {
            Some("ABB") => Self::Rapid,
            Some("Universal Robots") => Self::UrScript,
            _ => Self::Ros,
        }
    }
}

/// Which programs `--program` asks for: the listed languages, and with `auto` the arm's own.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ProgramChoice {
    /// The arm's own language (`auto`).
    pub native: bool,
    /// RAPID, URScript, ROS asked for by name.
    pub named: [bool; 3],
}

impl Default for ProgramChoice {
    /// `auto`.
    fn default() -> Self {
        Self { native: true, named: [false; 3] }
    }
}

/// The languages, in the order of [`ProgramChoice::named`].
const LANGUAGES: [Language; 3] = [Language::Rapid, Language::UrScript, Language::Ros];

impl ProgramChoice {
    /// Nothing (`none`).
    pub const NONE: Self = Self { native: false, named: [false; 3] };

    /// The languages written for `arm`, each once, in a fixed order.
    pub fn languages(&self, arm: &Robot) -> Vec<Language> {
        let native = Language::native(arm);
        LANGUAGES
            .iter()
            .zip(self.named)
            .filter(|&(&language, named)| named || (self.native && language == native))
            .map(|(&language, _)| language)
            .collect()
    }

    /// Whether `arm` can run every language asked for by name: RAPID's confdata names a
    /// spherical-wrist (opw) arm's configuration, and URScript runs on UR arms only.
    pub fn check(&self, arm: &Robot) -> Result<(), String> {
        let family = arm.ik.family();
        let [rapid, urscript, _] = self.named;
        if rapid && family != "opw" {
            return Err(format!(
                "rapid needs a spherical-wrist arm (kinematics opw), whose configuration RAPID's confdata \
                 names; the {} is kinematics {family}: give urscript or ros",
                arm.name
            ));
        }
        if urscript && family != "ur" {
            return Err(format!(
                "urscript runs on Universal Robots arms (kinematics ur); the {} is kinematics {family}: give \
                 rapid or ros",
                arm.name
            ));
        }
        Ok(())
    }
}

impl std::str::FromStr for ProgramChoice {
    type Err = String;

    /// A comma-separated list of `rapid`, `urscript`, `ros`, `auto`, or `none` alone.
    fn from_str(s: &str) -> Result<Self, String> {
        let mut choice = Self::NONE;
        let words: Vec<&str> = s.split(',').map(str::trim).collect();
        for word in &words {
            match *word {
                "auto" => choice.native = true,
                "none" if words.len() == 1 => {}
                "none" => return Err(format!("'{s}': none means no program, so it stands alone")),
                name => match LANGUAGES.iter().position(|l| l.as_str() == name) {
                    Some(i) => choice.named[i] = true,
                    None => {
                        return Err(format!(
                            "unknown program '{}' in '{s}'; give a comma-separated list of rapid, urscript, \
                             ros and auto (the arm's own: RAPID for ABB, URScript for UR, else ROS), or none",
                            name.escape_default()
                        ))
                    }
                },
            }
        }
        Ok(choice)
    }
}

impl std::fmt::Display for ProgramChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut words: Vec<&str> = self.native.then_some("auto").into_iter().collect();
        words.extend(LANGUAGES.iter().zip(self.named).filter(|(_, on)| *on).map(|(l, _)| l.as_str()));
        if words.is_empty() {
            words.push("none");
        }
        f.write_str(&words.join(","))
    }
}

/// What a program needs besides the motion: the arm with its needle, where the object is, what
/// holds it, and the cut's speed.
pub(crate) struct ProgramCell<'a> {
    /// The object's name (escaped wherever it is written).
    pub(crate) object: &'a str,
    /// The arm.
    pub(crate) arm: &'a Robot,
    /// The object's frame in the robot frame (RAPID's work object).
    pub(crate) placement: &'a Placement,
    /// What holds the object.
    pub(crate) positioner: Positioner,
    /// Tip speed and acceleration of straight moves, m/s and m/s².
    pub(crate) cut_speed: f64,
    pub(crate) cut_accel: f64,
}

/// How a controller makes one move.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum MoveKind {
    /// Straight in Cartesian space (RAPID `MoveL`, URScript `movel`).
    Linear,
    /// A line in joint space (`MoveAbsJ`, `movej`).
    Joint,
    /// The positioner alone, the arm at rest.
    Positioner,
}

/// One move of the executed motion: from the end of the move before, at rest, to `end`, at rest.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Move<'a> {
    /// How the controller makes it.
    pub(crate) kind: MoveKind,
    /// Its last sample (the move's `kind` name and number are there).
    pub(crate) end: &'a MotionSample,
    /// Planned duration, seconds.
    pub(crate) duration: f64,
    /// Whether its kind (`cut`, `transit`, …) differs from the move's before: where a program
    /// says in a comment what follows.
    pub(crate) new_kind: bool,
}

/// The moves of `samples` (the motion's first sample is the start, at home), in order.
pub(crate) fn moves(samples: &[MotionSample]) -> Vec<Move<'_>> {
    let mut moves: Vec<Move> = Vec::new();
    let Some(mut start) = samples.first() else { return moves };
    for (k, sample) in samples.iter().enumerate().skip(1) {
        if samples.get(k + 1).is_some_and(|next| next.segment == sample.segment) {
            continue;
        }
        let kind = if sample.straight {
            MoveKind::Linear
        } else if sample.pose.q == start.pose.q && sample.pose.positioner != start.pose.positioner {
            MoveKind::Positioner
        } else {
            MoveKind::Joint
        };
        let (duration, new_kind) = (sample.time_s - start.time_s, sample.kind != start.kind);
        moves.push(Move { kind, end: sample, duration, new_kind });
        start = sample;
    }
    moves
}

/// The controller's tool frame (the needle: origin at the tip, z along it) of `q`, robot frame.
pub(crate) fn tool_pose(arm: &Robot, q: &Joints) -> Isometry3<f64> {
    arm.chain.flange(q) * controller_flange(arm) * needle(arm)
}

/// The controller's flange frame in the DH flange frame.
pub fn controller_flange(arm: &Robot) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), arm.flange_turn),
    )
}

/// The needle's frame (tip, z along it) in the controller's flange frame: what `tooldata` and
/// `set_tcp` say.
pub fn needle(arm: &Robot) -> Isometry3<f64> {
    arm.tool.in_controller_flange()
}

/// `x` with `decimals` digits after the point, and no sign on a zero.
pub(crate) fn fixed(x: f64, decimals: usize) -> String {
    let mut text = String::new();
    push_fixed(&mut text, x, decimals);
    text
}

/// Appends [`fixed`]`(x, decimals)` to `out`. A trajectory writes tens of millions of numbers, so
/// `x` is rounded to an integer count of the last digit and that integer is written: 3 times as
/// fast as `format!("{x:.9}")`, and the same digits but in a tie's rounding, within half the last
/// digit either way.
pub(crate) fn push_fixed(out: &mut String, x: f64, decimals: usize) {
    use std::fmt::Write as _;
    let scaled = (x * 10f64.powi(decimals as i32)).round();
    if decimals > 15 || scaled.is_nan() || scaled.abs() >= 1e15 {
        let start = out.len();
        let _ = write!(out, "{x:.decimals$}");
        if out[start..].starts_with('-') && out[start + 1..].bytes().all(|b| b == b'0' || b == b'.') {
            out.remove(start);
        }
        return;
    }
    let count = scaled as i64;
    let unit = 10u64.pow(decimals as u32);
    let (whole, part) = (count.unsigned_abs() / unit, count.unsigned_abs() % unit);
    let sign = if count < 0 { "-" } else { "" };
    let _ = if decimals == 0 {
        write!(out, "{sign}{whole}")
    } else {
        write!(out, "{sign}{whole}.{part:0decimals$}")
    };
}

/// Writes the programs `choice` asks for of the motion `samples` into `dir`, named after `stem`.
pub(crate) fn export_programs(
    dir: &Path,
    stem: &str,
    cell: &ProgramCell,
    samples: &[MotionSample],
    choice: &ProgramChoice,
) -> Result<()> {
    for language in choice.languages(cell.arm) {
        let text = match language {
            Language::Rapid => rapid::program(cell, samples),
            Language::UrScript => urscript::program(cell, samples),
            Language::Ros => ros::trajectory(cell, samples),
        };
        write_replacing(&dir.join(format!("{stem}{}", language.suffix())), text.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
