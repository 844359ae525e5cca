//! `rsa compare`: runs algorithms x seeds in parallel (or hands them to Slurm, see
//! `compare_slurm`) and writes `summary.csv`, `summary.md` and `summary.png` (Fig. 4 style)
//! beside the run directories.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use rsa::core::trainer::RunDir;
use rsa::plugins::Registry;
use rsa::plugins::compare::slurm::{MANIFEST_FILE, SLURM_DIR, SlurmConfig, SweepManifest};
use rsa::plugins::compare::{
    CompareConfig, ComparePlan, RunOutcome, aggregate_dir, resume_plan, run_plan_until,
};

use super::{CliError, compare_local_status, compare_slurm};

/// Where the runs of `rsa compare` execute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// Worker threads on this machine (`--jobs` at a time).
    Local,
    /// A Slurm job array, one task per cell, and an aggregation job after it (docs/cluster.md).
    Slurm,
}

/// Arguments of `rsa compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Compare config: a base experiment plus `[compare] algorithms = [...], seeds = [...]`.
    #[arg(long, short, required_unless_present_any = ["aggregate", "status", "resubmit"])]
    pub config: Option<PathBuf>,
    /// Output directory (default: runs/compare_<task>); runs go to <out>/<algorithm>/seed_<n>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a value of the base experiment or of `[compare]`: `--set train.steps=1000`,
    /// `--set compare.seeds=[0,1]` (repeatable; `KEY=null` removes a key).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// Parallel runs (default: `compare.jobs`, else the number of cores); with `--backend slurm`
    /// the array's throttle (`compare.slurm.max_parallel`).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Only re-aggregate an existing compare directory (no training).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "out", "status", "resubmit"])]
    pub aggregate: Option<PathBuf>,
    /// Title of the figure (default: the task name).
    #[arg(long)]
    pub title: Option<String>,
    /// Delete run directories of an earlier compare in `--out` first (they are refused otherwise).
    #[arg(long)]
    pub force: bool,
    /// Go on with an earlier local compare in `--out` (same config and `--set`s; more
    /// `train.steps` is allowed): finished cells are kept, the others continue from their newest
    /// checkpoint, or start over if they have none.
    #[arg(long, conflicts_with_all = ["force", "aggregate", "status", "resubmit"])]
    pub resume: bool,
    /// Where the runs execute: here, or as a Slurm job array.
    #[arg(long, value_enum, default_value_t = Backend::Local)]
    pub backend: Backend,
    /// Print the batch scripts (`--backend slurm`, `--resubmit`) and submit nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Print the state of each cell of a sweep: of a Slurm sweep queued, running, done, failed or
    /// missing; of a local one done, running, stopped or not started.
    #[arg(long, value_name = "SWEEP_DIR", conflicts_with_all = ["config", "out", "set", "jobs", "title", "force", "resubmit", "dry_run"])]
    pub status: Option<PathBuf>,
    /// Submit the cells of a Slurm sweep that are not done (resumed from their checkpoint if
    /// they have one) and a new aggregation job.
    #[arg(long, value_name = "SWEEP_DIR", conflicts_with_all = ["config", "out", "set", "title", "force"])]
    pub resubmit: Option<PathBuf>,
    #[command(flatten)]
    pub slurm: SlurmArgs,
}

/// Scheduler settings of `--backend slurm` and `--resubmit`; each replaces its
/// `[compare.slurm]` value.
#[derive(Debug, Args)]
#[command(next_help_heading = "Slurm backend")]
pub struct SlurmArgs {
    /// Partition (`compare.slurm.partition`).
    #[arg(long)]
    pub partition: Option<String>,
    /// Account charged (`compare.slurm.account`).
    #[arg(long)]
    pub account: Option<String>,
    /// Time limit of one cell, e.g. `4:00:00` or `1-00:00:00` (`compare.slurm.time`).
    #[arg(long)]
    pub time: Option<String>,
    /// Cpus per cell; 0 = the runs' `threads` (`compare.slurm.cpus_per_task`).
    #[arg(long)]
    pub cpus_per_task: Option<usize>,
    /// Memory per cell, e.g. `4G` (`compare.slurm.mem`).
    #[arg(long)]
    pub mem: Option<String>,
    /// One more `#SBATCH` option for the jobs, e.g. `--sbatch=--qos=short` (repeatable; added to
    /// `compare.slurm.extra_sbatch`).
    #[arg(long = "sbatch", value_name = "OPTION", allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
    /// The `rsa` binary the batch scripts run (default: `compare.slurm.rsa`, else this one, a
    /// downstream binary with its own plugins included; for `--resubmit`, else the binary of the
    /// sweep's last submission).
    #[arg(long, value_name = "PATH")]
    pub rsa_bin: Option<PathBuf>,
}

impl SlurmArgs {
    /// The flags given, by name (to refuse them where they mean nothing).
    fn given(&self) -> Vec<&'static str> {
        let mut v = vec![];
        let mut flag = |set: bool, name| {
            if set {
                v.push(name);
            }
        };
        flag(self.partition.is_some(), "--partition");
        flag(self.account.is_some(), "--account");
        flag(self.time.is_some(), "--time");
        flag(self.cpus_per_task.is_some(), "--cpus-per-task");
        flag(self.mem.is_some(), "--mem");
        flag(!self.sbatch.is_empty(), "--sbatch");
        flag(self.rsa_bin.is_some(), "--rsa-bin");
        v
    }

    /// `cfg` with the flags given applied, validated.
    pub fn apply(&self, mut cfg: SlurmConfig, jobs: Option<usize>) -> Result<SlurmConfig, CliError> {
        if let Some(p) = &self.partition {
            cfg.partition = Some(p.clone());
        }
        if let Some(a) = &self.account {
            cfg.account = Some(a.clone());
        }
        if let Some(t) = &self.time {
            cfg.time = Some(t.clone());
        }
        if let Some(c) = self.cpus_per_task {
            cfg.cpus_per_task = c;
        }
        if let Some(m) = &self.mem {
            cfg.mem = Some(m.clone());
        }
        if let Some(j) = jobs {
            cfg.max_parallel = j;
        }
        for o in &self.sbatch {
            // A --resubmit repeating the first submission's --sbatch adds nothing twice.
            if !cfg.extra_sbatch.contains(o) {
                cfg.extra_sbatch.push(o.clone());
            }
        }
        cfg.validate()?;
        Ok(cfg)
    }

    /// The `rsa` binary for the batch scripts: `--rsa-bin`, else `configured`, else this
    /// process's own executable (so a downstream crate's binary, whose registry holds its own
    /// plugins, runs its cells); it must be a file.
    pub fn rsa_binary(&self, configured: Option<&Path>) -> Result<PathBuf, CliError> {
        let p = match (&self.rsa_bin, configured) {
            (Some(p), _) => p.clone(),
            (None, Some(p)) => p.to_path_buf(),
            (None, None) => std::env::current_exe().map_err(|e| CliError::io("the running rsa binary", e))?,
        };
        let p = std::path::absolute(&p).map_err(|e| CliError::io(&p, e))?;
        if !p.is_file() {
            return Err(rsa::plugins::PluginError::invalid(
                "--rsa-bin",
                p.display(),
                "the path of an rsa binary the compute nodes can run (a file)",
            )
            .into());
        }
        Ok(p)
    }
}

/// Runs `rsa compare`.
pub fn compare(registry: &Registry, args: &CompareArgs) -> Result<(), CliError> {
    if let Some(dir) = &args.aggregate {
        return aggregate_only(dir, args.title.as_deref());
    }
    if let Some(dir) = &args.status {
        return if dir.join(MANIFEST_FILE).is_file() {
            compare_slurm::status(dir)
        } else {
            compare_local_status::status(registry, dir)
        };
    }
    if let Some(dir) = &args.resubmit {
        return compare_slurm::resubmit(dir, args);
    }
    let given = args.slurm.given();
    if args.backend == Backend::Local
        && let Some(flag) = given.first().copied().or(args.dry_run.then_some("--dry-run"))
    {
        return Err(CliError::Failed(format!(
            "{flag} is a setting of the Slurm backend; add --backend slurm (or use it with --resubmit)"
        )));
    }
    let Some(path) = &args.config else { return Ok(()) };
    let text = super::train::read_config_file(path)?;
    let mut set = args.set.clone();
    if let (Some(j), Backend::Local) = (args.jobs, args.backend) {
        set.push(format!("compare.jobs={j}"));
    }
    let mut cfg = CompareConfig::parse(&text, &set)?;
    let task = task_of(&cfg).unwrap_or_else(|| "task".into());
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(format!("compare_{task}")));
    let plan = cfg.plan(registry, &out)?;
    if args.backend == Backend::Slurm {
        if args.resume {
            return Err(CliError::Failed(
                "--resume goes on with a local compare; a Slurm sweep goes on with --resubmit DIR".into(),
            ));
        }
        cfg.compare.slurm = args.slurm.apply(cfg.compare.slurm.clone(), args.jobs)?;
        let resolved = resolved_compare_file(&cfg, path, &args.set)?;
        return compare_slurm::submit(registry, args, &cfg, &plan, &resolved, &out, &task);
    }
    let plan = if args.resume {
        if out.join(MANIFEST_FILE).is_file() {
            return Err(CliError::Failed(format!(
                "{} holds a Slurm sweep ({MANIFEST_FILE}); it goes on with --resubmit {}",
                out.display(),
                out.display()
            )));
        }
        let (left, r) = resume_plan(plan, registry)?;
        eprintln!(
            "rsa compare --resume: {} cells done, {} go on from a checkpoint, {} start over (no checkpoint), {} new",
            r.done, r.resumed, r.restarted, r.fresh
        );
        left
    } else {
        clear_earlier(&plan, &out, args.force)?;
        plan
    };
    std::fs::create_dir_all(&out).map_err(|e| CliError::io(&out, e))?;
    let p = out.join("compare.toml");
    std::fs::write(&p, resolved_compare_file(&cfg, path, &args.set)?).map_err(|e| CliError::io(&p, e))?;
    eprintln!(
        "rsa compare: {} runs ({} algorithms x {} seeds), {} in parallel, into {}",
        plan.runs.len(),
        plan.algorithms.len(),
        cfg.compare.seeds.len(),
        plan.jobs,
        out.display()
    );
    let report = |o: &RunOutcome, n: usize, total: usize| match &o.result {
        Ok(s) if s.interrupted => eprintln!(
            "[{n}/{total}] {} seed {}: interrupted at env step {} (checkpoint written)",
            o.algorithm, o.seed, s.env_steps
        ),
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
    let stop = super::train::stop_on_signals();
    let outcomes = run_plan_until(&plan, registry, Some(std::sync::Arc::clone(&stop)), &report);
    if stop.load(std::sync::atomic::Ordering::SeqCst) {
        let finished = outcomes.iter().filter(|o| o.result.as_ref().is_ok_and(|s| !s.interrupted)).count();
        return Err(CliError::CompareInterrupted {
            unfinished: plan.runs.len() - finished,
            total: plan.runs.len(),
            out: out.display().to_string(),
        });
    }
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

/// The first words of a resolved `DIR/compare.toml` (see [`resolved_compare_file`]).
pub(super) const RESOLVED_HEADER: &str = "# Resolved by rsa compare from";

/// What a sweep saves as `DIR/compare.toml`: the compare file with the `--set`s applied
/// (so that `--aggregate` and a reader see the algorithms and seeds that ran), under a header
/// naming the file and the overrides it came from.
fn resolved_compare_file(cfg: &CompareConfig, path: &Path, sets: &[String]) -> Result<String, CliError> {
    let mut head = format!("{RESOLVED_HEADER} {}", path.display());
    for s in sets {
        head.push_str(&format!("\n#   --set '{s}'"));
    }
    Ok(format!("{head}\n{}", cfg.to_toml()?))
}

/// `--aggregate DIR`: the algorithms' order from the sweep manifest (a Slurm sweep) or the
/// compare file the runs came from (written by every `rsa compare`), the task for the title;
/// without either, the directories found.
fn aggregate_only(dir: &Path, title: Option<&str>) -> Result<(), CliError> {
    let saved = dir.join("compare.toml");
    let cfg = match std::fs::read_to_string(&saved) {
        Ok(text) => Some(CompareConfig::parse(&text, &[])?),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(CliError::io(&saved, e)),
    };
    let sweep = if dir.join(MANIFEST_FILE).is_file() { Some(SweepManifest::load(dir)?) } else { None };
    let algorithms = match (&sweep, &cfg) {
        (Some(m), _) => m.algorithms.clone(),
        (None, Some(c)) => c.compare.algorithms.clone(),
        (None, None) => vec![],
    };
    let title = title
        .map(str::to_string)
        .or_else(|| sweep.and_then(|m| m.title))
        .or_else(|| cfg.as_ref().and_then(task_of))
        .unwrap_or_else(|| dir.display().to_string());
    write_aggregate(dir, &algorithms, &title)
}

/// Never mixes a new sweep into an old one's directory (checkpoints and logs of both): run
/// directories holding runs, or a Slurm sweep's `sweep.json`, are refused, or with `force`
/// deleted first (a Slurm sweep only once none of its cells is queued or running).
pub(super) fn clear_earlier(plan: &ComparePlan, out: &Path, force: bool) -> Result<(), CliError> {
    let used: Vec<&PathBuf> = plan.runs.iter().map(|r| &r.dir).filter(|d| RunDir::holds_a_run(d)).collect();
    let sweep = out.join(MANIFEST_FILE).is_file();
    if used.is_empty() && !sweep {
        return Ok(());
    }
    if !force {
        let what = match used.first() {
            Some(first) => format!(
                "{} of the {} run directories under {} already hold runs (e.g. {})",
                used.len(),
                plan.runs.len(),
                out.display(),
                first.display()
            ),
            None => format!("{} holds a Slurm sweep ({MANIFEST_FILE})", out.display()),
        };
        return Err(CliError::Failed(format!(
            "{what}; pass --force to delete them first, or pick another --out"
        )));
    }
    if sweep {
        compare_slurm::refuse_active(out)?;
        for name in [MANIFEST_FILE, "summary.csv", "summary.md", "summary.png"] {
            let p = out.join(name);
            if p.exists() {
                std::fs::remove_file(&p).map_err(|e| CliError::io(&p, e))?;
            }
        }
        let slurm = out.join(SLURM_DIR);
        if slurm.exists() {
            std::fs::remove_dir_all(&slurm).map_err(|e| CliError::io(&slurm, e))?;
        }
        eprintln!(
            "removed the earlier Slurm sweep's {MANIFEST_FILE} and {SLURM_DIR}/ in {} (--force)",
            out.display()
        );
    }
    // Every directory is checked before any is deleted: a refusal leaves the sweep whole.
    for d in &used {
        RunDir::refuse_if_in_use(d)?;
    }
    for d in &used {
        std::fs::remove_dir_all(d).map_err(|e| CliError::io(d, e))?;
    }
    if !used.is_empty() {
        eprintln!("removed {} earlier run directories under {} (--force)", used.len(), out.display());
    }
    Ok(())
}

/// The `[task] kind` of a compare file's base experiment.
pub(super) fn task_of(cfg: &CompareConfig) -> Option<String> {
    cfg.base.get("task").and_then(|t| t.get("kind")).and_then(|k| k.as_str()).map(str::to_string)
}

pub(super) fn write_aggregate(out: &Path, algorithms: &[String], title: &str) -> Result<(), CliError> {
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
