//! `rsa compare`: runs algorithms x seeds in parallel and writes `summary.csv`, `summary.md` and
//! `summary.png` (Fig. 4 style) beside the run directories.

use std::path::{Path, PathBuf};

use clap::Args;
use rsa::core::trainer::RunDir;
use rsa::plugins::Registry;
use rsa::plugins::compare::{CompareConfig, RunOutcome, aggregate_dir, run_plan};

use super::CliError;

/// Arguments of `rsa compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Compare config: a base experiment plus `[compare] algorithms = [...], seeds = [...]`.
    #[arg(long, short, required_unless_present = "aggregate")]
    pub config: Option<PathBuf>,
    /// Output directory (default: runs/compare_<task>); runs go to <out>/<algorithm>/seed_<n>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a value of the base experiment or of `[compare]`: `--set train.steps=1000`,
    /// `--set compare.seeds=[0,1]` (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// Parallel runs (default: `compare.jobs`, else the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Only re-aggregate an existing compare directory (no training).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "out"])]
    pub aggregate: Option<PathBuf>,
    /// Title of the figure (default: the task name).
    #[arg(long)]
    pub title: Option<String>,
    /// Delete run directories of an earlier compare in `--out` first (they are refused otherwise).
    #[arg(long)]
    pub force: bool,
}

/// Runs `rsa compare`.
pub fn compare(registry: &Registry, args: &CompareArgs) -> Result<(), CliError> {
    if let Some(dir) = &args.aggregate {
        // The compare file the runs came from (written by every `rsa compare`) gives the
        // algorithms' order and the task for the title; without one, the directories found.
        let saved = dir.join("compare.toml");
        let cfg = match std::fs::read_to_string(&saved) {
            Ok(text) => Some(CompareConfig::parse(&text, &[])?),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(CliError::io(&saved, e)),
        };
        let algorithms = cfg.as_ref().map(|c| c.compare.algorithms.clone()).unwrap_or_default();
        let task = cfg.as_ref().and_then(task_of);
        let title = args.title.clone().or(task).unwrap_or_else(|| dir.display().to_string());
        return write_aggregate(dir, &algorithms, &title);
    }
    let Some(path) = &args.config else { return Ok(()) };
    let text = super::train::read_config_file(path)?;
    let mut set = args.set.clone();
    if let Some(j) = args.jobs {
        set.push(format!("compare.jobs={j}"));
    }
    let cfg = CompareConfig::parse(&text, &set)?;
    let task = task_of(&cfg).unwrap_or_else(|| "task".into());
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(format!("compare_{task}")));
    let plan = cfg.plan(registry, &out)?;
    // Never mix a new run into an old one's directory (checkpoints and logs of both).
    let used: Vec<&PathBuf> = plan.runs.iter().map(|r| &r.dir).filter(|d| RunDir::holds_a_run(d)).collect();
    if let Some(first) = used.first() {
        if !args.force {
            return Err(CliError::Failed(format!(
                "{} of the {} run directories under {} already hold runs (e.g. {}); pass --force to \
                 delete them first, or pick another --out",
                used.len(),
                plan.runs.len(),
                out.display(),
                first.display()
            )));
        }
        for d in &used {
            std::fs::remove_dir_all(d).map_err(|e| CliError::io(d, e))?;
        }
        eprintln!("removed {} earlier run directories under {} (--force)", used.len(), out.display());
    }
    std::fs::create_dir_all(&out).map_err(|e| CliError::io(&out, e))?;
    let p = out.join("compare.toml");
    std::fs::write(&p, &text).map_err(|e| CliError::io(&p, e))?;
    eprintln!(
        "rsa compare: {} runs ({} algorithms x {} seeds), {} in parallel, into {}",
        plan.runs.len(),
        plan.algorithms.len(),
        cfg.compare.seeds.len(),
        plan.jobs,
        out.display()
    );
    let report = |o: &RunOutcome, n: usize, total: usize| match &o.result {
        Ok(s) => eprintln!(
            "[{n}/{total}] {} seed {}: success {:.1}%, manual resets {}, {:.0} s",
            o.algorithm,
            o.seed,
            100.0 * s.final_success_rate,
            s.manual_resets,
            s.wall_time_s
        ),
        Err(e) => eprintln!("[{n}/{total}] {} seed {}: FAILED: {e}", o.algorithm, o.seed),
    };
    let outcomes = run_plan(&plan, registry, &report);
    let title = args.title.clone().unwrap_or(task);
    write_aggregate(&out, &plan.algorithms, &title)?;
    let failed: Vec<String> = outcomes
        .iter()
        .filter_map(|o| o.result.as_ref().err().map(|e| format!("{} seed {}: {e}", o.algorithm, o.seed)))
        .collect();
    if failed.is_empty() {
        Ok(())
    } else {
        Err(CliError::Failed(format!(
            "{} of {} runs failed:\n  {}",
            failed.len(),
            outcomes.len(),
            failed.join("\n  ")
        )))
    }
}

/// The `[task] kind` of a compare file's base experiment.
fn task_of(cfg: &CompareConfig) -> Option<String> {
    cfg.base.get("task").and_then(|t| t.get("kind")).and_then(|k| k.as_str()).map(str::to_string)
}

fn write_aggregate(out: &Path, algorithms: &[String], title: &str) -> Result<(), CliError> {
    let summary = aggregate_dir(out, algorithms)?;
    summary.write(out)?;
    let png = out.join("summary.png");
    match rsa::plot::compare_figure(&summary, title, &png) {
        Ok(()) => eprintln!("wrote {}", png.display()),
        Err(e) => eprintln!("warning: no figure: {e}"),
    }
    out!("{}", summary.to_markdown());
    eprintln!("wrote {} and {}", out.join("summary.csv").display(), out.join("summary.md").display());
    Ok(())
}
