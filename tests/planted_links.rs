//! Symbolic links planted in the output folders by someone who wants cutsim to overwrite another
//! file: `metrics.csv`, `metrics.jsonl`, `metrics.json`, `report.md`, `.cutsim.lock` in `--out`,
//! an export file in `--export`, and a generated object in `generate`'s folder, each a link to a
//! victim file. The run is refused with exit 2 (a results file), or the object's export is its
//! error and the run exits 3 (an export file), with a message that names the link, and the victim
//! keeps its bytes.

mod common;

use std::path::Path;

use common::{cutsim, object};

const VICTIM: &str = "precious bytes\n";

/// Runs `eval cube.obj --out OUT --export EXPORT` with `planted` (relative to the temp dir) a link
/// to a victim file; returns the run's stderr after checking the exit code `code` and the
/// untouched victim.
fn refused_with(planted: &str, code: i32) -> String {
    let dir = tempfile::tempdir().unwrap();
    for folder in ["out", "export"] {
        std::fs::create_dir(dir.path().join(folder)).unwrap();
    }
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, VICTIM).unwrap();
    symlink(&victim, &dir.path().join(planted));
    let output = cutsim()
        .arg("eval")
        .arg(object("cube.obj"))
        .arg("--out")
        .arg(dir.path().join("out"))
        .arg("--export")
        .arg(dir.path().join("export"))
        .arg("--no-robot")
        .output()
        .expect("cutsim runs");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(code), "{planted}: {stderr}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), VICTIM, "{planted} was written through");
    assert!(
        std::fs::symlink_metadata(dir.path().join(planted)).unwrap().file_type().is_symlink(),
        "{planted} is still the link"
    );
    stderr
}

#[cfg(unix)]
fn symlink(target: &Path, link: &Path) {
    std::os::unix::fs::symlink(target, link).unwrap();
}

#[cfg(unix)]
#[test]
fn links_planted_in_the_results_folder_are_refused_and_their_targets_untouched() {
    for planted in
        ["out/metrics.csv", "out/metrics.jsonl", "out/.cutsim.lock", "out/metrics.json", "out/report.md"]
    {
        let stderr = refused_with(planted, 2);
        assert!(stderr.contains("symbolic link"), "{planted}: {stderr}");
        assert!(stderr.contains(Path::new(planted).file_name().unwrap().to_str().unwrap()), "{stderr}");
    }
}

#[cfg(unix)]
#[test]
fn links_planted_in_the_export_folder_are_refused_and_their_targets_untouched() {
    for planted in ["export/cube.above.obj", "export/cube.below.obj", "export/cube.loops.csv"] {
        // The object's error (its export failed), the rest of the run written: exit 3.
        let stderr = refused_with(planted, 3);
        assert!(stderr.contains("symbolic link") || stderr.contains("failed"), "{planted}: {stderr}");
    }
}

#[cfg(unix)]
#[test]
fn a_link_planted_where_generate_writes_is_refused_and_its_target_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, VICTIM).unwrap();
    let out = dir.path().join("set");
    std::fs::create_dir(&out).unwrap();
    symlink(&victim, &out.join("cube.obj"));
    let output = cutsim().arg("generate").arg(&out).args(["--family", "cube"]).output().expect("cutsim runs");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("symbolic link") && stderr.contains("cube.obj"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), VICTIM, "cube.obj was written through");
}
