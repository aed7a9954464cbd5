//! The `cutsim` binary: parse the arguments, run the command, map the outcome to an exit code
//! (0 ok, 1 a check failed, 2 bad usage or an object that could not be evaluated).

use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;

use cutsim::cli::{CheckArgs, Cli, Command, CutArgs, EvalArgs, GenerateArgs, ReportArgs};
use cutsim::eval::{collect_inputs, evaluate_object, run_batch, BatchOptions};
use cutsim::record::Status;
use cutsim::{generate, report};

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Eval(args) => eval(&args),
        Command::Cut(args) => cut(&args),
        Command::Generate(args) => generate(&args),
        Command::Report(args) => report_command(&args),
        Command::Check(args) => check(&args),
    }
}

fn cut(args: &CutArgs) -> Result<ExitCode> {
    let config = args.config();
    let object = args.mesh.file_stem().map_or_else(|| "object".into(), |s| s.to_string_lossy().into_owned());
    let row = evaluate_object(&args.mesh, &object, &config);
    if row.status == Status::Error {
        eprintln!("error: {}", row.error);
        return Ok(ExitCode::from(2));
    }
    println!(
        "{object}: RE_V {:e} %, {} loops ({} holes), cap area {}; halves and loops in {}",
        row.re_v_pct.unwrap_or(f64::NAN),
        row.loops.unwrap_or(0),
        row.holes.unwrap_or(0),
        row.cap_area.unwrap_or(f64::NAN),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn generate(args: &GenerateArgs) -> Result<ExitCode> {
    if args.list {
        for family in generate::FAMILIES {
            println!("{family}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let resolution = args.resolution.unwrap_or_else(generate::default_resolution);
    let objects = generate::generate_all(&args.families, args.seed, resolution)?;
    let written = generate::write_set(&args.dir, &objects, args.seed, resolution)?;
    let triangles: usize = objects.iter().map(|g| g.mesh.triangles.len()).sum();
    eprintln!("wrote {} objects ({triangles} triangles) to {}", written.len(), args.dir.display());
    Ok(ExitCode::SUCCESS)
}

fn report_command(args: &ReportArgs) -> Result<ExitCode> {
    let record = cutsim::record::read_run(&args.metrics)?;
    let dir = args.out.clone().unwrap_or_else(|| {
        args.metrics.parent().map_or_else(|| std::path::PathBuf::from("."), std::path::Path::to_path_buf)
    });
    for format in [report::Format::Markdown, report::Format::Svg] {
        let bytes = format.exporter().serialize(&record)?;
        report::write_replacing(&dir.join(format.file_name()), &bytes)?;
    }
    eprintln!("wrote report.md and plane_time.svg to {}", dir.display());
    Ok(ExitCode::SUCCESS)
}

fn check(args: &CheckArgs) -> Result<ExitCode> {
    let outcome = cutsim::check::check_files(
        &args.metrics,
        &args.thresholds,
        args.baseline.as_deref(),
        &args.options(),
    )?;
    println!("{outcome}");
    Ok(if outcome.passed() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn eval(args: &EvalArgs) -> Result<ExitCode> {
    let config = match args.config() {
        Ok(config) => config,
        Err(message) => {
            eprintln!("error: {message}");
            return Ok(ExitCode::from(2));
        }
    };
    let inputs = collect_inputs(&args.inputs())?;
    if inputs.is_empty() {
        anyhow::bail!(
            "no .obj files in {}; give files or directories of OBJ meshes",
            list_paths(&args.inputs())
        );
    }
    let out_dir = args.out.clone();
    std::fs::create_dir_all(&out_dir)
        .map_err(|e| anyhow::anyhow!("cannot create the output directory {}: {e}", out_dir.display()))?;
    let save = |record: &cutsim::record::RunRecord| report::write_all(record, &out_dir);
    let record =
        run_batch(&inputs, &config, &BatchOptions { jobs: args.jobs(), quiet: args.quiet, save: &save })?;
    let failed: Vec<_> = record.objects.iter().filter(|r| r.status == Status::Error).collect();
    for row in &failed {
        eprintln!("error: {}", row.error);
    }
    eprintln!(
        "evaluated {} objects ({} failed); results in {}",
        record.objects.len(),
        failed.len(),
        out_dir.display()
    );
    Ok(if failed.is_empty() { ExitCode::SUCCESS } else { ExitCode::from(2) })
}

fn list_paths(paths: &[std::path::PathBuf]) -> String {
    paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
}
