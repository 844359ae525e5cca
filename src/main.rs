//! The `rsa` command: train, inspect configs and plugins, render tasks, benchmark, plot.

use std::process::ExitCode;

use clap::Parser;

mod cli;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_env("RSA_LOG"))
        .with_writer(std::io::stderr)
        .without_time()
        .init();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of stdout went away (`rsa tasks | head -1`): nothing left to say.
        Err(cli::CliError::BrokenPipe) => ExitCode::SUCCESS,
        // 130 = 128 + SIGINT, what a shell reports for a job stopped by Ctrl-C.
        Err(e @ cli::CliError::Interrupted { .. }) => {
            eprintln!("{e}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
