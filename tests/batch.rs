//! Batch behaviour: identical results whatever the thread count, and the CI gate both ways.

mod common;

use common::{cutsim, rows};
use serde_json::Value;

/// The row without its timings (fields ending in `_ms`).
fn without_timings(row: &Value) -> Value {
    let mut row = row.clone();
    if let Some(map) = row.as_object_mut() {
        map.retain(|k, _| !k.ends_with("_ms"));
    }
    row
}

fn eval_into(dir: &std::path::Path, jobs: &str) {
    cutsim()
        .args([
            "eval",
            "objects/cube.obj",
            "objects/teapot.obj",
            "objects/torus_r3.obj",
            "objects/u_shape.obj",
        ])
        .args(["objects/hollow_sphere_t0_4.obj", "--jobs", jobs, "--out"])
        .arg(dir)
        .assert()
        .success();
}

#[test]
fn results_do_not_depend_on_jobs_or_run() {
    let dirs: Vec<tempfile::TempDir> = (0..3).map(|_| tempfile::tempdir().expect("temp dir")).collect();
    eval_into(dirs[0].path(), "1");
    eval_into(dirs[1].path(), "2");
    eval_into(dirs[2].path(), "2");
    let runs: Vec<Vec<Value>> =
        dirs.iter().map(|d| rows(d.path()).iter().map(without_timings).collect()).collect();
    assert_eq!(runs[0].len(), 5);
    assert_eq!(runs[0], runs[1], "--jobs 1 and --jobs 2 differ");
    assert_eq!(runs[1], runs[2], "two runs differ");
}

#[test]
fn check_passes_a_real_run_and_fails_a_doctored_one() {
    let dir = tempfile::tempdir().expect("temp dir");
    eval_into(dir.path(), "2");
    let metrics = dir.path().join("metrics.json");
    // The shipped gate without its per-object tables, which name objects this run leaves out.
    let shipped = std::fs::read_to_string("thresholds.toml").expect("thresholds.toml");
    let default_only = shipped.split("\n[objects.").next().expect("a [default] table");
    let thresholds = dir.path().join("thresholds.toml");
    std::fs::write(&thresholds, default_only).expect("write");
    let ok =
        cutsim().args(["check"]).arg(&metrics).arg("--thresholds").arg(&thresholds).output().expect("runs");
    assert_eq!(ok.status.code(), Some(0), "{}", String::from_utf8_lossy(&ok.stderr));

    let mut json: Value =
        serde_json::from_str(&std::fs::read_to_string(&metrics).expect("read")).expect("json");
    json["objects"][1]["re_v_pct"] = Value::from(0.5);
    json["objects"][2]["status"] = Value::from("error");
    json["objects"][2]["error"] = Value::from("doctored");
    let doctored = dir.path().join("doctored.json");
    std::fs::write(&doctored, serde_json::to_string(&json).expect("json")).expect("write");
    let bad =
        cutsim().args(["check"]).arg(&doctored).arg("--thresholds").arg(&thresholds).output().expect("runs");
    assert_eq!(bad.status.code(), Some(1));
    let report = String::from_utf8_lossy(&bad.stderr);
    let failures: Vec<&str> = report.lines().filter(|l| l.starts_with("FAIL")).collect();
    assert_eq!(failures.len(), 2, "{report}");
    assert!(failures[0].contains("teapot") && failures[0].contains("re_v_pct"), "{report}");
    assert!(failures[1].contains("torus_r3") && failures[1].contains("status"), "{report}");

    // Against itself as baseline the run passes; against the doctored one it regressed.
    let baseline = cutsim()
        .args(["check"])
        .arg(&doctored)
        .arg("--thresholds")
        .arg(&thresholds)
        .arg("--baseline")
        .arg(&metrics)
        .output()
        .expect("runs");
    assert_eq!(baseline.status.code(), Some(1));

    let missing =
        cutsim().args(["check"]).arg(&metrics).args(["--thresholds", "no_such.toml"]).output().expect("runs");
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no_such.toml"));
}
