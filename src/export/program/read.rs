//! Reading programs back: a strict parser of exactly the subset of RAPID, URScript and YAML that
//! cutsim writes, for the replay that checks them against the plan ([`super::replay`]). Strict,
//! so that a damaged program (a comma deleted, a bracket lost, a word changed) is an error naming
//! its line rather than a different motion. It is not a parser of either language at large.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// What is wrong with a program, and on which line (1-based).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadError {
    /// Line of the program.
    pub line: usize,
    /// What was expected there.
    pub message: String,
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for ReadError {}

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

// ---------------------------------------------------------------------------------------------
// Tokens

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Word(String),
    Number(f64),
    Text(String),
    /// One of `[ ] ( ) , ; = : \` or `:=`.
    Mark(&'static str),
}

impl std::fmt::Display for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Word(w) => write!(f, "'{w}'"),
            Self::Number(n) => write!(f, "{n}"),
            Self::Text(t) => write!(f, "\"{}\"", t.escape_default()),
            Self::Mark(m) => write!(f, "'{m}'"),
        }
    }
}

const MARKS: [&str; 10] = [":=", "[", "]", "(", ")", ",", ";", "=", ":", "\\"];

/// The tokens of one line (without its comment, which starts at `comment`).
fn tokens(text: &str, line: usize, comment: char) -> Result<Vec<Token>, ReadError> {
    let err = |message: String| ReadError { line, message };
    let mut out = Vec::new();
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        let Some(c) = rest.chars().next() else { return Ok(out) };
        if c == comment {
            return Ok(out);
        }
        if let Some(mark) = MARKS.iter().find(|m| rest.starts_with(**m)) {
            out.push(Token::Mark(mark));
            rest = &rest[mark.len()..];
        } else if c == '"' {
            let end = rest[1..].find('"').ok_or_else(|| err("a string without its closing quote".into()))?;
            out.push(Token::Text(rest[1..=end].to_owned()));
            rest = &rest[end + 2..];
        } else if c.is_ascii_alphabetic() || c == '_' {
            let end = rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(rest.len());
            out.push(Token::Word(rest[..end].to_owned()));
            rest = &rest[end..];
        } else if c.is_ascii_digit() || c == '-' || c == '.' {
            let end = number_end(rest);
            let value =
                rest[..end].parse::<f64>().map_err(|_| err(format!("'{}' is not a number", &rest[..end])))?;
            out.push(Token::Number(value));
            rest = &rest[end..];
        } else {
            return Err(err(format!("unexpected character '{}'", c.escape_default())));
        }
    }
}

/// Length of the number at the start of `s`: `-?digits[.digits][(E|e)[+-]digits]`.
fn number_end(s: &str) -> usize {
    let b = s.as_bytes();
    let mut i = usize::from(b.first() == Some(&b'-'));
    let digits = |i: &mut usize| {
        while b.get(*i).is_some_and(u8::is_ascii_digit) {
            *i += 1;
        }
    };
    digits(&mut i);
    if b.get(i) == Some(&b'.') {
        i += 1;
        digits(&mut i);
    }
    if matches!(b.get(i), Some(b'E' | b'e')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        digits(&mut i);
    }
    i
}

/// A cursor over one statement's tokens.
struct Cursor {
    tokens: Vec<Token>,
    at: usize,
    line: usize,
}

impl Cursor {
    fn new(tokens: Vec<Token>, line: usize) -> Self {
        Self { tokens, at: 0, line }
    }

    fn err<T>(&self, message: String) -> Result<T, ReadError> {
        Err(ReadError { line: self.line, message })
    }

    fn next(&mut self) -> Option<&Token> {
        let token = self.tokens.get(self.at);
        self.at += 1;
        token
    }

    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.at)
    }

    fn found(&self) -> String {
        self.tokens
            .get(self.at.saturating_sub(1))
            .map_or_else(|| "the end of the line".into(), ToString::to_string)
    }

    fn mark(&mut self, mark: &str) -> Result<(), ReadError> {
        match self.next() {
            Some(Token::Mark(m)) if *m == mark => Ok(()),
            _ => self.err(format!("expected '{mark}', found {}", self.found())),
        }
    }

    fn word(&mut self, word: &str) -> Result<(), ReadError> {
        match self.next() {
            Some(Token::Word(w)) if w == word => Ok(()),
            _ => self.err(format!("expected '{word}', found {}", self.found())),
        }
    }

    fn any_word(&mut self) -> Result<String, ReadError> {
        match self.next() {
            Some(Token::Word(w)) => Ok(w.clone()),
            _ => self.err(format!("expected a name, found {}", self.found())),
        }
    }

    fn number(&mut self) -> Result<f64, ReadError> {
        match self.next() {
            Some(Token::Number(n)) => Ok(*n),
            _ => self.err(format!("expected a number, found {}", self.found())),
        }
    }

    /// Whether the next token is `mark`, taking it if so.
    fn take_mark(&mut self, mark: &str) -> bool {
        let hit = matches!(self.peek(), Some(Token::Mark(m)) if *m == mark);
        self.at += usize::from(hit);
        hit
    }

    fn end(&self) -> Result<(), ReadError> {
        match self.peek() {
            None => Ok(()),
            Some(t) => self.err(format!("unexpected {t} after the statement")),
        }
    }

    /// `[n, n, …]` of exactly `N` numbers.
    fn numbers<const N: usize>(&mut self) -> Result<[f64; N], ReadError> {
        self.mark("[")?;
        let mut out = [0.0; N];
        for (i, slot) in out.iter_mut().enumerate() {
            if i > 0 {
                self.mark(",")?;
            }
            *slot = self.number()?;
        }
        self.mark("]")?;
        Ok(out)
    }
}

/// The lines of `text` as statements: (line number, tokens), empty and comment lines left out.
fn statements(text: &str, comment: char) -> Result<Vec<Cursor>, ReadError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let tokens = tokens(line, i + 1, comment)?;
        if !tokens.is_empty() {
            out.push(Cursor::new(tokens, i + 1));
        }
    }
    Ok(out)
}

/// The pose of a RAPID position (mm) and quaternion `[w, x, y, z]`, metres.
pub fn rapid_pose(position: [f64; 3], q: [f64; 4]) -> Isometry3<f64> {
    let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
    let [x, y, z] = position.map(|v| v * 1e-3);
    Isometry3::from_parts(Translation3::new(x, y, z), rotation)
}

// ---------------------------------------------------------------------------------------------
// RAPID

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
    c.mark("[")?;
    let tcp = c.numbers::<3>()?;
    c.mark(",")?;
    let tq = c.numbers::<4>()?;
    c.mark("]")?;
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
    c.mark("[")?;
    let origin = c.numbers::<3>()?;
    c.mark(",")?;
    let oq = c.numbers::<4>()?;
    c.mark("]")?;
    c.mark(",")?;
    c.mark("[")?;
    if c.numbers::<3>()? != [0.0; 3] {
        return c.err("the object frame (oframe) is not the user frame".into());
    }
    c.mark(",")?;
    if c.numbers::<4>()? != [1.0, 0.0, 0.0, 0.0] {
        return c.err("the object frame (oframe) is not the user frame".into());
    }
    c.mark("]")?;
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

// ---------------------------------------------------------------------------------------------
// URScript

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

// ---------------------------------------------------------------------------------------------
// ROS trajectory YAML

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
