//! `--plane robot` against the default `exact` plane on one object, in one process (target: the
//! robot's choice at most 3× the default's time): the whole evaluation of the bunny and the
//! teapot (read, repair, plane, cut, placement, plan, tracking) through the library, as `cutsim
//! eval` makes a row. Both objects need the search (their exact plane leaves targets unexecuted).
//! The executed shares are printed once before timing.

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};

use cutsim::api::{evaluate_file, Setting, Settings};

fn settings(plane: &str) -> Settings {
    Settings::from_flags(&[("plane".to_owned(), Setting::Value(plane.to_owned()))]).expect("a plane method")
}

fn bench_plane_choice(c: &mut Criterion) {
    let mut group = c.benchmark_group("plane_choice");
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(15));
    for name in ["bunny", "teapot"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("objects/{name}.obj"));
        for plane in ["exact", "robot"] {
            let settings = settings(plane);
            let row = serde_json::to_value(evaluate_file(&path, &settings)).expect("a row");
            eprintln!(
                "plane_choice/{plane}/{name}: executes {} % of {} targets (the exact plane's {} %), {} normals \
                 screened, {} planned",
                row["feasible_pct"], row["targets"], row["exact_plane_feasible_pct"], row["plane_candidates"],
                row["plane_planned"]
            );
            group.bench_function(format!("{plane}/{name}"), |b| b.iter(|| evaluate_file(&path, &settings)));
        }
    }
    group.finish();
}

criterion_group!(benches, bench_plane_choice);
criterion_main!(benches);
