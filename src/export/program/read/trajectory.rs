//! The ROS JointTrajectory's YAML `ros.rs` writes, key by key.

use super::tokens::{tokens, Cursor};
use super::ReadError;

/// A ROS JointTrajectory as cutsim writes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// `joint_names`.
    pub joint_names: Vec<String>,
    /// `points`, in order.
    pub points: Vec<TrajectoryPoint>,
}

/// One point of a [`Trajectory`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryPoint {
    /// Per joint, rad.
    pub positions: Vec<f64>,
    /// Per joint, rad/s.
    pub velocities: Vec<f64>,
    /// Per joint, rad/s².
    pub accelerations: Vec<f64>,
    /// `time_from_start`, nanoseconds.
    pub nanos: u64,
}

/// Reads a JointTrajectory's YAML as cutsim writes it.
pub fn read_trajectory(text: &str) -> Result<Trajectory, ReadError> {
    let mut joint_names = None;
    let mut points: Vec<TrajectoryPoint> = Vec::new();
    let mut expect = "header";
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let err = |message: String| Err(ReadError { line, message });
        let trimmed = raw.trim_start();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let (key, value) = match trimmed.trim_start_matches("- ").split_once(':') {
            Some((k, v)) => (k.trim(), v.trim()),
            None => return err(format!("expected 'key: value', found '{}'", raw.escape_default())),
        };
        let list = |value: &str| -> Result<Vec<f64>, ReadError> {
            let mut c = Cursor::new(tokens(value, line, '#')?, line);
            c.mark("[")?;
            let mut out = Vec::new();
            if !c.take_mark("]") {
                loop {
                    out.push(c.number()?);
                    if c.take_mark("]") {
                        break;
                    }
                    c.mark(",")?;
                }
            }
            c.end()?;
            Ok(out)
        };
        match (expect, key, trimmed.starts_with("- ")) {
            ("header", "header" | "stamp" | "frame_id", false) => {}
            ("header", "joint_names", false) => {
                let mut c = Cursor::new(tokens(value, line, '#')?, line);
                c.mark("[")?;
                let mut names = vec![c.any_word()?];
                while c.take_mark(",") {
                    names.push(c.any_word()?);
                }
                c.mark("]")?;
                c.end()?;
                joint_names = Some(names);
            }
            ("header", "points", false) if joint_names.is_some() => expect = "positions",
            ("positions", "positions", true) => {
                points.push(TrajectoryPoint {
                    positions: list(value)?,
                    velocities: Vec::new(),
                    accelerations: Vec::new(),
                    nanos: 0,
                });
                expect = "velocities";
            }
            ("velocities", "velocities", false) => {
                points.last_mut().expect("a point").velocities = list(value)?;
                expect = "accelerations";
            }
            ("accelerations", "accelerations", false) => {
                points.last_mut().expect("a point").accelerations = list(value)?;
                expect = "time_from_start";
            }
            ("time_from_start", "time_from_start", false) => {
                let bad = || ReadError {
                    line,
                    message: format!("expected {{sec: S, nanosec: N}}, found '{value}'"),
                };
                let inside = value.strip_prefix('{').and_then(|v| v.strip_suffix('}')).ok_or_else(bad)?;
                let mut c = Cursor::new(tokens(inside, line, '#')?, line);
                c.word("sec")?;
                c.mark(":")?;
                let sec = c.number()?;
                c.mark(",")?;
                c.word("nanosec")?;
                c.mark(":")?;
                let nanosec = c.number()?;
                c.end()?;
                if sec < 0.0 || sec.fract() != 0.0 || !(0.0..1e9).contains(&nanosec) || nanosec.fract() != 0.0
                {
                    return Err(bad());
                }
                points.last_mut().expect("a point").nanos = sec as u64 * 1_000_000_000 + nanosec as u64;
                expect = "positions";
            }
            _ => return err(format!("unexpected '{key}' (expected {expect})")),
        }
    }
    let joint_names = joint_names
        .ok_or_else(|| ReadError { line: text.lines().count(), message: "no joint_names".into() })?;
    if expect != "positions" {
        return Err(ReadError {
            line: text.lines().count(),
            message: format!("the last point has no {expect}"),
        });
    }
    let n = joint_names.len();
    if let Some(k) = points
        .iter()
        .position(|p| [&p.positions, &p.velocities, &p.accelerations].iter().any(|v| v.len() != n))
    {
        return Err(ReadError {
            line: 0,
            message: format!("point {k} does not have {n} values in each list"),
        });
    }
    Ok(Trajectory { joint_names, points })
}
