//! The command line as a user meets it: pipes, shell completions, man pages, output folders,
//! where messages go, and what `-q` and `-v` show.

mod common;

use std::process::Stdio;

use common::{cutsim, object};

fn stderr_of(output: &std::process::Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn a_closed_pipe_ends_quietly_with_zero() {
    // `cutsim generate --list | head -1`: the reader goes away after the first line.
    let bin = assert_cmd::cargo::cargo_bin("cutsim");
    let mut child = std::process::Command::new(bin)
        .args(["generate", "--list"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cutsim starts");
    // Close the reading end before cutsim writes: its first write then fails with EPIPE.
    drop(child.stdout.take());
    let output = child.wait_with_output().expect("cutsim ends");
    assert_eq!(output.status.code(), Some(0), "{}", stderr_of(&output));
    assert!(!stderr_of(&output).contains("panicked"), "{}", stderr_of(&output));
}

#[test]
fn completions_and_man_page_are_printed() {
    let bash = cutsim().args(["completions", "bash"]).output().expect("runs");
    assert!(bash.status.success());
    let script = String::from_utf8_lossy(&bash.stdout);
    assert!(script.contains("_cutsim") && script.contains("eval") && script.contains("--no-robot"));

    let man = cutsim().arg("man").output().expect("runs");
    assert!(man.status.success());
    let page = String::from_utf8_lossy(&man.stdout);
    assert!(page.starts_with(".ie") || page.contains(".TH cutsim"), "{}", &page[..page.len().min(200)]);

    let dir = tempfile::tempdir().expect("temp dir");
    let pages = dir.path().join("man/man1");
    let out = cutsim().args(["man", "--out"]).arg(&pages).output().expect("runs");
    assert!(out.status.success(), "{}", stderr_of(&out));
    for page in ["cutsim.1", "cutsim-eval.1", "cutsim-check.1"] {
        assert!(pages.join(page).is_file(), "{page}");
    }
}

#[test]
fn every_command_creates_its_out_folder_and_summarises_on_stderr() {
    let dir = tempfile::tempdir().expect("temp dir");
    let results = dir.path().join("new/results");
    let eval = cutsim()
        .args(["eval", "objects/cube.obj", "--no-robot", "--out"])
        .arg(&results)
        .output()
        .expect("runs");
    assert!(eval.status.success(), "{}", stderr_of(&eval));
    assert!(eval.stdout.is_empty());
    assert!(stderr_of(&eval).contains("evaluated 1 object (0 failed)"), "{}", stderr_of(&eval));

    let report_dir = dir.path().join("fresh/report");
    let report = cutsim()
        .arg("report")
        .arg(results.join("metrics.json"))
        .arg("--out")
        .arg(&report_dir)
        .output()
        .expect("runs");
    assert!(report.status.success(), "{}", stderr_of(&report));
    assert!(report_dir.join("report.md").is_file() && report_dir.join("plane_time.svg").is_file());
    assert!(report.stdout.is_empty());

    let cut_dir = dir.path().join("deep/cut");
    let cut = cutsim().args(["cut", "objects/cube.obj", "--out"]).arg(&cut_dir).output().expect("runs");
    assert!(cut.status.success(), "{}", stderr_of(&cut));
    assert!(cut_dir.join("cube.above.obj").is_file());
    assert!(cut.stdout.is_empty());
    assert!(stderr_of(&cut).contains("1 loop (0 holes)"), "{}", stderr_of(&cut));
    // One object's warnings in full, one a line: `cut` writes no metrics.csv to point to.
    let teapot = cutsim().args(["cut", "objects/teapot.obj", "--out"]).arg(&cut_dir).output().expect("runs");
    let said = stderr_of(&teapot);
    assert!(teapot.status.success(), "{said}");
    assert!(!said.contains("metrics.csv") && !said.contains('…'), "{said}");
    let warnings: Vec<&str> = said.lines().filter(|l| l.starts_with("warning: teapot: ")).collect();
    assert!(warnings.len() >= 2, "{said}");
    assert!(warnings.iter().any(|l| l.contains("cross each other: resolved into the solid")), "{said}");
    // An object that cannot be cut is exit 3, as eval's failed objects are.
    let empty =
        cutsim().arg("cut").arg(common::fixture("empty.obj")).arg("--out").arg(&cut_dir).output().unwrap();
    assert_eq!(empty.status.code(), Some(3), "{}", stderr_of(&empty));

    let thresholds = dir.path().join("gate.toml");
    std::fs::write(&thresholds, "[default]\nstatus = \"ok\"\n").expect("write");
    let check = cutsim()
        .arg("check")
        .arg(results.join("metrics.json"))
        .arg("--thresholds")
        .arg(&thresholds)
        .output()
        .expect("runs");
    assert!(check.status.success(), "{}", stderr_of(&check));
    assert!(check.stdout.is_empty());
    assert!(stderr_of(&check).contains("check passed: 1 check holds"), "{}", stderr_of(&check));
}

#[test]
fn warnings_show_unless_quiet_and_verbose_shows_key_figures() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = |extra: &[&str]| {
        cutsim()
            .args(["eval", "--no-robot", "--out"])
            .arg(dir.path())
            .arg(object("teapot.obj"))
            .arg(object("cube.obj"))
            .args(extra)
            .output()
            .expect("runs")
    };
    let plain = stderr_of(&run(&[]));
    let warning: Vec<&str> = plain.lines().filter(|l| l.starts_with("warning: teapot: ")).collect();
    assert_eq!(warning.len(), 1, "{plain}");
    assert!(warning[0].chars().count() <= 250, "{}", warning[0]);
    assert!(!plain.contains("warning: cube"), "{plain}");

    let quiet = stderr_of(&run(&["-q"]));
    assert!(!quiet.contains("warning:"), "{quiet}");
    assert!(quiet.contains("evaluated 2 objects"), "{quiet}");

    let verbose = stderr_of(&run(&["-v"]));
    let cube = verbose.lines().find(|l| l.starts_with("cube: ok")).unwrap_or_else(|| panic!("{verbose}"));
    assert!(cube.contains("12 triangles") && cube.contains("RE_V 0 %") && cube.contains("1 loop,"), "{cube}");
}

#[test]
fn check_help_and_usage_errors_lead_to_init_and_strict() {
    let help = cutsim().args(["check", "--help"]).output().expect("runs");
    assert!(help.status.success(), "{}", stderr_of(&help));
    let text = String::from_utf8_lossy(&help.stdout);
    for needle in ["--init", "--strict", "expected_failures", "github", "Exit codes: 0"] {
        assert!(text.contains(needle), "{needle}: {text}");
    }
    let bare = cutsim().arg("check").output().expect("runs");
    assert_eq!(bare.status.code(), Some(2));
    assert!(bare.stdout.is_empty(), "text puts nothing on stdout");
    assert!(
        stderr_of(&bare)
            .starts_with("error: check needs a metrics file: cutsim check METRICS.json --thresholds FILE")
            && stderr_of(&bare).contains("cutsim check --init > thresholds.toml"),
        "{}",
        stderr_of(&bare)
    );
    let both = cutsim().args(["check", "--init", "--thresholds", "t.toml"]).output().expect("runs");
    assert_eq!(both.status.code(), Some(2));
    assert!(stderr_of(&both).contains("cannot be used with"), "{}", stderr_of(&both));
}
