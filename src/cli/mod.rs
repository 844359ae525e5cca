//! The `rsa` command as a library: argument types and dispatch over a [`Registry`] the caller
//! gives. Every error is printed as one message naming the field and the allowed values, with
//! exit code 2.
//!
//! A downstream crate with its own plugins gets the whole command (train, config, plugins, tasks,
//! compare with its Slurm backend, viz, diagnose, plot, bench) from a `main` of a few lines:
//!
//! ```no_run
//! use rsa::plugins::Registry;
//!
//! fn main() -> std::process::ExitCode {
//!     let mut registry = Registry::with_builtins();
//!     // registry.add_explorer::<MyConfig>("mine", "what it does", |cfg, ctx| ...)?;
//!     rsa::cli::main_with(registry)
//! }
//! ```

/// `println!` to stdout that returns [`CliError::BrokenPipe`] from the enclosing function when
/// stdout is closed (`rsa tasks | head -1`) instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*).map_err($crate::cli::CliError::stdout)?
    }};
}

/// `print!` counterpart of [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut o = std::io::stdout().lock();
        write!(o, $($arg)*).and_then(|()| o.flush()).map_err($crate::cli::CliError::stdout)?
    }};
}

mod bench;
mod compare;
mod compare_local_status;
mod compare_slurm;
mod diagnose;
mod error;
mod listing;
mod plot;
mod progress_bar;
mod render;
mod train;
mod viz;

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use rsa::plugins::Registry;

pub use error::CliError;

/// rsa: reset-free reinforcement learning in irreversible environments.
#[derive(Debug, Parser)]
#[command(name = "rsa", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Train an agent (default: the embedded default config).
    Train(TrainArgs),
    /// Print the fully resolved config as TOML (default: the embedded default config).
    Config(ConfigArgs),
    /// List every registered plugin per kind, with a one-line description.
    Plugins,
    /// List the registered tasks with their dimensions.
    Tasks,
    /// Draw a task as PNG: its top-down layout, or front and side views of its 3-D scene.
    Render(render::RenderArgs),
    /// Maps of I and psi per checkpoint of a maze run (paper Fig. 5 and 6), as PNG.
    Viz(viz::VizArgs),
    /// I and psi of every checkpoint against the task's ground truth (AUC, Brier, recall), with a
    /// reliability plot.
    Diagnose(diagnose::DiagnoseArgs),
    /// Success rate and manual resets against env steps for runs (paper Fig. 4), as PNG.
    Plot(plot::PlotArgs),
    /// Benchmarks: env, linear models, learner.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// Run algorithms x seeds in parallel or on Slurm; write summary.csv, summary.md and a Fig.
    /// 4-style PNG.
    Compare(Box<compare::CompareArgs>),
}

/// Where the config comes from, shared by `train` and `config`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Experiment config (TOML); `-` or `/dev/stdin` reads standard input. Default: embedded.
    #[arg(long, short)]
    pub config: Option<PathBuf>,
    /// Override a value: `--set train.steps=1000` (repeatable; bare words are strings; `KEY=null`
    /// removes a key, which then takes its default).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// Run seed (same as `--set seed=N`).
    #[arg(long)]
    pub seed: Option<u64>,
}

/// Arguments of `rsa train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Where the config comes from.
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Run directory (default: runs/<algorithm>_<task>_s<seed>, numbered if it exists).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Resume the run in this directory from its newest checkpoint that verifies (uses its
    /// config.toml; `--set` may change only the loop's schedule: train.steps, train.eval_every,
    /// train.checkpoint_every, train.keep_checkpoints, threads).
    #[arg(long, value_name = "RUN_DIR", conflicts_with_all = ["config", "out", "force"])]
    pub resume: Option<PathBuf>,
    /// Delete the run directory given with `--out` first if it holds a run.
    #[arg(long)]
    pub force: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// The whole `rsa` command over `registry`, for a binary's `main`: parses the process's
/// arguments (`--help` and usage errors print and exit as clap does), sends log lines filtered by
/// `RSA_LOG` to stderr (unless the program installed a tracing subscriber already), runs the
/// command and maps its result to the exit code: 0 on success (and when stdout's reader went
/// away), 130 when interrupted, 2 on any other error, printed as `error: ...`.
///
/// Every subcommand resolves plugin names in `registry` only; `rsa compare --backend slurm`
/// runs this same binary on the compute nodes (unless `--rsa-bin` or `[compare.slurm] rsa` names
/// another), so its plugins resolve there too.
pub fn main_with(registry: Registry) -> ExitCode {
    let cli = Cli::parse();
    // A subscriber the program set up itself stays; this is only the default.
    let _ = tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_env("RSA_LOG"))
        .with_writer(std::io::stderr)
        .without_time()
        .try_init();
    let result = run(cli, &registry);
    if let Err(e) = &result {
        e.report();
    }
    exit_code(&result)
}

/// Runs one command line over `registry`: `args` as a process gets them, the program name
/// first (`["rsa", "train", "--config", "x.toml"]`). Usage errors, `--help` and `--version`
/// come back as [`CliError::Usage`] with clap's text; nothing is printed to stderr and no
/// logging is set up (for tests and programs that embed the command).
pub fn run_with<I, T>(args: I, registry: &Registry) -> Result<(), CliError>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = Cli::try_parse_from(args).map_err(|e| CliError::Usage(e.render().to_string()))?;
    run(cli, registry)
}

/// The exit code of a command's result (see [`main_with`]).
pub fn exit_code(result: &Result<(), CliError>) -> ExitCode {
    match result {
        Ok(()) | Err(CliError::BrokenPipe) => ExitCode::SUCCESS,
        // 130 = 128 + SIGINT, what a shell reports for a job stopped by Ctrl-C.
        Err(CliError::Interrupted { .. } | CliError::CompareInterrupted { .. }) => ExitCode::from(130),
        Err(_) => ExitCode::from(2),
    }
}

/// Runs a parsed command line over `registry`.
pub fn run(cli: Cli, registry: &Registry) -> Result<(), CliError> {
    match cli.command {
        Command::Train(a) => train::train(registry, &a),
        Command::Config(a) => {
            let cfg = train::load_config(registry, &a)?;
            out!("{}", cfg.to_toml()?);
            Ok(())
        }
        Command::Plugins => listing::plugins(registry),
        Command::Tasks => listing::tasks(registry),
        Command::Render(a) => render::render(registry, &a),
        Command::Bench(c) => bench::bench(registry, &c),
        Command::Viz(a) => viz::viz(registry, &a),
        Command::Diagnose(a) => diagnose::diagnose(registry, &a),
        Command::Plot(a) => plot::plot(&a),
        Command::Compare(a) => compare::compare(registry, &a),
    }
}
