//! The `cutsim` binary: parse the arguments, run the command, map the outcome to an exit code
//! (0 ok, 1 a check failed, 2 bad usage or an object that could not be evaluated). A closed pipe
//! (`cutsim generate --list | head -1`) ends quietly with 0. A usage error goes through
//! [`cutsim::usage_error`], which also writes it as `check --format`'s document.

#![forbid(unsafe_code)]

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = match cutsim::Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => return cutsim::usage_error(&error),
    };
    match cutsim::run(cli) {
        Ok(code) => code,
        Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::from(2)
        }
    }
}

fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
