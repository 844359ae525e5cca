//! `rsa compare --status DIR` on a local sweep (a directory `rsa compare` wrote without
//! `--backend slurm`): one line per cell of `DIR/compare.toml`.

use std::path::Path;

use rsa::plugins::Registry;
use rsa::plugins::compare::{CompareConfig, LocalCellState, local_status};

use super::CliError;
use super::compare::RESOLVED_HEADER;

/// Prints the cells of the local sweep in `dir`: done, running, stopped or not started.
pub fn status(registry: &Registry, dir: &Path) -> Result<(), CliError> {
    let saved = dir.join("compare.toml");
    let text = std::fs::read_to_string(&saved).map_err(|e| {
        CliError::Failed(format!(
            "{}: {e} (neither a Slurm sweep's sweep.json nor a local sweep's compare.toml in {})",
            saved.display(),
            dir.display()
        ))
    })?;
    let plan = CompareConfig::parse(&text, &[])?.plan(registry, dir)?;
    let cells = local_status(&plan);
    let states =
        [LocalCellState::Done, LocalCellState::Running, LocalCellState::Stopped, LocalCellState::NotStarted];
    let counts: Vec<String> = states
        .iter()
        .map(|s| (s, cells.iter().filter(|c| c.state == *s).count()))
        .filter(|(_, n)| *n > 0)
        .map(|(s, n)| format!("{n} {}", s.name()))
        .collect();
    outln!("sweep {} (local): {} cells, {}", dir.display(), cells.len(), counts.join(", "));
    let w = cells.iter().map(|c| c.algorithm.len()).max().unwrap_or(0).max("algorithm".len());
    outln!("{:<w$}  {:>6}  {:<11}  detail", "algorithm", "seed", "state");
    for c in &cells {
        outln!("{:<w$}  {:>6}  {:<11}  {}", c.algorithm, c.seed, c.state.name(), c.detail());
    }
    if !text.starts_with(RESOLVED_HEADER) {
        outln!(
            "note: {} is the compare file as given (written before sweeps saved their --sets): the cells and \
             train.steps above may differ from what was run; a --resume with this build rewrites it",
            saved.display()
        );
    }
    if cells.iter().any(|c| c.state == LocalCellState::Stopped || c.state == LocalCellState::NotStarted) {
        outln!("go on with the command that made the sweep plus --resume (cells per {})", saved.display());
    }
    Ok(())
}
