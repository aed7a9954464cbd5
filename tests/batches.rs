//! Dataset-scale batches through the binary: one writer per folder, a killed run marked
//! incomplete and finished by `--resume`, shards merged into the tables of one run, and write
//! failures (a full disk, a read-only folder) that stop cleanly with consistent rows.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::cutsim;
use serde_json::Value;

/// Objects with the robot stage that take a few seconds together, so a run can be caught in
/// the middle.
const SLOW: [&str; 6] = [
    "objects/cube.obj",
    "objects/teapot.obj",
    "objects/torus_r3.obj",
    "objects/u_shape.obj",
    "objects/banana.obj",
    "objects/uv_sphere.obj",
];

fn stderr_of(output: &std::process::Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn all_objects() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("objects"))
        .expect("objects/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .map(|p| PathBuf::from("objects").join(p.file_name().expect("name")))
        .collect();
    files.sort();
    files
}

/// `cutsim eval` started in the background, for killing or racing.
fn spawn_eval(args: &[&str], out: &Path) -> std::process::Child {
    Command::new(assert_cmd::cargo::cargo_bin("cutsim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("eval")
        .args(args)
        .args(["--jobs", "1", "-q", "--out"])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cutsim starts")
}

/// Waits until `metrics.jsonl` in `dir` has at least `lines` lines.
fn wait_for_rows(dir: &Path, lines: usize) {
    let started = Instant::now();
    while std::fs::read_to_string(dir.join("metrics.jsonl")).map_or(0, |t| t.lines().count()) < lines {
        assert!(started.elapsed() < Duration::from_secs(120), "no rows appeared in {}", dir.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The CSV without its timing columns (`*_ms`), as text.
fn csv_without_timings(path: &Path) -> String {
    let mut reader = csv::Reader::from_path(path).expect("metrics.csv");
    let headers = reader.headers().expect("header").clone();
    let keep: Vec<usize> = (0..headers.len()).filter(|&i| !headers[i].ends_with("_ms")).collect();
    let mut out = String::new();
    let line = |record: &csv::StringRecord| keep.iter().map(|&i| &record[i]).collect::<Vec<_>>().join(",");
    out.push_str(&line(&headers));
    out.push('\n');
    for record in reader.records() {
        out.push_str(&line(&record.expect("record")));
        out.push('\n');
    }
    out
}

fn without_timings(row: &Value) -> Value {
    let mut row = row.clone();
    if let Some(map) = row.as_object_mut() {
        map.retain(|k, _| !k.ends_with("_ms"));
    }
    row
}

/// Every non-timing byte of a finished folder: CSV, JSONL and the rows and config of metrics.json.
fn tables(dir: &Path) -> (String, Vec<Value>, Vec<Value>, Value) {
    let jsonl: Vec<Value> = std::fs::read_to_string(dir.join("metrics.jsonl"))
        .expect("metrics.jsonl")
        .lines()
        .map(|l| without_timings(&serde_json::from_str(l).expect("a JSON row per line")))
        .collect();
    let json: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).expect("json"))
        .expect("json");
    let rows = json["objects"].as_array().expect("objects").iter().map(without_timings).collect();
    (csv_without_timings(&dir.join("metrics.csv")), jsonl, rows, json["config"].clone())
}

fn metrics(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).expect("metrics.json"))
        .expect("metrics.json is JSON")
}

fn no_temporaries(dir: &Path) {
    for entry in std::fs::read_dir(dir).expect("dir") {
        let name = entry.expect("entry").file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp-"), "{name} left in {}", dir.display());
    }
}

#[test]
fn a_second_writer_is_refused_and_told_who_holds_the_folder() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut first = spawn_eval(&SLOW, dir.path());
    wait_for_rows(dir.path(), 0);
    let started = Instant::now();
    while !std::fs::read_to_string(dir.path().join(".cutsim.lock")).is_ok_and(|t| t.starts_with("pid")) {
        assert!(started.elapsed() < Duration::from_secs(60), "no lock file");
        std::thread::sleep(Duration::from_millis(10));
    }
    let second = cutsim()
        .args(["eval", "objects/cube.obj", "--no-robot", "--out"])
        .arg(dir.path())
        .output()
        .expect("runs");
    let still_running = first.try_wait().expect("wait").is_none();
    first.kill().expect("kill");
    first.wait().expect("wait");
    assert!(still_running, "the first eval ended before the second started; the test proves nothing");
    assert_eq!(second.status.code(), Some(2), "{}", stderr_of(&second));
    let message = stderr_of(&second);
    assert!(message.contains(&format!("pid {}", first.id())), "{message}");
    assert!(message.contains("another cutsim"), "{message}");
}

#[test]
fn a_killed_run_is_incomplete_and_resume_finishes_it_as_a_fresh_run_would() {
    let fresh = tempfile::tempdir().expect("temp dir");
    let fresh_run =
        cutsim().arg("eval").args(SLOW).args(["-q", "--out"]).arg(fresh.path()).output().expect("runs");
    assert!(fresh_run.status.success(), "{}", stderr_of(&fresh_run));
    assert_eq!(metrics(fresh.path())["complete"], true);

    let dir = tempfile::tempdir().expect("temp dir");
    let mut child = spawn_eval(&SLOW, dir.path());
    wait_for_rows(dir.path(), 1);
    child.kill().expect("kill -9");
    child.wait().expect("wait");
    let killed = metrics(dir.path());
    assert_eq!(killed["complete"], false, "{killed}");
    let thresholds = dir.path().join("gate.toml");
    std::fs::write(&thresholds, "[default]\nstatus = \"ok\"\n").expect("write");
    let check = |extra: &[&str]| {
        cutsim()
            .arg("check")
            .arg(dir.path().join("metrics.json"))
            .arg("--thresholds")
            .arg(&thresholds)
            .args(["--allow-empty"])
            .args(extra)
            .output()
            .expect("runs")
    };
    let gate = check(&[]);
    assert_eq!(gate.status.code(), Some(1), "{}", stderr_of(&gate));
    assert!(stderr_of(&gate).contains("incomplete run"), "{}", stderr_of(&gate));
    assert_eq!(check(&["--allow-incomplete"]).status.code(), Some(0));

    let resumed = cutsim()
        .arg("eval")
        .args(SLOW)
        .args(["--resume", "-q", "--out"])
        .arg(dir.path())
        .output()
        .expect("runs");
    assert!(resumed.status.success(), "{}", stderr_of(&resumed));
    let summary = stderr_of(&resumed);
    assert!(summary.contains(" reused)"), "nothing was reused: {summary}");
    assert_eq!(metrics(dir.path())["complete"], true);
    assert_eq!(tables(dir.path()), tables(fresh.path()));
    assert_eq!(check(&[]).status.code(), Some(0));

    // An edited input is evaluated again, not reused.
    let copy = dir.path().join("cube.obj");
    std::fs::copy("objects/cube.obj", &copy).expect("copy");
    let first = cutsim()
        .arg("eval")
        .arg(&copy)
        .args(["--no-robot", "-q", "--out"])
        .arg(dir.path())
        .output()
        .expect("runs");
    assert!(first.status.success());
    let mut text = std::fs::read_to_string(&copy).expect("read");
    text.push_str("# edited\n");
    std::fs::write(&copy, text).expect("write");
    let again = cutsim()
        .arg("eval")
        .arg(&copy)
        .args(["--no-robot", "--resume", "-q", "--out"])
        .arg(dir.path())
        .output()
        .expect("runs");
    assert!(!stderr_of(&again).contains("reused"), "{}", stderr_of(&again));
}

#[test]
fn resume_without_export_keeps_the_earlier_runs_3d_views_or_says_they_are_gone() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (out, export) = (dir.path().join("results"), dir.path().join("export"));
    let eval = |extra: &[&str]| {
        cutsim()
            .arg("eval")
            .args(["objects/cube.obj", "objects/uv_sphere.obj", "--no-robot", "-q", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .expect("runs")
    };
    let exported = eval(&["--export", export.to_str().expect("a UTF-8 path")]);
    assert!(exported.status.success(), "{}", stderr_of(&exported));
    let views = || {
        std::fs::read_to_string(out.join("report.html"))
            .expect("report.html")
            .matches("<figure class=\"scene\"")
            .count()
    };
    assert_eq!(views(), 2);

    let resumed = eval(&["--resume"]);
    assert!(resumed.status.success(), "{}", stderr_of(&resumed));
    assert!(stderr_of(&resumed).contains("2 reused"), "{}", stderr_of(&resumed));
    assert_eq!(views(), 2, "the reused rows keep their scenes from the earlier export folder");
    assert_eq!(metrics(&out)["scenes"], serde_json::json!([export.display().to_string()]));
    assert!(!stderr_of(&resumed).contains("no 3D view"), "{}", stderr_of(&resumed));

    std::fs::remove_file(export.join("cube.glb")).expect("the cube's scene was written");
    let resumed = eval(&["--resume"]);
    assert!(resumed.status.success(), "{}", stderr_of(&resumed));
    assert_eq!(views(), 1);
    let said = stderr_of(&resumed);
    assert!(
        said.contains("report.html has no 3D view of 1 object (cube)")
            && said.contains("--export DIR")
            && said.contains("--scenes DIR"),
        "{said}"
    );
}

#[test]
fn a_journal_row_edited_by_hand_is_evaluated_again_with_a_warning() {
    let dir = tempfile::tempdir().expect("temp dir");
    let eval = |extra: &[&str]| {
        cutsim()
            .arg("eval")
            .args(["objects/cube.obj", "objects/uv_sphere.obj", "--no-robot", "-q", "--out"])
            .arg(dir.path())
            .args(extra)
            .output()
            .expect("runs")
    };
    assert!(eval(&[]).status.success());
    let written = metrics(dir.path());
    // The input is untouched; only the recorded volume of the cube is changed, as an editor would.
    let journal = dir.path().join("metrics.jsonl");
    let text = std::fs::read_to_string(&journal).expect("journal");
    let volume = written["objects"][0]["volume"].to_string();
    let edited = text.replacen(&format!("\"volume\":{volume}"), "\"volume\":2.5", 1);
    assert_ne!(edited, text);
    std::fs::write(&journal, edited).expect("write");

    let resumed = eval(&["--resume"]);
    assert!(resumed.status.success(), "{}", stderr_of(&resumed));
    let summary = stderr_of(&resumed);
    assert!(
        summary.contains("journal rows of 1 object do not verify") && summary.contains(": cube"),
        "{summary}"
    );
    assert!(summary.contains("1 reused"), "the sphere's row verifies and is reused: {summary}");
    assert_eq!(metrics(dir.path())["objects"][0]["volume"], written["objects"][0]["volume"]);
}

#[test]
fn three_shards_merge_into_the_tables_of_one_run() {
    let objects = all_objects();
    let single = tempfile::tempdir().expect("temp dir");
    let run =
        cutsim().arg("eval").args(&objects).args(["--no-robot", "-q", "--out"]).arg(single.path()).output();
    assert!(run.expect("runs").status.success());
    let shards: Vec<tempfile::TempDir> = (0..3).map(|_| tempfile::tempdir().expect("temp dir")).collect();
    let mut sizes = Vec::new();
    for (i, shard) in shards.iter().enumerate() {
        let part = cutsim()
            .arg("eval")
            .args(&objects)
            .args(["--no-robot", "-q", "--shard", &format!("{i}/3"), "--out"])
            .arg(shard.path())
            .output()
            .expect("runs");
        assert!(part.status.success(), "{}", stderr_of(&part));
        sizes.push(metrics(shard.path())["objects"].as_array().expect("objects").len());
    }
    assert_eq!(sizes.iter().sum::<usize>(), objects.len());
    assert!(sizes.iter().all(|&n| n > 0), "an empty shard: {sizes:?}");

    let merged = tempfile::tempdir().expect("temp dir");
    let merge = |dirs: &[&Path], extra: &[&str]| {
        cutsim().arg("merge").args(dirs).arg("--out").arg(merged.path()).args(extra).output().expect("runs")
    };
    let paths: Vec<&Path> = shards.iter().map(|d| d.path()).collect();
    let ok = merge(&paths, &[]);
    assert!(ok.status.success(), "{}", stderr_of(&ok));
    assert_eq!(tables(merged.path()), tables(single.path()));
    assert_eq!(metrics(merged.path())["complete"], true);
    let merged_json = metrics(merged.path());
    assert!(merged_json.get("shard").is_none());

    let overlapping = merge(&[paths[0], paths[1], paths[2], paths[1]], &[]);
    assert_eq!(overlapping.status.code(), Some(2));
    assert!(stderr_of(&overlapping).contains("overlapping shards"), "{}", stderr_of(&overlapping));
    let missing = merge(&[paths[0], paths[2]], &[]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(stderr_of(&missing).contains("missing shards 1/3"), "{}", stderr_of(&missing));
    let allowed = merge(&[paths[0], paths[2]], &["--allow-missing"]);
    assert!(allowed.status.success(), "{}", stderr_of(&allowed));
    assert_eq!(metrics(merged.path())["complete"], false);

    let other = tempfile::tempdir().expect("temp dir");
    let boxed = cutsim()
        .arg("eval")
        .args(&objects)
        .args(["--no-robot", "-q", "--plane", "box", "--shard", "1/3", "--out"])
        .arg(other.path())
        .output()
        .expect("runs");
    assert!(boxed.status.success());
    let mixed = merge(&[paths[0], other.path(), paths[2]], &[]);
    assert_eq!(mixed.status.code(), Some(2));
    assert!(stderr_of(&mixed).contains("different configs"), "{}", stderr_of(&mixed));
}

/// Mounts a tmpfs of `options` at `dir`; false when this machine does not let us (not root, or
/// no mount permission in the container).
fn mount_tmpfs(dir: &Path, options: &str) -> bool {
    Command::new("mount")
        .args(["-t", "tmpfs", "-o", options, "tmpfs"])
        .arg(dir)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

struct Unmount(PathBuf);

impl Drop for Unmount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_stops_with_exit_2_consistent_rows_and_no_temporaries() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mount = dir.path().join("small");
    std::fs::create_dir(&mount).expect("mkdir");
    if !mount_tmpfs(&mount, "size=48k") {
        eprintln!("skipped: cannot mount a tmpfs here (needs root with mount permission)");
        return;
    }
    let _unmount = Unmount(mount.clone());
    let out =
        cutsim().arg("eval").args(all_objects()).args(["--no-robot", "-q", "--out"]).arg(&mount).output();
    let out = out.expect("runs");
    assert_eq!(out.status.code(), Some(2), "{}", stderr_of(&out));
    let message = stderr_of(&out);
    assert!(message.contains("No space left on device") && message.contains("free some space"), "{message}");
    assert!(message.contains(&mount.display().to_string()), "{message}");
    assert!(!message.contains("panicked"), "{message}");
    no_temporaries(&mount);
    let jsonl: Vec<Value> = std::fs::read_to_string(mount.join("metrics.jsonl"))
        .expect("metrics.jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).expect("every line whole"))
        .collect();
    let mut csv_rows = csv::Reader::from_path(mount.join("metrics.csv")).expect("csv");
    let csv_objects: Vec<String> =
        csv_rows.records().map(|r| r.expect("every record whole")[0].to_string()).collect();
    let jsonl_objects: Vec<String> =
        jsonl.iter().map(|r| r["object"].as_str().expect("name").to_string()).collect();
    assert!(!jsonl_objects.is_empty(), "no row fitted: the test needs a bigger tmpfs");
    assert!(jsonl_objects.len() < all_objects().len(), "every row fitted: the test needs a smaller tmpfs");
    assert_eq!(csv_objects, jsonl_objects);
    assert_eq!(metrics(&mount)["complete"], false);
}

#[test]
fn a_read_only_folder_is_a_clear_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let locked = dir.path().join("ro");
    std::fs::create_dir(&locked).expect("mkdir");
    // root writes through permission bits, so a read-only mount stands in for them there.
    let _unmount = if mount_tmpfs(&locked, "ro,size=16k") {
        Some(Unmount(locked.clone()))
    } else {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).expect("chmod");
        None
    };
    let out = cutsim()
        .args(["eval", "objects/cube.obj", "--no-robot", "--out"])
        .arg(&locked)
        .output()
        .expect("runs");
    if out.status.success() {
        eprintln!("skipped: this user can write into a read-only folder");
        return;
    }
    assert_eq!(out.status.code(), Some(2));
    let message = stderr_of(&out);
    assert!(message.contains(&locked.display().to_string()) && message.contains("--out"), "{message}");
}
