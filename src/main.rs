//! The `cutsim` binary: parse the arguments, run the command, map the outcome to an exit code
//! (0 ok, 1 a check failed, 2 bad usage or an object that could not be evaluated).

use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;

use cutsim::cli::{Cli, Command, EvalArgs};
use cutsim::eval::{collect_inputs, run_batch, BatchOptions, Status};
use cutsim::report;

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
    }
}

fn eval(args: &EvalArgs) -> Result<ExitCode> {
    let config = args.config();
    let inputs = collect_inputs(&args.inputs())?;
    if inputs.is_empty() {
        anyhow::bail!("no .obj files in {}; give files or directories of OBJ meshes", list_paths(&args.inputs()));
    }
    let out_dir = args.out.clone();
    std::fs::create_dir_all(&out_dir)
        .map_err(|e| anyhow::anyhow!("cannot create the output directory {}: {e}", out_dir.display()))?;
    let save = |record: &cutsim::eval::RunRecord| report::write_all(record, &out_dir);
    let record = run_batch(&inputs, &config, &BatchOptions { jobs: args.jobs(), quiet: args.quiet, save: &save })?;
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
