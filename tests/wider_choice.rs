//! A wider choice never executes less, on every shipped object: `--max-tilt 20` at least what the
//! straight needle executes, `--positioner turntable` what the fixed table does, `tilt-turn` what
//! the turntable does, and `--plane robot` what `exact` does. Five evaluations of `objects/`
//! (about 2.5 minutes in a release build on 2 cores), so it is ignored by a plain `cargo test` and
//! run by `.ci/run` (`cargo test --release --test wider_choice -- --ignored`). The same property on
//! generated objects runs in every `cargo test` (`eval::wider_tests`).

mod common;

use std::collections::BTreeMap;

/// Every object's `feasible_pct` in `cutsim eval objects/*.obj ARGS`.
fn executed(args: &[&str]) -> BTreeMap<String, f64> {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut objects: Vec<_> = std::fs::read_dir(common::object(""))
        .expect("objects/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .collect();
    objects.sort();
    common::cutsim()
        .arg("eval")
        .args(&objects)
        .args(args)
        .arg("--out")
        .arg(dir.path())
        .arg("-q")
        .assert()
        .success();
    common::rows(dir.path())
        .iter()
        .map(|r| (r["object"].as_str().expect("a name").to_owned(), common::f(r, "feasible_pct")))
        .collect()
}

#[test]
#[ignore = "five evaluations of objects/ (~2.5 min in release); .ci/run runs it"]
fn on_every_shipped_object_a_wider_choice_executes_at_least_the_narrower() {
    let exact = executed(&[]);
    assert_eq!(exact.len(), 32, "every shipped object");
    let pairs = [
        ("--max-tilt 20", executed(&["--max-tilt", "20"]), "--max-tilt 0", &exact),
        ("--positioner turntable", executed(&["--positioner", "turntable"]), "none", &exact),
        ("--plane robot", executed(&["--plane", "robot"]), "exact", &exact),
    ];
    let turntable = &pairs[1].1;
    let tilt_turn = executed(&["--positioner", "tilt-turn"]);
    let mut failures = Vec::new();
    for object in exact.keys() {
        for (wide, shares, narrower, base) in &pairs {
            let (w, n) = (shares[object], base[object]);
            if w < n {
                failures.push(format!("{object}: {wide} executes {w:.1} %, {narrower} {n:.1} %"));
            }
        }
        let (w, n) = (tilt_turn[object], turntable[object]);
        if w < n {
            failures.push(format!("{object}: tilt-turn executes {w:.1} %, turntable {n:.1} %"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
