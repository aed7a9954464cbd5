//! Running the `cutsim` binary in a temporary directory and reading back what it wrote.
// Each test binary uses its own subset of these helpers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub(crate) mod tools;

use assert_cmd::Command;
use serde_json::Value;

/// The binary, run from the crate root so that `objects/` and `tests/fixtures/` resolve.
pub(crate) fn cutsim() -> Command {
    let mut cmd = Command::cargo_bin("cutsim").expect("the cutsim binary is built");
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
    cmd
}

pub(crate) fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

pub(crate) fn object(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("objects").join(name)
}

/// The rows of `DIR/metrics.json`, keyed by object name.
pub(crate) fn rows(dir: &Path) -> Vec<Value> {
    let text = std::fs::read_to_string(dir.join("metrics.json")).expect("metrics.json was written");
    let json: Value = serde_json::from_str(&text).expect("metrics.json is JSON");
    json["objects"].as_array().expect("an objects array").clone()
}

pub(crate) fn row<'a>(rows: &'a [Value], object: &str) -> &'a Value {
    rows.iter().find(|r| r["object"] == object).unwrap_or_else(|| panic!("no row for {object}"))
}

pub(crate) fn f(row: &Value, key: &str) -> f64 {
    row[key].as_f64().unwrap_or_else(|| panic!("{key} is not a number in {row}"))
}

/// `cutsim eval PATHS --out TMP EXTRA...`: its output, the rows of `TMP/metrics.json`, and `TMP`
/// (kept alive for the caller's other files).
pub(crate) fn eval(
    paths: &[std::path::PathBuf],
    extra: &[&str],
) -> (std::process::Output, Vec<serde_json::Value>, tempfile::TempDir) {
    let out = tempfile::tempdir().expect("a temp dir");
    let output = cutsim()
        .arg("eval")
        .args(paths)
        .arg("--out")
        .arg(out.path())
        .args(extra)
        .output()
        .expect("cutsim runs");
    let rows = rows(out.path());
    (output, rows, out)
}
