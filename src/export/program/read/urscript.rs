//! URScript: the program `urscript.rs` writes, call by call.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::tokens::{statements, Cursor, Token};
use super::ReadError;

/// A URScript program as cutsim writes it.
#[derive(Debug, Clone, PartialEq)]
pub struct UrProgram {
    /// The function's name.
    pub name: String,
    /// `set_tcp`'s pose in the flange frame, metres.
    pub tcp: Isometry3<f64>,
    /// The moves, in order.
    pub moves: Vec<UrMove>,
}

/// One move call.
#[derive(Debug, Clone, PartialEq)]
pub enum UrMove {
    /// `movej(q, a, v, t, r)`.
    Joint {
        /// Joints, radians.
        q: [f64; 6],
        /// `t`, seconds, `None` when not given.
        t: Option<f64>,
    },
    /// `movel(p[…], a, v, t, r)`.
    Linear {
        /// The TCP's pose in the base frame.
        pose: Isometry3<f64>,
        /// `t`, seconds, `None` when not given.
        t: Option<f64>,
    },
    /// `move_positioner(q7, q8, t)`.
    Positioner {
        /// The positioner's axes, radians.
        q: [f64; 2],
        /// Seconds.
        t: f64,
    },
}

/// Reads a URScript program cutsim wrote.
pub fn read_urscript(text: &str) -> Result<UrProgram, ReadError> {
    let mut lines = statements(text, '#')?.into_iter().peekable();
    let last_line = text.lines().count();
    let ends = |what: &str| ReadError { line: last_line, message: format!("the program ends before {what}") };
    let mut c = lines.next().ok_or_else(|| ends("def"))?;
    c.word("def")?;
    let name = c.any_word()?;
    c.mark("(")?;
    c.mark(")")?;
    c.mark(":")?;
    c.end()?;
    let mut c = lines.next().ok_or_else(|| ends("set_tcp"))?;
    c.word("set_tcp")?;
    c.mark("(")?;
    c.word("p")?;
    let tcp = ur_pose(&c.numbers::<6>()?);
    c.mark(")")?;
    c.end()?;
    let mut moves = Vec::new();
    loop {
        let mut c = lines.next().ok_or_else(|| ends("end"))?;
        let word = c.any_word()?;
        match word.as_str() {
            "end" => {
                c.end()?;
                break;
            }
            "def" => {
                // The positioner's stub: `def move_positioner(q7, q8, t):`, `sleep(t)`, `end`.
                c.word("move_positioner")?;
                c.mark("(")?;
                for (i, arg) in ["q7", "q8", "t"].iter().enumerate() {
                    if i > 0 {
                        c.mark(",")?;
                    }
                    c.word(arg)?;
                }
                c.mark(")")?;
                c.mark(":")?;
                c.end()?;
                let mut c = lines.next().ok_or_else(|| ends("the positioner's end"))?;
                c.word("sleep")?;
                c.mark("(")?;
                c.word("t")?;
                c.mark(")")?;
                c.end()?;
                let mut c = lines.next().ok_or_else(|| ends("the positioner's end"))?;
                c.word("end")?;
                c.end()?;
            }
            "movej" => {
                c.mark("(")?;
                let q = c.numbers::<6>()?;
                let t = move_arguments(&mut c)?;
                moves.push(UrMove::Joint { q, t });
            }
            "movel" => {
                c.mark("(")?;
                c.word("p")?;
                let pose = ur_pose(&c.numbers::<6>()?);
                let t = move_arguments(&mut c)?;
                moves.push(UrMove::Linear { pose, t });
            }
            "move_positioner" => {
                c.mark("(")?;
                let q7 = c.number()?;
                c.mark(",")?;
                let q8 = c.number()?;
                c.mark(",")?;
                let t = c.number()?;
                c.mark(")")?;
                c.end()?;
                moves.push(UrMove::Positioner { q: [q7, q8], t });
            }
            other => return c.err(format!("unexpected call '{other}'")),
        }
    }
    if let Some(c) = lines.next() {
        return c.err("text after the program's end".into());
    }
    Ok(UrProgram { name, tcp, moves })
}

/// `, a=…, v=…[, t=…], r=0)` after a move's target: the time.
fn move_arguments(c: &mut Cursor) -> Result<Option<f64>, ReadError> {
    let mut t = None;
    for name in ["a", "v", "t", "r"] {
        if name == "t" && !matches!(c.tokens.get(c.at + 1), Some(Token::Word(w)) if w == "t") {
            continue;
        }
        c.mark(",")?;
        c.word(name)?;
        c.mark("=")?;
        let value = c.number()?;
        match name {
            "t" => t = Some(value),
            "r" if value != 0.0 => return c.err(format!("r={value}: cutsim's moves end at rest (r=0)")),
            _ => {}
        }
    }
    c.mark(")")?;
    c.end()?;
    Ok(t)
}

/// `p[x, y, z, rx, ry, rz]`: metres and a rotation vector.
fn ur_pose(v: &[f64; 6]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::from_scaled_axis(Vector3::new(v[3], v[4], v[5])),
    )
}
