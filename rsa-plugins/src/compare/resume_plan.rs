//! `rsa compare --resume`: a local sweep that was stopped (a crash, a killed session, Ctrl-C)
//! goes on where each cell stands: finished cells are kept, cells with a checkpoint continue from
//! it, cells without one start over.

use rsa_core::trainer::RunDir;

use super::ComparePlan;
use super::slurm::RunProgress;
use crate::{Experiment, PluginError, Registry};

/// What `--resume` found in each cell, by count.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ResumeReport {
    /// Cells whose last evaluation is at the planned `train.steps`: kept as they are.
    pub done: usize,
    /// Cells that go on from their newest checkpoint.
    pub resumed: usize,
    /// Cells that had started but left no checkpoint: cleared and run from the start.
    pub restarted: usize,
    /// Cells with no run yet.
    pub fresh: usize,
}

/// Turns `plan` into the plan of what is left. Every cell that holds a run is checked first: a
/// cell another process is training (its lock is held) is refused, then the cell is checked
/// against its own `config.toml`: the plan may differ from it only where a resumed run may
/// (`ExperimentConfig::resume_changes`: more `train.steps`, the evaluation and checkpoint
/// schedule, ...); anything else is refused before a single cell runs, naming the key. Cells
/// left out of the returned plan are done; their directories stay for the aggregation.
pub fn resume_plan(
    mut plan: ComparePlan,
    registry: &Registry,
) -> Result<(ComparePlan, ResumeReport), PluginError> {
    let mut report = ResumeReport::default();
    let mut left = Vec::with_capacity(plan.runs.len());
    for mut run in std::mem::take(&mut plan.runs) {
        let progress = RunProgress::read(&run.dir, 0).planned(run.config.train.steps);
        if !progress.holds_a_run {
            report.fresh += 1;
            left.push(run);
            continue;
        }
        // A cell another process trains (a second --resume of a running sweep) stops it all.
        RunDir::refuse_if_in_use(&run.dir).map_err(|e| PluginError::sweep(&run.dir, e))?;
        let saved = Experiment::saved_config(registry, &run.dir)
            .map_err(|e| PluginError::sweep(&run.dir, format!("cannot resume this cell: {e}")))?;
        run.config.resume_changes(&saved).map_err(|e| PluginError::sweep(&run.dir, e))?;
        if progress.done() {
            report.done += 1;
        } else if progress.checkpoint.is_some() {
            run.resume = true;
            report.resumed += 1;
            left.push(run);
        } else {
            std::fs::remove_dir_all(&run.dir).map_err(|e| PluginError::sweep(&run.dir, e))?;
            report.restarted += 1;
            left.push(run);
        }
    }
    plan.runs = left;
    plan.jobs = plan.jobs.min(plan.runs.len()).max(1);
    Ok((plan, report))
}
