//! The verdict for machines: `--format json` (one object: passed, checked, failures) and
//! `--format junit` (JUnit XML, the format GitLab's `artifacts:reports:junit` and Jenkins' JUnit
//! plugin read): one test suite, one test case per object (plus one for the run itself when it
//! failed as a whole), and in each failed case one `<failure>` listing its failed checks.

use std::fmt;
use std::str::FromStr;

use serde_json::json;

use super::outcome::CheckReport;
use crate::text::escape_markup as escape;

/// How `check` reports its verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ReportFormat {
    Text,
    Json,
    Junit,
}

impl FromStr for ReportFormat {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "text" => Ok(Self::Text),
            "json" => Ok(Self::Json),
            "junit" => Ok(Self::Junit),
            _ => Err(format!("'{s}' is not a report format: use text, json or junit")),
        }
    }
}

impl fmt::Display for ReportFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Text => "text",
            Self::Json => "json",
            Self::Junit => "junit",
        })
    }
}

/// The report as pretty JSON: `{passed, checked, summary, failures: [{object, metric, value,
/// limit, kind}]}`.
pub(crate) fn to_json(report: &CheckReport) -> String {
    let failures: Vec<_> = report
        .failures
        .iter()
        .map(|f| {
            json!({"object": f.object, "metric": f.metric, "value": f.value, "limit": f.limit,
                   "kind": f.kind.to_string()})
        })
        .collect();
    let summary = report.to_string().lines().last().unwrap_or_default().to_string();
    let value = json!({"passed": report.passed(), "checked": report.checked, "summary": summary,
                       "failures": failures});
    format!("{value:#}\n")
}

/// The report as JUnit XML.
pub(crate) fn to_junit(report: &CheckReport) -> String {
    let mut cases: Vec<&str> = report.objects.iter().map(String::as_str).collect();
    for failure in &report.failures {
        if !cases.contains(&failure.object.as_str()) {
            cases.push(&failure.object);
        }
    }
    let failed_cases = cases.iter().filter(|case| report.failures.iter().any(|f| f.object == **case)).count();
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let totals = format!("tests=\"{}\" failures=\"{failed_cases}\" errors=\"0\"", cases.len());
    xml.push_str(&format!("<testsuites name=\"cutsim check\" {totals}>\n"));
    xml.push_str(&format!("  <testsuite name=\"cutsim check\" {totals} skipped=\"0\">\n"));
    for case in cases {
        let failures: Vec<_> = report.failures.iter().filter(|f| f.object == case).collect();
        let name = escape(case);
        if failures.is_empty() {
            xml.push_str(&format!("    <testcase classname=\"cutsim.check\" name=\"{name}\"/>\n"));
            continue;
        }
        let first = &failures[0];
        let message = match failures.len() {
            1 => format!("{} {}", first.metric, first.kind),
            n => format!("{n} checks failed, first {} {}", first.metric, first.kind),
        };
        let body: Vec<String> = failures.iter().map(|f| escape(&f.to_string())).collect();
        xml.push_str(&format!(
            "    <testcase classname=\"cutsim.check\" name=\"{name}\">\n      <failure message=\"{}\" type=\"{}\">{}</failure>\n    </testcase>\n",
            escape(&message),
            escape(&first.kind.to_string()),
            body.join("\n")
        ));
    }
    xml.push_str("  </testsuite>\n</testsuites>\n");
    xml
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::tests::{run, thresholds};
    use crate::check::{check_run, CheckOptions};

    fn doctored() -> CheckReport {
        let mut bad = run();
        bad.objects[1].re_v_pct = Some(0.25);
        bad.objects[2].fail("mesh <open> & \"broken\"");
        check_run(&bad, &thresholds(), None, &CheckOptions::default()).unwrap()
    }

    #[test]
    fn junit_has_a_case_per_object_and_a_failure_per_failed_object() {
        let xml = to_junit(&doctored());
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites"), "{xml}");
        assert!(xml.contains("tests=\"3\" failures=\"2\""), "{xml}");
        assert_eq!(xml.matches("<testcase ").count(), 3);
        assert_eq!(xml.matches("<failure ").count(), 2);
        assert!(xml.contains("<testcase classname=\"cutsim.check\" name=\"cube\"/>"), "{xml}");
        assert!(xml.contains("mesh &lt;open&gt; &amp; &quot;broken&quot;"), "{xml}");
        assert!(!xml.contains("<open>"));
    }

    #[test]
    fn json_carries_the_verdict_and_every_failure() {
        let value: serde_json::Value = serde_json::from_str(&to_json(&doctored())).unwrap();
        assert_eq!(value["passed"], false);
        assert_eq!(value["failures"].as_array().unwrap().len(), 2);
        assert_eq!(value["failures"][0]["object"], "bunny");
        assert_eq!(value["failures"][0]["kind"], "above max");
        assert!(value["summary"].as_str().unwrap().starts_with("check failed: 2 of"));
    }
}
