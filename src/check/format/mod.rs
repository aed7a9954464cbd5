//! The verdict for machines, on stdout: `--format json` (one object), `--format junit` (JUnit
//! XML, [`junit`]) and `--format github` (GitHub Actions workflow commands, [`github`]). Each
//! also has a form for the error that stopped `check` before a verdict (an unreadable metrics
//! file, a malformed thresholds file), so a CI job that collects the output always gets a
//! document it can read, saying what went wrong. Text goes to stderr and is not written here.

mod github;
mod junit;

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use serde_json::json;

use super::outcome::{CheckReport, Failure};

/// How `check` reports its verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ReportFormat {
    Text,
    Json,
    Junit,
    Github,
}

impl FromStr for ReportFormat {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "text" => Ok(Self::Text),
            "json" => Ok(Self::Json),
            "junit" => Ok(Self::Junit),
            "github" => Ok(Self::Github),
            _ => Err(format!("'{s}' is not a report format: use text, json, junit or github")),
        }
    }
}

impl fmt::Display for ReportFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Text => "text",
            Self::Json => "json",
            Self::Junit => "junit",
            Self::Github => "github",
        })
    }
}

/// The files a verdict is about, for the formats that point at them (GitHub annotations).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sources<'a> {
    /// The run's metrics.json: failed checks are annotated on it.
    pub metrics: &'a Path,
    /// The thresholds file: warnings about its names are annotated on it.
    pub thresholds: &'a Path,
}

/// What `check` writes on stdout for `report` in `format`; nothing for text.
pub(crate) fn report_output(format: ReportFormat, report: &CheckReport, sources: Sources) -> String {
    match format {
        ReportFormat::Text => String::new(),
        ReportFormat::Json => to_json(report),
        ReportFormat::Junit => junit::to_junit(report),
        ReportFormat::Github => github::to_github(report, sources),
    }
}

/// What `check` writes on stdout when `message`, an error, stopped it before a verdict; nothing
/// for text (the error goes to stderr in every format).
pub(crate) fn error_output(format: ReportFormat, message: &str) -> String {
    match format {
        ReportFormat::Text => String::new(),
        ReportFormat::Json => format!("{:#}\n", json!({"passed": false, "error": message})),
        ReportFormat::Junit => junit::error_junit(message),
        ReportFormat::Github => github::error_github(message),
    }
}

/// The report as pretty JSON: `{passed, checked, summary, failures: [{object, metric, value,
/// limit, kind}], expected_failures: [the same], warnings: [{object, message}]}`.
fn to_json(report: &CheckReport) -> String {
    let failures = |list: &[Failure]| -> Vec<_> {
        list.iter()
            .map(|f| {
                json!({"object": f.object, "metric": f.metric, "value": f.value, "limit": f.limit,
                       "kind": f.kind.to_string()})
            })
            .collect()
    };
    let warnings: Vec<_> =
        report.warnings.iter().map(|w| json!({"object": w.object, "message": w.message})).collect();
    let value = json!({"passed": report.passed(), "checked": report.checked, "summary": summary(report),
                       "failures": failures(&report.failures),
                       "expected_failures": failures(&report.expected), "warnings": warnings});
    format!("{value:#}\n")
}

/// The verdict line of `report`, its text's last line.
pub(crate) fn summary(report: &CheckReport) -> String {
    report.to_string().lines().last().unwrap_or_default().to_string()
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::check::tests::{run, thresholds};
    use crate::check::{check_run, CheckOptions, Thresholds};

    /// The shared run with bunny's RE_V too high and teapot errored (a name with markup in it).
    pub(in crate::check) fn doctored() -> CheckReport {
        let mut bad = run();
        bad.objects[1].re_v_pct = Some(0.25);
        bad.objects[2].fail("mesh <open> & \"broken\"");
        check_run(&bad, &thresholds(), None, &CheckOptions::default()).unwrap()
    }

    /// [`doctored`] with teapot an expected failure and a table for an object the run lacks.
    pub(in crate::check) fn with_expected_failure() -> CheckReport {
        let mut bad = run();
        bad.objects[1].re_v_pct = Some(0.25);
        bad.objects[2].fail("mesh <open> & \"broken\"");
        let text = format!(
            "expected_failures = [\"teapot\"]\n{}\n[objects.suzanne]\nloops = 1\n",
            crate::check::tests::THRESHOLDS
        );
        check_run(&bad, &Thresholds::parse(&text).unwrap(), None, &CheckOptions::default()).unwrap()
    }

    #[test]
    fn json_carries_the_verdict_and_every_failure() {
        let value: serde_json::Value = serde_json::from_str(&to_json(&doctored())).unwrap();
        assert_eq!(value["passed"], false);
        assert_eq!(value["failures"].as_array().unwrap().len(), 2);
        assert_eq!(value["failures"][0]["object"], "bunny");
        assert_eq!(value["failures"][0]["kind"], "above max");
        assert!(value["summary"].as_str().unwrap().starts_with("check failed: 2 of"));
        assert_eq!(value["warnings"], json!([]));
    }

    #[test]
    fn json_keeps_expected_failures_and_warnings_apart() {
        let value: serde_json::Value = serde_json::from_str(&to_json(&with_expected_failure())).unwrap();
        assert_eq!(value["failures"].as_array().unwrap().len(), 1, "{value:#}");
        assert_eq!(value["expected_failures"][0]["object"], "teapot");
        assert_eq!(value["warnings"][0]["object"], "suzanne");
        let warning = value["warnings"][0]["message"].as_str().unwrap();
        assert!(warning.contains("[objects.suzanne]") && warning.contains("--strict"), "{warning}");
    }

    #[test]
    fn a_json_error_is_an_object_with_the_message() {
        let value: serde_json::Value =
            serde_json::from_str(&error_output(ReportFormat::Json, "cannot read m.json: gone")).unwrap();
        assert_eq!(value, json!({"passed": false, "error": "cannot read m.json: gone"}));
        assert_eq!(error_output(ReportFormat::Text, "x"), "");
    }
}
