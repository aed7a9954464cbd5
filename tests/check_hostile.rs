//! `cutsim check` on metrics an attacker (or a broken pipeline) wrote: the same object twice,
//! a negative RE_V, and a baseline whose cell is `null` where the run has a number. Duplicates
//! are refused (exit 2), the impossible value and the silent comparison are failures (exit 1).

mod common;

use std::path::Path;

use common::{cutsim, object};
use serde_json::Value;

/// A real run of the cube (no robot), as JSON, with the folder it lives in.
fn cube_run() -> (Value, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let eval = cutsim()
        .arg("eval")
        .arg(object("cube.obj"))
        .arg("--out")
        .arg(&out)
        .arg("--no-robot")
        .output()
        .unwrap();
    assert!(eval.status.success(), "{}", String::from_utf8_lossy(&eval.stderr));
    let json = serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    std::fs::write(dir.path().join("thresholds.toml"), "[default]\nstatus = \"ok\"\n").unwrap();
    (json, dir)
}

fn check(dir: &Path, run: &Value, baseline: Option<&Value>) -> (Option<i32>, String) {
    std::fs::write(dir.join("m.json"), run.to_string()).unwrap();
    let mut cmd = cutsim();
    cmd.arg("check").arg(dir.join("m.json")).arg("--thresholds").arg(dir.join("thresholds.toml"));
    if let Some(baseline) = baseline {
        std::fs::write(dir.join("b.json"), baseline.to_string()).unwrap();
        cmd.arg("--baseline").arg(dir.join("b.json"));
    }
    let output = cmd.output().unwrap();
    let text =
        format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    (output.status.code(), text)
}

#[test]
fn the_untouched_run_passes() {
    let (run, dir) = cube_run();
    assert_eq!(check(dir.path(), &run, Some(&run)).0, Some(0));
}

#[test]
fn the_same_object_twice_is_refused() {
    let (mut run, dir) = cube_run();
    let row = run["objects"][0].clone();
    run["objects"].as_array_mut().unwrap().push(row);
    let (code, text) = check(dir.path(), &run, None);
    assert_eq!(code, Some(2), "{text}");
    assert!(text.contains("'cube' has more than one row"), "{text}");
    let (clean, _) = cube_run();
    assert_eq!(check(dir.path(), &clean, Some(&run)).0, Some(2), "a baseline with duplicates too");
}

#[test]
fn a_negative_re_v_fails_without_a_threshold_for_it() {
    let (mut run, dir) = cube_run();
    run["objects"][0]["re_v_pct"] = (-0.5).into();
    let (code, text) = check(dir.path(), &run, None);
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("re_v_pct"), "{text}");
}

#[test]
fn a_null_in_the_baseline_where_the_run_has_a_number_is_a_regression() {
    let (run, dir) = cube_run();
    let mut baseline = run.clone();
    baseline["objects"][0]["re_v_pct"] = Value::Null;
    let (code, text) = check(dir.path(), &run, Some(&baseline));
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("re_v_pct"), "{text}");
    // And the reverse: the run lost a value the baseline has.
    let (code, text) = check(dir.path(), &baseline, Some(&run));
    assert_eq!(code, Some(1), "{text}");
}
