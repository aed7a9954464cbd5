//! What a check found: one [`Failure`] per failed comparison, with its numbers formatted at full
//! precision, and the [`CheckReport`] that prints them and a one-line verdict.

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

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}: {} = {}, limit {} ({})", self.object, self.metric, self.value, self.limit, self.kind)
    }
}

/// Everything a check found.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct CheckReport {
    pub failures: Vec<Failure>,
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

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        for failure in &self.failures {
            writeln!(f, "FAIL {failure}")?;
        }
        if self.passed() {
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
            )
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
