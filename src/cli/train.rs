//! `rsa train` and config loading.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use rsa::core::trainer::{Progress, RunDir, Summary};
use rsa::plugins::{DEFAULT_CONFIG, Experiment, ExperimentConfig, MAX_CONFIG_BYTES, PluginError, Registry};

use super::progress_bar::Bar;
use super::{CliError, ConfigArgs, TrainArgs};

/// Reads the config text from a file, stdin (`-` or `/dev/stdin`) or the embedded default.
fn config_text(path: Option<&Path>) -> Result<String, CliError> {
    match path {
        None => Ok(DEFAULT_CONFIG.to_string()),
        Some(p) if p.as_os_str() == "-" || p == Path::new("/dev/stdin") => {
            read_bounded(std::io::stdin().lock(), Path::new("stdin"))
        }
        Some(p) => read_config_file(p),
    }
}

/// Reads a config file with the bound of [`read_bounded`].
pub fn read_config_file(p: &Path) -> Result<String, CliError> {
    read_bounded(std::fs::File::open(p).map_err(|e| CliError::io(p, e))?, p)
}

/// Reads at most [`MAX_CONFIG_BYTES`] of UTF-8 text (`--config /dev/zero` fails at once).
fn read_bounded(r: impl Read, p: &Path) -> Result<String, CliError> {
    let mut bytes = Vec::new();
    r.take(MAX_CONFIG_BYTES as u64 + 1).read_to_end(&mut bytes).map_err(|e| CliError::io(p, e))?;
    if bytes.len() > MAX_CONFIG_BYTES {
        let what = format!("config {}", p.display());
        return Err(PluginError::TooLarge { what, limit: MAX_CONFIG_BYTES }.into());
    }
    String::from_utf8(bytes).map_err(|e| {
        CliError::io(p, std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text: {e}")))
    })
}

/// Loads, overrides, validates and resolves the config of `args`.
pub fn load_config(registry: &Registry, args: &ConfigArgs) -> Result<ExperimentConfig, CliError> {
    let text = config_text(args.config.as_deref())?;
    Ok(ExperimentConfig::load(&text, &overrides(args), registry)?)
}

fn default_out(cfg: &ExperimentConfig) -> PathBuf {
    let base = format!("{}_{}_s{}", cfg.algorithm.kind, cfg.task.kind, cfg.seed);
    let mut p = PathBuf::from("runs").join(&base);
    let mut i = 1;
    while p.exists() {
        i += 1;
        p = PathBuf::from("runs").join(format!("{base}_{i}"));
    }
    p
}

/// The `--set` overrides of `args`, `--seed` included.
fn overrides(args: &ConfigArgs) -> Vec<String> {
    let mut o = args.set.clone();
    if let Some(seed) = args.seed {
        o.push(format!("seed={seed}"));
    }
    o
}

/// Trains, printing a progress bar and a summary, in a rayon pool of the config's `threads`.
/// SIGINT/SIGTERM stop after the current step with a final checkpoint; a second one exits at once.
pub fn train(registry: &Registry, args: &TrainArgs) -> Result<(), CliError> {
    let (cfg, out, resume) = match &args.resume {
        Some(dir) => {
            let p = dir.join("config.toml");
            let text = read_config_file(&p)?;
            let cfg = ExperimentConfig::load(&text, &overrides(&args.config), registry)?;
            (cfg, dir.clone(), true)
        }
        None => {
            let cfg = load_config(registry, &args.config)?;
            let out = args.out.clone().unwrap_or_else(|| default_out(&cfg));
            if RunDir::holds_a_run(&out) {
                if !args.force {
                    return Err(CliError::RunExists { path: out.display().to_string() });
                }
                RunDir::refuse_if_in_use(&out)?;
                std::fs::remove_dir_all(&out).map_err(|e| CliError::io(&out, e))?;
                eprintln!("removed the run in {} (--force)", out.display());
            }
            (cfg, out, false)
        }
    };
    let threads = cfg.threads;
    rsa::plugins::in_run_threads(threads, move || train_in(registry, args, cfg, out, resume))?
}

/// The body of [`train`], inside the run's thread pool.
fn train_in(
    registry: &Registry,
    args: &TrainArgs,
    cfg: ExperimentConfig,
    out: PathBuf,
    resume: bool,
) -> Result<(), CliError> {
    let (mut exp, changes) = if resume {
        Experiment::resume(&cfg, registry, &out)?
    } else {
        (Experiment::build(&cfg, registry, Some(&out), false)?, vec![])
    };
    if let Some(r) = &exp.resumed {
        for (p, why) in &r.skipped {
            eprintln!("skipped checkpoint {}: {why} (renamed to *.ckpt.bad)", p.display());
        }
        eprintln!("resumed from {} (env step {})", r.checkpoint.display(), r.env_step);
        let t = r.truncated;
        if t.metrics_rows + t.event_lines + t.stats_rows > 0 {
            eprintln!(
                "cut back to step {}: {} metrics rows, {} event lines and {} stats rows written after the checkpoint",
                r.env_step, t.metrics_rows, t.event_lines, t.stats_rows
            );
        }
        if !r.env_exact {
            eprintln!(
                "warning: the task's state could not be replayed exactly; the run goes on from its saved observation"
            );
        }
    }
    for c in &changes {
        eprintln!("config {}: {} -> {} (recorded in config.toml and events.jsonl)", c.key, c.from, c.to);
    }
    exp.trainer.set_stop_flag(stop_on_signals());
    let start = exp.trainer.env_step();
    let mut bar: Box<dyn Progress> =
        if args.quiet { Box::new(()) } else { Box::new(Bar::new(cfg.train.steps, start)) };
    let summary = exp.trainer.run(bar.as_mut())?;
    print_summary(&summary)?;
    if summary.interrupted {
        return Err(CliError::Interrupted { step: summary.env_steps, dir: out.display().to_string() });
    }
    // The Fig. 4 layout of this run: success rate and cumulative manual resets.
    let curves = out.join("curves.png");
    // `rsa viz` draws I and psi over a top-down layout: point it out only where it can.
    let mappable = exp.trainer.agent_mut().probe().is_some() && matches!(exp.factory.layout(), Ok(Some(_)));
    match rsa::viz::plot_runs(&[out.as_path()], &curves) {
        Ok(()) if mappable => outln!(
            "curves           {}  (rsa viz {} draws the I and psi maps)",
            curves.display(),
            out.display()
        ),
        Ok(()) => outln!("curves           {}", curves.display()),
        Err(e) => eprintln!("warning: no curves plot: {e}"),
    }
    Ok(())
}

/// A flag set by the first SIGINT/SIGTERM (the trainer then stops after the current step); the
/// second exits at once with code 130.
pub(super) fn stop_on_signals() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let installed = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            eprintln!("\nsecond interrupt: exiting now (the last checkpoint stays usable)");
            std::process::exit(130);
        }
        eprintln!("\ninterrupt: finishing the current step and writing a checkpoint (again to exit at once)");
    });
    if let Err(e) = installed {
        eprintln!(
            "warning: no SIGINT/SIGTERM handler ({e}); an interrupt kills the run without a final checkpoint"
        );
    }
    stop
}

fn print_summary(s: &Summary) -> Result<(), CliError> {
    outln!("algorithm        {}", s.algorithm);
    outln!("task             {}", s.task);
    outln!("env steps        {}", s.env_steps);
    outln!("final success    {:.1}%", 100.0 * s.final_success_rate);
    let causes: Vec<String> = s.resets_by_cause.iter().map(|(c, n)| format!("{c}: {n}")).collect();
    let causes = if causes.is_empty() { String::new() } else { format!(" ({})", causes.join(", ")) };
    outln!("manual resets    {}{causes}", s.manual_resets);
    if s.episode_resets > 0 {
        outln!("episode resets   {} (the episodic protocol's clock; not manual resets)", s.episode_resets);
    }
    outln!(
        "wall time        {:.1} s ({:.0} env steps/s)",
        s.wall_time_s,
        s.env_steps as f64 / s.wall_time_s.max(1e-9)
    );
    if let Some(d) = &s.run_dir {
        outln!("run directory    {d}  (metrics.csv, events.jsonl, config.toml)");
    }
    if let Some(c) = &s.last_checkpoint {
        outln!("last checkpoint  {c}");
    }
    Ok(())
}
