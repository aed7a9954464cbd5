//! The names a thresholds file gives objects, against the run's. A gate made for one dataset is
//! reused on another, so an `[objects.<name>]` table or an `expected_failures` name that matches
//! no object of the run is a warning (the rest of the file still judges), and an error only with
//! `--strict`. The failed checks of an expected failure are set apart: reported, not failing the
//! gate. One whose checks all hold is a warning to take it off the list, or with `--strict` a
//! failure (pytest's `xfail(strict=True)`): a fix that nobody noticed would otherwise let the
//! object break again unseen.

use super::outcome::{CheckReport, FailureKind, Warning};
use super::thresholds::{self, Thresholds, ThresholdsError};
use super::{CheckOptions, SiteOf};
use crate::record::RunRecord;

/// A warning per name of `thresholds` that matches no object of `run`; with `--strict`, the
/// error of the first instead.
pub(super) fn warn_unmatched(
    run: &RunRecord,
    thresholds: &Thresholds,
    options: &CheckOptions,
    site: SiteOf,
    report: &mut CheckReport,
) -> Result<(), ThresholdsError> {
    for (object, problem) in unmatched_names(run, thresholds) {
        if options.strict {
            return Err(problem);
        }
        let (table, key) = problem.key().unwrap_or_default();
        let message = format!("{}: {problem}; ignored (--strict makes this an error)", site(table, key));
        report.warnings.push(Warning { object, message });
    }
    Ok(())
}

/// Every `[objects.<name>]` table and `expected_failures` name that matches no object of `run`,
/// with the error it is under `--strict`.
fn unmatched_names(run: &RunRecord, thresholds: &Thresholds) -> Vec<(String, ThresholdsError)> {
    let in_run = |name: &str| run.objects.iter().any(|row| row.object == name);
    let present = || names_shown(run.objects.iter().map(|row| row.object.as_str()));
    let tables = thresholds.objects.keys().filter(|name| !in_run(name)).map(|object| {
        (object.clone(), ThresholdsError::UnknownObject { object: object.clone(), present: present() })
    });
    let listed = thresholds.expected_failures.iter().filter(|name| !in_run(name)).map(|object| {
        (
            object.clone(),
            ThresholdsError::UnknownExpectedFailure { object: object.clone(), present: present() },
        )
    });
    tables.chain(listed).collect()
}

/// Most object names a message lists before it says how many more there are.
const NAMES_SHOWN: usize = 12;

/// `a, b, c`, or the first [`NAMES_SHOWN`] and `… (N more)`: a dataset may have thousands.
fn names_shown<'a>(names: impl ExactSizeIterator<Item = &'a str>) -> String {
    let count = names.len();
    let shown: Vec<&str> = names.take(NAMES_SHOWN).collect();
    match count.saturating_sub(NAMES_SHOWN) {
        0 => shown.join(", "),
        more => format!("{}, … ({more} more)", shown.join(", ")),
    }
}

/// Moves the failures of the run's objects listed in `expected_failures` to `report.expected`;
/// a listed object with none passes unexpectedly: a warning, or with `--strict` a failure.
pub(super) fn set_apart_expected_failures(
    run: &RunRecord,
    thresholds: &Thresholds,
    options: &CheckOptions,
    site: SiteOf,
    report: &mut CheckReport,
) {
    let listed = |object: &str| thresholds.expected_failures.iter().any(|name| name == object);
    let (expected, failures) =
        std::mem::take(&mut report.failures).into_iter().partition(|f| listed(&f.object));
    report.failures = failures;
    report.expected = expected;
    for row in run.objects.iter().filter(|row| listed(&row.object)) {
        if report.expected.iter().any(|f| f.object == row.object) {
            continue;
        }
        let object = row.object.as_str();
        if options.strict {
            report.checked += 1;
            let limit = "fails (it is in expected_failures: remove it there)";
            report.fail(object, thresholds::EXPECTED_FAILURES, "passes", limit, FailureKind::UnexpectedPass);
        } else {
            let message = format!(
                "{}: expected failure now passes: remove `{object}` from expected_failures (--strict fails the gate on this)",
                site("", thresholds::EXPECTED_FAILURES)
            );
            report.warnings.push(Warning { object: object.to_string(), message });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::baseline::DEFAULT_TOLERANCE_PCT;
    use crate::check::tests::{check_texts, lines, row, run, THRESHOLDS};
    use crate::check::{check_run, CheckError};

    const STRICT: CheckOptions = CheckOptions {
        tolerance_pct: DEFAULT_TOLERANCE_PCT,
        timing_ratio: None,
        allow_empty: false,
        allow_incomplete: false,
        strict: true,
    };

    #[test]
    fn thresholds_for_an_absent_object_are_a_warning_and_with_strict_an_error() {
        let text = format!("{THRESHOLDS}\n[objects.suzanne]\nre_v_pct.max = 1\n");
        let t = Thresholds::parse(&text).unwrap();
        let report = check_run(&run(), &t, None, &CheckOptions::default()).unwrap();
        assert!(report.passed(), "{report}");
        assert_eq!(report.checked, 12, "the other tables still judge");
        assert_eq!(report.warnings.len(), 1);
        assert_eq!(report.warnings[0].object, "suzanne");
        assert_eq!(
            report.warnings[0].message,
            "thresholds: [objects.suzanne] names an object that is not in the metrics; objects there: cube, bunny, teapot; ignored (--strict makes this an error)"
        );
        let err = check_run(&run(), &t, None, &STRICT).unwrap_err();
        assert_eq!(
            err,
            ThresholdsError::UnknownObject {
                object: "suzanne".into(),
                present: "cube, bunny, teapot".into()
            }
        );
    }

    #[test]
    fn warnings_name_the_file_and_line_and_long_runs_are_cut_short() {
        let mut big = run();
        big.objects = (0..20).map(|i| row(&format!("part{i:02}"), 12, 0.0, 0.02)).collect();
        let text = format!("{THRESHOLDS}\n[objects.suzanne]\nre_v_pct.max = 1\n");
        let report = check_texts(&big, &text, &CheckOptions::default()).unwrap();
        let message = &report.warnings[0].message;
        assert!(message.contains("thresholds.toml:10: [objects.suzanne]"), "{message}");
        assert!(message.contains("part00, part01,") && message.contains("part11, … (8 more)"), "{message}");
        assert!(!message.contains("part12"), "{message}");
        let err = check_texts(&big, &text, &STRICT).unwrap_err();
        assert!(err.to_string().contains("thresholds.toml:10: [objects.suzanne] names an object"), "{err}");
    }

    #[test]
    fn a_gate_whose_tables_all_name_other_objects_checks_nothing_and_is_an_error() {
        let err =
            check_texts(&run(), "[objects.suzanne]\nloops = 1\n", &CheckOptions::default()).unwrap_err();
        assert!(matches!(err, CheckError::Empty { .. }), "{err:?}");
        assert!(err.to_string().contains("no bound applies to an object of the run"), "{err}");
    }

    /// The shared run with teapot errored, judged by [`THRESHOLDS`] with `listed` expected to fail.
    fn with_expected(listed: &str, options: &CheckOptions) -> Result<CheckReport, ThresholdsError> {
        let mut broken = run();
        broken.objects[2].fail("mesh is not closed: 3 boundary loops");
        let t = Thresholds::parse(&format!("expected_failures = [{listed}]\n{THRESHOLDS}")).unwrap();
        check_run(&broken, &t, None, options)
    }

    #[test]
    fn an_expected_failure_that_fails_passes_the_gate_and_is_reported() {
        let report = with_expected("\"teapot\"", &CheckOptions::default()).unwrap();
        assert!(report.passed(), "{report}");
        assert!(report.failures.is_empty() && report.warnings.is_empty(), "{report:?}");
        assert_eq!(
            lines(&report),
            [
                "XFAIL teapot: status = error (mesh is not closed: 3 boundary loops), limit = ok (not equal)",
                "check passed: 8 of 9 checks hold; 1 failed as expected (teapot)",
            ]
        );
        // The other objects are judged as ever.
        let mut worse = run();
        worse.objects[2].fail("mesh is not closed");
        worse.objects[0].re_v_pct = Some(1.0);
        let t = Thresholds::parse(&format!("expected_failures = [\"teapot\"]\n{THRESHOLDS}")).unwrap();
        let report = check_run(&worse, &t, None, &CheckOptions::default()).unwrap();
        assert!(!report.passed());
        assert_eq!(
            lines(&report).last().unwrap(),
            "check failed: 1 of 9 checks failed, in 1 object; 1 failed as expected (teapot)"
        );
    }

    #[test]
    fn an_expected_failure_that_passes_is_a_warning_and_with_strict_a_failure() {
        let report = with_expected("\"teapot\", \"cube\"", &CheckOptions::default()).unwrap();
        assert!(report.passed(), "{report}");
        assert_eq!(report.warnings.len(), 1, "{report:?}");
        assert_eq!(report.warnings[0].object, "cube");
        assert!(
            report.warnings[0]
                .message
                .contains("expected failure now passes: remove `cube` from expected_failures"),
            "{}",
            report.warnings[0]
        );
        let strict = with_expected("\"teapot\", \"cube\"", &STRICT).unwrap();
        assert!(!strict.passed());
        assert!(strict.warnings.is_empty());
        assert_eq!(strict.failures.len(), 1);
        assert_eq!(strict.failures[0].kind, FailureKind::UnexpectedPass);
        assert_eq!(
            strict.failures[0].to_string(),
            "cube: expected_failures = passes, limit fails (it is in expected_failures: remove it there) (expected failure passed)"
        );
    }

    #[test]
    fn an_expected_failure_naming_no_object_follows_strict() {
        let report = with_expected("\"teapot\", \"ghost\"", &CheckOptions::default()).unwrap();
        assert!(report.passed(), "{report}");
        assert_eq!(report.warnings.len(), 1);
        assert!(
            report.warnings[0].message.contains("expected_failures names `ghost`"),
            "{}",
            report.warnings[0]
        );
        let err = with_expected("\"teapot\", \"ghost\"", &STRICT).unwrap_err();
        assert!(
            matches!(err, ThresholdsError::UnknownExpectedFailure { ref object, .. } if object == "ghost")
        );
    }
}
