//! A fixed run shared by the exporter tests: three thesis objects, one object without robot
//! stage, one that failed to load, so every kind of cell (tiny, missing, error) is exercised.

use crate::record::{Row, RunRecord, SkippedReason};

/// A fully measured ok row; the callers adjust what their case needs.
fn ok_row(object: &str, triangles: u64, plane_method: &str) -> Row {
    let mut row = Row::new(object, format!("objects/{object}.obj"));
    row.triangles = Some(triangles);
    row.vertices = Some(triangles / 2 + 2);
    row.shells = Some(1);
    row.closed = Some(true);
    row.repaired = Some(false);
    row.volume = Some(1.0);
    row.plane_method = Some(plane_method.to_string());
    row.plane_nx = Some(0.0);
    row.plane_ny = Some(0.0);
    row.plane_nz = Some(1.0);
    row.plane_d = Some(0.0);
    row.plane_evaluations = Some(40);
    row.plane_ms = Some(0.05);
    row.re_v_pct = Some(0.0);
    row.volume_balance = Some(-2.220446049250313e-16);
    row.loops = Some(1);
    row.holes = Some(0);
    row.cap_triangles = Some(2);
    row.cap_area = Some(1.0);
    row.cut_ms = Some(0.02);
    row.targets = Some(80);
    row.mean_tool_distance_mm = Some(0.0123);
    row.max_tool_distance_mm = Some(0.0456);
    row.p95_tool_distance_mm = Some(0.04);
    row.reached_pct = Some(100.0);
    row.mean_orientation_error_deg = Some(0.25);
    row.limit_violations = Some(0);
    row.collisions = Some(0);
    row.cycle_time_s = Some(4.75);
    row.ik_ms = Some(3.5);
    row.load_ms = Some(0.1);
    row.total_ms = Some(4.0);
    row
}

pub(crate) fn sample_run() -> RunRecord {
    let mut cube = ok_row("cube", 12, "exact");
    cube.re_v_pct = Some(1.234_567_890_123_4e-13);

    let mut bunny = ok_row("bunny", 69_451, "exact");
    bunny.warnings = vec!["welded 24 duplicate vertices".to_string(), "filled 1 hole".to_string()];
    bunny.closed = Some(false);
    bunny.repaired = Some(true);
    bunny.volume = Some(0.001_157_3);
    bunny.plane_nx = Some(0.301_511_344_577_763_6);
    bunny.plane_ny = Some(-0.904_534_033_733_290_9);
    bunny.plane_nz = Some(0.301_511_344_577_763_6);
    bunny.plane_d = Some(-0.012_5);
    bunny.plane_ms = Some(1.75);
    bunny.re_v_pct = Some(3.1e-11);
    bunny.loops = Some(2);
    bunny.holes = Some(1);
    bunny.cap_triangles = Some(412);
    bunny.cap_area = Some(0.011_2);
    bunny.targets = Some(640);
    bunny.mean_tool_distance_mm = Some(0.087);
    bunny.max_tool_distance_mm = Some(1.5);
    bunny.p95_tool_distance_mm = Some(0.31);
    bunny.reached_pct = Some(99.53);
    bunny.skipped_targets = Some(7);
    (bunny.skipped_range, bunny.skipped_collision) = (Some(5), Some(2));
    bunny.skipped_reasons = [(0, "range:q3", 4), (0, "floor:forearm", 2), (1, "range:q5", 1)]
        .map(|(loop_index, reason, targets)| SkippedReason { loop_index, reason: reason.into(), targets })
        .into();
    bunny.ik_ms = Some(120.0);
    bunny.total_ms = Some(140.5);

    let mut teapot = ok_row("teapot", 8_160, "box");
    teapot.plane_ms = Some(12.4);
    teapot.re_v_pct = Some(0.021_3);
    teapot.plane_evaluations = Some(412);
    teapot.mean_tool_distance_mm = Some(0.43);
    teapot.collisions = Some(3);

    // Evaluated without the robot stage: every robot field stays None.
    let mut knot = ok_row("torus_knot", 4_096, "exact");
    knot.plane_ms = Some(0.61);
    knot.targets = None;
    knot.mean_tool_distance_mm = None;
    knot.max_tool_distance_mm = None;
    knot.p95_tool_distance_mm = None;
    knot.reached_pct = None;
    knot.mean_orientation_error_deg = None;
    knot.limit_violations = None;
    knot.collisions = None;
    knot.cycle_time_s = None;
    knot.ik_ms = None;

    let mut broken = Row::new("nan_coords", "objects/nan_coords.obj");
    broken.fail("vertex 3 has a NaN coordinate | line 5");
    broken.load_ms = Some(0.01);

    RunRecord::new(
        serde_json::json!({
            "plane": "exact",
            "size_m": 0.2,
            "centre_m": [0.4, 0.0, 0.2],
            "robot": { "tool_length_m": 0.1, "tolerance_mm": 0.1, "max_iterations": 50 },
            "seed": 1
        }),
        vec![cube, bunny, teapot, knot, broken],
    )
}

mod write_and_read {
    use super::sample_run;
    use crate::output::write_all;
    use crate::record::read_run;
    use crate::report::Format;

    #[test]
    fn write_all_writes_every_format_and_reads_back() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("results");
        let run = sample_run();
        write_all(&run, &out).unwrap();
        // Rewriting after another object replaces the files and leaves no temporaries behind.
        write_all(&run, &out).unwrap();
        let mut names: Vec<_> =
            std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        names.sort();
        let mut expected: Vec<_> = Format::ALL.iter().map(|f| f.file_name()).collect();
        expected.sort();
        assert_eq!(names, expected);
        assert_eq!(read_run(&out.join("metrics.json")).unwrap(), run);
    }
}

#[cfg(unix)]
mod planted_links {
    use crate::files::write_replacing;

    /// A link planted where the temporary of the old naming (`.NAME.tmp-PID`) would be, and one
    /// at the file itself: neither target is written, and the second write is refused.
    #[test]
    fn write_replacing_never_writes_through_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "kept").unwrap();
        let planted = dir.path().join(format!(".metrics.json.tmp-{}", std::process::id()));
        std::os::unix::fs::symlink(&victim, planted).unwrap();
        let path = dir.path().join("metrics.json");
        write_replacing(&path, b"{}").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "{}");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "kept");

        let linked = dir.path().join("report.md");
        std::os::unix::fs::symlink(&victim, &linked).unwrap();
        let error = write_replacing(&linked, b"# report").unwrap_err().to_string();
        assert!(error.contains("symbolic link") && error.contains("report.md"), "{error}");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "kept");
    }
}
