//! Parse, prepare and load + prepare of every format's icosphere, interleaved in one process: the
//! medians of `REPS` rounds, each round visiting every file in turn, so that a noisy machine's
//! drift falls on every format alike (criterion's groups run one after another). The files are
//! the ones `cargo bench --bench load` writes into `target/bench-inputs/`.
//!
//!     cargo run --release --example format_timing [REPS] [--parse-only] [NAME …]
//!
//! A `NAME` keeps only the files whose names contain it (e.g. `ply`).
#![allow(missing_docs)]

use std::path::Path;
use std::time::Instant;

const FILES: [&str; 8] = [
    "icosphere_8.obj",
    "icosphere_8.stl",
    "icosphere_8_ascii.stl",
    "icosphere_8.ply",
    "icosphere_8_ascii.ply",
    "icosphere_8.off",
    "icosphere_8.glb",
    "icosphere_8.gltf",
];

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parse_only = args.iter().any(|a| a == "--parse-only");
    let reps: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(9);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-inputs");
    let names: Vec<&str> = args
        .iter()
        .filter(|a| !a.starts_with("--") && a.parse::<usize>().is_err())
        .map(String::as_str)
        .collect();
    let chosen: Vec<&str> =
        FILES.into_iter().filter(|f| names.is_empty() || names.iter().any(|n| f.contains(n))).collect();
    let files: Vec<_> = chosen.iter().map(|f| dir.join(f)).collect();
    if let Some(missing) = files.iter().find(|f| !f.exists()) {
        eprintln!(
            "{} is missing: run `cargo bench --bench load` first (it writes the inputs)",
            missing.display()
        );
        std::process::exit(2);
    }
    let ms = |t: Instant| t.elapsed().as_secs_f64() * 1e3;
    // Per file: parse, prepare and load + prepare times, one per round.
    let mut times = vec![[Vec::new(), Vec::new(), Vec::new()]; files.len()];
    for _ in 0..reps {
        for (file, [parse, prepare, load]) in files.iter().zip(&mut times) {
            let t = Instant::now();
            let raw = cutsim::mesh::read_mesh(file, 100_000).expect("the bench inputs read");
            parse.push(ms(t));
            if parse_only {
                continue;
            }
            let t = Instant::now();
            drop(cutsim::mesh::prepare(raw).expect("the icosphere is a solid"));
            prepare.push(ms(t));
            let t = Instant::now();
            drop(cutsim::mesh::load(file).expect("the bench inputs load"));
            load.push(ms(t));
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).map_or("-".to_string(), |m| format!("{m:.1}"))
    };
    println!("{:<24} {:>9} {:>11} {:>9}", "file", "parse_ms", "prepare_ms", "load_ms");
    for (name, [parse, prepare, load]) in chosen.iter().zip(&mut times) {
        println!("{name:<24} {:>9} {:>11} {:>9}", median(parse), median(prepare), median(load));
    }
}
