//! Comparing a run with an older one. Every metric with a better side has a [`Direction`]; a
//! change counts only when it exceeds both a tolerance (percent of the old value) and a per-metric
//! floor, so round-off noise (1e-14 → 2e-14) is not a 100 % regression. Timings (`*_ms`) are
//! compared only on request and by ratio.

use super::outcome::{show, show_f64, CheckReport, FailureKind};
use super::CheckOptions;
use crate::record::{row_fields, Row, RunRecord, Status};

/// Default baseline tolerance: 1 % leaves room for intended numeric changes (a reordered sum)
/// while a real regression of a deterministic metric is far larger.
pub(crate) const DEFAULT_TOLERANCE_PCT: f64 = 1.0;
/// Default timing ratio: wall-clock times on a shared 2-core machine vary by tens of percent.
pub(crate) const DEFAULT_TIMING_RATIO: f64 = 2.0;
/// Timings are compared as `max(old, TIMING_FLOOR_MS)`: sub-millisecond stages are pure noise.
pub(super) const TIMING_FLOOR_MS: f64 = 1.0;
/// Floor of the metrics that must stay equal: absorbs sign flips of values that are zero up to
/// rounding (a plane offset of ±1e-17).
pub(super) const EQUAL_FLOOR: f64 = 1e-12;

/// Which way a metric may move against the baseline without being a regression.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Direction {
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
pub(super) const DIRECTIONS: [(&str, Direction, f64); 17] = [
    // %, so 1e-10 % is ~1e-12 relative: far below any real halving error, above round-off.
    ("re_v_pct", Direction::LowerIsBetter, 1e-10),
    // Relative; the halves of a closed mesh sum to V within a few ULPs of a sum over N triangles.
    ("volume_balance", Direction::SmallerMagnitudeIsBetter, 1e-12),
    // mm; 1 nm is far below any IK tolerance.
    ("mean_tool_distance_mm", Direction::LowerIsBetter, 1e-6),
    ("max_tool_distance_mm", Direction::LowerIsBetter, 1e-6),
    ("p95_tool_distance_mm", Direction::LowerIsBetter, 1e-6),
    ("mean_orientation_error_deg", Direction::LowerIsBetter, 1e-9),
    // Along the straight moves: mm (1 nm, as the tool distance) and °.
    ("max_path_deviation_mm", Direction::LowerIsBetter, 1e-6),
    ("mean_path_deviation_mm", Direction::LowerIsBetter, 1e-6),
    ("max_plane_deviation_mm", Direction::LowerIsBetter, 1e-6),
    ("max_direction_error_deg", Direction::LowerIsBetter, 1e-9),
    // Counts: any new violation or collision counts.
    ("limit_violations", Direction::LowerIsBetter, 0.0),
    ("collisions", Direction::LowerIsBetter, 0.0),
    // Simulated robot time, deterministic (not a wall-clock timing); s.
    ("cycle_time_s", Direction::LowerIsBetter, 1e-9),
    ("cut_time_s", Direction::LowerIsBetter, 1e-9),
    // Shares of the limits: any value at most 1 is as good as another; 1e-6 is the gate's slack.
    ("max_joint_speed_ratio", Direction::LowerIsBetter, 1e-6),
    ("max_joint_accel_ratio", Direction::LowerIsBetter, 1e-6),
    ("reached_pct", Direction::HigherIsBetter, 1e-9),
];

/// The direction and floor of `metric` (see [`DIRECTIONS`]).
pub(super) fn direction_of(metric: &str) -> (Direction, f64) {
    DIRECTIONS
        .iter()
        .find(|(name, _, _)| *name == metric)
        .map_or((Direction::Equal, EQUAL_FLOOR), |&(_, d, floor)| (d, floor))
}

/// Wall-clock timings, compared only on request and by ratio.
pub(super) fn is_timing(metric: &str) -> bool {
    metric.ends_with("_ms")
}

/// Identity of the input and free text: never compared against a baseline.
const NOT_COMPARED: [&str; 8] =
    ["object", "file", "input_bytes", "input_sha256", "input_up", "status", "error", "warnings"];

pub(super) fn compare_baseline(
    run: &RunRecord,
    baseline: &RunRecord,
    options: &CheckOptions,
    report: &mut CheckReport,
) {
    // The first row of a name wins: object names are file stems, unique in a sane batch.
    let find = |rows: &'_ [Row], name: &str| rows.iter().position(|r| r.object == name);
    for row in &run.objects {
        report.checked += 1;
        match find(&baseline.objects, &row.object) {
            Some(i) => compare_rows(&baseline.objects[i], row, options, report),
            None => report.fail(
                &row.object,
                "object",
                "present",
                "absent from the baseline",
                FailureKind::ObjectNotInBaseline,
            ),
        }
    }
    for old in &baseline.objects {
        if find(&run.objects, &old.object).is_none() {
            report.checked += 1;
            report.fail(
                &old.object,
                "object",
                "absent",
                "present in the baseline",
                FailureKind::ObjectMissing,
            );
        }
    }
}

fn compare_rows(old: &Row, new: &Row, options: &CheckOptions, report: &mut CheckReport) {
    report.checked += 1;
    if old.status == Status::Ok && new.status == Status::Error {
        let value = format!("error ({})", new.error);
        report.fail(&new.object, "status", value, "baseline ok", FailureKind::StatusRegressed);
    }
    // An errored object has no metrics to compare; one that now works has only gained some.
    if new.status == Status::Error || old.status == Status::Error {
        return;
    }
    let tolerance = options.tolerance_pct;
    for ((metric, now), (_, before)) in row_fields(new).into_iter().zip(row_fields(old)) {
        if NOT_COMPARED.contains(&metric) {
            continue;
        }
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
                report.fail(&new.object, metric, show(&now), limit, FailureKind::TimingRegressed);
            }
            continue;
        }
        if before.is_null() {
            // A value the baseline did not have is a change too: dropping it silently let a run
            // pass whose every other check was missing from the baseline.
            if !now.is_null() {
                report.checked += 1;
                let limit = "= baseline null (not measured there)";
                report.fail(&new.object, metric, show(&now), limit, FailureKind::Changed);
            }
            continue;
        }
        report.checked += 1;
        match (before.as_f64(), now.as_f64()) {
            (Some(_), None) => report.fail(
                &new.object,
                metric,
                "missing",
                format!("baseline {}", show(&before)),
                FailureKind::Missing,
            ),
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
                    report.fail(&new.object, metric, show(&now), limit, kind);
                }
            }
            // Booleans and text (closed, repaired, plane_method) must simply stay the same.
            (None, _) => {
                if now != before {
                    let limit = format!("= baseline {}", show(&before));
                    report.fail(&new.object, metric, show(&now), limit, FailureKind::Changed);
                }
            }
        }
    }
}

/// The verdict on one metric moving from `old` to `new`: a change counts only when it exceeds
/// both `tolerance_pct % × |old|` and the metric's absolute `floor`.
pub(super) fn judge(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::tests::{lines, run};
    use crate::check::{check_run, Thresholds};
    use crate::record::row_field_names;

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
    fn the_direction_table_names_real_metrics() {
        for (metric, _, floor) in DIRECTIONS {
            assert!(row_field_names().iter().any(|n| n == metric), "{metric}");
            assert!(!is_timing(metric) && floor >= 0.0);
        }
    }
}
