//! A batch of objects: evaluated in parallel on a rayon pool of `--jobs` threads, with a progress
//! bar. Each finished row goes to the results folder at once ([`RunOutput`]: appended, constant
//! cost per object), so a crash loses only the objects in flight; the final record has the rows
//! in input order, whatever the thread count.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use super::identity::{identify, InputIdentity};
use super::{evaluate_source, EvalConfig, Evaluated, Source};
use crate::output::RunOutput;
use crate::record::{now_utc, Row, RunRecord, Stage};
use crate::text::plural;

/// One input file and the object name it gets in the table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Input {
    pub path: PathBuf,
    pub object: String,
}

/// The inputs of a batch, and the files its directories held that cutsim does not read.
#[derive(Debug, Default, PartialEq, Eq)]
pub(crate) struct Collected {
    pub inputs: Vec<Input>,
    /// Extension (lower case, with its dot; empty for none) and how many files had it, the most
    /// frequent first, ties by extension (none last).
    pub skipped: Vec<(String, usize)>,
}

impl Collected {
    /// `skipped 3 files: 2 .urdf, 1 .dae`, or `None` when nothing was skipped.
    pub(crate) fn skipped_line(&self) -> Option<String> {
        let total: usize = self.skipped.iter().map(|(_, n)| n).sum();
        let kinds: Vec<String> = self
            .skipped
            .iter()
            .map(
                |(ext, n)| {
                    if ext.is_empty() {
                        format!("{n} without extension")
                    } else {
                        format!("{n} {ext}")
                    }
                },
            )
            .collect();
        (total > 0).then(|| format!("skipped {}: {}", plural(total, "file"), kinds.join(", ")))
    }
}

/// Expands files and directories into inputs with unique object names. A directory is searched
/// recursively for every mesh extension cutsim reads (any case), in sorted order; symlinked
/// directories are not followed (they could loop). Its other files are counted by extension,
/// except hidden ones and those in hidden folders. A path that does not exist, or is not a
/// regular file, is kept, so that its row says so.
///
/// A file given directly is named by its stem (`objects/bunny.obj` → `bunny`); a file found in a
/// directory by its path relative to that directory, without the extension, with `__` between
/// folders (`chairs/0001.off` → `chairs__0001`), so that names stay valid file names for
/// `--export`. Characters that need quoting in CSV (`,`, `"`, control characters) become `_`.
/// Files whose names are equal but whose extensions differ keep their extensions
/// (`monkey.glb`, `monkey.ply`); a name still taken gets `-2`, `-3`, … in input order.
pub(crate) fn collect_inputs(paths: &[PathBuf]) -> Result<Collected> {
    let mut named: Vec<(PathBuf, String)> = Vec::new();
    let mut skipped = std::collections::BTreeMap::<String, usize>::new();
    for path in paths {
        if path.is_dir() {
            let mut found = Vec::new();
            find_meshes(path, &mut found, &mut skipped)?;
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
    let mut skipped: Vec<(String, usize)> = skipped.into_iter().collect();
    skipped.sort_by_key(|(ext, n)| (std::cmp::Reverse(*n), ext.is_empty(), ext.clone()));
    Ok(Collected { inputs: unique_names(named), skipped })
}

/// Names made unique: a name shared by files of different extensions gets each file's extension,
/// then a name still taken gets `-2`, `-3`, … in input order.
fn unique_names(named: Vec<(PathBuf, String)>) -> Vec<Input> {
    let extension = |path: &Path| path.extension().map(|e| safe_name(&e.to_string_lossy()));
    let mut extensions = rustc_hash::FxHashMap::<&str, rustc_hash::FxHashSet<Option<String>>>::default();
    for (path, name) in &named {
        extensions.entry(name).or_default().insert(extension(path));
    }
    let names: Vec<String> = named
        .iter()
        .map(|(path, name)| match extension(path) {
            Some(ext) if extensions[name.as_str()].len() > 1 => format!("{name}.{ext}"),
            _ => name.clone(),
        })
        .collect();
    let mut taken = rustc_hash::FxHashSet::default();
    named
        .into_iter()
        .zip(names)
        .map(|((path, _), stem)| {
            let mut object = stem.clone();
            let mut k = 2;
            while taken.contains(&object) {
                object = format!("{stem}-{k}");
                k += 1;
            }
            taken.insert(object.clone());
            Input { path, object }
        })
        .collect()
}

/// Every file under `dir` with a mesh extension; the others, unless hidden, counted in `skipped`
/// by their lower-case extension.
fn find_meshes(
    dir: &Path,
    found: &mut Vec<PathBuf>,
    skipped: &mut std::collections::BTreeMap<String, usize>,
) -> Result<()> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot list the directory {}", dir.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot list the directory {}", dir.display()))?;
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        let hidden = entry.file_name().to_string_lossy().starts_with('.');
        if is_dir {
            // Meshes in a hidden folder are still read; its other files are its own business.
            let mut ignored = std::collections::BTreeMap::new();
            find_meshes(&path, found, if hidden { &mut ignored } else { skipped })?;
        } else if is_mesh_extension(&path) {
            found.push(path);
        } else if !hidden {
            let ext = path.extension().map(|e| format!(".{}", e.to_string_lossy().to_lowercase()));
            *skipped.entry(ext.unwrap_or_default()).or_default() += 1;
        }
    }
    Ok(())
}

/// The error of a batch whose `paths` hold no mesh file.
pub(crate) fn no_inputs_message(paths: &[PathBuf]) -> String {
    let paths: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    format!(
        "no mesh files (.obj, .stl, .ply, .off, .gltf, .glb) in {}; give mesh files or directories of them",
        paths.join(", ")
    )
}

fn is_mesh_extension(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| crate::mesh::formats::extensions().any(|known| known.eq_ignore_ascii_case(e)))
}

/// `name` with the characters CSV would have to quote replaced by `_`.
fn safe_name(name: &str) -> String {
    name.chars().map(|c| if c == ',' || c == '"' || c.is_control() { '_' } else { c }).collect()
}

/// The object name a file gets: its stem (`bunny` for `objects/bunny.obj`).
pub(crate) fn object_name(path: &Path) -> String {
    safe_name(&path.file_stem().map_or_else(|| "object".to_string(), |s| s.to_string_lossy().into_owned()))
}

/// Writes the per-object files of an evaluated object into `dir`; a failure makes the row an
/// error of the `export` stage, naming the file it could not write.
pub(crate) fn export_evaluated(dir: &Path, row: &mut Row, artifacts: &crate::export::Artifacts) {
    match crate::export::export_object(dir, &row.object, artifacts) {
        Ok(()) => row.warnings.extend(crate::export::stem::shortened_note(&row.object)),
        Err(e) => row.fail_in(Stage::Export, format!("{}: {e:#}", row.file)),
    }
}

/// The row of one input as a batch writes it: evaluated, exported with `--export`, and with the
/// input's size and hash.
pub(crate) fn evaluate_input(input: &Input, config: &EvalConfig) -> Row {
    let identity = identify(&input.path, config.max_input_mb.saturating_mul(1_000_000)).ok();
    evaluate_identified(input, identity, config)
}

fn evaluate_identified(input: &Input, identity: Option<InputIdentity>, config: &EvalConfig) -> Row {
    let mut row = evaluate_exported(Source::File(&input.path), &input.object, config);
    row.input_bytes = identity.as_ref().map(|id| id.bytes);
    row.input_sha256 = identity.map(|id| id.sha256);
    row
}

/// The row of `source` named `object`, its files exported when `--export` asks for them.
pub(crate) fn evaluate_exported(source: Source, object: &str, config: &EvalConfig) -> Row {
    let Evaluated { mut row, artifacts } = evaluate_source(source, object, config);
    if let (Some(dir), Some(artifacts)) = (&config.export_dir, artifacts) {
        export_evaluated(dir, &mut row, &artifacts);
    }
    row
}

/// How the batch reports progress and which earlier rows it may reuse.
pub(crate) struct BatchOptions<'a> {
    pub jobs: usize,
    pub quiet: bool,
    /// An earlier row that stands for evaluating `input` again (`--resume`), given the input's
    /// size and hash (`None` when it cannot be read).
    pub reuse: &'a (dyn Fn(&Input, Option<&InputIdentity>) -> Option<Row> + Sync),
    /// Lines to show on stderr, above the progress bar, for each finished object.
    pub finished: &'a (dyn Fn(&Row) -> Vec<String> + Sync),
}

/// What a batch did.
pub(crate) struct BatchOutcome {
    /// The final record, `complete`, rows in input order.
    pub record: RunRecord,
    /// How many rows were reused from an earlier run rather than evaluated.
    pub reused: usize,
}

/// Evaluates every input into `output`, whose record so far is `run` (config, start time, shard;
/// no rows), and finishes the folder with the complete record. A write error stops the batch:
/// the rows written up to then stay in the journal.
pub(crate) fn run_batch(
    inputs: &[Input],
    config: &EvalConfig,
    run: RunRecord,
    output: RunOutput,
    options: &BatchOptions,
) -> Result<BatchOutcome> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .build()
        .context("cannot start the worker threads")?;
    let progress = progress_bar(inputs.len() as u64, options.quiet);
    // Rows by input position, the output, how many were reused, and whether rows have been
    // appended in input order so far (the position after the last one appended, or None).
    let state = Mutex::new((vec![None::<Row>; inputs.len()], output, 0usize, Some(0usize)));
    let in_order = |rows: &[Option<Row>]| rows.iter().flatten().cloned().collect::<Vec<Row>>();
    pool.install(|| {
        inputs.par_iter().enumerate().try_for_each(|(i, input)| -> Result<()> {
            let identity = identify(&input.path, config.max_input_mb.saturating_mul(1_000_000)).ok();
            let reused = (options.reuse)(input, identity.as_ref());
            let was_reused = reused.is_some();
            let row = reused.unwrap_or_else(|| {
                progress.set_message(input.object.clone());
                evaluate_identified(input, identity, config)
            });
            let lines = (options.finished)(&row);
            if !lines.is_empty() {
                progress.suspend(|| lines.iter().for_each(|line| eprintln!("{line}")));
            }
            progress.inc(1);
            let mut guard = state.lock().map_err(|_| anyhow::anyhow!("a worker thread panicked"))?;
            let (rows, output, reused, next_in_order) = &mut *guard;
            output.append(&row, was_reused)?;
            *next_in_order = next_in_order.filter(|&next| next == i).map(|next| next + 1);
            rows[i] = Some(row);
            *reused += usize::from(was_reused);
            if output.snapshot_due() {
                output.snapshot(&run.with_objects(in_order(rows)))?;
            }
            Ok(())
        })
    })?;
    progress.finish_and_clear();
    let (rows, output, reused, next_in_order) =
        state.into_inner().map_err(|_| anyhow::anyhow!("a worker thread panicked"))?;
    let mut record = run.with_objects(in_order(&rows));
    record.complete = true;
    record.finished = Some(now_utc());
    output.finish(&record, next_in_order.is_some())?;
    Ok(BatchOutcome { record, reused })
}

pub(crate) fn progress_bar(len: u64, quiet: bool) -> ProgressBar {
    let target = if quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    // The message is the object most recently started: one in flight.
    if let Ok(style) = ProgressStyle::with_template(
        "{bar:30} {pos}/{len} objects  {elapsed} elapsed, about {eta} to go  {msg}",
    ) {
        bar.set_style(style);
    }
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(paths: &[&str]) -> Vec<String> {
        let named = paths.iter().map(|p| (PathBuf::from(p), object_name(Path::new(p)))).collect();
        unique_names(named).into_iter().map(|i| i.object).collect()
    }

    #[test]
    fn files_that_share_a_stem_keep_their_extensions() {
        assert_eq!(
            names(&["m/monkey.glb", "m/monkey.ply", "m/monkey.stl", "m/cube.obj"]),
            ["monkey.glb", "monkey.ply", "monkey.stl", "cube"]
        );
        // Equal names of the same extension still count up, after the extension is added.
        assert_eq!(names(&["a/x.obj", "b/x.obj"]), ["x", "x-2"]);
        assert_eq!(names(&["a/x.obj", "b/x.obj", "x.glb"]), ["x.obj", "x.obj-2", "x.glb"]);
        // A name the extension makes is taken like any other.
        assert_eq!(names(&["x.glb.obj", "x.glb", "x.ply"]), ["x.glb", "x.glb-2", "x.ply"]);
    }

    #[test]
    fn skipped_files_are_summed_up_by_count_then_extension() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path();
        for file in
            ["a.urdf", "b.URDF", "c.dae", "sub/d.png", "sub/e.obj", "README", ".hidden", ".git/f.pack"]
        {
            let path = root.join(file);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, b"").unwrap();
        }
        let collected = collect_inputs(&[root.to_path_buf()]).unwrap();
        assert_eq!(collected.inputs.len(), 1);
        assert_eq!(
            collected.skipped_line().as_deref(),
            Some("skipped 5 files: 2 .urdf, 1 .dae, 1 .png, 1 without extension")
        );
        let none = collect_inputs(&[root.join("sub/e.obj")]).unwrap();
        assert_eq!(none.skipped_line(), None);
    }
}
