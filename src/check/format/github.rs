//! `--format github`: GitHub Actions workflow commands, one line each, which the runner turns
//! into annotations on the job: `::error` per failed check (on the metrics file, titled with the
//! object and metric), `::notice` per expected failure, `::warning` per warning (on the
//! thresholds file), and a bare `::error::` for an error that stopped `check`. A command ends at
//! its line's end and its properties at `,` and `::`, so messages are escaped as the runner
//! decodes them: `%` `\r` `\n` as `%25` `%0D` `%0A`, and in properties also `:` `,` as `%3A` `%2C`.

use std::path::Path;

use super::super::outcome::{CheckReport, Failure};
use super::Sources;

/// The report as workflow commands, one per line.
pub(super) fn to_github(report: &CheckReport, sources: Sources) -> String {
    let mut out = String::new();
    for failure in &report.failures {
        out.push_str(&annotation("error", sources.metrics, &title(failure, ""), &failure.detail()));
    }
    for failure in &report.expected {
        let title = title(failure, " (expected failure)");
        out.push_str(&annotation("notice", sources.metrics, &title, &failure.detail()));
    }
    for warning in &report.warnings {
        out.push_str(&annotation("warning", sources.thresholds, &warning.object, &warning.message));
    }
    out
}

/// The error that stopped `check`, as one `::error::` command.
pub(super) fn error_github(message: &str) -> String {
    format!("::error::{}\n", data(message))
}

/// `bunny: re_v_pct` and `suffix`.
fn title(failure: &Failure, suffix: &str) -> String {
    format!("{}: {}{suffix}", failure.object, failure.metric)
}

/// `::LEVEL file=FILE,title=TITLE::MESSAGE` and a line end.
fn annotation(level: &str, file: &Path, title: &str, message: &str) -> String {
    let file = property(&file.display().to_string());
    format!("::{level} file={file},title={}::{}\n", property(title), data(message))
}

/// A command's message: `%`, carriage return and line feed escaped.
fn data(text: &str) -> String {
    text.replace('%', "%25").replace('\r', "%0D").replace('\n', "%0A")
}

/// A command's property value: as [`data`], and `:` and `,` too.
fn property(text: &str) -> String {
    data(text).replace(':', "%3A").replace(',', "%2C")
}

#[cfg(test)]
mod tests {
    use super::super::tests::{doctored, with_expected_failure};
    use super::*;

    fn sources() -> Sources<'static> {
        Sources { metrics: Path::new("out/metrics.json"), thresholds: Path::new("gate,v1.toml") }
    }

    #[test]
    fn every_failed_check_is_an_error_annotation_on_the_metrics() {
        let out = to_github(&doctored(), sources());
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(
            lines,
            [
                "::error file=out/metrics.json,title=bunny%3A re_v_pct::re_v_pct = 0.25, limit max 1e-10 (above max)",
                "::error file=out/metrics.json,title=teapot%3A status::status = error (mesh <open> & \"broken\"), limit = ok (not equal)",
            ]
        );
    }

    #[test]
    fn expected_failures_are_notices_and_warnings_point_at_the_thresholds() {
        let out = to_github(&with_expected_failure(), sources());
        assert!(
            out.contains(
                "::notice file=out/metrics.json,title=teapot%3A status (expected failure)::status = error"
            ),
            "{out}"
        );
        let warning = out.lines().find(|l| l.starts_with("::warning ")).unwrap();
        assert!(
            warning.starts_with("::warning file=gate%2Cv1.toml,title=suzanne::thresholds: [objects.suzanne]"),
            "{warning}"
        );
        assert_eq!(out.lines().count(), 3, "{out}");
    }

    #[test]
    fn messages_and_properties_are_escaped_as_the_runner_reads_them() {
        assert_eq!(data("100% done\r\nnext"), "100%25 done%0D%0Anext");
        assert_eq!(property("a: b, c%\n"), "a%3A b%2C c%25%0A");
        assert_eq!(error_github("m.json: bad\nline 2"), "::error::m.json: bad%0Aline 2\n");
        let mut report = doctored();
        report.failures[0].object = "odd, name:\n%".into();
        let first = to_github(&report, sources()).lines().next().unwrap().to_string();
        assert!(first.contains("title=odd%2C name%3A%0A%25%3A re_v_pct::"), "{first}");
    }
}
