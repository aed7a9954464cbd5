//! What a check found: one [`Failure`] per failed comparison, with its numbers formatted at full
//! precision, and the [`CheckReport`] that prints them and a one-line verdict. The failures of an
//! object listed in `expected_failures` are kept apart ([`CheckReport::expected`]): reported,
//! but the gate passes. [`Warning`]s are what the gate did not judge, such as thresholds for
//! objects the run does not have; they never fail it.

use std::fmt;

use serde_json::Value;

/// Why a check failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FailureKind {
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
    /// The run did not finish.
    Incomplete,
    /// Listed in `expected_failures`, but every check holds (a failure only with `--strict`).
    UnexpectedPass,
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
            FailureKind::Incomplete => "incomplete run",
            FailureKind::UnexpectedPass => "expected failure passed",
        })
    }
}

/// One failed check, with its numbers already formatted at full precision.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Failure {
    pub object: String,
    pub metric: String,
    pub value: String,
    pub limit: String,
    pub kind: FailureKind,
}

impl Failure {
    /// What failed, without the object: `re_v_pct = 0.25, limit max 1e-10 (above max)`.
    pub(crate) fn detail(&self) -> String {
        format!("{} = {}, limit {} ({})", self.metric, self.value, self.limit, self.kind)
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}: {}", self.object, self.detail())
    }
}

/// Something the gate did not judge and the user should know: a name in the thresholds that
/// matches no object of the run, an expected failure that now passes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Warning {
    /// The object the warning is about.
    pub object: String,
    /// The whole message, naming the file and the fix.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Everything a check found.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct CheckReport {
    pub failures: Vec<Failure>,
    /// Failed checks of the objects in `expected_failures`: reported, not failing the gate.
    pub expected: Vec<Failure>,
    pub warnings: Vec<Warning>,
    /// Number of individual comparisons made (bounds, baseline metrics, object presence).
    pub checked: usize,
    /// The run's objects, in run order: the test cases of a JUnit report.
    pub objects: Vec<String>,
}

impl CheckReport {
    /// True when no check failed.
    pub(crate) fn passed(&self) -> bool {
        self.failures.is_empty()
    }

    /// Records that `metric` of `object` failed: it is `value`, the limit says `limit`.
    pub(super) fn fail(
        &mut self,
        object: &str,
        metric: &str,
        value: impl Into<String>,
        limit: impl Into<String>,
        kind: FailureKind,
    ) {
        self.failures.push(Failure {
            object: object.to_string(),
            metric: metric.to_string(),
            value: value.into(),
            limit: limit.into(),
            kind,
        });
    }
}

impl CheckReport {
    /// The objects with expected failures, each once, in report order.
    pub(crate) fn expected_objects(&self) -> Vec<&str> {
        let mut objects: Vec<&str> = Vec::new();
        for failure in &self.expected {
            if !objects.contains(&failure.object.as_str()) {
                objects.push(&failure.object);
            }
        }
        objects
    }
}

/// `FAIL` and `XFAIL` lines (the latter: an object in `expected_failures` failed as expected),
/// then the verdict. Warnings are not part of it: they go to stderr in every format.
impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        for failure in &self.failures {
            writeln!(f, "FAIL {failure}")?;
        }
        for failure in &self.expected {
            writeln!(f, "XFAIL {failure}")?;
        }
        let as_expected = match self.expected.len() {
            0 => String::new(),
            n => format!("{n} failed as expected ({})", self.expected_objects().join(", ")),
        };
        if self.passed() && !self.expected.is_empty() {
            let held = self.checked.saturating_sub(self.expected.len());
            write!(f, "check passed: {held} of {} checks hold; {as_expected}", self.checked)
        } else if self.passed() {
            match self.checked {
                1 => write!(f, "check passed: 1 check holds"),
                n => write!(f, "check passed: all {n} checks hold"),
            }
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
            )?;
            if !as_expected.is_empty() {
                write!(f, "; {as_expected}")?;
            }
            Ok(())
        }
    }
}

/// A field value for a failure line: floats at full round-trip precision (`1e-13`, `0.5`),
/// integers and text as they are, `null` as `missing`.
pub(super) fn show(value: &Value) -> String {
    match value {
        Value::Null => "missing".into(),
        Value::Number(n) if n.is_f64() => n.as_f64().map_or_else(|| n.to_string(), show_f64),
        Value::Number(n) => n.to_string(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Round-trip form without a redundant `.0` (`1e-10`, `0.5`, `3`).
pub(super) fn show_f64(x: f64) -> String {
    let text = crate::text::round_trip(x);
    match text.strip_suffix(".0") {
        Some(integral) => integral.to_string(),
        None => text,
    }
}
