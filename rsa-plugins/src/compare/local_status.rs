//! `rsa compare --status DIR` for a local sweep: where each cell of the plan stands, from its run
//! directory alone (a local sweep has no scheduler to ask): done, running (another process holds
//! its lock), stopped (a run that is neither, with or without a checkpoint) or not started.

use rsa_core::trainer::{MetricsRow, RunDir};

use super::ComparePlan;
use super::slurm::RunProgress;

/// Where a cell of a local sweep is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LocalCellState {
    /// Its last evaluation is at the planned `train.steps`.
    Done,
    /// A process holds its run directory's lock: it is being trained now.
    Running,
    /// It holds a run that is neither done nor being trained: `--resume` goes on with it.
    Stopped,
    /// Its run directory holds no run yet.
    NotStarted,
}

impl LocalCellState {
    /// The word printed for it.
    pub fn name(self) -> &'static str {
        match self {
            LocalCellState::Done => "done",
            LocalCellState::Running => "running",
            LocalCellState::Stopped => "stopped",
            LocalCellState::NotStarted => "not started",
        }
    }
}

/// One cell of a local sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalCell {
    /// Algorithm name.
    pub algorithm: String,
    /// Run seed.
    pub seed: u64,
    /// Where it is.
    pub state: LocalCellState,
    /// Its run directory's progress, with the plan's `train.steps`.
    pub progress: RunProgress,
    /// The lock holder (`pid N`) of a running cell.
    pub holder: Option<String>,
    /// Its last evaluation.
    pub last: Option<MetricsRow>,
}

impl LocalCell {
    /// A line on where it stands: the env step, the last evaluation, the checkpoint.
    pub fn detail(&self) -> String {
        let p = &self.progress;
        let eval = self.last.as_ref().map_or_else(String::new, |m| {
            format!("; success {:.1} %, {} manual resets", 100.0 * m.success_rate, m.manual_resets)
        });
        let ckpt = p.checkpoint.map_or_else(|| "no checkpoint".to_string(), |c| format!("checkpoint at {c}"));
        let at = p.last_step.unwrap_or(0);
        match self.state {
            LocalCellState::Done => format!("{} env steps{eval}", p.last_step.unwrap_or(p.steps)),
            LocalCellState::Running => {
                format!(
                    "env step {at} of {} ({}){eval}",
                    p.steps,
                    self.holder.as_deref().unwrap_or("unknown")
                )
            }
            LocalCellState::Stopped => format!("env step {at} of {}, {ckpt}{eval}", p.steps),
            LocalCellState::NotStarted => format!("0 of {} env steps", p.steps),
        }
    }
}

/// Every cell of `plan` as its run directory shows it now. Done is judged against the plan's
/// `train.steps` (as `--resume` does), so a sweep extended with `--set train.steps=N` shows its
/// cells stopped until they reach `N`.
pub fn local_status(plan: &ComparePlan) -> Vec<LocalCell> {
    plan.runs
        .iter()
        .map(|run| {
            let (progress, last) = RunProgress::read_with_last_row(&run.dir, 0);
            let progress = progress.planned(run.config.train.steps);
            let holder = RunDir::lock_holder(&run.dir);
            let state = if holder.is_some() {
                LocalCellState::Running
            } else if progress.done() {
                LocalCellState::Done
            } else if progress.holds_a_run {
                LocalCellState::Stopped
            } else {
                LocalCellState::NotStarted
            };
            LocalCell { algorithm: run.algorithm.clone(), seed: run.seed, state, progress, holder, last }
        })
        .collect()
}
