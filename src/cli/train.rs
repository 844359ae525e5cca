//! `rsa train` and config loading.

use std::io::Read;
use std::path::{Path, PathBuf};

use rsa::core::trainer::{Progress, Summary};
use rsa::plugins::{DEFAULT_CONFIG, Experiment, ExperimentConfig, Registry};

use super::progress_bar::Bar;
use super::{CliError, ConfigArgs, TrainArgs};

/// Reads the config text from a file, stdin (`-` or `/dev/stdin`) or the embedded default.
fn config_text(path: Option<&Path>) -> Result<String, CliError> {
    match path {
        None => Ok(DEFAULT_CONFIG.to_string()),
        Some(p) if p.as_os_str() == "-" || p == Path::new("/dev/stdin") => {
            let mut s = String::new();
            std::io::stdin().read_to_string(&mut s).map_err(|e| CliError::io("stdin", e))?;
            Ok(s)
        }
        Some(p) => std::fs::read_to_string(p).map_err(|e| CliError::io(p, e)),
    }
}

/// Loads, overrides, validates and resolves the config of `args`.
pub fn load_config(registry: &Registry, args: &ConfigArgs) -> Result<ExperimentConfig, CliError> {
    let text = config_text(args.config.as_deref())?;
    let mut overrides = args.set.clone();
    if let Some(seed) = args.seed {
        overrides.push(format!("seed={seed}"));
    }
    Ok(ExperimentConfig::load(&text, &overrides, registry)?)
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

/// Trains, printing a progress bar and a summary.
pub fn train(registry: &Registry, args: &TrainArgs) -> Result<(), CliError> {
    let (cfg, out, resume) = match &args.resume {
        Some(dir) => {
            let p = dir.join("config.toml");
            let text = std::fs::read_to_string(&p).map_err(|e| CliError::io(&p, e))?;
            (ExperimentConfig::load(&text, &args.config.set, registry)?, dir.clone(), true)
        }
        None => {
            let cfg = load_config(registry, &args.config)?;
            let out = args.out.clone().unwrap_or_else(|| default_out(&cfg));
            (cfg, out, false)
        }
    };
    let mut exp = Experiment::build(&cfg, registry, Some(&out), resume)?;
    let start = exp.trainer.env_step();
    let mut bar: Box<dyn Progress> =
        if args.quiet { Box::new(()) } else { Box::new(Bar::new(cfg.train.steps, start)) };
    let summary = exp.trainer.run(bar.as_mut())?;
    print_summary(&summary);
    // The Fig. 4 layout of this run: success rate and cumulative manual resets.
    let curves = out.join("curves.png");
    match rsa::viz::plot_runs(&[out.as_path()], &curves) {
        Ok(()) => println!(
            "curves           {}  (rsa viz {} draws the I and psi maps)",
            curves.display(),
            out.display()
        ),
        Err(e) => eprintln!("warning: no curves plot: {e}"),
    }
    Ok(())
}

fn print_summary(s: &Summary) {
    println!("algorithm        {}", s.algorithm);
    println!("task             {}", s.task);
    println!("env steps        {}", s.env_steps);
    println!("final success    {:.1}%", 100.0 * s.final_success_rate);
    let causes: Vec<String> = s.resets_by_cause.iter().map(|(c, n)| format!("{c}: {n}")).collect();
    let causes = if causes.is_empty() { String::new() } else { format!(" ({})", causes.join(", ")) };
    println!("manual resets    {}{causes}", s.manual_resets);
    println!(
        "wall time        {:.1} s ({:.0} env steps/s)",
        s.wall_time_s,
        s.env_steps as f64 / s.wall_time_s.max(1e-9)
    );
    if let Some(d) = &s.run_dir {
        println!("run directory    {d}  (metrics.csv, events.jsonl, config.toml)");
    }
}
