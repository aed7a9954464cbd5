//! The CI gate: a run's metrics against fixed thresholds (TOML) and, optionally, against an
//! older run. Thresholds bound a metric (`re_v_pct.max = 1e-10`) or pin a value (`status = "ok"`)
//! for all objects, overridden per object. A baseline flags every metric that got worse by more
//! than a tolerance, where "worse" has a direction per metric ([`baseline::DIRECTIONS`]) and changes below a
//! per-metric floor never count, so round-off noise (1e-14 → 2e-14) is not a 100 % regression.
//! Failed checks are the answer (exit 1); unreadable or malformed inputs are [`CheckError`]s (exit 2).
//! The gate cannot be fooled by what checks nothing: a thresholds file without bounds, a run
//! without objects, NaN bounds and another tool's JSON are errors, and a run that did not finish
//! (`complete: false`) fails, unless the caller says it means it (`--allow-empty`,
//! `--allow-incomplete`). A run or baseline that lists an object twice is refused, values that
//! cannot be negative (RE_V, distances, shares, times) are bounded at 0 whatever the thresholds
//! say, and a baseline `null` against a number counts as a change.
//! One gate serves any dataset: names in the thresholds that match no object of the run are
//! warnings (`--strict`: errors), and `expected_failures` lists objects known to fail, whose failed
//! checks are reported but pass the gate; one that now passes is a warning (`--strict`: a
//! failure, as pytest's `xfail(strict=True)`). [`init`] writes a starting file of the physical
//! bounds. [`format`] writes the verdict, or the error that stopped it, as text, JSON, JUnit XML
//! or GitHub workflow commands.

mod baseline;
mod bounds;
mod format;
mod init;
mod names;
mod outcome;
mod thresholds;

use std::fmt;
use std::path::{Path, PathBuf};

pub(crate) use baseline::{DEFAULT_TIMING_RATIO, DEFAULT_TOLERANCE_PCT};
pub(crate) use format::{error_output, report_output, summary, ReportFormat, Sources};
pub(crate) use init::init_text;
pub(crate) use outcome::CheckReport;
pub(crate) use thresholds::{Thresholds, ThresholdsError};

use outcome::FailureKind;

use crate::record::{ReadRunError, RunRecord};

/// How a baseline comparison is judged.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CheckOptions {
    /// Allowed worsening against the baseline, in percent of the baseline value.
    pub tolerance_pct: f64,
    /// `Some(r)`: a timing fails when it exceeds `r ×` the baseline's. `None`: timings ignored.
    /// Only meaningful when the baseline was written on the same machine.
    pub timing_ratio: Option<f64>,
    /// Accept thresholds that bound nothing and runs without objects.
    pub allow_empty: bool,
    /// Judge a run with `complete: false` instead of failing it.
    pub allow_incomplete: bool,
    /// Names in the thresholds that match no object are errors, not warnings, and an expected
    /// failure that passes fails the gate.
    pub strict: bool,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            tolerance_pct: DEFAULT_TOLERANCE_PCT,
            timing_ratio: None,
            allow_empty: false,
            allow_incomplete: false,
            strict: false,
        }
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

/// Inputs that could not be used at all; the caller exits 2.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum CheckError {
    #[error("cannot read {}: {message}", path.display())]
    Read { path: PathBuf, message: String },
    #[error("{} is not a cutsim metrics.json: {message}", path.display())]
    Metrics { path: PathBuf, message: String },
    #[error("{}: {problem}", Site(path, *line))]
    Thresholds { path: PathBuf, line: Option<usize>, problem: ThresholdsError },
    #[error("{message}")]
    BadOption { message: String },
    /// Another tool's JSON, or a newer cutsim's.
    #[error("{0}")]
    Foreign(String),
    #[error("{}: {message}; pass --allow-empty if that is meant", path.display())]
    Empty { path: PathBuf, message: String },
}

/// `file:line`, or `file` when the line is not known.
struct Site<'a>(&'a Path, Option<usize>);

impl fmt::Display for Site<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.1 {
            Some(line) => write!(f, "{}:{line}", self.0.display()),
            None => write!(f, "{}", self.0.display()),
        }
    }
}

fn read(path: &Path) -> Result<String, CheckError> {
    std::fs::read_to_string(path)
        .map_err(|e| CheckError::Read { path: path.to_path_buf(), message: e.to_string() })
}

/// Reads a `metrics.json`; errors name the file.
pub(crate) fn load_run(path: &Path) -> Result<RunRecord, CheckError> {
    crate::record::read_run(path).map_err(|e| match e {
        ReadRunError::Read { path, message } => CheckError::Read { path, message },
        ReadRunError::NotARun { path, message } => CheckError::Metrics { path, message },
        foreign @ ReadRunError::Foreign { .. } => CheckError::Foreign(foreign.to_string()),
    })
}

/// `cutsim check`: loads the files and judges them.
pub(crate) fn check_files(
    metrics: &Path,
    thresholds: &Path,
    baseline: Option<&Path>,
    options: &CheckOptions,
) -> Result<CheckReport, CheckError> {
    options.validate()?;
    let run = load_run(metrics)?;
    let (limits, lines) = Thresholds::load(thresholds)?;
    if !options.allow_empty && limits.is_empty() {
        let message = "no bounds: a gate that checks nothing passes everything".to_string();
        return Err(CheckError::Empty { path: thresholds.to_path_buf(), message });
    }
    if !options.allow_empty && run.objects.is_empty() {
        let message = "the run has no objects, so no threshold is checked".to_string();
        return Err(CheckError::Empty { path: metrics.to_path_buf(), message });
    }
    refuse_duplicates(&run, metrics)?;
    let old = baseline.map(load_run).transpose()?;
    if let (Some(old), Some(path)) = (&old, baseline) {
        refuse_duplicates(old, path)?;
    }
    let site = |table: &str, key: &str| Site(thresholds, lines.of_key(table, key)).to_string();
    let mut report = judge(&run, &limits, old.as_ref(), options, &site).map_err(|problem| {
        CheckError::Thresholds { path: thresholds.to_path_buf(), line: lines.of_error(&problem), problem }
    })?;
    if !options.allow_empty && report.checked == 0 {
        let message = "no bound applies to an object of the run (the file has no [default] bounds, and its [objects.<name>] tables name other objects)".to_string();
        return Err(CheckError::Empty { path: thresholds.to_path_buf(), message });
    }
    if !run.complete && !options.allow_incomplete {
        report.checked += 1;
        report.fail(
            RUN,
            "complete",
            "false",
            "= true: the run was killed or is still going; finish it with `cutsim eval --resume`, or pass --allow-incomplete",
            FailureKind::Incomplete,
        );
    }
    Ok(report)
}

/// An error when two rows of `run` share an object name: thresholds, the baseline and the
/// report all find an object by its name, so the second row would go unchecked.
fn refuse_duplicates(run: &RunRecord, path: &Path) -> Result<(), CheckError> {
    let mut seen = std::collections::BTreeSet::new();
    match run.objects.iter().find(|row| !seen.insert(row.object.as_str())) {
        Some(row) => Err(CheckError::Metrics {
            path: path.to_path_buf(),
            message: format!(
                "the object '{}' has more than one row; object names are unique in a run (merge the shards with `cutsim merge`, which refuses overlaps)",
                row.object
            ),
        }),
        None => Ok(()),
    }
}

/// The object name of failures about the whole run rather than one object.
pub(crate) const RUN: &str = "(run)";

/// Checks `run` against `thresholds` and, if given, `baseline`, with no file to name: the tests'
/// way in ([`check_files`] names the thresholds file in its warnings).
#[cfg(test)]
pub(crate) fn check_run(
    run: &RunRecord,
    thresholds: &Thresholds,
    baseline: Option<&RunRecord>,
    options: &CheckOptions,
) -> Result<CheckReport, ThresholdsError> {
    judge(run, thresholds, baseline, options, &|_, _| "thresholds".to_string())
}

/// Where a key of the thresholds file is, `thresholds.toml:12`, given its table (`""` at the top
/// level) and name.
pub(super) type SiteOf<'a> = &'a dyn Fn(&str, &str) -> String;

/// Checks `run` against `thresholds` and, if given, `baseline`; warnings about the thresholds
/// file start with the `site` of the name. Failures come in run order, per object in `Row` field
/// order, then objects that only the baseline has.
fn judge(
    run: &RunRecord,
    thresholds: &Thresholds,
    baseline: Option<&RunRecord>,
    options: &CheckOptions,
    site: SiteOf,
) -> Result<CheckReport, ThresholdsError> {
    let mut report = CheckReport {
        objects: run.objects.iter().map(|r| r.object.clone()).collect(),
        ..CheckReport::default()
    };
    names::warn_unmatched(run, thresholds, options, site, &mut report)?;
    for row in &run.objects {
        bounds::check_bounds(row, &thresholds.for_object(&row.object), &mut report);
        bounds::check_physical(row, &mut report);
    }
    if let Some(baseline) = baseline {
        baseline::compare_baseline(run, baseline, options, &mut report);
    }
    names::set_apart_expected_failures(run, thresholds, options, site, &mut report);
    Ok(report)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::outcome::FailureKind;
    use super::*;
    use crate::record::Row;
    use serde_json::Value;

    pub(super) fn row(object: &str, triangles: u64, re_v: f64, distance_mm: f64) -> Row {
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

    pub(super) fn run() -> RunRecord {
        let mut run = RunRecord::new(
            Value::Null,
            vec![
                row("cube", 12, 0.0, 0.02),
                row("bunny", 17_582, 3e-12, 0.08),
                row("teapot", 8_160, 1e-13, 0.3),
            ],
        );
        run.complete = true;
        run
    }

    pub(super) const THRESHOLDS: &str = r#"
        [default]
        status = "ok"
        re_v_pct.max = 1e-10
        mean_tool_distance_mm.max = 0.1
        limit_violations.max = 0
        [objects.teapot]
        mean_tool_distance_mm.max = 0.5
    "#;

    pub(super) fn thresholds() -> Thresholds {
        Thresholds::parse(THRESHOLDS).unwrap()
    }

    pub(super) fn lines(report: &CheckReport) -> Vec<String> {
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
    fn bad_options_are_errors() {
        let bad = CheckOptions { tolerance_pct: -1.0, ..CheckOptions::default() };
        assert!(matches!(bad.validate(), Err(CheckError::BadOption { .. })));
    }

    /// `check_files` on `run` written to a file and `thresholds` as the thresholds file.
    pub(super) fn check_texts(
        run: &RunRecord,
        thresholds: &str,
        options: &CheckOptions,
    ) -> Result<CheckReport, CheckError> {
        let dir = tempfile::tempdir().unwrap();
        let metrics = dir.path().join("metrics.json");
        let limits = dir.path().join("thresholds.toml");
        std::fs::write(&metrics, serde_json::to_string(run).unwrap()).unwrap();
        std::fs::write(&limits, thresholds).unwrap();
        check_files(&metrics, &limits, None, options)
    }

    #[test]
    fn an_incomplete_run_fails_unless_allowed() {
        let mut killed = run();
        killed.complete = false;
        let report = check_texts(&killed, THRESHOLDS, &CheckOptions::default()).unwrap();
        assert!(!report.passed());
        assert_eq!(report.failures.len(), 1);
        assert_eq!(report.failures[0].kind, FailureKind::Incomplete);
        let allowed = CheckOptions { allow_incomplete: true, ..CheckOptions::default() };
        assert!(check_texts(&killed, THRESHOLDS, &allowed).unwrap().passed());
        assert!(check_texts(&run(), THRESHOLDS, &CheckOptions::default()).unwrap().passed());
    }

    #[test]
    fn empty_gates_and_empty_runs_are_errors_unless_allowed() {
        let allowed = CheckOptions { allow_empty: true, ..CheckOptions::default() };
        for text in ["", "# only a comment\n", "[default]\n"] {
            let err = check_texts(&run(), text, &CheckOptions::default()).unwrap_err();
            assert!(matches!(err, CheckError::Empty { .. }), "{text:?}: {err:?}");
            assert!(err.to_string().contains("--allow-empty"), "{err}");
            assert!(check_texts(&run(), text, &allowed).unwrap().passed());
        }
        let mut empty = run();
        empty.objects.clear();
        let gate = "[default]\nstatus = \"ok\"\n";
        let err = check_texts(&empty, gate, &CheckOptions::default()).unwrap_err();
        assert!(err.to_string().contains("no objects"), "{err}");
        assert!(check_texts(&empty, gate, &allowed).unwrap().passed());
    }

    #[test]
    fn nan_bounds_no_longer_pass_a_bad_run_and_the_error_names_the_line() {
        let mut bad = run();
        bad.objects[0].re_v_pct = Some(5.0);
        let err =
            check_texts(&bad, "[default]\nstatus = \"ok\"\nre_v_pct.max = nan\n", &CheckOptions::default())
                .unwrap_err();
        let message = err.to_string();
        assert!(message.contains("thresholds.toml:3: `re_v_pct` in [default]"), "{message}");
    }

    #[test]
    fn another_tools_json_is_refused() {
        let mut foreign = run();
        foreign.tool = "trimesh-bench".into();
        let err = check_texts(&foreign, THRESHOLDS, &CheckOptions::default()).unwrap_err();
        assert!(err.to_string().contains("`trimesh-bench`, not by cutsim"), "{err}");
    }
}
