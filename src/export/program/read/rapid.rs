//! RAPID: the module `rapid.rs` writes, declaration by declaration, then `main`'s moves.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use super::tokens::{statements, Cursor, Token};
use super::ReadError;

/// A RAPID module as cutsim writes it.
#[derive(Debug, Clone, PartialEq)]
pub struct RapidProgram {
    /// The module's name.
    pub module: String,
    /// `tNeedle`'s TCP in the controller's flange frame, metres.
    pub tool: Isometry3<f64>,
    /// `wObject`'s user frame in the base frame, metres.
    pub wobj: Isometry3<f64>,
    /// `vCut`'s TCP speed, mm/s.
    pub cut_speed_mm_s: f64,
    /// The moves of `main`, in order.
    pub moves: Vec<RapidMove>,
}

/// One move instruction.
#[derive(Debug, Clone, PartialEq)]
pub enum RapidMove {
    /// `MoveAbsJ`.
    Joint {
        /// The arm's joints, degrees.
        joints_deg: [f64; 6],
        /// The external axes, degrees; `None` for 9E+09 (no axis).
        external_deg: [Option<f64>; 6],
        /// `\T`, seconds.
        time: Option<f64>,
    },
    /// `MoveL`.
    Linear {
        /// The TCP's position in the work object, mm.
        position_mm: [f64; 3],
        /// Its orientation, `[w, x, y, z]`.
        quaternion: [f64; 4],
        /// `[cf1, cf4, cf6, cfx]`.
        conf: [i32; 4],
        /// The external axes, degrees; `None` for 9E+09.
        external_deg: [Option<f64>; 6],
        /// `\T`, seconds.
        time: Option<f64>,
    },
}

/// The pose of a RAPID position (mm) and quaternion `[w, x, y, z]`, metres.
pub fn rapid_pose(position: [f64; 3], q: [f64; 4]) -> Isometry3<f64> {
    let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
    let [x, y, z] = position.map(|v| v * 1e-3);
    Isometry3::from_parts(Translation3::new(x, y, z), rotation)
}

/// Reads a RAPID module cutsim wrote.
pub fn read_rapid(text: &str) -> Result<RapidProgram, ReadError> {
    let mut lines = statements(text, '!')?.into_iter();
    let last_line = text.lines().count();
    let mut next = |what: &str| {
        lines
            .next()
            .ok_or_else(|| ReadError { line: last_line, message: format!("the module ends before {what}") })
    };
    let mut c = next("MODULE")?;
    c.word("MODULE")?;
    let module = c.any_word()?;
    c.end()?;

    let mut c = next("the tool")?;
    declaration(&mut c, "PERS", "tooldata", "tNeedle")?;
    c.mark("[")?;
    c.word("TRUE")?;
    c.mark(",")?;
    let (tcp, tq) = c.pose()?;
    c.mark(",")?;
    c.mark("[")?;
    let mass = c.number()?;
    if mass <= 0.0 {
        return c.err(format!("the tool's mass is {mass}; the controller needs a positive load"));
    }
    c.mark(",")?;
    c.numbers::<3>()?;
    c.mark(",")?;
    c.numbers::<4>()?;
    for _ in 0..3 {
        c.mark(",")?;
        c.number()?;
    }
    c.mark("]")?;
    c.mark("]")?;
    c.mark(";")?;
    c.end()?;

    let mut c = next("the work object")?;
    declaration(&mut c, "PERS", "wobjdata", "wObject")?;
    c.mark("[")?;
    c.word("FALSE")?;
    c.mark(",")?;
    c.word("TRUE")?;
    c.mark(",")?;
    match c.next() {
        Some(Token::Text(t)) if t.is_empty() => {}
        _ => return c.err(format!("expected \"\" (no mechanical unit), found {}", c.found())),
    }
    c.mark(",")?;
    let (origin, oq) = c.pose()?;
    c.mark(",")?;
    if c.pose()? != ([0.0; 3], [1.0, 0.0, 0.0, 0.0]) {
        return c.err("the object frame (oframe) is not the user frame".into());
    }
    c.mark("]")?;
    c.mark(";")?;
    c.end()?;

    let mut c = next("vCut")?;
    declaration(&mut c, "CONST", "speeddata", "vCut")?;
    let speed = c.numbers::<4>()?;
    c.mark(";")?;
    c.end()?;

    let mut c = next("PROC main()")?;
    c.word("PROC")?;
    c.word("main")?;
    c.mark("(")?;
    c.mark(")")?;
    c.end()?;
    for conf in ["ConfJ", "ConfL"] {
        let mut c = next(conf)?;
        c.word(conf)?;
        c.mark("\\")?;
        c.word("On")?;
        c.mark(";")?;
        c.end()?;
    }
    let mut moves = Vec::new();
    loop {
        let mut c = next("ENDPROC")?;
        let instruction = c.any_word()?;
        match instruction.as_str() {
            "ENDPROC" => {
                c.end()?;
                break;
            }
            "MoveAbsJ" => {
                c.mark("[")?;
                let joints_deg = c.numbers::<6>()?;
                c.mark(",")?;
                let external_deg = external(&mut c)?;
                c.mark("]")?;
                c.mark("\\")?;
                c.word("NoEOffs")?;
                let time = move_tail(&mut c)?;
                moves.push(RapidMove::Joint { joints_deg, external_deg, time });
            }
            "MoveL" => {
                c.mark("[")?;
                let position_mm = c.numbers::<3>()?;
                c.mark(",")?;
                let quaternion = c.numbers::<4>()?;
                c.mark(",")?;
                let conf = c.numbers::<4>()?;
                if conf.iter().any(|v| v.fract() != 0.0) {
                    return c.err(format!("confdata {conf:?} is not four integers"));
                }
                c.mark(",")?;
                let external_deg = external(&mut c)?;
                c.mark("]")?;
                let time = move_tail(&mut c)?;
                moves.push(RapidMove::Linear {
                    position_mm,
                    quaternion,
                    conf: conf.map(|v| v as i32),
                    external_deg,
                    time,
                });
            }
            other => return c.err(format!("unexpected instruction '{other}'")),
        }
    }
    let mut c = next("ENDMODULE")?;
    c.word("ENDMODULE")?;
    c.end()?;
    if let Some(c) = lines.next() {
        return c.err("text after ENDMODULE".into());
    }
    Ok(RapidProgram {
        module,
        tool: rapid_pose(tcp, tq),
        wobj: rapid_pose(origin, oq),
        cut_speed_mm_s: speed[0],
        moves,
    })
}

/// `KEYWORD type name :=`.
fn declaration(c: &mut Cursor, keyword: &str, data_type: &str, name: &str) -> Result<(), ReadError> {
    c.word(keyword)?;
    c.word(data_type)?;
    c.word(name)?;
    c.mark(":=")
}

/// Six external axes, `None` for 9E+09.
fn external(c: &mut Cursor) -> Result<[Option<f64>; 6], ReadError> {
    let values = c.numbers::<6>()?;
    Ok(values.map(|v| (v != 9e9).then_some(v)))
}

/// `, speed [\T:=t], fine, tNeedle \WObj:=wObject;` after a move's target: the time.
fn move_tail(c: &mut Cursor) -> Result<Option<f64>, ReadError> {
    c.mark(",")?;
    c.any_word()?;
    let time = if c.take_mark("\\") {
        c.word("T")?;
        c.mark(":=")?;
        Some(c.number()?)
    } else {
        None
    };
    c.mark(",")?;
    c.word("fine")?;
    c.mark(",")?;
    c.word("tNeedle")?;
    c.mark("\\")?;
    c.word("WObj")?;
    c.mark(":=")?;
    c.word("wObject")?;
    c.mark(";")?;
    c.end()?;
    Ok(time)
}
