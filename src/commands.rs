//! What each command does, from a parsed command line to an exit code: the glue between the CLI
//! and the pipeline, and the only place that talks to the terminal. Messages, warnings and
//! summaries go to stderr; data that a user pipes (`generate --list`, `completions`, `man`) goes
//! to stdout. Exit codes: 0 ok, 1 a check failed, 2 bad usage or an object that failed.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::CommandFactory;

use crate::check::{error_output, report_output, ReportFormat, Sources};
use crate::cli::{
    CheckArgs, Cli, Command, CompletionsArgs, CutArgs, EvalArgs, GenerateArgs, ManArgs, MergeArgs,
    ReportArgs, Verbosity,
};
use crate::eval::{collect_inputs, evaluate_object, no_inputs_message, run_batch, BatchOptions, Resume};
use crate::output::{FolderLock, RunOutput};
use crate::record::{merge_runs, now_utc, read_run, Row, RunRecord, Status};
use crate::report::markdown::format_significant;
use crate::text::plural;
use crate::{generate, report};

/// Longest per-object warning line on the terminal; the full text is in the tables.
const WARNING_LINE_CHARS: usize = 160;

/// Runs the command `cli` asks for.
pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Eval(args) => eval(&args),
        Command::Cut(args) => cut(&args),
        Command::Generate(args) => generate(&args),
        Command::Report(args) => report_command(&args),
        Command::Check(args) => check(&args),
        Command::Merge(args) => merge(&args),
        Command::Completions(args) => completions(&args),
        Command::Man(args) => man(&args),
    }
}

fn cut(args: &CutArgs) -> Result<ExitCode> {
    let config = match args.config() {
        Ok(config) => config,
        Err(message) => {
            eprintln!("error: {message}");
            return Ok(ExitCode::from(2));
        }
    };
    let object = crate::eval::object_name(&args.mesh);
    let crate::eval::Evaluated { mut row, artifacts } = evaluate_object(&args.mesh, &object, &config);
    if let (Some(dir), Some(artifacts)) = (&config.export_dir, artifacts) {
        crate::eval::export_evaluated(dir, &mut row, &artifacts);
    }
    // One object: its warnings in full, each on its line (no metrics.csv to point to).
    for warning in &row.warnings {
        eprintln!("warning: {object}: {warning}");
    }
    if row.status == Status::Error {
        eprintln!("error: {}", row.error);
        return Ok(ExitCode::from(SOME_FAILED));
    }
    eprintln!(
        "{object}: RE_V {:e} %, {} ({}), cap area {}; halves and loops in {}",
        row.re_v_pct.unwrap_or(f64::NAN),
        plural(row.loops.unwrap_or(0) as usize, "loop"),
        plural(row.holes.unwrap_or(0) as usize, "hole"),
        row.cap_area.unwrap_or(f64::NAN),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn generate(args: &GenerateArgs) -> Result<ExitCode> {
    if args.list {
        let mut out = std::io::stdout().lock();
        for family in generate::family_names() {
            writeln!(out, "{family}")?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    let objects = generate::generate_all(&args.families, args.seed, args.resolution)?;
    let written = generate::write_set(&args.dir, &objects, args.seed, args.resolution)?;
    let triangles: usize = objects.iter().map(|g| g.mesh.triangles.len()).sum();
    eprintln!(
        "wrote {} ({}) to {}",
        plural(written.len(), "object"),
        plural(triangles, "triangle"),
        args.dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn report_command(args: &ReportArgs) -> Result<ExitCode> {
    let record = crate::record::read_run(&args.metrics)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| args.metrics.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf));
    create_out_dir(&dir)?;
    for format in [report::Format::Markdown, report::Format::Svg] {
        let bytes = format.exporter().serialize(&record)?;
        crate::files::write_replacing(&dir.join(format.file_name()), &bytes)?;
    }
    // --scenes, else the folders the run recorded.
    let recorded: Vec<PathBuf> = record.scenes.iter().map(PathBuf::from).collect();
    let dirs: Vec<&Path> = match &args.scenes {
        Some(dir) => vec![dir.as_path()],
        None => recorded.iter().map(PathBuf::as_path).collect(),
    };
    let without_view = report::html::write_report(&record, &dir, &dirs)?;
    if !dirs.is_empty() {
        views_dropped(&without_view, &dirs, &args.metrics).into_iter().for_each(|line| eprintln!("{line}"));
    }
    eprintln!("wrote report.md, plane_time.svg and report.html to {}", dir.display());
    Ok(ExitCode::SUCCESS)
}

/// `check`: warnings and the verdict on stderr, the document of `--format` on stdout. An input
/// error is a document too (exit 2), so that a CI job collecting stdout always has one.
fn check(args: &CheckArgs) -> Result<ExitCode> {
    if args.init {
        let run = match &args.metrics {
            Some(metrics) => match read_run(metrics) {
                Ok(run) => Some(run),
                Err(e) => return check_error(args.format, &format!("{e:#}")),
            },
            None => None,
        };
        std::io::stdout().lock().write_all(crate::check::init_text(run.as_ref()).as_bytes())?;
        return Ok(ExitCode::SUCCESS);
    }
    let (Some(metrics), Some(thresholds)) = (&args.metrics, &args.thresholds) else {
        let missing = if args.metrics.is_none() { "a metrics file" } else { "--thresholds FILE" };
        let message = format!(
            "check needs {missing}: cutsim check METRICS.json --thresholds FILE (start a thresholds file with `cutsim check --init > thresholds.toml`)"
        );
        return check_error(args.format, &message);
    };
    let report =
        match crate::check::check_files(metrics, thresholds, args.baseline.as_deref(), &args.options()) {
            Ok(report) => report,
            Err(error) => return check_error(args.format, &error.to_string()),
        };
    for warning in &report.warnings {
        eprintln!("warning: {warning}");
    }
    match args.format {
        ReportFormat::Text => eprintln!("{report}"),
        format => {
            let sources = Sources { metrics, thresholds };
            std::io::stdout().lock().write_all(report_output(format, &report, sources).as_bytes())?;
            eprintln!("{}", crate::check::summary(&report));
        }
    }
    Ok(if report.passed() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// A command line clap refused (or `--help`, `--version`): printed as clap prints it, and for
/// `check --format json|junit|github` also as that document on stdout; clap's exit code.
pub fn usage_error(error: &clap::Error) -> ExitCode {
    if error.use_stderr() {
        if let Some(format) = crate::cli::check_format_in(&std::env::args_os().collect::<Vec<_>>()) {
            let text = error.render().to_string();
            let message = text.trim_start_matches("error: ").trim_end();
            // A closed stdout leaves the message on stderr, which follows.
            let _ = std::io::stdout().lock().write_all(error_output(format, message).as_bytes());
        }
    }
    // When even stderr is closed, there is no one left to tell.
    let _ = error.print();
    ExitCode::from(u8::try_from(error.exit_code()).unwrap_or(2))
}

/// `message`, the error that stopped `check`, as `format`'s document on stdout and on stderr.
fn check_error(format: ReportFormat, message: &str) -> Result<ExitCode> {
    std::io::stdout().lock().write_all(error_output(format, message).as_bytes())?;
    eprintln!("error: {message}");
    Ok(ExitCode::from(2))
}

fn merge(args: &MergeArgs) -> Result<ExitCode> {
    let mut shards = Vec::with_capacity(args.shards.len());
    for dir in &args.shards {
        let metrics = if dir.is_dir() { dir.join(report::Format::Json.file_name()) } else { dir.clone() };
        let run = read_run(&metrics)?;
        shards.push((dir.clone(), run));
    }
    refuse_out_in_a_shard(&args.out, &args.shards)?;
    let merged = merge_runs(&shards, args.allow_missing)?;
    let lock = FolderLock::acquire(&args.out)?;
    crate::output::remove_stale_temporaries(lock.dir());
    crate::output::write_all(&merged, lock.dir())?;
    report::html::write_report(&merged, lock.dir(), &[])?;
    let failed = merged.objects.iter().filter(|r| r.status == Status::Error).count();
    eprintln!(
        "merged {} ({} failed) from {}{}; results in {}",
        plural(merged.objects.len(), "object"),
        failed,
        plural(shards.len(), "shard"),
        if merged.complete { "" } else { ", some missing: marked incomplete" },
        folder(&args.out)
    );
    Ok(ExitCode::SUCCESS)
}

/// An error when `out` is one of the shard folders or inside one (or the folder of a shard given
/// as its metrics.json): the merge would overwrite the rows it reads, or mix its files in a shard.
fn refuse_out_in_a_shard(out: &Path, shards: &[PathBuf]) -> Result<()> {
    let out_resolved = resolved(out);
    for shard in shards {
        let (folder, inside_counts) = if shard.is_dir() {
            (shard.as_path(), true)
        } else {
            (shard.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")), false)
        };
        let folder_resolved = resolved(folder);
        let clash = if inside_counts {
            out_resolved.starts_with(&folder_resolved)
        } else {
            out_resolved == folder_resolved
        };
        if clash {
            anyhow::bail!(
                "--out {} is the shard {} or inside it: the merge would overwrite the files it reads; give another --out",
                out.display(),
                shard.display()
            );
        }
    }
    Ok(())
}

/// `path` absolute, with the part of it that exists resolved (links, `.`, `..`) and the rest
/// appended, so that folders which do not exist yet compare too.
fn resolved(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut existing = absolute.clone();
    let mut rest = Vec::new();
    let base = loop {
        if let Ok(canonical) = existing.canonicalize() {
            break canonical;
        }
        match existing.file_name() {
            Some(name) => {
                rest.push(name.to_os_string());
                existing.pop();
            }
            // A trailing `..` or the root: nothing exists to resolve.
            None => break existing,
        }
    };
    rest.into_iter().rev().fold(base, |mut p, name| {
        p.push(name);
        p
    })
}

fn completions(args: &CompletionsArgs) -> Result<ExitCode> {
    let mut command = Cli::command();
    let mut out = Vec::new();
    clap_complete::generate(args.shell, &mut command, "cutsim", &mut out);
    std::io::stdout().lock().write_all(&out)?;
    Ok(ExitCode::SUCCESS)
}

fn man(args: &ManArgs) -> Result<ExitCode> {
    let command = Cli::command();
    let Some(dir) = &args.out else {
        let mut out = Vec::new();
        clap_mangen::Man::new(command).render(&mut out)?;
        std::io::stdout().lock().write_all(&out)?;
        return Ok(ExitCode::SUCCESS);
    };
    create_out_dir(dir)?;
    clap_mangen::generate_to(command, dir)
        .with_context(|| format!("cannot write man pages to {}", dir.display()))?;
    eprintln!("wrote man pages to {}", dir.display());
    Ok(ExitCode::SUCCESS)
}

fn eval(args: &EvalArgs) -> Result<ExitCode> {
    let config = match args.config() {
        Ok(config) => config,
        Err(message) => {
            eprintln!("error: {message}");
            return Ok(ExitCode::from(2));
        }
    };
    let collected = collect_inputs(&args.inputs())?;
    if let Some(line) = collected.skipped_line() {
        eprintln!("{line}");
    }
    let inputs = collected.inputs;
    if inputs.is_empty() {
        anyhow::bail!(no_inputs_message(&args.inputs()));
    }
    let (inputs, shard) = match args.shard {
        Some(shard) => {
            let (mine, record) = shard.select(inputs);
            (mine, Some(record))
        }
        None => (inputs, None),
    };
    let config_json = serde_json::to_value(&config).context("cannot record the configuration")?;
    let lock = FolderLock::acquire(&args.out)?;
    let resume = if args.resume { Resume::load(lock.dir(), &config_json)? } else { Resume::default() };
    if let Some(note) = &resume.note {
        eprintln!("resume: {note}");
    }
    if !resume.unverified.is_empty() {
        eprintln!(
            "warning: resume: the journal rows of {} do not verify (edited since they were written, or \
             written by an older cutsim); evaluating them again: {}",
            plural(resume.unverified.len(), "object"),
            resume.unverified.join(", ")
        );
    }
    let mut run = RunRecord::new(config_json, Vec::new());
    run.started = Some(now_utc());
    run.shard = shard;
    // This run's scenes first, then the earlier run's for the rows it reuses.
    let mut scene_dirs: Vec<PathBuf> = config.export_dir.iter().cloned().collect();
    for dir in &resume.scenes {
        if !scene_dirs.contains(dir) {
            scene_dirs.push(dir.clone());
        }
    }
    run.scenes = scene_dirs.iter().map(|d| d.display().to_string()).collect();
    let output = RunOutput::create(lock, &run, resume.carried())?;
    let verbosity = args.verbosity;
    let finished = |row: &Row| object_lines(row, verbosity);
    let reuse = |input: &_, identity: Option<&_>| resume.reuse(input, identity);
    let options =
        BatchOptions { jobs: args.jobs(), quiet: verbosity.quiet, reuse: &reuse, finished: &finished };
    let outcome = run_batch(&inputs, &config, run, output, &options)?;
    let record = outcome.record;
    // Once, at the end: the page embeds every exported scene, too much to rewrite per object.
    let dirs: Vec<&Path> = scene_dirs.iter().map(PathBuf::as_path).collect();
    let without_view = report::html::write_report(&record, &args.out, &dirs)?;
    // A run that exported nothing, now or in the run it resumes, asked for no views.
    if !dirs.is_empty() {
        let metrics = args.out.join(report::Format::Json.file_name());
        views_dropped(&without_view, &dirs, &metrics).into_iter().for_each(|line| eprintln!("{line}"));
    }
    let failed: Vec<_> = record.objects.iter().filter(|r| r.status == Status::Error).collect();
    for row in &failed {
        eprintln!("error: {}", row.error);
    }
    let reused = if outcome.reused > 0 { format!(", {} reused", outcome.reused) } else { String::new() };
    let part = args.shard.map(|s| format!(" (shard {s})")).unwrap_or_default();
    eprintln!(
        "evaluated {}{part} ({} failed{reused}); results in {}",
        plural(record.objects.len(), "object"),
        failed.len(),
        folder(&args.out)
    );
    Ok(if failed.is_empty() || args.allow_failures { ExitCode::SUCCESS } else { ExitCode::from(SOME_FAILED) })
}

/// `eval`'s exit code when every object was attempted and some failed (without
/// `--allow-failures`): apart from bad usage (2), so that scripts tell the two apart.
const SOME_FAILED: u8 = 3;

/// The warning for ok objects that `report.html` shows without a 3D view (none of `dirs` has their
/// scene), and how to restore them; `metrics` is the run's metrics.json.
fn views_dropped(objects: &[String], dirs: &[&Path], metrics: &Path) -> Option<String> {
    if objects.is_empty() {
        return None;
    }
    let searched = dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(" or ");
    Some(format!(
        "warning: report.html has no 3D view of {} ({}): no scene in {searched}; evaluate with --export DIR to write \
         the scenes, or run `cutsim report {} --scenes DIR` with a folder that has them",
        plural(objects.len(), "object"),
        objects.join(", "),
        metrics.display()
    ))
}

/// What the terminal shows for one finished object: its key figures with `-v`, its warnings
/// unless `-q`. Errors are listed once at the end of the batch.
fn object_lines(row: &Row, verbosity: Verbosity) -> Vec<String> {
    let mut lines = Vec::new();
    if verbosity.verbose {
        lines.push(key_figures(row));
    }
    if !verbosity.quiet {
        lines.extend(warning_line(row));
    }
    lines
}

/// `warning: teapot: filled 4 holes; …` on one line, cut to [`WARNING_LINE_CHARS`].
fn warning_line(row: &Row) -> Option<String> {
    if row.warnings.is_empty() {
        return None;
    }
    let text = row.warnings.join("; ");
    let shown: String = if text.chars().count() > WARNING_LINE_CHARS {
        let cut: String = text.chars().take(WARNING_LINE_CHARS).collect();
        format!("{cut}… ({}, in full in metrics.csv)", plural(row.warnings.len(), "warning"))
    } else {
        text
    };
    Some(format!("warning: {}: {shown}", row.object))
}

/// Longest first clause a `-v` line shows of an error, characters (the whole text is listed at
/// the end of the batch).
const ERROR_CLAUSE_CHARS: usize = 120;

/// A results folder as the summary line shows it: with a trailing `/`, so `results in results/`
/// reads as a folder.
fn folder(dir: &Path) -> String {
    let shown = dir.display().to_string();
    if shown.ends_with(std::path::MAIN_SEPARATOR) || shown.ends_with('/') {
        shown
    } else {
        format!("{shown}/")
    }
}

/// `bunny: ok, 69451 triangles, RE_V 1.2e-13 %, …`: the figures a person looks at first.
fn key_figures(row: &Row) -> String {
    if row.status == Status::Error {
        let stage = row.error_stage.map(|s| format!(" in {}", s.as_str())).unwrap_or_default();
        return format!("{}: error{stage}: {}", row.object, row.error_summary(ERROR_CLAUSE_CHARS));
    }
    let show = |x: Option<f64>| x.map_or_else(|| "–".to_string(), format_significant);
    let mut parts = vec![
        format!("{}: ok", row.object),
        plural(row.triangles.unwrap_or(0) as usize, "triangle"),
        format!("RE_V {} %", show(row.re_v_pct)),
        format!("plane {} ms", show(row.plane_ms)),
        plural(row.loops.unwrap_or(0) as usize, "loop"),
    ];
    if row.targets.is_some() {
        parts.push(format!("reached {} %", show(row.reached_pct)));
        parts.push(format!("mean distance {} mm", show(row.mean_tool_distance_mm)));
        parts.push(format!("orientation error {}°", show(row.mean_orientation_error_deg)));
        parts.push(plural(row.collisions.unwrap_or(0) as usize, "collision"));
    }
    parts.push(format!("{} ms", show(row.total_ms)));
    parts.join(", ")
}

fn create_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output directory {}", dir.display()))
}
