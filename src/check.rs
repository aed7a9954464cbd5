//! The CI gate: a run's metrics against fixed thresholds (TOML) and, optionally, against an
//! older run. Thresholds bound a metric (`re_v_pct.max = 1e-10`) or pin a value (`status = "ok"`)
//! for all objects, overridden per object. A baseline flags every metric that got worse by more
//! than a tolerance, where "worse" has a direction per metric ([`DIRECTIONS`]) and changes below a
//! per-metric floor never count, so round-off noise (1e-14 → 2e-14) is not a 100 % regression.
//! Failed checks are the answer (exit 1); unreadable or malformed inputs are [`CheckError`]s (exit 2).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::record::{row_field_names, row_fields, ReadRunError, Row, RunRecord, Status};

/// Default baseline tolerance: 1 % leaves room for intended numeric changes (a reordered sum)
/// while a real regression of a deterministic metric is far larger.
pub const DEFAULT_TOLERANCE_PCT: f64 = 1.0;
/// Default timing ratio: wall-clock times on a shared 2-core machine vary by tens of percent.
pub const DEFAULT_TIMING_RATIO: f64 = 2.0;
/// Timings are compared as `max(old, TIMING_FLOOR_MS)`: sub-millisecond stages are pure noise.
pub const TIMING_FLOOR_MS: f64 = 1.0;
/// Floor of the metrics that must stay equal: absorbs sign flips of values that are zero up to
/// rounding (a plane offset of ±1e-17).
pub const EQUAL_FLOOR: f64 = 1e-12;

/// Which way a metric may move against the baseline without being a regression.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// An increase beyond the tolerance is a regression.
    LowerIsBetter,
    /// An increase of the absolute value beyond the tolerance is a regression.
    SmallerMagnitudeIsBetter,
    /// A decrease beyond the tolerance is a regression.
    HigherIsBetter,
    /// Any change beyond the tolerance is reported (sizes, plane, topology of the cut).
    Equal,
}

/// Direction and absolute floor of every metric with a better side. A change is ignored unless
/// it exceeds both `tolerance % × |baseline|` and the floor, so two values both below the floor
/// always compare as equal. Floors are in the metric's own unit. Every other numeric or boolean
/// field is [`Direction::Equal`] with [`EQUAL_FLOOR`]; fields ending in `_ms` are timings.
pub const DIRECTIONS: [(&str, Direction, f64); 10] = [
    // %, so 1e-10 % is ~1e-12 relative: far below any real halving error, above round-off.
    ("re_v_pct", Direction::LowerIsBetter, 1e-10),
    // Relative; the halves of a closed mesh sum to V within a few ULPs of a sum over N triangles.
    ("volume_balance", Direction::SmallerMagnitudeIsBetter, 1e-12),
    // mm; 1 nm is far below any IK tolerance.
    ("mean_tool_distance_mm", Direction::LowerIsBetter, 1e-6),
    ("max_tool_distance_mm", Direction::LowerIsBetter, 1e-6),
    ("p95_tool_distance_mm", Direction::LowerIsBetter, 1e-6),
    ("mean_orientation_error_deg", Direction::LowerIsBetter, 1e-9),
    // Counts: any new violation or collision counts.
    ("limit_violations", Direction::LowerIsBetter, 0.0),
    ("collisions", Direction::LowerIsBetter, 0.0),
    // Simulated robot time, deterministic (not a wall-clock timing); s.
    ("cycle_time_s", Direction::LowerIsBetter, 1e-9),
    ("reached_pct", Direction::HigherIsBetter, 1e-9),
];

/// The direction and floor of `metric` (see [`DIRECTIONS`]).
pub fn direction_of(metric: &str) -> (Direction, f64) {
    DIRECTIONS
        .iter()
        .find(|(name, _, _)| *name == metric)
        .map_or((Direction::Equal, EQUAL_FLOOR), |&(_, d, floor)| (d, floor))
}

/// Wall-clock timings, compared only on request and by ratio.
pub fn is_timing(metric: &str) -> bool {
    metric.ends_with("_ms")
}

/// Identity and free text: never compared against a baseline.
const NOT_COMPARED: [&str; 5] = ["object", "file", "status", "error", "warnings"];

/// How a baseline comparison is judged.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOptions {
    /// Allowed worsening against the baseline, in percent of the baseline value.
    pub tolerance_pct: f64,
    /// `Some(r)`: a timing fails when it exceeds `r ×` the baseline's. `None`: timings ignored.
    pub timing_ratio: Option<f64>,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self { tolerance_pct: DEFAULT_TOLERANCE_PCT, timing_ratio: None }
    }
}

impl CheckOptions {
    fn validate(&self) -> Result<(), CheckError> {
        if !(self.tolerance_pct.is_finite() && self.tolerance_pct >= 0.0) {
            return Err(CheckError::BadOption {
                message: format!("--tolerance must be a percentage >= 0, got {}", self.tolerance_pct),
            });
        }
        if let Some(ratio) = self.timing_ratio {
            if !(ratio.is_finite() && ratio > 0.0) {
                return Err(CheckError::BadOption {
                    message: format!("--timing-ratio must be a number > 0 (e.g. 2), got {ratio}"),
                });
            }
        }
        Ok(())
    }
}

/// Limits on one metric; any combination may be set.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MetricBounds {
    pub max: Option<f64>,
    pub min: Option<f64>,
    /// The value the field must have, in its JSON form (`"ok"`, `true`, `0`).
    pub equals: Option<Value>,
}

impl MetricBounds {
    /// `self` with every bound that `over` sets replaced by `over`'s.
    fn overridden_by(&self, over: &MetricBounds) -> MetricBounds {
        MetricBounds {
            max: over.max.or(self.max),
            min: over.min.or(self.min),
            equals: over.equals.clone().or_else(|| self.equals.clone()),
        }
    }
}

/// A parsed thresholds file: `[default]` bounds and `[objects.<name>]` overrides, the latter
/// replacing the default per bound (an object's `max` keeps the default's `min`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Thresholds {
    pub default: BTreeMap<String, MetricBounds>,
    pub objects: BTreeMap<String, BTreeMap<String, MetricBounds>>,
}

/// What is wrong with a thresholds file (or its fit to the metrics).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThresholdsError {
    #[error("malformed TOML: {message}")]
    Syntax { message: String },
    #[error("unknown table `{key}`: use [default] and [objects.<name>]")]
    UnknownTable { key: String },
    #[error("unknown metric `{key}` in [{table}]; valid metrics: {valid}")]
    UnknownMetric { table: String, key: String, valid: String },
    #[error("`{key}` in [{table}]: {message}")]
    BadBound { table: String, key: String, message: String },
    #[error("[objects.{object}] names an object that is not in the metrics; objects there: {present}")]
    UnknownObject { object: String, present: String },
}

/// Inputs that could not be used at all; the caller exits 2.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckError {
    #[error("cannot read {}: {message}", path.display())]
    Read { path: PathBuf, message: String },
    #[error("{} is not a cutsim metrics.json: {message}", path.display())]
    Metrics { path: PathBuf, message: String },
    #[error("{}: {problem}", path.display())]
    Thresholds { path: PathBuf, problem: ThresholdsError },
    #[error("{message}")]
    BadOption { message: String },
}

/// Why a check failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    AboveMax,
    BelowMin,
    NotEqual,
    /// A bounded or baseline metric has no value (its stage did not run).
    Missing,
    /// Worse than the baseline beyond tolerance and floor.
    Regressed,
    /// A metric that must stay equal changed beyond tolerance and floor.
    Changed,
    /// `ok` in the baseline, `error` now.
    StatusRegressed,
    TimingRegressed,
    /// In the baseline, not in this run.
    ObjectMissing,
    /// In this run, not in the baseline.
    ObjectNotInBaseline,
}

impl fmt::Display for FailureKind {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(match self {
            FailureKind::AboveMax => "above max",
            FailureKind::BelowMin => "below min",
            FailureKind::NotEqual => "not equal",
            FailureKind::Missing => "missing",
            FailureKind::Regressed => "regressed",
            FailureKind::Changed => "changed",
            FailureKind::StatusRegressed => "status regressed",
            FailureKind::TimingRegressed => "slower",
            FailureKind::ObjectMissing => "object missing",
            FailureKind::ObjectNotInBaseline => "object not in baseline",
        })
    }
}

/// One failed check, with its numbers already formatted at full precision.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub object: String,
    pub metric: String,
    pub value: String,
    pub limit: String,
    pub kind: FailureKind,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}: {} = {}, limit {} ({})", self.object, self.metric, self.value, self.limit, self.kind)
    }
}

/// Everything a check found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CheckReport {
    pub failures: Vec<Failure>,
    /// Number of individual comparisons made (bounds, baseline metrics, object presence).
    pub checked: usize,
}

impl CheckReport {
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        for failure in &self.failures {
            writeln!(f, "FAIL {failure}")?;
        }
        if self.passed() {
            write!(f, "check passed: all {} checks hold", self.checked)
        } else {
            let mut objects: Vec<&str> = self.failures.iter().map(|x| x.object.as_str()).collect();
            objects.sort_unstable();
            objects.dedup();
            write!(
                f,
                "check failed: {} of {} checks failed, in {} object{}",
                self.failures.len(),
                self.checked,
                objects.len(),
                if objects.len() == 1 { "" } else { "s" }
            )
        }
    }
}

impl Thresholds {
    /// Parses a thresholds file's text. Metric names and value types are checked here, against
    /// `Row`'s own fields; object names only in [`check_run`], which has the metrics.
    pub fn parse(text: &str) -> Result<Self, ThresholdsError> {
        let table: toml::Table = toml::from_str(text)
            .map_err(|e| ThresholdsError::Syntax { message: e.to_string().trim_end().to_string() })?;
        let mut thresholds = Thresholds::default();
        for (key, value) in &table {
            match (key.as_str(), value) {
                ("default", toml::Value::Table(bounds)) => {
                    thresholds.default = parse_bounds("default", bounds)?;
                }
                ("objects", toml::Value::Table(objects)) => {
                    for (object, bounds) in objects {
                        let name = format!("objects.{object}");
                        let toml::Value::Table(bounds) = bounds else {
                            return Err(ThresholdsError::BadBound {
                                table: "objects".into(),
                                key: object.clone(),
                                message: format!("must be a table: write [objects.{object}]"),
                            });
                        };
                        thresholds.objects.insert(object.clone(), parse_bounds(&name, bounds)?);
                    }
                }
                _ => return Err(ThresholdsError::UnknownTable { key: key.clone() }),
            }
        }
        Ok(thresholds)
    }

    /// Reads and parses a thresholds file; errors name it.
    pub fn load(path: &Path) -> Result<Self, CheckError> {
        let text = read(path)?;
        Self::parse(&text).map_err(|problem| CheckError::Thresholds { path: path.to_path_buf(), problem })
    }

    /// The bounds that apply to `object`: the default, overridden by its own table.
    pub fn for_object(&self, object: &str) -> BTreeMap<String, MetricBounds> {
        let mut bounds = self.default.clone();
        for (metric, over) in self.objects.get(object).into_iter().flatten() {
            let merged = bounds.get(metric).cloned().unwrap_or_default().overridden_by(over);
            bounds.insert(metric.clone(), merged);
        }
        bounds
    }
}

fn parse_bounds(
    table: &str,
    entries: &toml::Table,
) -> Result<BTreeMap<String, MetricBounds>, ThresholdsError> {
    let names = row_field_names();
    let mut out = BTreeMap::new();
    for (key, value) in entries {
        if !names.iter().any(|n| n == key) {
            return Err(ThresholdsError::UnknownMetric {
                table: table.to_string(),
                key: key.clone(),
                valid: names.join(", "),
            });
        }
        let bad = |message: String| ThresholdsError::BadBound {
            table: table.to_string(),
            key: key.clone(),
            message,
        };
        let mut bounds = MetricBounds::default();
        match value {
            toml::Value::Table(limits) => {
                if !accepts(key, Value::from(1)) {
                    return Err(bad(format!(
                        "`max`/`min` need a numeric metric; pin this one with `{key} = <value>`"
                    )));
                }
                for (limit, number) in limits {
                    let number = match number {
                        toml::Value::Integer(i) => *i as f64,
                        toml::Value::Float(x) => *x,
                        other => {
                            return Err(bad(format!("`{limit}` must be a number, got {}", other.type_str())))
                        }
                    };
                    match limit.as_str() {
                        "max" => bounds.max = Some(number),
                        "min" => bounds.min = Some(number),
                        _ => {
                            return Err(bad(format!(
                                "unknown bound `{limit}`: use `max`, `min`, or `{key} = <value>`"
                            )))
                        }
                    }
                }
            }
            toml::Value::String(_)
            | toml::Value::Integer(_)
            | toml::Value::Float(_)
            | toml::Value::Boolean(_) => {
                let json = toml_scalar_to_json(value);
                if let Err(message) = accepts_or_why(key, json.clone()) {
                    return Err(bad(format!("{} is not a valid value: {message}", value)));
                }
                bounds.equals = Some(json);
            }
            other => {
                return Err(bad(format!(
                    "expected a value or a table of `max`/`min`, got {}",
                    other.type_str()
                )))
            }
        }
        out.insert(key.clone(), bounds);
    }
    Ok(out)
}

fn toml_scalar_to_json(value: &toml::Value) -> Value {
    match value {
        toml::Value::String(s) => Value::from(s.as_str()),
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(x) => Value::from(*x),
        toml::Value::Boolean(b) => Value::from(*b),
        _ => Value::Null,
    }
}

/// Whether `Row`'s field `metric` can hold `value`, asked of serde itself: the field types are
/// then known without a second list of them to keep in step with `Row`.
fn accepts_or_why(metric: &str, value: Value) -> Result<(), String> {
    let Ok(Value::Object(mut map)) = serde_json::to_value(Row::new("x", "x")) else {
        unreachable!("a Row serialises to a JSON object");
    };
    map.insert(metric.to_string(), value);
    serde_json::from_value::<Row>(Value::Object(map)).map(drop).map_err(|e| e.to_string())
}

fn accepts(metric: &str, value: Value) -> bool {
    accepts_or_why(metric, value).is_ok()
}

fn read(path: &Path) -> Result<String, CheckError> {
    std::fs::read_to_string(path)
        .map_err(|e| CheckError::Read { path: path.to_path_buf(), message: e.to_string() })
}

/// Reads a `metrics.json`; errors name the file.
pub fn load_run(path: &Path) -> Result<RunRecord, CheckError> {
    crate::record::read_run(path).map_err(|e| match e {
        ReadRunError::Read { path, message } => CheckError::Read { path, message },
        ReadRunError::NotARun { path, message } => CheckError::Metrics { path, message },
    })
}

/// `cutsim check`: loads the files and runs [`check_run`].
pub fn check_files(
    metrics: &Path,
    thresholds: &Path,
    baseline: Option<&Path>,
    options: &CheckOptions,
) -> Result<CheckReport, CheckError> {
    options.validate()?;
    let run = load_run(metrics)?;
    let limits = Thresholds::load(thresholds)?;
    let old = baseline.map(load_run).transpose()?;
    check_run(&run, &limits, old.as_ref(), options)
        .map_err(|problem| CheckError::Thresholds { path: thresholds.to_path_buf(), problem })
}

/// Checks `run` against `thresholds` and, if given, `baseline`. Failures come in run order,
/// per object in `Row` field order, then objects that only the baseline has.
pub fn check_run(
    run: &RunRecord,
    thresholds: &Thresholds,
    baseline: Option<&RunRecord>,
    options: &CheckOptions,
) -> Result<CheckReport, ThresholdsError> {
    if let Some(object) =
        thresholds.objects.keys().find(|name| !run.objects.iter().any(|row| &row.object == *name))
    {
        let present: Vec<&str> = run.objects.iter().map(|r| r.object.as_str()).collect();
        return Err(ThresholdsError::UnknownObject { object: object.clone(), present: present.join(", ") });
    }
    let mut report = CheckReport::default();
    for row in &run.objects {
        check_bounds(row, &thresholds.for_object(&row.object), &mut report);
    }
    if let Some(baseline) = baseline {
        compare_baseline(run, baseline, options, &mut report);
    }
    Ok(report)
}

/// One object's bounds. When the status is pinned and the object errored, only the status is
/// judged: its missing metrics follow from the error and would bury it in noise.
fn check_bounds(row: &Row, bounds: &BTreeMap<String, MetricBounds>, report: &mut CheckReport) {
    let status_pinned = bounds.get("status").is_some_and(|b| b.equals.is_some());
    let only_status = status_pinned && row.status == Status::Error;
    for (metric, value) in row_fields(row) {
        let Some(bound) = bounds.get(metric) else {
            continue;
        };
        if only_status && metric != "status" {
            continue;
        }
        let mut fail = |value: String, limit: String, kind| {
            report.failures.push(Failure {
                object: row.object.clone(),
                metric: metric.to_string(),
                value,
                limit,
                kind,
            })
        };
        if let Some(expected) = &bound.equals {
            report.checked += 1;
            if !same_value(&value, expected) {
                let shown = if metric == "status" && row.status == Status::Error {
                    format!("error ({})", row.error)
                } else {
                    show(&value)
                };
                fail(shown, format!("= {}", show(expected)), FailureKind::NotEqual);
            }
        }
        let number = value.as_f64();
        for (limit, is_max) in [(bound.max, true), (bound.min, false)] {
            let Some(limit) = limit else { continue };
            report.checked += 1;
            let (name, kind) =
                if is_max { ("max", FailureKind::AboveMax) } else { ("min", FailureKind::BelowMin) };
            match number {
                None => fail("missing".into(), format!("{name} {}", show_f64(limit)), FailureKind::Missing),
                Some(x) if (is_max && x > limit) || (!is_max && x < limit) => {
                    fail(show(&value), format!("{name} {}", show_f64(limit)), kind)
                }
                Some(_) => {}
            }
        }
    }
}

fn same_value(a: &Value, b: &Value) -> bool {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

fn compare_baseline(run: &RunRecord, baseline: &RunRecord, options: &CheckOptions, report: &mut CheckReport) {
    // The first row of a name wins: object names are file stems, unique in a sane batch.
    let find = |rows: &'_ [Row], name: &str| rows.iter().position(|r| r.object == name);
    for row in &run.objects {
        report.checked += 1;
        match find(&baseline.objects, &row.object) {
            Some(i) => compare_rows(&baseline.objects[i], row, options, report),
            None => report.failures.push(Failure {
                object: row.object.clone(),
                metric: "object".into(),
                value: "present".into(),
                limit: "absent from the baseline".into(),
                kind: FailureKind::ObjectNotInBaseline,
            }),
        }
    }
    for old in &baseline.objects {
        if find(&run.objects, &old.object).is_none() {
            report.checked += 1;
            report.failures.push(Failure {
                object: old.object.clone(),
                metric: "object".into(),
                value: "absent".into(),
                limit: "present in the baseline".into(),
                kind: FailureKind::ObjectMissing,
            });
        }
    }
}

fn compare_rows(old: &Row, new: &Row, options: &CheckOptions, report: &mut CheckReport) {
    report.checked += 1;
    if old.status == Status::Ok && new.status == Status::Error {
        report.failures.push(Failure {
            object: new.object.clone(),
            metric: "status".into(),
            value: format!("error ({})", new.error),
            limit: "baseline ok".into(),
            kind: FailureKind::StatusRegressed,
        });
    }
    // An errored object has no metrics to compare; one that now works has only gained some.
    if new.status == Status::Error || old.status == Status::Error {
        return;
    }
    let tolerance = options.tolerance_pct;
    for ((metric, now), (_, before)) in row_fields(new).into_iter().zip(row_fields(old)) {
        if NOT_COMPARED.contains(&metric) || before.is_null() {
            continue;
        }
        let mut fail = |value: String, limit: String, kind| {
            report.failures.push(Failure {
                object: new.object.clone(),
                metric: metric.to_string(),
                value,
                limit,
                kind,
            })
        };
        if is_timing(metric) {
            let (Some(ratio), Some(t_old), Some(t_new)) =
                (options.timing_ratio, before.as_f64(), now.as_f64())
            else {
                continue;
            };
            report.checked += 1;
            if t_new > ratio * t_old.max(TIMING_FLOOR_MS) {
                let limit = format!(
                    "<= {} x baseline {} (floor {} ms)",
                    show_f64(ratio),
                    show_f64(t_old),
                    show_f64(TIMING_FLOOR_MS)
                );
                fail(show(&now), limit, FailureKind::TimingRegressed);
            }
            continue;
        }
        report.checked += 1;
        match (before.as_f64(), now.as_f64()) {
            (Some(_), None) => {
                fail("missing".into(), format!("baseline {}", show(&before)), FailureKind::Missing)
            }
            (Some(b), Some(n)) => {
                let (direction, floor) = direction_of(metric);
                if let Some(kind) = judge(direction, floor, tolerance, b, n) {
                    let sign = match direction {
                        Direction::LowerIsBetter | Direction::SmallerMagnitudeIsBetter => "<=",
                        Direction::HigherIsBetter => ">=",
                        Direction::Equal => "=",
                    };
                    let limit = format!(
                        "{sign} baseline {} within {}% (floor {})",
                        show_f64(b),
                        show_f64(tolerance),
                        show_f64(floor)
                    );
                    fail(show(&now), limit, kind);
                }
            }
            // Booleans and text (closed, repaired, plane_method) must simply stay the same.
            (None, _) => {
                if now != before {
                    let limit = format!("= baseline {}", show(&before));
                    fail(show(&now), limit, FailureKind::Changed);
                }
            }
        }
    }
}

/// The verdict on one metric moving from `old` to `new`: a change counts only when it exceeds
/// both `tolerance_pct % × |old|` and the metric's absolute `floor`.
pub fn judge(
    direction: Direction,
    floor: f64,
    tolerance_pct: f64,
    old: f64,
    new: f64,
) -> Option<FailureKind> {
    let allowance = (tolerance_pct / 100.0 * old.abs()).max(floor);
    let worse = match direction {
        Direction::LowerIsBetter => new - old > allowance,
        Direction::SmallerMagnitudeIsBetter => new.abs() - old.abs() > allowance,
        Direction::HigherIsBetter => old - new > allowance,
        Direction::Equal => (new - old).abs() > allowance,
    };
    match (worse, direction) {
        (false, _) => None,
        (true, Direction::Equal) => Some(FailureKind::Changed),
        (true, _) => Some(FailureKind::Regressed),
    }
}

/// A field value for a failure line: floats at full round-trip precision (`1e-13`, `0.5`),
/// integers and text as they are, `null` as `missing`.
fn show(value: &Value) -> String {
    match value {
        Value::Null => "missing".into(),
        Value::Number(n) if n.is_f64() => n.as_f64().map_or_else(|| n.to_string(), show_f64),
        Value::Number(n) => n.to_string(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Round-trip form without a redundant `.0` (`1e-10`, `0.5`, `3`).
fn show_f64(x: f64) -> String {
    let text = format!("{x:?}");
    match text.strip_suffix(".0") {
        Some(integral) => integral.to_string(),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(object: &str, triangles: u64, re_v: f64, distance_mm: f64) -> Row {
        let mut row = Row::new(object, format!("objects/{object}.obj"));
        row.triangles = Some(triangles);
        row.closed = Some(true);
        row.plane_method = Some("exact".into());
        row.plane_nz = Some(1.0);
        row.plane_d = Some(0.0);
        row.plane_ms = Some(2.0);
        row.re_v_pct = Some(re_v);
        row.volume_balance = Some(1e-16);
        row.loops = Some(1);
        row.mean_tool_distance_mm = Some(distance_mm);
        row.reached_pct = Some(100.0);
        row.limit_violations = Some(0);
        row.collisions = Some(0);
        row.cycle_time_s = Some(3.25);
        row.ik_ms = Some(20.0);
        row
    }

    fn run() -> RunRecord {
        RunRecord {
            tool: "cutsim".into(),
            version: "0.1.0".into(),
            config: Value::Null,
            objects: vec![
                row("cube", 12, 0.0, 0.02),
                row("bunny", 17_582, 3e-12, 0.08),
                row("teapot", 8_160, 1e-13, 0.3),
            ],
        }
    }

    const THRESHOLDS: &str = r#"
        [default]
        status = "ok"
        re_v_pct.max = 1e-10
        mean_tool_distance_mm.max = 0.1
        limit_violations.max = 0
        [objects.teapot]
        mean_tool_distance_mm.max = 0.5
    "#;

    fn thresholds() -> Thresholds {
        Thresholds::parse(THRESHOLDS).unwrap()
    }

    fn lines(report: &CheckReport) -> Vec<String> {
        report.to_string().lines().map(str::to_string).collect()
    }

    #[test]
    fn a_good_run_passes() {
        let report = check_run(&run(), &thresholds(), None, &CheckOptions::default()).unwrap();
        assert!(report.passed(), "{report}");
        // 4 bounds per object.
        assert_eq!(report.checked, 12);
        assert_eq!(report.to_string(), "check passed: all 12 checks hold");
    }

    #[test]
    fn per_object_bounds_override_the_default_per_bound() {
        let t = Thresholds::parse(
            "[default]\nreached_pct.min = 90\nreached_pct.max = 100\n\
             [objects.cube]\nreached_pct.min = 99.5\n",
        )
        .unwrap();
        let cube = &t.for_object("cube")["reached_pct"];
        assert_eq!((cube.min, cube.max), (Some(99.5), Some(100.0)));
        assert_eq!(t.for_object("bunny")["reached_pct"].min, Some(90.0));
    }

    #[test]
    fn a_doctored_run_fails_with_exactly_those_lines() {
        let mut doctored = run();
        doctored.objects[1].re_v_pct = Some(0.25);
        doctored.objects[2].fail("mesh is not closed: 3 boundary loops");
        let report = check_run(&doctored, &thresholds(), None, &CheckOptions::default()).unwrap();
        assert_eq!(
            lines(&report),
            [
                "FAIL bunny: re_v_pct = 0.25, limit max 1e-10 (above max)",
                "FAIL teapot: status = error (mesh is not closed: 3 boundary loops), limit = ok (not equal)",
                "check failed: 2 of 9 checks failed, in 2 objects",
            ]
        );
    }

    #[test]
    fn a_bounded_metric_that_was_not_measured_fails_as_missing() {
        let mut no_robot = run();
        no_robot.objects[0].mean_tool_distance_mm = None;
        let report = check_run(&no_robot, &thresholds(), None, &CheckOptions::default()).unwrap();
        assert_eq!(report.failures.len(), 1);
        let failure = &report.failures[0];
        assert_eq!(failure.kind, FailureKind::Missing);
        assert_eq!(failure.to_string(), "cube: mean_tool_distance_mm = missing, limit max 0.1 (missing)");
    }

    #[test]
    fn an_expected_error_can_be_pinned() {
        let mut with_broken = run();
        with_broken.objects.push({
            let mut r = Row::new("nan", "objects/nan.obj");
            r.fail("vertex 1 has a NaN coordinate");
            r
        });
        let t = Thresholds::parse(&format!("{THRESHOLDS}\n[objects.nan]\nstatus = \"error\"\n")).unwrap();
        let report = check_run(&with_broken, &t, None, &CheckOptions::default()).unwrap();
        assert!(report.passed(), "{report}");
    }

    #[test]
    fn malformed_toml_is_an_error_naming_the_file() {
        let err = Thresholds::parse("[default\nre_v_pct.max = 1").unwrap_err();
        assert!(matches!(err, ThresholdsError::Syntax { .. }), "{err:?}");

        let dir = tempfile::tempdir().unwrap();
        let metrics = dir.path().join("metrics.json");
        let bad = dir.path().join("thresholds.toml");
        std::fs::write(&metrics, serde_json::to_string(&run()).unwrap()).unwrap();
        std::fs::write(&bad, "re_v_pct.max = = 3").unwrap();
        let err = check_files(&metrics, &bad, None, &CheckOptions::default()).unwrap_err();
        let message = err.to_string();
        assert!(message.starts_with(&bad.display().to_string()), "{message}");
        assert!(message.contains("malformed TOML"), "{message}");
    }

    #[test]
    fn unreadable_and_malformed_metrics_are_errors_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let limits = dir.path().join("t.toml");
        std::fs::write(&limits, THRESHOLDS).unwrap();
        let absent = dir.path().join("absent.json");
        let err = check_files(&absent, &limits, None, &CheckOptions::default()).unwrap_err();
        assert!(matches!(&err, CheckError::Read { path, .. } if path == &absent));
        assert!(err.to_string().contains("absent.json"));

        let garbage = dir.path().join("metrics.json");
        std::fs::write(&garbage, "{\"objects\": 3}").unwrap();
        let err = check_files(&garbage, &limits, None, &CheckOptions::default()).unwrap_err();
        assert!(matches!(&err, CheckError::Metrics { path, .. } if path == &garbage));
    }

    #[test]
    fn unknown_metric_names_the_key_and_lists_the_valid_ones() {
        let err = Thresholds::parse("[default]\nre_v.max = 1e-10\n").unwrap_err();
        let ThresholdsError::UnknownMetric { table, key, valid } = &err else {
            panic!("{err:?}");
        };
        assert_eq!((table.as_str(), key.as_str()), ("default", "re_v"));
        assert!(valid.contains("re_v_pct") && valid.contains("mean_tool_distance_mm"));
        assert!(err
            .to_string()
            .starts_with("unknown metric `re_v` in [default]; valid metrics: object, file, status"));

        let err = Thresholds::parse("[objects.cube]\nvolume_ratio = 1\n").unwrap_err();
        assert!(matches!(err, ThresholdsError::UnknownMetric { ref table, .. } if table == "objects.cube"));
        let err = Thresholds::parse("[defaults]\n").unwrap_err();
        assert_eq!(err, ThresholdsError::UnknownTable { key: "defaults".into() });
    }

    #[test]
    fn bounds_must_fit_the_field() {
        for (text, needle) in [
            ("[default]\nstatus = \"okay\"", "unknown variant"),
            ("[default]\nplane_method.max = 3", "numeric metric"),
            ("[default]\nre_v_pct.maximum = 3", "unknown bound `maximum`"),
            ("[default]\nre_v_pct.max = \"small\"", "must be a number"),
            ("[default]\nclosed = 1", "not a valid value"),
        ] {
            let err = Thresholds::parse(text).unwrap_err();
            assert!(matches!(err, ThresholdsError::BadBound { .. }), "{text}: {err:?}");
            assert!(err.to_string().contains(needle), "{text}: {err}");
        }
        assert!(Thresholds::parse("[default]\nclosed = true\nloops = 1\nplane_method = \"exact\"").is_ok());
    }

    #[test]
    fn thresholds_for_an_absent_object_are_an_error() {
        let t = Thresholds::parse("[objects.suzanne]\nre_v_pct.max = 1").unwrap();
        let err = check_run(&run(), &t, None, &CheckOptions::default()).unwrap_err();
        assert_eq!(
            err,
            ThresholdsError::UnknownObject {
                object: "suzanne".into(),
                present: "cube, bunny, teapot".into()
            }
        );
    }

    #[test]
    fn an_identical_baseline_passes() {
        let report =
            check_run(&run(), &Thresholds::default(), Some(&run()), &CheckOptions::default()).unwrap();
        assert!(report.passed(), "{report}");
        assert!(report.checked > 3 * 10);
    }

    #[test]
    fn a_baseline_with_other_objects_fails_both_ways() {
        let mut old = run();
        old.objects[0].object = "sphere".into();
        let report = check_run(&run(), &Thresholds::default(), Some(&old), &CheckOptions::default()).unwrap();
        assert_eq!(
            lines(&report)[..2],
            [
                "FAIL cube: object = present, limit absent from the baseline (object not in baseline)",
                "FAIL sphere: object = absent, limit present in the baseline (object missing)",
            ]
        );
        assert_eq!(report.failures.len(), 2);
    }

    #[test]
    fn status_ok_to_error_is_a_regression() {
        let mut new = run();
        new.objects[0].fail("no halving plane");
        let report = check_run(&new, &Thresholds::default(), Some(&run()), &CheckOptions::default()).unwrap();
        assert_eq!(
            lines(&report)[0],
            "FAIL cube: status = error (no halving plane), limit baseline ok (status regressed)"
        );
        assert_eq!(report.failures.len(), 1);
    }

    #[test]
    fn the_floor_keeps_round_off_from_counting_as_regression() {
        let (d, floor) = direction_of("re_v_pct");
        assert_eq!(judge(d, floor, 1.0, 1e-14, 2e-14), None);
        assert_eq!(judge(d, floor, 1.0, 0.0, 5e-11), None);
        assert_eq!(judge(d, floor, 1.0, 1e-14, 1e-9), Some(FailureKind::Regressed));
        // Better is never a failure.
        assert_eq!(judge(d, floor, 0.0, 0.5, 1e-14), None);
        // Counts have no floor: the first collision counts.
        let (d, floor) = direction_of("collisions");
        assert_eq!(judge(d, floor, 5.0, 0.0, 1.0), Some(FailureKind::Regressed));
        assert_eq!(judge(d, floor, 5.0, 100.0, 104.0), None);
        let (d, floor) = direction_of("reached_pct");
        assert_eq!(judge(d, floor, 1.0, 100.0, 98.0), Some(FailureKind::Regressed));
        assert_eq!(judge(d, floor, 1.0, 98.0, 100.0), None);
        let (d, floor) = direction_of("volume_balance");
        assert_eq!(judge(d, floor, 1.0, 1e-16, -3e-16), None);
        assert_eq!(judge(d, floor, 1.0, 1e-16, -1e-9), Some(FailureKind::Regressed));
        let (d, floor) = direction_of("plane_d");
        assert_eq!(d, Direction::Equal);
        assert_eq!(judge(d, floor, 0.0, 1e-17, -1e-17), None);
        assert_eq!(judge(d, floor, 1.0, 0.5, 0.4), Some(FailureKind::Changed));
    }

    #[test]
    fn baseline_regressions_and_changes_are_reported() {
        let mut new = run();
        new.objects[1].re_v_pct = Some(2e-6);
        new.objects[1].triangles = Some(17_000);
        new.objects[1].reached_pct = Some(97.0);
        new.objects[2].re_v_pct = Some(2e-13);
        new.objects[2].plane_method = Some("box".into());
        new.objects[0].mean_tool_distance_mm = None;
        let report = check_run(&new, &Thresholds::default(), Some(&run()), &CheckOptions::default()).unwrap();
        let got: Vec<_> =
            report.failures.iter().map(|f| (f.object.as_str(), f.metric.as_str(), f.kind)).collect();
        assert_eq!(
            got,
            [
                ("cube", "mean_tool_distance_mm", FailureKind::Missing),
                ("bunny", "triangles", FailureKind::Changed),
                ("bunny", "re_v_pct", FailureKind::Regressed),
                ("bunny", "reached_pct", FailureKind::Regressed),
                ("teapot", "plane_method", FailureKind::Changed),
            ]
        );
        assert_eq!(
            report.failures[2].to_string(),
            "bunny: re_v_pct = 2e-6, limit <= baseline 3e-12 within 1% (floor 1e-10) (regressed)"
        );
    }

    #[test]
    fn timings_count_only_on_request_and_above_the_floor() {
        let mut slow = run();
        slow.objects[0].ik_ms = Some(50.0);
        slow.objects[1].plane_ms = Some(0.1);
        let mut old = run();
        old.objects[1].plane_ms = Some(0.01);
        let off = check_run(&slow, &Thresholds::default(), Some(&old), &CheckOptions::default()).unwrap();
        assert!(off.passed(), "{off}");
        let options = CheckOptions { timing_ratio: Some(2.0), ..CheckOptions::default() };
        let on = check_run(&slow, &Thresholds::default(), Some(&old), &options).unwrap();
        assert_eq!(lines(&on)[0], "FAIL cube: ik_ms = 50, limit <= 2 x baseline 20 (floor 1 ms) (slower)");
        assert_eq!(on.failures.len(), 1);
    }

    #[test]
    fn bad_options_are_errors() {
        let bad = CheckOptions { tolerance_pct: -1.0, timing_ratio: None };
        assert!(matches!(bad.validate(), Err(CheckError::BadOption { .. })));
    }

    #[test]
    fn the_direction_table_names_real_metrics() {
        for (metric, _, floor) in DIRECTIONS {
            assert!(row_field_names().iter().any(|n| n == metric), "{metric}");
            assert!(!is_timing(metric) && floor >= 0.0);
        }
    }
}
