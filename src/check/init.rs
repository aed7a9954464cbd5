//! `cutsim check --init`: a thresholds file any set of objects can start from. It holds only the
//! bounds physics sets whatever the objects are ([`PHYSICAL_BOUNDS`]): a closed cut halves the
//! volume to rounding, the arm stays in its joint ranges and touches nothing but with the needle
//! tip, and the needle follows the cut. Bounds that depend on the objects (how much of a shape the
//! arm reaches) belong in `[objects."name"]` tables the user adds. The shipped `thresholds.toml`
//! has these bounds, with these comments, as its `[default]`; a test holds the two equal.

use crate::record::{row_fields, RunRecord};

/// Each physical bound as its line in `[default]`, and what it bounds.
pub(super) const PHYSICAL_BOUNDS: [(&str, &str); 16] = [
    ("status = \"ok\"", "every stage ran: loaded, repaired, cut, planned and executed"),
    ("re_v_pct.max = 1e-10", "|V1 − V2| / V in %, from the two closed halves"),
    ("volume_balance.max = 1e-12", "(V_above + V_below − V) / V: the halves hold the whole volume"),
    ("volume_balance.min = -1e-12", ""),
    ("mean_tool_distance_mm.max = 0.1", "needle tip to cut target, mean (thesis: 2.74 … 8.56 mm)"),
    ("p95_tool_distance_mm.max = 0.5", "the same, 95th percentile"),
    ("limit_violations.max = 0", "joints outside their range, over the executed motion"),
    ("colliding_poses = 0", "the executed motion touches nothing but with the needle tip"),
    ("collisions = 0", "cut poses with a link or the needle in the object"),
    ("max_orientation_error_deg.max = 0.1", "the needle's tilt at the targets (default --max-tilt 0)"),
    ("max_path_deviation_mm.max = 0.1", "the tip from the straight segment it follows"),
    ("mean_path_deviation_mm.max = 0.1", "the same, averaged along the moves"),
    ("max_plane_deviation_mm.max = 0.1", "any needle point inside the object, from the cut plane"),
    ("max_direction_error_deg.max = 1.0", "the needle from the desired direction along the moves"),
    ("max_joint_speed_ratio.max = 1.000001", "every axis' speed over its limit, by finite differences"),
    ("max_joint_accel_ratio.max = 1.000001", "the same for accelerations (1e-6: rounding of the times)"),
];

/// The column comments start at, as in the shipped file.
const COMMENT_COLUMN: usize = 36;

/// The `[default]` table of [`PHYSICAL_BOUNDS`], one commented line each.
pub(crate) fn default_table() -> String {
    default_table_measured(&|_| true)
}

/// [`default_table`] with the bounds on metrics that `measured` says a run lacks commented out.
fn default_table_measured(measured: &dyn Fn(&str) -> bool) -> String {
    let mut text = String::from("[default]\n");
    for (line, comment) in PHYSICAL_BOUNDS {
        let metric = line.split(['.', ' ']).next().unwrap_or(line);
        let (line, comment) = if measured(metric) {
            (line.to_string(), comment)
        } else {
            (format!("# {line}"), "not measured by the run --init was given")
        };
        match comment {
            "" => text.push_str(&format!("{line}\n")),
            _ => text.push_str(&format!("{line:<width$} # {comment}\n", width = COMMENT_COLUMN - 2)),
        }
    }
    text
}

/// The metrics that some row of `run` has a value for.
fn measured_by(run: &RunRecord) -> impl Fn(&str) -> bool + '_ {
    let fields: Vec<Vec<(&'static str, serde_json::Value)>> = run.objects.iter().map(row_fields).collect();
    move |metric: &str| {
        fields.iter().any(|row| row.iter().any(|(name, value)| *name == metric && !value.is_null()))
    }
}

/// The whole file `cutsim check --init` prints: how to use it, the commented-out
/// `expected_failures` (a top-level key, so above the first table), [`default_table`], and a
/// commented-out `[objects."name"]` table. Given a `run` (`check --init METRICS`), the bounds on
/// metrics none of its rows measured are commented out (a run `--no-robot` has no robot metrics,
/// and a bound on a missing metric fails).
pub(crate) fn init_text(run: Option<&RunRecord>) -> String {
    format!(
        "\
# Thresholds for `cutsim check` (made by `cutsim check --init`):
#   cutsim check results/metrics.json --thresholds thresholds.toml
# Keys are metrics.json row fields (docs/columns.md); `.max` / `.min` bound a number, a plain
# value must match.

# Objects known to fail, by name: their failed checks are reported and the gate passes. One that
# passes again is a warning (a failure with --strict): take it off the list. A top-level key, so
# it stays above the first [table].
# expected_failures = [\"broken_scan\", \"open_shell\"]

# Bounds for every object. They are physical, true of any closed mesh cut by a working arm, so
# they fit any set of objects. The robot's need a run with the robot: after
# `cutsim eval --no-robot` they fail as missing, so keep only status, re_v_pct and volume_balance.
{}
# One object's own bounds, replacing [default]'s bound by bound. A name that matches no object of
# the run is a warning (an error with --strict).
# [objects.\"my part\"]
# feasible_pct.min = 90            # at least 90 % of its cut targets executed
",
        match run {
            Some(run) => default_table_measured(&measured_by(run)),
            None => default_table(),
        }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::Thresholds;

    #[test]
    fn init_is_a_gate_of_the_physical_bounds_only() {
        let init = Thresholds::parse(&init_text(None)).unwrap();
        assert!(init.objects.is_empty() && init.expected_failures.is_empty(), "{init:?}");
        assert_eq!(init.default.len(), PHYSICAL_BOUNDS.len() - 1, "volume_balance has two bounds");
        assert_eq!(init.default["re_v_pct"].max, Some(1e-10));
        assert_eq!(init.default["status"].equals, Some(serde_json::json!("ok")));
        let balance = &init.default["volume_balance"];
        assert_eq!((balance.min, balance.max), (Some(-1e-12), Some(1e-12)));
    }

    #[test]
    fn bounds_a_given_run_did_not_measure_are_commented_out() {
        let mut row = crate::record::Row::new("cube", "cube.obj");
        row.re_v_pct = Some(0.0);
        row.volume_balance = Some(0.0);
        let run = RunRecord::new(serde_json::Value::Null, vec![row]);
        let text = init_text(Some(&run));
        let init = Thresholds::parse(&text).unwrap();
        let mut kept: Vec<&str> = init.default.keys().map(String::as_str).collect();
        kept.sort_unstable();
        assert_eq!(kept, ["re_v_pct", "status", "volume_balance"], "{text}");
        assert!(text.contains("# limit_violations.max = 0"), "{text}");
    }

    #[test]
    fn the_shipped_default_is_the_init_default() {
        let shipped = include_str!("../../thresholds.toml");
        let (shipped_bounds, init) =
            (Thresholds::parse(shipped).unwrap(), Thresholds::parse(&init_text(None)).unwrap());
        assert_eq!(shipped_bounds.default, init.default);
        assert!(
            shipped.contains(&default_table()),
            "thresholds.toml's [default] differs from --init's:\n{}",
            default_table()
        );
    }

    #[test]
    fn the_commented_examples_parse_when_uncommented() {
        let uncommented: String = init_text(None)
            .lines()
            .map(|line| {
                line.strip_prefix("# ")
                    .filter(|l| {
                        ["expected_failures", "[objects", "feasible_pct"].iter().any(|k| l.starts_with(k))
                    })
                    .unwrap_or(line)
            })
            .map(|line| format!("{line}\n"))
            .collect();
        let t = Thresholds::parse(&uncommented).unwrap();
        assert_eq!(t.expected_failures, ["broken_scan", "open_shell"]);
        assert_eq!(t.objects["my part"]["feasible_pct"].min, Some(90.0));
    }
}
