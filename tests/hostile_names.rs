//! Names written by an attacker: cubes whose file names are markup (`<img src=x onerror=…>`),
//! spreadsheet formulas (`=HYPERLINK(…)`), characters XML 1.0 forbids (U+FFFE) and names that
//! differ only in punctuation. Every output shows them as text: escaped in report.html, report.md,
//! plane_time.svg and check's JUnit XML, quoted in metrics.csv, and each gets its own ids.

mod common;

use std::path::Path;

use common::{cutsim, object};

const MARKUP: &str = "<img src=x onerror=alert(1)>";
const FORMULA: &str = "=HYPERLINK(\"http:x\";1)";
const NONCHARACTER: &str = "bad\u{FFFE}name";

/// Evaluates one cube per name (each a copy of the shipped cube) into `out`, exporting to `export`.
fn eval_named(names: &[&str], dir: &Path) -> std::process::Output {
    let inputs = dir.join("in");
    std::fs::create_dir(&inputs).unwrap();
    let cube = std::fs::read(object("cube.obj")).unwrap();
    for name in names {
        std::fs::write(inputs.join(format!("{name}.obj")), &cube).unwrap();
    }
    cutsim()
        .arg("eval")
        .arg(&inputs)
        .arg("--out")
        .arg(dir.join("out"))
        .arg("--export")
        .arg(dir.join("export"))
        .output()
        .expect("cutsim runs")
}

#[test]
fn names_reach_every_report_as_text() {
    let dir = tempfile::tempdir().unwrap();
    let output = eval_named(&[MARKUP, FORMULA, NONCHARACTER], dir.path());
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let read = |name: &str| std::fs::read_to_string(dir.path().join("out").join(name)).unwrap();
    for file in ["report.html", "report.md", "plane_time.svg"] {
        let text = read(file);
        assert!(!text.contains("<img"), "{file} carries a raw tag: {text}");
        if file != "report.md" {
            assert!(!text.contains('\u{FFFE}'), "{file} carries a character XML forbids");
        }
    }
    assert!(read("report.html").contains("&lt;img src=x onerror=alert(1)&gt;"));
    let csv = read("metrics.csv");
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let objects: Vec<String> = reader.records().map(|r| r.unwrap()[0].to_string()).collect();
    assert!(objects.iter().any(|o| o.starts_with("'=HYPERLINK")), "{objects:?}");
    assert!(objects.iter().all(|o| !o.starts_with(['=', '+', '-', '@'])), "{objects:?}");

    let thresholds = dir.path().join("thresholds.toml");
    std::fs::write(&thresholds, "[default]\nre_v_pct.max = -1\n").unwrap();
    let junit = cutsim()
        .args(["check"])
        .arg(dir.path().join("out/metrics.json"))
        .arg("--thresholds")
        .arg(&thresholds)
        .args(["--format", "junit"])
        .output()
        .expect("cutsim runs");
    let junit = String::from_utf8(junit.stdout).unwrap();
    // Every object fails its bound, so every name is in a <failure>.
    assert!(junit.contains("<testsuite") && junit.matches("<failure").count() == 3, "{junit}");
    assert!(!junit.contains('\u{FFFE}') && !junit.contains("<img"), "{junit}");
}

#[test]
fn names_that_differ_only_in_punctuation_get_their_own_scene_ids() {
    let dir = tempfile::tempdir().unwrap();
    let output = eval_named(&["a-b", "a_b", "a b"], dir.path());
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let html = std::fs::read_to_string(dir.path().join("out/report.html")).unwrap();
    let ids: Vec<&str> =
        html.match_indices(" id=\"").map(|(at, _)| html[at + 5..].split('"').next().unwrap()).collect();
    let unique: std::collections::BTreeSet<&&str> = ids.iter().collect();
    assert_eq!(ids.iter().filter(|id| id.starts_with("glb-")).count(), 3, "{ids:?}");
    assert_eq!(unique.len(), ids.len(), "ids repeat: {ids:?}");
}

/// The viewer builds its legend from the scene's material names, which come from a file: the
/// script must never parse them as HTML.
#[test]
fn the_viewer_never_parses_text_as_html() {
    let viewer = include_str!("../src/report/html/viewer.js");
    for sink in ["innerHTML", "outerHTML", "insertAdjacentHTML", "document.write", "eval("] {
        assert!(!viewer.contains(sink), "viewer.js uses {sink}");
    }
}
