//! Running out of memory is that object's error row, never an abort of the batch. This test
//! binary's allocator keeps a budget: an allocation that would take the live total over it
//! fails, as on a machine whose memory is spent. The eval runs in this process once unlimited,
//! to measure what it needs, and then under budgets from a tenth of that to several times it;
//! at every budget it must finish with the row evaluated or saying memory ran out. A stage that
//! needs more than it reserves up front would fail an allocation it cannot refuse and abort the
//! whole test binary.

// A global allocator can only be written with `unsafe`; it forwards to the system allocator.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use clap::Parser;

/// Bytes allocated and not yet freed, the most of it seen, and the budget (`usize::MAX`: none).
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static BUDGET: AtomicUsize = AtomicUsize::new(usize::MAX);

struct Budgeted;

impl Budgeted {
    /// Takes `size` bytes from the budget, or refuses.
    fn take(size: usize) -> bool {
        let live = LIVE.fetch_add(size, Ordering::Relaxed) + size;
        if live > BUDGET.load(Ordering::Relaxed) {
            LIVE.fetch_sub(size, Ordering::Relaxed);
            return false;
        }
        PEAK.fetch_max(live, Ordering::Relaxed);
        true
    }
}

// SAFETY: every call goes to the system allocator unchanged, except that one over the budget
// returns null, which `GlobalAlloc` allows (the allocation failed).
unsafe impl GlobalAlloc for Budgeted {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !Self::take(layout.size()) {
            return std::ptr::null_mut();
        }
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if !Self::take(new_size) {
            return std::ptr::null_mut();
        }
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            LIVE.fetch_sub(new_size, Ordering::Relaxed);
        } else {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Budgeted = Budgeted;

/// `cutsim eval INPUT` (with the robot or without) under `budget` bytes beyond what is live now:
/// the row's status and error, and the most the eval had allocated at once.
fn eval_under(input: &Path, robot: bool, budget: Option<usize>) -> (String, String, usize) {
    let out = tempfile::tempdir().expect("a temp dir");
    let mut args = vec!["cutsim".into(), "eval".into(), input.as_os_str().to_owned(), "--quiet".into()];
    args.extend(["--jobs".into(), "1".into(), "--out".into(), out.path().as_os_str().to_owned()]);
    if !robot {
        args.push("--no-robot".into());
    }
    let cli = cutsim::Cli::parse_from(args);
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    BUDGET.store(budget.map_or(usize::MAX, |b| base + b), Ordering::Relaxed);
    let result = cutsim::run(cli);
    BUDGET.store(usize::MAX, Ordering::Relaxed);
    let peak = PEAK.load(Ordering::Relaxed) - base;
    result.unwrap_or_else(|e| panic!("under {budget:?} bytes the eval itself failed: {e:#}"));
    let text = std::fs::read_to_string(out.path().join("metrics.json")).expect("metrics.json");
    let json: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let row = &json["objects"][0];
    let text = |key: &str| row[key].as_str().unwrap_or_default().to_owned();
    (text("status"), text("error"), peak)
}

fn sweep(input: &Path, robot: bool) {
    let (status, error, need) = eval_under(input, robot, None);
    assert_eq!(status, "ok", "{error}");
    let mut outcomes = Vec::new();
    for tenths in [1, 3, 5, 7, 9, 11, 15, 25, 40] {
        let budget = need * tenths / 10;
        let (status, error, _) = eval_under(input, robot, Some(budget));
        match status.as_str() {
            "ok" => {}
            "error" => assert!(error.contains("not enough memory"), "under {budget} bytes: {error}"),
            other => panic!("under {budget} bytes: status {other:?}"),
        }
        outcomes.push((tenths, status, error));
    }
    eprintln!("{} needs {need} bytes: {outcomes:#?}", input.display());
    assert_eq!(outcomes[0].1, "error", "a tenth of the need is refused");
    assert_eq!(outcomes[outcomes.len() - 1].1, "ok", "four times the need is enough");
}

#[test]
fn a_mesh_too_big_for_memory_is_an_error_row_at_every_budget() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let write = |name: &str, subdivisions: u32, bytes: &dyn Fn(&cutsim::mesh::Mesh) -> Vec<u8>| {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes(&cutsim::generate::icosphere(subdivisions, 1.0))).expect("written");
        path
    };
    use cutsim::mesh::formats::write;
    // GLB parses to the most memory per file byte, a binary STL (a soup) to the most per triangle.
    sweep(&write("icosphere_7.glb", 7, &|m| write::glb(m, None)), false);
    sweep(&write("icosphere_7.stl", 7, &write::binary_stl), false);
    sweep(&write("icosphere_6.obj", 6, &write::obj), true);
}
