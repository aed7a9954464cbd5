//! Arms as data: a TOML file gives the DH table with ranges, speeds and accelerations, the kinematic family whose
//! closed form solves it, the link capsules, the home pose, the base radius and where an object
//! goes by default, and optionally the needle's mount on the flange (`tool_offset`, which `--tool-offset`
//! replaces). The files of `robots/` are built in (`--robot NAME`); any other file is read by
//! path. Angles are degrees in the file (converted as `deg·π/180`), lengths metres; every value is
//! checked here, so the planner never sees a chain its solver cannot solve.

use std::f64::consts::PI;
use std::path::Path;
use std::sync::{Mutex, OnceLock};

use nalgebra::Point3;
use serde::Deserialize;

use super::dh::{DhChain, DhJoint, JointRange, Joints, JOINTS};
use super::ik::Kinematics;
use super::tool::{Tool, ToolOffset};
use super::{LinkCapsule, Robot};

include!(concat!(env!("OUT_DIR"), "/robots.rs"));

/// One arm file, as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmFile {
    /// Display name, maker and model.
    name: String,
    /// Kinematic family: `opw` or `ur`.
    kinematics: String,
    /// Who makes it (`ABB`, `Universal Robots`): which program `--program auto` writes.
    #[serde(default)]
    vendor: Option<String>,
    /// The controller's flange frame (ABB's tool0) is the DH flange frame turned by this about its
    /// z axis, degrees; what a program's poses are given in.
    #[serde(default)]
    flange_turn_deg: f64,
    /// The needle's mount, `[x, y, z]` metres or `[x, y, z, rx, ry, rz]` with degrees, in the
    /// controller's flange frame (see [`super::tool`]); the needle on the flange axis when absent.
    #[serde(default)]
    tool_offset: Option<Vec<f64>>,
    /// The built-in arm used when no `--robot` is given (exactly one built-in says so).
    #[serde(default)]
    default: bool,
    home_deg: [f64; JOINTS],
    base_radius: f64,
    object_centre: [f64; 3],
    joint: Vec<JointEntry>,
    capsule: Vec<CapsuleEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointEntry {
    name: String,
    /// The joint's name in the maker's ROS description (`joint_1`); the name with `_` for what is
    /// not a letter or digit when absent.
    #[serde(default)]
    ros_name: Option<String>,
    offset_deg: f64,
    d: f64,
    a: f64,
    alpha_deg: f64,
    range_deg: [f64; 2],
    speed_deg_s: f64,
    /// Read as an option so that a file without it is told which joint lacks it.
    accel_deg_s2: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CapsuleEntry {
    name: String,
    frame: usize,
    a: [f64; 3],
    b: [f64; 3],
    radius: f64,
}

fn rad(deg: f64) -> f64 {
    deg * PI / 180.0
}

/// Names of the built-in arms, sorted.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(name, _)| *name).collect()
}

impl Robot {
    /// The built-in arm `name` (a file stem of `robots/`) with a needle of `tool_length`.
    pub fn builtin(name: &str, tool_length: f64) -> Result<Self, String> {
        let (id, text) = BUILTIN.iter().find(|(n, _)| *n == name).ok_or_else(|| {
            format!(
                "unknown robot '{name}'; built in: {}, or give the path of a robot .toml file",
                builtin_names().join(", ")
            )
        })?;
        Self::from_toml(id, text, tool_length).map_err(|e| format!("built-in robot {id}: {e}"))
    }

    /// The built-in arm whose file says `default = true`, with a needle of `tool_length`.
    pub fn default_arm(tool_length: f64) -> Self {
        static DEFAULT: OnceLock<Robot> = OnceLock::new();
        let arm = DEFAULT.get_or_init(|| {
            let (id, text) = BUILTIN
                .iter()
                .find(|(_, text)| toml::from_str::<ArmFile>(text).is_ok_and(|f| f.default))
                .expect("a built-in arm says default = true");
            Self::from_toml(id, text, 0.0).expect("the built-in arms are valid (tested)")
        });
        let mut arm = arm.clone();
        arm.tool = Tool::new(tool_length, arm.tool.offset, arm.flange_turn);
        arm
    }

    /// The arm with its needle mounted at `offset` instead of where its file mounts it.
    pub fn with_tool_offset(mut self, offset: ToolOffset) -> Self {
        self.tool = Tool::new(self.tool.length, offset, self.flange_turn);
        self
    }

    /// `--robot`: a built-in name, or the path of a robot file (anything with a `/` or ending in
    /// `.toml`), with a needle of `tool_length`.
    pub fn named_or_file(spec: &str, tool_length: f64) -> Result<Self, String> {
        if !spec.ends_with(".toml") && !spec.contains(std::path::MAIN_SEPARATOR) && !spec.contains('/') {
            return Self::builtin(spec, tool_length);
        }
        let path = Path::new(spec);
        let text = std::fs::read_to_string(path).map_err(|e| format!("robot file {spec}: {e}"))?;
        let id = path.file_stem().and_then(|s| s.to_str()).unwrap_or("robot");
        Self::from_toml(id, &text, tool_length).map_err(|e| format!("robot file {spec}: {e}"))
    }

    /// The arm of a robot file's `text`, called `id` (its file stem), with a needle of
    /// `tool_length`; or what is wrong with the file.
    pub fn from_toml(id: &str, text: &str, tool_length: f64) -> Result<Self, String> {
        let file: ArmFile = toml::from_str(text).map_err(|e| e.to_string())?;
        if file.joint.len() != JOINTS {
            return Err(format!("{} [[joint]] entries; an arm has {JOINTS}", file.joint.len()));
        }
        let joints: Vec<DhJoint> =
            file.joint.iter().enumerate().map(|(i, j)| joint(i, j)).collect::<Result<_, _>>()?;
        let chain = DhChain { joints: std::array::from_fn(|i| joints[i]) };
        let ik = Kinematics::of(&file.kinematics, &chain)
            .map_err(|e| format!("kinematics = \"{}\" does not fit the DH table: {e}", file.kinematics))?;
        let home: Joints = file.home_deg.map(rad);
        if let Some(j) = super::ik::first_out_of_range(&chain, &home) {
            return Err(format!("home_deg: q{} = {}° is outside its range", j + 1, file.home_deg[j]));
        }
        let mut capsules = file.capsule.iter().map(capsule).collect::<Result<Vec<_>, _>>()?;
        // Base outwards: collision checks report the first touching part in this order.
        capsules.sort_by_key(|c| c.frame);
        if !(file.base_radius.is_finite() && file.base_radius >= 0.0) {
            return Err(format!("base_radius = {} is not a length ≥ 0", file.base_radius));
        }
        if !file.object_centre.iter().all(|v| v.is_finite()) {
            return Err("object_centre has a coordinate that is not finite".into());
        }
        if !file.flange_turn_deg.is_finite() {
            return Err(format!("flange_turn_deg = {} is not a finite angle", file.flange_turn_deg));
        }
        let tool_offset = match &file.tool_offset {
            None => ToolOffset::default(),
            Some(values) => {
                ToolOffset::from_values(values).map_err(|e| format!("tool_offset = {values:?}: {e}"))?
            }
        };
        let flange_turn = rad(file.flange_turn_deg);
        let joint_names = std::array::from_fn(|i| ros_name(&file.joint[i]));
        if let Some(bad) = joint_names.iter().find(|n| !is_ros_name(n)) {
            return Err(format!(
                "ros_name = \"{}\" is not a ROS name: a letter first, then letters, digits and _",
                bad.escape_default()
            ));
        }
        Ok(Self {
            id: id.to_owned(),
            name: file.name,
            chain,
            ik,
            tool: Tool::new(tool_length, tool_offset, flange_turn),
            capsules,
            needle_radius: 0.0,
            home,
            base_radius: file.base_radius,
            object_centre: Point3::from(file.object_centre),
            vendor: file.vendor,
            flange_turn,
            joint_names,
        })
    }
}

/// A joint's ROS name: the file's `ros_name`, else its name with `_` for every character that is
/// not an ASCII letter or digit (and a leading `j` when it starts with a digit).
fn ros_name(j: &JointEntry) -> String {
    if let Some(name) = &j.ros_name {
        return name.clone();
    }
    let name: String = j.name.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
    if name.starts_with(|c: char| c.is_ascii_alphabetic()) {
        name
    } else {
        format!("j{name}")
    }
}

/// Whether `name` is a ROS name: an ASCII letter, then letters, digits and `_`.
fn is_ros_name(name: &str) -> bool {
    name.starts_with(|c: char| c.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn joint(i: usize, j: &JointEntry) -> Result<DhJoint, String> {
    let which = format!("joint {} ({})", i + 1, j.name);
    let finite = [j.offset_deg, j.d, j.a, j.alpha_deg, j.range_deg[0], j.range_deg[1], j.speed_deg_s];
    if !finite.iter().all(|v| v.is_finite()) {
        return Err(format!("{which}: a value is not finite"));
    }
    if j.range_deg[0] >= j.range_deg[1] {
        return Err(format!("{which}: range_deg = {:?} is empty; give [min, max]", j.range_deg));
    }
    if j.speed_deg_s <= 0.0 {
        return Err(format!("{which}: speed_deg_s = {} must be positive", j.speed_deg_s));
    }
    let accel = j.accel_deg_s2.ok_or_else(|| {
        format!(
            "{which}: accel_deg_s2 is missing: give the joint's acceleration limit in °/s² (makers rarely \
             publish one; a MoveIt configuration's joint_limits.yaml has max_acceleration in rad/s²)"
        )
    })?;
    if !(accel.is_finite() && accel > 0.0) {
        return Err(format!("{which}: accel_deg_s2 = {accel} must be a positive number"));
    }
    Ok(DhJoint {
        offset: rad(j.offset_deg),
        d: j.d,
        a: j.a,
        alpha: rad(j.alpha_deg),
        range: JointRange::new(rad(j.range_deg[0]), rad(j.range_deg[1])),
        speed: rad(j.speed_deg_s),
        accel: rad(accel),
    })
}

fn capsule(c: &CapsuleEntry) -> Result<LinkCapsule, String> {
    if c.frame > JOINTS {
        return Err(format!(
            "capsule {}: frame = {}; frames are 0 (base) to {JOINTS} (flange)",
            c.name, c.frame
        ));
    }
    let finite = c.a.iter().chain(&c.b).all(|v| v.is_finite());
    if !(finite && c.radius.is_finite() && c.radius >= 0.0) {
        return Err(format!("capsule {}: a, b and radius must be finite, the radius ≥ 0", c.name));
    }
    // Part names live as long as the run: reasons (`collision:forearm`) carry them by reference.
    Ok(LinkCapsule {
        name: intern(&c.name),
        frame: c.frame,
        a: Point3::from(c.a),
        b: Point3::from(c.b),
        radius: c.radius,
    })
}

/// `name` as a string that lives as long as the run, leaked once per distinct name.
fn intern(name: &str) -> &'static str {
    static NAMES: OnceLock<Mutex<Vec<&'static str>>> = OnceLock::new();
    let mut names = NAMES.get_or_init(Mutex::default).lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&known) = names.iter().find(|&&n| n == name) {
        return known;
    }
    let leaked: &'static str = Box::leak(name.to_owned().into_boxed_str());
    names.push(leaked);
    leaked
}
