//! The CI gate through the binary, on the committed run: machine-readable verdicts on stdout,
//! and the inputs that would make a gate pass by checking nothing refused.

mod common;

use std::path::Path;

use common::cutsim;

fn check(metrics: &Path, thresholds: &str, extra: &[&str]) -> std::process::Output {
    let dir = tempfile::tempdir().expect("temp dir");
    let gate = dir.path().join("gate.toml");
    std::fs::write(&gate, thresholds).expect("write");
    cutsim().arg("check").arg(metrics).arg("--thresholds").arg(&gate).args(extra).output().expect("runs")
}

const GATE: &str = "[default]\nstatus = \"ok\"\nre_v_pct.max = 1e-10\n";

#[test]
fn junit_and_json_verdicts_go_to_stdout() {
    let run = Path::new("results/metrics.json");
    let junit = check(run, GATE, &["--format", "junit"]);
    assert_eq!(junit.status.code(), Some(0), "{}", String::from_utf8_lossy(&junit.stderr));
    let xml = String::from_utf8(junit.stdout).expect("utf-8");
    assert!(xml.starts_with("<?xml") && xml.contains("failures=\"0\""), "{xml}");
    assert!(xml.contains("<testcase classname=\"cutsim.check\" name=\"bunny\"/>"), "{xml}");

    let failing = check(run, "[default]\nre_v_pct.max = 1e-30\n", &["--format", "json"]);
    assert_eq!(failing.status.code(), Some(1));
    let verdict: serde_json::Value = serde_json::from_slice(&failing.stdout).expect("JSON on stdout");
    assert_eq!(verdict["passed"], false);
    assert!(!verdict["failures"].as_array().expect("failures").is_empty());
}

#[test]
fn gates_that_check_nothing_are_refused() {
    let run = Path::new("results/metrics.json");
    let nan = check(run, "[default]\nstatus = \"ok\"\nre_v_pct.max = nan\n", &[]);
    assert_eq!(nan.status.code(), Some(2));
    let message = String::from_utf8_lossy(&nan.stderr);
    assert!(message.contains("gate.toml:3:") && message.contains("finite"), "{message}");

    let empty = check(run, "# nothing\n", &[]);
    assert_eq!(empty.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&empty.stderr).contains("--allow-empty"));
    assert_eq!(check(run, "# nothing\n", &["--allow-empty"]).status.code(), Some(0));

    let dir = tempfile::tempdir().expect("temp dir");
    let foreign = dir.path().join("metrics.json");
    std::fs::write(&foreign, r#"{"tool": "other", "version": "1", "config": {}, "objects": []}"#)
        .expect("write");
    let refused = check(&foreign, GATE, &[]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("not by cutsim"));
}
