//! The settings of one evaluation, as plain data: the CLI builds it, the pipeline reads it, and
//! `metrics.json` records it so a run can be reproduced.

use std::path::PathBuf;

use serde::Serialize;

use crate::cut::DEFAULT_ON_PLANE_EPSILON;
use crate::mesh::Axis;
use crate::path::DEFAULT_SPACING;
use crate::plane::PlaneMethod;
use crate::robot::IkMethod;
use crate::robot::{
    max_tip_reach, DEFAULT_CUT_SPEED, DEFAULT_IK_MAX_SWEEPS, DEFAULT_IK_TOL, DEFAULT_OBJECT_CENTRE,
    DEFAULT_TOOL_LENGTH, SHOULDER,
};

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

/// The robot scene and the tracking settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct RobotSettings {
    /// How big the placed object is.
    pub size: ObjectSize,
    /// Where the object's centroid goes in the robot base frame, metres.
    pub at: [f64; 3],
    /// Needle length along the flange z axis, metres.
    pub tool_length: f64,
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
    /// Largest allowed angle between the needle and the into-material direction, degrees (0 means
    /// within 0.1°).
    pub max_tilt_deg: f64,
    /// Tip speed of the straight moves with the needle in the material, mm/s; a move is slower
    /// where a joint's speed limit needs it.
    pub cut_speed_mm_s: f64,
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

/// What holds the object.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Positioner {
    /// A fixed table.
    #[default]
    None,
    /// A turntable about the vertical through the object's centroid (a seventh axis).
    Turntable,
}

/// How big the object is in the cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub(crate) enum ObjectSize {
    /// Scaled so that its largest bounding-box edge is this many metres (`--size M`).
    Fit(f64),
    /// The file's own size, one file unit being one `keep` (`--size keep --units U`).
    Keep { keep: Units },
}

impl ObjectSize {
    /// Metres per file unit for an object whose largest bounding-box edge is `extent` file units.
    pub(crate) fn scale(self, extent: f64) -> f64 {
        match self {
            Self::Fit(size) if extent > 0.0 => size / extent,
            Self::Fit(_) => 1.0,
            Self::Keep { keep } => keep.metres(),
        }
    }
}

impl std::fmt::Display for ObjectSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Fit(size) => write!(f, "{size}"),
            Self::Keep { .. } => f.write_str("keep"),
        }
    }
}

/// What one file unit is, for `--size keep`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Units {
    /// Metres (what exporters of real-size models write).
    #[default]
    M,
    /// Centimetres.
    Cm,
    /// Millimetres (most CAD parts).
    Mm,
    /// Inches.
    In,
}

impl Units {
    /// Lower-case name, as on the command line.
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Self::M => "m",
            Self::Cm => "cm",
            Self::Mm => "mm",
            Self::In => "in",
        }
    }

    /// Metres in one unit.
    pub(crate) fn metres(self) -> f64 {
        match self {
            Self::M => 1.0,
            Self::Cm => 0.01,
            Self::Mm => 0.001,
            Self::In => 0.0254,
        }
    }
}

/// Default largest needle tilt from the into-material direction, degrees: 0, the exact direction
/// (within 0.1°).
pub(crate) const DEFAULT_MAX_TILT_DEG: f64 = 0.0;

/// Default seed of the seeded searches and shapes.
pub(crate) const DEFAULT_SEED: u64 = 1;

/// Default object size: 0.15 m, a hand-sized object that the IRB 120 (reach 0.58 m) can circle.
pub(crate) const DEFAULT_SIZE: f64 = 0.15;

impl Default for RobotSettings {
    fn default() -> Self {
        Self {
            size: ObjectSize::Fit(DEFAULT_SIZE),
            at: DEFAULT_OBJECT_CENTRE,
            tool_length: DEFAULT_TOOL_LENGTH,
            spacing: DEFAULT_SPACING,
            ik_tol: DEFAULT_IK_TOL,
            ik_max_sweeps: DEFAULT_IK_MAX_SWEEPS,
            ik: IkMethod::default(),
            placement: PlacementMode::default(),
            positioner: Positioner::default(),
            max_tilt_deg: DEFAULT_MAX_TILT_DEG,
            cut_speed_mm_s: DEFAULT_CUT_SPEED * 1e3,
        }
    }
}

impl RobotSettings {
    /// Whether the whole placed object lies within the IRB 120's reach with this needle (its
    /// farthest point, taken as `size / 2` from the centroid, measured from the shoulder). Of an
    /// object kept at its own size only the centroid is checked: the rest is each target's
    /// `reach`.
    pub(crate) fn check_reach(&self) -> Result<(), String> {
        let half = match self.size {
            ObjectSize::Fit(size) => size / 2.0,
            ObjectSize::Keep { .. } => 0.0,
        };
        let far = (nalgebra::Point3::from(self.at) - SHOULDER).norm() + half;
        let reach = max_tip_reach(self.tool_length);
        if far > reach {
            return Err(format!(
                "--at {},{},{} with --size {} puts the object up to {far:.3} m from the shoulder, beyond the \
                 IRB 120's reach of {reach:.3} m with a {} m needle",
                self.at[0], self.at[1], self.at[2], self.size, self.tool_length
            ));
        }
        Ok(())
    }
}

impl Positioner {
    /// Lower-case name, as on the command line.
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Turntable => "turntable",
        }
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
named_choice!(Positioner, "positioner", [None, Turntable]);
named_choice!(IkMethod, "IK method", [Analytic, Ccd]);
named_choice!(Units, "unit", [M, Cm, Mm, In]);
