//! The CI gate through the binary, on the committed run: machine-readable verdicts on stdout,
//! the inputs that would make a gate pass by checking nothing refused, `--init`'s gate on objects
//! it has never seen, expected failures, and a JUnit, JSON or GitHub document in every failure
//! mode, the input errors included.

mod common;

use std::path::{Path, PathBuf};

use common::cutsim;
use serde_json::Value;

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

/// The committed run with every object renamed (`part_00`, …), written to `path`: a dataset none
/// of whose names the shipped thresholds know. Each row is passed to `edit` with its index first.
fn other_objects(path: &Path, edit: impl Fn(usize, &mut Value)) -> PathBuf {
    let text = std::fs::read_to_string("results/metrics.json").expect("the committed run");
    let mut run: Value = serde_json::from_str(&text).expect("JSON");
    for (i, row) in run["objects"].as_array_mut().expect("objects").iter_mut().enumerate() {
        row["object"] = format!("part_{i:02}").into();
        edit(i, row);
    }
    std::fs::write(path, run.to_string()).expect("write");
    path.to_path_buf()
}

fn stderr_of(output: &std::process::Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn init_writes_a_gate_that_judges_objects_it_has_never_seen() {
    let init = cutsim().args(["check", "--init"]).output().expect("runs");
    assert_eq!(init.status.code(), Some(0), "{}", stderr_of(&init));
    let text = String::from_utf8(init.stdout).expect("utf-8");
    assert!(
        text.contains("[default]\nstatus = \"ok\"") && text.contains("# expected_failures = ["),
        "{text}"
    );
    assert!(text.contains("re_v_pct.max = 1e-10") && text.contains("# [objects.\"my part\"]"), "{text}");

    let dir = tempfile::tempdir().expect("temp dir");
    let gate = dir.path().join("thresholds.toml");
    std::fs::write(&gate, &text).expect("write");
    let run = other_objects(&dir.path().join("metrics.json"), |_, _| {});
    let passed = cutsim().arg("check").arg(&run).arg("--thresholds").arg(&gate).output().expect("runs");
    assert_eq!(passed.status.code(), Some(0), "{}", stderr_of(&passed));
    // 32 objects, 16 bounds each (volume_balance has two), all judged.
    assert_eq!(stderr_of(&passed).trim(), "check passed: all 512 checks hold");

    let broken = other_objects(&dir.path().join("metrics.json"), |i, row| {
        if i == 3 {
            row["collisions"] = 2.into();
        }
    });
    let failed = cutsim().arg("check").arg(&broken).arg("--thresholds").arg(&gate).output().expect("runs");
    assert_eq!(failed.status.code(), Some(1), "{}", stderr_of(&failed));
    assert!(
        stderr_of(&failed).starts_with("FAIL part_03: collisions = 2, limit = 0 (not equal)\n"),
        "{}",
        stderr_of(&failed)
    );
}

#[test]
fn shipped_tables_for_absent_objects_warn_and_with_strict_are_errors() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = other_objects(&dir.path().join("metrics.json"), |_, _| {});
    let shipped = |extra: &[&str]| {
        cutsim()
            .arg("check")
            .arg(&run)
            .args(["--thresholds", "thresholds.toml"])
            .args(extra)
            .output()
            .expect("runs")
    };
    let lenient = shipped(&[]);
    assert_eq!(lenient.status.code(), Some(0), "{}", stderr_of(&lenient));
    let message = stderr_of(&lenient);
    for name in ["bunny", "uv_sphere"] {
        let line = message
            .lines()
            .find(|l| l.contains(&format!("[objects.{name}]")))
            .unwrap_or_else(|| panic!("{message}"));
        assert!(
            line.starts_with("warning: thresholds.toml:") && line.ends_with("(--strict makes this an error)"),
            "{line}"
        );
    }
    assert!(message.ends_with("check passed: all 512 checks hold\n"), "{message}");

    let strict = shipped(&["--strict"]);
    assert_eq!(strict.status.code(), Some(2));
    assert!(
        stderr_of(&strict).contains("[objects.bunny] names an object that is not in the metrics"),
        "{}",
        stderr_of(&strict)
    );
}

#[test]
fn expected_failures_pass_the_gate_and_one_that_passes_is_reported() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = other_objects(&dir.path().join("metrics.json"), |i, row| {
        if i == 0 {
            row["status"] = "error".into();
            row["error"] = "part_00.obj: mesh is not closed".into();
        }
    });
    let gate = |listed: &str| format!("expected_failures = [{listed}]\n{GATE}");
    let xfail = check(&run, &gate("\"part_00\""), &[]);
    assert_eq!(xfail.status.code(), Some(0), "{}", stderr_of(&xfail));
    assert!(
        stderr_of(&xfail).starts_with("XFAIL part_00: status = error (part_00.obj: mesh is not closed)"),
        "{}",
        stderr_of(&xfail)
    );

    let xpass = check(&run, &gate("\"part_00\", \"part_01\""), &[]);
    assert_eq!(xpass.status.code(), Some(0), "{}", stderr_of(&xpass));
    assert!(
        stderr_of(&xpass).contains("expected failure now passes: remove `part_01` from expected_failures"),
        "{}",
        stderr_of(&xpass)
    );
    let strict = check(&run, &gate("\"part_00\", \"part_01\""), &["--strict"]);
    assert_eq!(strict.status.code(), Some(1), "{}", stderr_of(&strict));
    assert!(
        stderr_of(&strict).contains("FAIL part_01: expected_failures = passes"),
        "{}",
        stderr_of(&strict)
    );
}

/// Every test case of a JUnit document as `(name, child element, its message)`, after checking
/// that the document parses and that the suite's counts match its cases.
fn junit_cases(stdout: &[u8]) -> Vec<(String, Option<String>, String)> {
    let xml = std::str::from_utf8(stdout).expect("utf-8");
    let doc = roxmltree::Document::parse(xml).unwrap_or_else(|e| panic!("not XML ({e}): {xml:?}"));
    assert_eq!(doc.root_element().tag_name().name(), "testsuites");
    let suite = doc.descendants().find(|n| n.has_tag_name("testsuite")).expect("a testsuite");
    let cases: Vec<_> = suite
        .children()
        .filter(|n| n.has_tag_name("testcase"))
        .map(|case| {
            let child = case.children().find(roxmltree::Node::is_element);
            (
                case.attribute("name").expect("a name").to_string(),
                child.map(|c| c.tag_name().name().to_string()),
                child.and_then(|c| c.attribute("message")).unwrap_or_default().to_string(),
            )
        })
        .collect();
    let count = |tag: &str| cases.iter().filter(|c| c.1.as_deref() == Some(tag)).count().to_string();
    assert_eq!(suite.attribute("tests"), Some(cases.len().to_string().as_str()), "{xml}");
    for (attribute, tag) in [("failures", "failure"), ("errors", "error"), ("skipped", "skipped")] {
        assert_eq!(suite.attribute(attribute), Some(count(tag).as_str()), "{attribute}: {xml}");
    }
    cases
}

#[test]
fn junit_is_a_valid_document_in_every_failure_mode() {
    let committed = Path::new("results/metrics.json");
    let dir = tempfile::tempdir().expect("temp dir");
    let junit = ["--format", "junit"];

    let passing = check(committed, GATE, &junit);
    assert_eq!(passing.status.code(), Some(0));
    let cases = junit_cases(&passing.stdout);
    assert_eq!(cases.len(), 32);
    assert!(cases.iter().all(|c| c.1.is_none()), "{cases:?}");

    let failing = check(committed, "[default]\nre_v_pct.max = 1e-30\n", &junit);
    assert_eq!(failing.status.code(), Some(1));
    let cases = junit_cases(&failing.stdout);
    assert!(
        cases.iter().any(|c| c.1.as_deref() == Some("failure") && c.2 == "re_v_pct above max"),
        "{cases:?}"
    );

    let slower = other_objects(&dir.path().join("metrics.json"), |i, row| {
        if i == 4 {
            row["cycle_time_s"] = (row["cycle_time_s"].as_f64().expect("a cycle time") * 2.0).into();
        }
    });
    let baseline = other_objects(&dir.path().join("baseline.json"), |_, _| {});
    let regressed =
        check(&slower, GATE, &["--format", "junit", "--baseline", baseline.to_str().expect("utf-8")]);
    assert_eq!(regressed.status.code(), Some(1), "{}", stderr_of(&regressed));
    let cases = junit_cases(&regressed.stdout);
    let failed: Vec<_> = cases.iter().filter(|c| c.1.is_some()).collect();
    assert_eq!(failed.len(), 1, "{cases:?}");
    assert_eq!((failed[0].0.as_str(), failed[0].2.as_str()), ("part_04", "cycle_time_s regressed"));

    let xfail = check(
        &slower,
        &format!("expected_failures = [\"part_04\"]\n{GATE}"),
        &["--format", "junit", "--baseline", baseline.to_str().expect("utf-8")],
    );
    assert_eq!(xfail.status.code(), Some(0), "{}", stderr_of(&xfail));
    let cases = junit_cases(&xfail.stdout);
    assert!(
        cases.contains(&(
            "part_04".into(),
            Some("skipped".into()),
            "expected failure: cycle_time_s regressed".into()
        )),
        "{cases:?}"
    );

    let absent = dir.path().join("absent.json");
    for (output, needle) in [
        (check(&absent, GATE, &junit), "absent.json"),
        (check(committed, "re_v_pct.max = = 3", &junit), "malformed TOML"),
        (
            check(
                committed,
                &format!("{GATE}[objects.suzanne]\nloops = 1\n"),
                &["--format", "junit", "--strict"],
            ),
            "[objects.suzanne] names an object",
        ),
        (
            check(committed, GATE, &["--format", "junit", "--tolerance=-1"]),
            "--tolerance must be a percentage",
        ),
        (check(committed, GATE, &["--format", "junit", "--tolerance", "-1"]), "unexpected argument '-1'"),
        (check(committed, GATE, &["--format", "junit", "--timing-ratio", "fast"]), "invalid value 'fast'"),
        (
            cutsim().args(["check", "--format", "junit"]).arg(committed).output().expect("runs"),
            "check needs --thresholds FILE",
        ),
    ] {
        assert_eq!(output.status.code(), Some(2), "{needle}: {}", stderr_of(&output));
        let cases = junit_cases(&output.stdout);
        assert_eq!(cases.len(), 1, "{needle}: {cases:?}");
        assert_eq!((cases[0].0.as_str(), cases[0].1.as_deref()), ("(check)", Some("error")));
        assert!(cases[0].2.contains(needle), "{needle}: {cases:?}");
        assert!(stderr_of(&output).starts_with(&format!("error: {}", cases[0].2)), "{}", stderr_of(&output));
    }
}

#[test]
fn json_says_what_stopped_check() {
    let dir = tempfile::tempdir().expect("temp dir");
    let output = check(&dir.path().join("absent.json"), GATE, &["--format", "json"]);
    assert_eq!(output.status.code(), Some(2));
    let value: Value = serde_json::from_slice(&output.stdout).expect("JSON on stdout");
    assert_eq!(value["passed"], false);
    assert!(value["error"].as_str().expect("an error").contains("absent.json"), "{value}");

    let run = other_objects(&dir.path().join("metrics.json"), |_, _| {});
    let warned = cutsim()
        .arg("check")
        .arg(&run)
        .args(["--thresholds", "thresholds.toml", "--format", "json"])
        .output()
        .expect("runs");
    assert_eq!(warned.status.code(), Some(0), "{}", stderr_of(&warned));
    let value: Value = serde_json::from_slice(&warned.stdout).expect("JSON on stdout");
    let objects: Vec<&str> = value["warnings"]
        .as_array()
        .expect("warnings")
        .iter()
        .map(|w| w["object"].as_str().expect("a name"))
        .collect();
    assert_eq!(objects, ["bunny", "uv_sphere"]);
}

#[test]
fn github_annotates_failures_warnings_and_errors() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = other_objects(&dir.path().join("metrics.json"), |i, row| {
        if i == 2 {
            row["re_v_pct"] = 0.5.into();
        }
    });
    let gate = format!("{GATE}[objects.ghost]\nloops = 1\n");
    let output = check(&run, &gate, &["--format", "github"]);
    assert_eq!(output.status.code(), Some(1), "{}", stderr_of(&output));
    let text = String::from_utf8_lossy(&output.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    let metrics = run.display().to_string();
    assert_eq!(
        lines[0],
        format!(
            "::error file={metrics},title=part_02%3A re_v_pct::re_v_pct = 0.5, limit max 1e-10 (above max)"
        )
    );
    assert!(
        lines[1].starts_with("::warning file=") && lines[1].contains("gate.toml,title=ghost::"),
        "{}",
        lines[1]
    );
    assert!(lines[1].contains("gate.toml:4: [objects.ghost] names an object"), "{}", lines[1]);
    assert!(
        stderr_of(&output).ends_with("check failed: 1 of 64 checks failed, in 1 object\n"),
        "{}",
        stderr_of(&output)
    );

    let error = check(&dir.path().join("absent.json"), GATE, &["--format", "github"]);
    assert_eq!(error.status.code(), Some(2));
    let text = String::from_utf8(error.stdout).expect("utf-8");
    assert!(
        text.starts_with("::error::cannot read ")
            && text.contains("absent.json")
            && text.lines().count() == 1,
        "{text}"
    );
}

#[test]
fn init_gates_a_fresh_eval_of_objects_named_as_none_shipped() {
    let dir = tempfile::tempdir().expect("temp dir");
    let made = dir.path().join("made");
    let generate = cutsim()
        .args(["generate", "--family", "cube", "--family", "capsule"])
        .arg(&made)
        .output()
        .expect("runs");
    assert!(generate.status.success(), "{}", stderr_of(&generate));
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).expect("mkdir");
    for entry in std::fs::read_dir(&made).expect("read_dir") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "obj") {
            let name = path.file_name().expect("a name").to_string_lossy().into_owned();
            std::fs::copy(&path, mine.join(format!("scan {name}"))).expect("copy");
        }
    }
    let out = dir.path().join("run");
    let eval = cutsim().arg("eval").arg(&mine).args(["-q", "--out"]).arg(&out).output().expect("runs");
    assert!(eval.status.success(), "{}", stderr_of(&eval));

    let gate = dir.path().join("thresholds.toml");
    let init = cutsim().args(["check", "--init"]).output().expect("runs");
    std::fs::write(&gate, init.stdout).expect("write");
    let check = cutsim()
        .arg("check")
        .arg(out.join("metrics.json"))
        .arg("--thresholds")
        .arg(&gate)
        .args(["--format", "junit", "--strict"])
        .output()
        .expect("runs");
    assert_eq!(check.status.code(), Some(0), "{}", stderr_of(&check));
    let cases = junit_cases(&check.stdout);
    let names: Vec<&str> = cases.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(names, ["scan capsule_long", "scan capsule_short", "scan cube"]);
    assert!(cases.iter().all(|c| c.1.is_none()), "{cases:?}");
    assert_eq!(stderr_of(&check).trim(), "check passed: all 48 checks hold");
}

#[test]
fn init_given_a_run_without_the_robot_bounds_only_what_it_measured() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("results");
    let eval = cutsim()
        .args(["eval", "objects/cube.obj", "objects/torus_r3.obj", "--no-robot", "-q", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(eval.status.success(), "{}", stderr_of(&eval));
    let metrics = out.join("metrics.json");
    // The full file fails such a run on every robot metric, as missing.
    let gate = dir.path().join("thresholds.toml");
    let full = cutsim().args(["check", "--init"]).output().expect("runs");
    std::fs::write(&gate, &full.stdout).expect("write");
    let missing = cutsim().arg("check").arg(&metrics).arg("--thresholds").arg(&gate).output().expect("runs");
    assert_eq!(missing.status.code(), Some(1), "{}", stderr_of(&missing));
    // Made from the run, it keeps the cut's bounds and comments the robot's out.
    let init = cutsim().args(["check", "--init"]).arg(&metrics).output().expect("runs");
    assert_eq!(init.status.code(), Some(0), "{}", stderr_of(&init));
    let text = String::from_utf8(init.stdout).expect("utf-8");
    assert!(text.contains("\nre_v_pct.max = 1e-10") && text.contains("\n# collisions = 0"), "{text}");
    std::fs::write(&gate, &text).expect("write");
    let passed = cutsim().arg("check").arg(&metrics).arg("--thresholds").arg(&gate).output().expect("runs");
    assert_eq!(passed.status.code(), Some(0), "{}", stderr_of(&passed));
    // Two objects, status, RE_V and two volume-balance bounds each.
    assert_eq!(stderr_of(&passed).trim(), "check passed: all 8 checks hold");
}

#[test]
fn eval_with_expected_failures_then_check_runs_in_one_and_chain_and_bad_usage_still_stops_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    let gate = dir.path().join("gate.toml");
    std::fs::write(&gate, "expected_failures = [\"empty\"]\n[default]\nstatus = \"ok\"\n").expect("write");
    let inputs = [common::object("cube.obj"), common::fixture("empty.obj")];
    let eval = |extra: &[&str]| {
        cutsim()
            .arg("eval")
            .args(inputs.iter())
            .args(["--no-robot", "-q", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    // An object that failed is exit 3, not bad usage's 2.
    assert_eq!(eval(&[]).status.code(), Some(3));
    let script = format!(
        "{cutsim} eval {cube} {empty} --no-robot -q --out {out} --allow-failures && {cutsim} check {out}/metrics.json \
         --thresholds {gate}",
        cutsim = env!("CARGO_BIN_EXE_cutsim"),
        cube = inputs[0].display(),
        empty = inputs[1].display(),
        out = out.display(),
        gate = gate.display()
    );
    let chain = std::process::Command::new("sh").arg("-c").arg(&script).output().unwrap();
    assert_eq!(chain.status.code(), Some(0), "{}", String::from_utf8_lossy(&chain.stderr));
    let said = String::from_utf8_lossy(&chain.stderr);
    assert!(said.contains("XFAIL empty: status = error"), "{said}");
    // Bad usage is still 2 with --allow-failures, and stops the chain.
    let usage = eval(&["--allow-failures", "--spacing", "nan"]);
    assert_eq!(usage.status.code(), Some(2), "{}", String::from_utf8_lossy(&usage.stderr));
}
