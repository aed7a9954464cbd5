//! Judging one run's rows against the thresholds that apply to each object.

use std::collections::BTreeMap;

use serde_json::Value;

use super::outcome::{show, show_f64, CheckReport, FailureKind};
use super::thresholds::MetricBounds;
use crate::record::{row_fields, Row, Status};

/// One object's bounds. When the status is pinned and the object errored, only the status is
/// judged: its missing metrics follow from the error and would bury it in noise.
pub(super) fn check_bounds(row: &Row, bounds: &BTreeMap<String, MetricBounds>, report: &mut CheckReport) {
    let status_pinned = bounds.get("status").is_some_and(|b| b.equals.is_some());
    let only_status = status_pinned && row.status == Status::Error;
    for (metric, value) in row_fields(row) {
        let Some(bound) = bounds.get(metric) else {
            continue;
        };
        if only_status && metric != "status" {
            continue;
        }
        if let Some(expected) = &bound.equals {
            report.checked += 1;
            if !same_value(&value, expected) {
                let shown = if metric == "status" && row.status == Status::Error {
                    format!("error ({})", row.error)
                } else {
                    show(&value)
                };
                report.fail(
                    &row.object,
                    metric,
                    shown,
                    format!("= {}", show(expected)),
                    FailureKind::NotEqual,
                );
            }
        }
        let number = value.as_f64();
        for (limit, is_max) in [(bound.max, true), (bound.min, false)] {
            let Some(limit) = limit else { continue };
            report.checked += 1;
            let (name, kind) =
                if is_max { ("max", FailureKind::AboveMax) } else { ("min", FailureKind::BelowMin) };
            match number {
                None => report.fail(
                    &row.object,
                    metric,
                    "missing",
                    format!("{name} {}", show_f64(limit)),
                    FailureKind::Missing,
                ),
                Some(x) if (is_max && x > limit) || (!is_max && x < limit) => report.fail(
                    &row.object,
                    metric,
                    show(&value),
                    format!("{name} {}", show_f64(limit)),
                    kind,
                ),
                Some(_) => {}
            }
        }
    }
}

/// Metrics that cannot be negative whatever the thresholds say: a negative value is a corrupt or
/// forged row. (Counts are unsigned in the row and cannot even be read negative.)
pub(super) const PHYSICAL_MINIMA: [&str; 14] = [
    "re_v_pct",
    "volume",
    "cap_area",
    "feasible_pct",
    "reached_pct",
    "mean_tool_distance_mm",
    "max_tool_distance_mm",
    "p95_tool_distance_mm",
    "mean_orientation_error_deg",
    "max_orientation_error_deg",
    "cycle_time_s",
    "cut_time_s",
    "max_joint_speed_ratio",
    "max_joint_accel_ratio",
];

/// The built-in bounds of every row: [`PHYSICAL_MINIMA`] and timings at least 0, NaN nowhere.
/// They are counted as checks only when one fails, so that a report's count is its thresholds'.
pub(super) fn check_physical(row: &Row, report: &mut CheckReport) {
    for (metric, value) in row_fields(row) {
        if !(PHYSICAL_MINIMA.contains(&metric) || super::baseline::is_timing(metric)) {
            continue;
        }
        if let Some(x) = value.as_f64().filter(|x| x.is_nan() || *x < 0.0) {
            report.checked += 1;
            report.fail(
                &row.object,
                metric,
                show_f64(x),
                "min 0 (built in: it cannot be negative)",
                FailureKind::BelowMin,
            );
        }
    }
}

fn same_value(a: &Value, b: &Value) -> bool {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}
