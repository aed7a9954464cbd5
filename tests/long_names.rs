//! Names longer than a file name can be: a 251-byte stem, and folders whose joined name passes
//! 255 bytes. Each object is evaluated and exported (before, `File name too long` turned it into
//! an error): its export files get a stem shortened with a stable hash, within the limit, and its
//! row warns with the stem used.

mod common;

use common::{cutsim, object, rows};

#[test]
fn objects_named_longer_than_a_file_name_are_exported_under_a_shortened_stem() {
    let dir = tempfile::tempdir().unwrap();
    let inputs = dir.path().join("in");
    let deep = inputs.join("b".repeat(200)).join("c".repeat(200));
    std::fs::create_dir_all(&deep).unwrap();
    let cube = std::fs::read(object("cube.obj")).unwrap();
    std::fs::write(inputs.join(format!("{}.obj", "a".repeat(247))), &cube).unwrap();
    std::fs::write(deep.join("cube.obj"), &cube).unwrap();
    let (out, export) = (dir.path().join("out"), dir.path().join("export"));
    let run = |extra: &[&str]| {
        cutsim()
            .arg("eval")
            .arg(&inputs)
            .arg("--out")
            .arg(&out)
            .arg("--export")
            .arg(&export)
            .args(extra)
            .output()
            .unwrap()
    };
    let output = run(&["--no-robot"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let rows = rows(&out);
    assert_eq!(rows.len(), 2);
    for row in &rows {
        assert_eq!(row["status"], "ok", "{row}");
        let warnings = row["warnings"].to_string();
        assert!(warnings.contains("longer than a file name may be"), "{warnings}");
    }
    let mut names: Vec<String> =
        std::fs::read_dir(&export).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert!(names.iter().all(|n| n.len() <= 255), "{names:?}");
    assert_eq!(names.iter().filter(|n| n.ends_with(".above.obj")).count(), 2, "{names:?}");
    assert_eq!(names.iter().filter(|n| n.ends_with(".glb")).count(), 2, "{names:?}");
    // The same stems on a second run, and the report finds the scenes under them.
    let again = run(&["--no-robot"]);
    assert!(again.status.success());
    let mut second: Vec<String> =
        std::fs::read_dir(&export).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    second.sort();
    assert_eq!(names, second);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(html.matches("<figure class=\"scene\"").count(), 2);
}
