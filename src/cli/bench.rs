//! `rsa bench`: env, linear-model and learner throughput, as text or JSON.

use clap::{Args, Subcommand};
use rsa::envs::{BenchOptions, POINT_IMAZE, POINT_IMAZE_TRAP, PointMazeConfig, bench_env};
use rsa::plugins::{PluginKind, PluginSection, Registry};

use super::CliError;

/// What to benchmark.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Env steps/s with random actions, beside the bare Bullet world step rate.
    Env(EnvArgs),
    /// IRLS fit, LSTD solve and candidate scoring of the linear models.
    Linear(LinearArgs),
    /// SAC updates/s with the machine's peak matmul rate measured in the same run.
    Learner(LearnerArgs),
}

/// Arguments of `rsa bench env`.
#[derive(Debug, Args)]
pub struct EnvArgs {
    /// Task (`point-imaze`, `point-imaze-trap`).
    #[arg(long)]
    pub task: String,
    /// Env steps per timed run.
    #[arg(long, default_value_t = 200_000)]
    pub steps: u64,
    /// Physics steps per env step (default: the task's).
    #[arg(long)]
    pub frame_skip: Option<u32>,
    /// Timed runs (medians are reported).
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rsa bench linear`.
#[derive(Debug, Args)]
pub struct LinearArgs {
    /// Smaller problems, fewer repetitions.
    #[arg(long)]
    pub quick: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rsa bench learner`.
#[derive(Debug, Args)]
pub struct LearnerArgs {
    /// Algorithm (only `sac`).
    #[arg(long, default_value = "sac")]
    pub algo: String,
    /// Hidden layer widths, comma-separated.
    #[arg(long, default_value = "256,256", value_delimiter = ',')]
    pub hidden: Vec<usize>,
    /// Minibatch size.
    #[arg(long, default_value_t = 256)]
    pub batch: usize,
    /// Threads of the model's pool.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Timed updates.
    #[arg(long, default_value_t = 300)]
    pub updates: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn print<T: serde::Serialize + std::fmt::Debug>(report: &T, json: bool) -> Result<(), CliError> {
    if json {
        println!("{}", serde_json::to_string_pretty(report).map_err(|e| CliError::Render(e.to_string()))?);
    } else {
        println!("{report:#?}");
    }
    Ok(())
}

/// Runs one benchmark.
pub fn bench(registry: &Registry, cmd: &BenchCommand) -> Result<(), CliError> {
    match cmd {
        BenchCommand::Env(a) => {
            if a.task != POINT_IMAZE && a.task != POINT_IMAZE_TRAP {
                return Err(rsa::plugins::PluginError::invalid(
                    "--task",
                    format!("\"{}\"", a.task),
                    format!("{POINT_IMAZE}, {POINT_IMAZE_TRAP}"),
                )
                .into());
            }
            let resolved = registry.resolve(PluginKind::Task, "task", &PluginSection::named(&a.task))?;
            let cfg: PointMazeConfig = resolved
                .try_into()
                .map_err(|e: toml::de::Error| rsa::plugins::PluginError::Parse(e.message().to_string()))?;
            let opts = BenchOptions { steps: a.steps, frame_skip: a.frame_skip, repeats: a.repeats, seed: 0 };
            let r =
                bench_env(&a.task, &cfg, &opts).map_err(|e| rsa::plugins::PluginError::build(&a.task, e))?;
            if a.json {
                print(&r, true)
            } else {
                println!("{r}");
                Ok(())
            }
        }
        BenchCommand::Linear(a) => print(&rsa::models::linear::bench::run(a.quick), a.json),
        BenchCommand::Learner(a) => {
            if a.algo != "sac" {
                return Err(
                    rsa::plugins::PluginError::invalid("--algo", format!("\"{}\"", a.algo), "sac").into()
                );
            }
            let cfg = rsa::models::neural::bench::LearnerBenchConfig {
                hidden: a.hidden.clone(),
                batch: a.batch,
                threads: a.threads,
                updates: a.updates,
                ..Default::default()
            };
            let r = rsa::models::neural::bench::bench_sac(cfg)
                .map_err(|e| rsa::plugins::PluginError::build("sac", e))?;
            print(&r, a.json)
        }
    }
}
