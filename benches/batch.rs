//! Batch scaling (target: time(10,000 objects) / time(1,000) ≤ 11 with `--no-robot`): the
//! `cutsim` binary evaluates 1,000 and then 10,000 copies of objects/cube.obj in a temporary
//! folder, in the same bench process, at `--jobs 1` and the default thread count. Everything a
//! user pays is in the figure: start-up, listing, hashing, the appended journal, and the
//! whole-run files written at the end.

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

/// A folder of `n` copies of the cube.
fn copies(root: &Path, n: usize) -> PathBuf {
    let cube = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("objects/cube.obj")).expect("cube");
    let dir = root.join(format!("cubes_{n}"));
    std::fs::create_dir_all(&dir).expect("mkdir");
    for k in 0..n {
        std::fs::write(dir.join(format!("cube_{k:06}.obj")), &cube).expect("write");
    }
    dir
}

fn eval(inputs: &Path, out: &Path, jobs: Option<&str>) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_cutsim"));
    command.arg("eval").arg(inputs).args(["--no-robot", "-q", "--out"]).arg(out);
    if let Some(jobs) = jobs {
        command.args(["--jobs", jobs]);
    }
    let status = command.status().expect("cutsim runs");
    assert!(status.success(), "eval failed");
}

fn bench_scaling(c: &mut Criterion) {
    let root = tempfile::tempdir().expect("temp dir");
    let mut group = c.benchmark_group("batch_no_robot");
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(15));
    for n in [1_000, 10_000] {
        let inputs = copies(root.path(), n);
        let out = root.path().join(format!("out_{n}"));
        for (name, jobs) in [("jobs1", Some("1")), ("jobs_default", None)] {
            group
                .bench_with_input(BenchmarkId::new(name, n), &n, |b, _| b.iter(|| eval(&inputs, &out, jobs)));
        }
    }
    group.finish();
}

criterion_group!(benches, bench_scaling);
criterion_main!(benches);
