//! A wider choice never executes less, on every shipped object: `--max-tilt 20` at least what the
//! straight needle executes, `--positioner turntable` what the fixed table does, `tilt-turn` what
//! the turntable does, and `--plane robot` what `exact` does. Five evaluations of `objects/`
//! (about 3 minutes in a release build on 2 cores), so it is ignored by a plain `cargo test` and
//! run by `.ci/run` (`cargo test --release --test wider_choice -- --ignored`), which passes the
//! runs of its metric gate in `CUTSIM_CLI_RESULTS` (the default there, `--plane robot` in its
//! `robot/`, `--positioner tilt-turn` in its `tilt-turn/`) so that those three are not made again. The same property on generated objects runs in
//! every `cargo test` (`eval::wider_tests`).

mod common;

use std::collections::BTreeMap;
use std::path::Path;

/// Every object's `feasible_pct` in the run whose `metrics.json` is in `dir`.
fn executed_in(dir: &Path) -> BTreeMap<String, f64> {
    common::rows(dir)
        .iter()
        .map(|r| (r["object"].as_str().expect("a name").to_owned(), common::f(r, "feasible_pct")))
        .collect()
}

/// Every object's `feasible_pct` in `cutsim eval objects/*.obj ARGS`, or in the run of it in
/// `$CUTSIM_CLI_RESULTS/given` when that is set.
fn executed(args: &[&str], given: Option<&str>) -> BTreeMap<String, f64> {
    if let (Some(folder), Some(given)) = (std::env::var_os("CUTSIM_CLI_RESULTS"), given) {
        return executed_in(&Path::new(&folder).join(given));
    }
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut objects: Vec<_> = std::fs::read_dir(common::object(""))
        .expect("objects/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .collect();
    objects.sort();
    let out = dir.path();
    common::cutsim().arg("eval").args(&objects).args(args).arg("--out").arg(out).arg("-q").assert().success();
    executed_in(out)
}

#[test]
#[ignore = "five evaluations of objects/ (~3 min in release); .ci/run runs it"]
fn on_every_shipped_object_a_wider_choice_executes_at_least_the_narrower() {
    let exact = executed(&[], Some(""));
    assert_eq!(exact.len(), 32, "every shipped object");
    let turntable = executed(&["--positioner", "turntable"], None);
    let pairs = [
        ("--max-tilt 20", executed(&["--max-tilt", "20"], None), "--max-tilt 0", &exact),
        ("--positioner turntable", turntable.clone(), "none", &exact),
        (
            "--positioner tilt-turn",
            executed(&["--positioner", "tilt-turn"], Some("tilt-turn")),
            "turntable",
            &turntable,
        ),
        ("--plane robot", executed(&["--plane", "robot"], Some("robot")), "exact", &exact),
    ];
    let mut failures = Vec::new();
    for object in exact.keys() {
        for (wide, shares, narrower, base) in &pairs {
            let (w, n) = (shares[object], base[object]);
            if w < n {
                failures.push(format!("{object}: {wide} executes {w:.1} %, {narrower} {n:.1} %"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
