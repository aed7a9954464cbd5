//! The settings of one evaluation, as plain data: the CLI builds it, the pipeline reads it, and
//! `metrics.json` records it so a run can be reproduced.

use std::path::PathBuf;
use std::sync::Arc;

use serde::{Serialize, Serializer};

use crate::cut::DEFAULT_ON_PLANE_EPSILON;
use crate::export::program::ProgramChoice;
use crate::mesh::Axis;
use crate::path::DEFAULT_SPACING;
use crate::plane::PlaneMethod;
use crate::robot::cell::{ObjectSize, Positioner, Units, TILT_TURN, TURNTABLE};
use crate::robot::IkMethod;
use crate::robot::{Robot, DEFAULT_CUT_ACCEL, DEFAULT_CUT_SPEED, DEFAULT_IK_MAX_SWEEPS, DEFAULT_IK_TOL};

/// Everything the per-object pipeline needs to know. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct EvalConfig {
    /// How the halving plane is chosen.
    pub plane: PlaneMethod,
    /// Seed for the seeded searches (`box`).
    pub seed: u64,
    /// Vertices nearer the plane than this fraction of the object's size count as on it.
    pub on_plane_epsilon: f64,
    /// The robot stage; `None` skips it (`--no-robot`).
    pub robot: Option<RobotSettings>,
    /// Where to write the per-object halves, loops, path and joints (`--export`).
    #[serde(skip)]
    pub export_dir: Option<PathBuf>,
    /// Input files over this many MB are refused before they are read (`--max-input-mb`).
    pub max_input_mb: u64,
    /// The files' up axis (`--up`); `None`: each format's own (y for glTF, z for the rest).
    pub up: Option<Axis>,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self {
            plane: PlaneMethod::Exact,
            seed: DEFAULT_SEED,
            on_plane_epsilon: DEFAULT_ON_PLANE_EPSILON,
            robot: Some(RobotSettings::default()),
            export_dir: None,
            max_input_mb: crate::mesh::DEFAULT_MAX_INPUT_MB,
            up: None,
        }
    }
}

/// The robot scene and the tracking settings, validated and in SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct RobotSettings {
    /// The arm with its needle (recorded by id, name, family and needle length).
    #[serde(serialize_with = "arm_record")]
    pub arm: Arc<Robot>,
    /// How big the placed object is.
    pub size: ObjectSize,
    /// Where the object's centroid goes in the robot base frame, metres.
    pub at: [f64; 3],
    /// Largest step between cut targets, metres.
    pub spacing: f64,
    /// CCD stops when the tip is this close to the target, metres.
    pub ik_tol: f64,
    /// CCD sweeps per target at most.
    pub ik_max_sweeps: u64,
    /// Which solver's answers the robot executes.
    pub ik: IkMethod,
    /// How the object's centre and yaw are chosen.
    pub placement: PlacementMode,
    /// What holds the object.
    pub positioner: Positioner,
    /// Largest allowed angle between the needle and the into-material direction, radians (0 means
    /// within 0.1°).
    #[serde(rename = "max_tilt_rad")]
    pub max_tilt: f64,
    /// Tip speed of the straight moves with the needle in the material, m/s; a move is slower
    /// where a joint's speed limit needs it.
    #[serde(rename = "cut_speed_m_s")]
    pub cut_speed: f64,
    /// Largest tip acceleration along those moves, m/s².
    #[serde(rename = "cut_accel_m_s2")]
    pub cut_accel: f64,
    /// The programs `--export` writes (`--program`): about the files, not the evaluation.
    #[serde(skip)]
    pub programs: ProgramChoice,
}

/// The arm as `metrics.json` records it.
fn arm_record<S: Serializer>(arm: &Arc<Robot>, s: S) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct Arm<'a> {
        id: &'a str,
        name: &'a str,
        kinematics: &'static str,
        tool_length: f64,
        /// [x, y, z] m and [rx, ry, rz] °: only when the needle is mounted off the flange centre,
        /// so the records of runs without one are unchanged.
        #[serde(skip_serializing_if = "Option::is_none")]
        tool_offset: Option<([f64; 3], [f64; 3])>,
    }
    let offset = arm.tool.offset;
    let tool_offset = (!offset.is_zero()).then_some((offset.xyz, offset.rxyz_deg));
    Arm {
        id: &arm.id,
        name: &arm.name,
        kinematics: arm.ik.family(),
        tool_length: arm.tool.length,
        tool_offset,
    }
    .serialize(s)
}

/// How the object is placed in front of the robot.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum PlacementMode {
    /// The centroid at `at`, not turned.
    Fixed,
    /// The centre and yaw with the largest robust feasible share.
    #[default]
    Auto,
}

impl PlacementMode {
    /// Lower-case name, as on the command line.
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Auto => "auto",
        }
    }
}

/// Default largest needle tilt from the into-material direction, degrees: 0, the exact direction
/// (within 0.1°).
pub(crate) const DEFAULT_MAX_TILT_DEG: f64 = 0.0;

/// Default seed of the seeded searches and shapes.
pub(crate) const DEFAULT_SEED: u64 = 1;

/// Default object size: 0.15 m, a hand-sized object that the default arm (reach 0.58 m) can circle.
pub(crate) const DEFAULT_SIZE: f64 = 0.15;

impl Default for RobotSettings {
    fn default() -> Self {
        let arm = Robot::default();
        Self {
            at: arm.object_centre.into(),
            arm: Arc::new(arm),
            size: ObjectSize::Fit(DEFAULT_SIZE),
            spacing: DEFAULT_SPACING,
            ik_tol: DEFAULT_IK_TOL,
            ik_max_sweeps: DEFAULT_IK_MAX_SWEEPS,
            ik: IkMethod::default(),
            placement: PlacementMode::default(),
            positioner: Positioner::default(),
            max_tilt: DEFAULT_MAX_TILT_DEG.to_radians(),
            cut_speed: DEFAULT_CUT_SPEED,
            cut_accel: DEFAULT_CUT_ACCEL,
            programs: ProgramChoice::default(),
        }
    }
}

impl RobotSettings {
    /// Whether the whole placed object lies within the arm's reach with its needle (its
    /// farthest point, taken as `size / 2` from the centroid, measured from the shoulder). Of an
    /// object kept at its own size only the centroid is checked: the rest is each target's
    /// `reach`.
    pub(crate) fn check_reach(&self) -> Result<(), String> {
        let half = match self.size {
            ObjectSize::Fit(size) => size / 2.0,
            ObjectSize::Keep { .. } => 0.0,
        };
        let far = (nalgebra::Point3::from(self.at) - self.arm.shoulder()).norm() + half;
        let reach = self.arm.max_tip_reach();
        if far > reach {
            return Err(format!(
                "--at {},{},{} with --size {} puts the object up to {far:.3} m from the shoulder, beyond the \
                 {}'s reach of {reach:.3} m with a {} m needle",
                self.at[0], self.at[1], self.at[2], self.size, self.arm.name, self.arm.tool.length
            ));
        }
        Ok(())
    }
}

/// Named choices read from and written as their lower-case names (`auto`, `turntable`, `ccd`).
macro_rules! named_choice {
    ($type:ty, $what:literal, [$($variant:ident),+]) => {
        impl std::fmt::Display for $type {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl std::str::FromStr for $type {
            type Err = String;

            fn from_str(s: &str) -> Result<Self, String> {
                [$(<$type>::$variant),+].into_iter().find(|v| v.as_str() == s).ok_or_else(|| {
                    let names: Vec<&str> = [$(<$type>::$variant),+].iter().map(|v| v.as_str()).collect();
                    format!("unknown {} '{s}'; use {}", $what, names.join(" or "))
                })
            }
        }
    };
}

named_choice!(PlacementMode, "placement", [Fixed, Auto]);

impl std::fmt::Display for Positioner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Positioner {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        [Positioner::None, TURNTABLE, TILT_TURN]
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| format!("unknown positioner '{s}'; use none, turntable or tilt-turn"))
    }
}
named_choice!(IkMethod, "IK method", [Analytic, Ccd]);
named_choice!(Units, "unit", [M, Cm, Mm, In]);
