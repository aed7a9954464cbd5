//! The speed regression check: load, plane and cut, each timed as a ratio to a fixed reference
//! computation run in the same process, and compared with the ratios stored in
//! `benches/speed_ratios.toml`. Machine speed cancels out of a ratio; what is left is the code.
//!
//!     cargo run --release --example speed_check                  # check (exit 1 on a regression)
//!     cargo run --release --example speed_check -- --record      # store this run's ratios
//!     cargo run --release --example speed_check -- --slow cut:0.4  # pretend cut got 40 % slower
//!
//! - Steps: `load` parses and prepares an 81,920-triangle icosphere OBJ held in memory; `plane`
//!   is the exact halving-plane search on the bunny and two bumpy spheres (2k and 20k triangles,
//!   where the volume tree's build and fixed costs show); `cut` is `cut_mesh` on the bunny and the
//!   icosphere at a fixed plane.
//! - The reference: sorting 2^19 pseudo-random integers, memory-bound like the steps.
//! - Everything runs on one thread (a one-thread rayon pool), so a busy second core does not
//!   change a step's share. Each of `ROUNDS` rounds times the reference and then each step; a
//!   step's ratio is the median over rounds of its time over that round's reference.
//! - A step fails when its ratio exceeds the stored one by more than `LIMIT` (25 %). `--slow
//!   STEP:F` busy-waits F times each timed run of STEP after it, to show that the check catches
//!   such a slowdown.
#![allow(missing_docs)]

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use nalgebra::Vector3;

use cutsim::cut::{cut_mesh, DEFAULT_ON_PLANE_EPSILON};
use cutsim::generate::{bumpy_sphere, icosphere};
use cutsim::mesh::formats::write;
use cutsim::mesh::{self, Mesh, PreparedMesh};
use cutsim::plane::{find_halving_plane, Plane, PlaneMethod};

/// Rounds of reference + every step.
const ROUNDS: usize = 21;
/// A step slower than its stored ratio by more than this fails.
const LIMIT: f64 = 0.25;
/// Each timed run repeats its work until it takes at least this long.
const MIN_RUN: Duration = Duration::from_millis(25);
const STORED: &str = "benches/speed_ratios.toml";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let record = args.iter().any(|a| a == "--record");
    let slow: BTreeMap<String, f64> = args
        .windows(2)
        .filter(|w| w[0] == "--slow")
        .filter_map(|w| {
            w[1].split_once(':').map(|(s, f)| (s.to_string(), f.parse().expect("--slow STEP:FRACTION")))
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a one-thread pool");
    let ratios = pool.install(|| measure(&slow));
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(STORED);
    if record {
        let mut text = String::from(
            "# Written by `cargo run --release --example speed_check -- --record`: each step's time as a\n\
             # ratio to the reference computation in the same process (see examples/speed_check.rs).\n\
             # Record again, on an idle machine, after a change that makes a step faster on purpose.\n[ratio]\n",
        );
        for (step, ratio) in &ratios {
            text.push_str(&format!("{step} = {ratio:.5}\n"));
        }
        std::fs::write(&path, text).expect("the ratios file is writable");
        println!("recorded {}", path.display());
        return;
    }
    let stored = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}; run with --record first", path.display()));
    let stored: toml::Table = stored.parse().expect("the ratios file is TOML");
    let stored = stored.get("ratio").and_then(|t| t.as_table()).expect("a [ratio] table");
    let mut failed = Vec::new();
    println!("{:<6} {:>9} {:>9} {:>8}", "step", "stored", "now", "change");
    for (step, now) in &ratios {
        let Some(before) = stored.get(step).and_then(|v| v.as_float()) else {
            failed.push(format!("{step}: no stored ratio (run with --record)"));
            continue;
        };
        let change = now / before - 1.0;
        println!("{step:<6} {before:>9.4} {now:>9.4} {:>+7.1} %", change * 100.0);
        if change > LIMIT {
            failed.push(format!(
                "{step} is {:.0} % slower than stored (limit {:.0} %)",
                change * 100.0,
                LIMIT * 100.0
            ));
        }
    }
    if !failed.is_empty() {
        eprintln!("speed check failed: {}", failed.join("; "));
        std::process::exit(1);
    }
    println!("speed check passed: every step within {:.0} % of its stored ratio", LIMIT * 100.0);
}

/// A named step of work.
type Step<'a> = (&'static str, Box<dyn Fn() + 'a>);

/// Each step's median ratio to the reference.
fn measure(slow: &BTreeMap<String, f64>) -> BTreeMap<String, f64> {
    let bunny_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("objects/bunny.obj");
    let bunny = mesh::load(&bunny_path).expect("objects/bunny.obj loads");
    let icosphere = icosphere(6, 1.0);
    let sphere_obj = write::obj(&icosphere);
    let sphere = prepared(icosphere);
    let small = [bunny.clone(), prepared(bumpy_sphere(2_000, 3)), prepared(bumpy_sphere(20_000, 5))];
    let cuts = [bunny, sphere];
    let planes: Vec<Plane> = cuts.iter().map(fixed_plane).collect();

    let steps: Vec<Step> = vec![
        (
            "load",
            Box::new(|| {
                let raw = mesh::parse_bytes(&sphere_obj, Path::new("icosphere.obj")).expect("parses");
                black_box(mesh::prepare(raw).expect("prepares"));
            }),
        ),
        (
            "plane",
            Box::new(|| {
                for p in &small {
                    black_box(find_halving_plane(&p.mesh, &p.mass, PlaneMethod::Exact, 1));
                }
            }),
        ),
        (
            "cut",
            Box::new(|| {
                for (p, plane) in cuts.iter().zip(&planes) {
                    black_box(cut_mesh(p, plane, DEFAULT_ON_PLANE_EPSILON).expect("cuts"));
                }
            }),
        ),
    ];
    let reference = || black_box(sort_reference());
    // Repetitions per timed run, fixed once, so every round does the same work.
    let reps_ref = repetitions(&reference);
    let reps: Vec<usize> = steps.iter().map(|(_, f)| repetitions(f.as_ref())).collect();
    let mut ratios: Vec<Vec<f64>> = vec![Vec::new(); steps.len()];
    for _ in 0..ROUNDS {
        let t_ref = timed(&reference, reps_ref, 0.0);
        for (k, (name, f)) in steps.iter().enumerate() {
            let t = timed(f.as_ref(), reps[k], slow.get(*name).copied().unwrap_or(0.0));
            ratios[k].push(t / t_ref);
        }
    }
    steps.iter().zip(ratios).map(|((name, _), mut r)| (name.to_string(), median(&mut r))).collect()
}

fn prepared(mesh: Mesh) -> PreparedMesh {
    mesh::prepare(mesh).expect("generated meshes are solids")
}

/// The plane of normal (1, 2, 3) through the centroid.
fn fixed_plane(p: &PreparedMesh) -> Plane {
    let normal = Vector3::new(1.0, 2.0, 3.0).normalize();
    Plane { normal, offset: normal.dot(&p.mass.centroid.coords) }
}

/// The reference computation: sort 2^19 xorshift integers and fold them.
fn sort_reference() -> u64 {
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    let mut keys: Vec<u64> = (0..1 << 19)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        })
        .collect();
    keys.sort_unstable();
    keys.iter().step_by(4096).fold(0, |a, &k| a ^ k)
}

/// How many runs of `f` take at least `MIN_RUN`.
fn repetitions<T>(f: &dyn Fn() -> T) -> usize {
    let started = Instant::now();
    black_box(f());
    let once = started.elapsed().max(Duration::from_micros(1));
    (MIN_RUN.as_secs_f64() / once.as_secs_f64()).ceil().max(1.0) as usize
}

/// Seconds per run of `f` over `reps` runs, with `slow` × that time busy-waited after each run.
fn timed<T>(f: &dyn Fn() -> T, reps: usize, slow: f64) -> f64 {
    let started = Instant::now();
    for _ in 0..reps {
        let run = Instant::now();
        black_box(f());
        if slow > 0.0 {
            let extra = run.elapsed().mul_f64(slow);
            let wait = Instant::now();
            while wait.elapsed() < extra {
                std::hint::spin_loop();
            }
        }
    }
    started.elapsed().as_secs_f64() / reps as f64
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}
