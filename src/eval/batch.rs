//! A batch of objects: evaluated in parallel on a rayon pool of `--jobs` threads, with a progress
//! bar, and the outputs rewritten after every finished object (rows in input order, whatever the
//! thread count) so that a crash late in a long batch loses nothing.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use super::{evaluate_object, EvalConfig};
use crate::record::{Row, RunRecord};

/// One input file and the object name it gets in the table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Input {
    pub path: PathBuf,
    pub object: String,
}

/// Expands files and directories into inputs with unique object names. A directory is searched
/// recursively for every mesh extension cutsim reads (any case), in sorted order; symlinked
/// directories are not followed (they could loop). A path that does not exist, or is not a
/// regular file, is kept, so that its row says so.
///
/// A file given directly is named by its stem (`objects/bunny.obj` → `bunny`); a file found in a
/// directory by its path relative to that directory, without the extension, with `__` between
/// folders (`chairs/0001.off` → `chairs__0001`), so that names stay valid file names for
/// `--export`. Characters that need quoting in CSV (`,`, `"`, control characters) become `_`.
/// A name already taken gets `-2`, `-3`, … in input order.
pub(crate) fn collect_inputs(paths: &[PathBuf]) -> Result<Vec<Input>> {
    let mut named: Vec<(PathBuf, String)> = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut found = Vec::new();
            find_meshes(path, &mut found)?;
            found.sort();
            named.extend(found.into_iter().map(|file| {
                let relative = file.strip_prefix(path).unwrap_or(&file).with_extension("");
                let parts: Vec<String> =
                    relative.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
                let name = safe_name(&parts.join("__"));
                (file, name)
            }));
        } else {
            named.push((path.clone(), object_name(path)));
        }
    }
    let mut inputs: Vec<Input> = Vec::with_capacity(named.len());
    let mut taken = rustc_hash::FxHashSet::default();
    for (path, stem) in named {
        let mut object = stem.clone();
        let mut k = 2;
        while taken.contains(&object) {
            object = format!("{stem}-{k}");
            k += 1;
        }
        taken.insert(object.clone());
        inputs.push(Input { path, object });
    }
    Ok(inputs)
}

/// Every file under `dir` with a mesh extension.
fn find_meshes(dir: &Path, found: &mut Vec<PathBuf>) -> Result<()> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot list the directory {}", dir.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot list the directory {}", dir.display()))?;
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir {
            find_meshes(&path, found)?;
        } else if is_mesh_extension(&path) {
            found.push(path);
        }
    }
    Ok(())
}

fn is_mesh_extension(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| crate::mesh::formats::EXTENSIONS.iter().any(|known| known.eq_ignore_ascii_case(e)))
}

/// `name` with the characters CSV would have to quote replaced by `_`.
fn safe_name(name: &str) -> String {
    name.chars().map(|c| if c == ',' || c == '"' || c.is_control() { '_' } else { c }).collect()
}

/// The object name a file gets: its stem (`bunny` for `objects/bunny.obj`).
pub(crate) fn object_name(path: &Path) -> String {
    safe_name(&path.file_stem().map_or_else(|| "object".to_string(), |s| s.to_string_lossy().into_owned()))
}

/// How the batch reports progress and where it saves what it has so far.
pub(crate) struct BatchOptions<'a> {
    pub jobs: usize,
    pub quiet: bool,
    /// Called with the record so far after every finished object (in input order).
    pub save: &'a (dyn Fn(&RunRecord) -> Result<()> + Sync),
    /// Lines to show on stderr, above the progress bar, for each finished object.
    pub finished: &'a (dyn Fn(&Row) -> Vec<String> + Sync),
}

/// Evaluates every input and returns the complete record.
pub(crate) fn run_batch(inputs: &[Input], config: &EvalConfig, options: &BatchOptions) -> Result<RunRecord> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .build()
        .context("cannot start the worker threads")?;
    let progress = progress_bar(inputs.len() as u64, options.quiet);
    let done: Mutex<Vec<Option<Row>>> = Mutex::new(vec![None; inputs.len()]);
    let config_json = serde_json::to_value(config).context("cannot record the configuration")?;
    let record_of =
        |rows: &[Option<Row>]| RunRecord::new(config_json.clone(), rows.iter().flatten().cloned().collect());
    pool.install(|| {
        inputs.par_iter().enumerate().try_for_each(|(i, input)| -> Result<()> {
            let row = evaluate_object(&input.path, &input.object, config);
            let lines = (options.finished)(&row);
            if !lines.is_empty() {
                progress.suspend(|| lines.iter().for_each(|line| eprintln!("{line}")));
            }
            progress.set_message(input.object.clone());
            progress.inc(1);
            let mut rows = done.lock().map_err(|_| anyhow::anyhow!("a worker thread panicked"))?;
            rows[i] = Some(row);
            (options.save)(&record_of(&rows))
        })
    })?;
    progress.finish_and_clear();
    let rows = done.into_inner().map_err(|_| anyhow::anyhow!("a worker thread panicked"))?;
    Ok(record_of(&rows))
}

fn progress_bar(len: u64, quiet: bool) -> ProgressBar {
    let target = if quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    if let Ok(style) = ProgressStyle::with_template("{bar:30} {pos}/{len} objects  {elapsed}  {msg}") {
        bar.set_style(style);
    }
    bar
}
