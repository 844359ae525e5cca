//! The state of each cell of a sweep (queued, running, done, failed, missing), from what the
//! scheduler says of its latest job and what its run directory holds.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rsa_core::trainer::{MetricsRow, RunDir};

use super::batch_script::cell_log;
use super::scheduler::{JobPhase, Scheduler, TaskRecord};
use super::{Submission, SweepManifest};
use crate::PluginError;

/// Where a cell is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum CellState {
    /// Its job waits in the queue.
    Queued,
    /// Its job runs.
    Running,
    /// Its run directory holds a finished run (the last evaluation at `train.steps`).
    Done,
    /// Its job ended without finishing the run (failed, cancelled, timed out, node failure).
    Failed,
    /// No job and no run: never submitted, refused by `sbatch`, or cancelled before it started
    /// and since forgotten by the scheduler.
    Missing,
}

impl CellState {
    /// The lower-case name `--status` prints.
    pub fn name(self) -> &'static str {
        match self {
            CellState::Queued => "queued",
            CellState::Running => "running",
            CellState::Done => "done",
            CellState::Failed => "failed",
            CellState::Missing => "missing",
        }
    }

    /// Queued or running: a job of it is alive.
    pub fn is_active(self) -> bool {
        matches!(self, CellState::Queued | CellState::Running)
    }
}

impl std::fmt::Display for CellState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a cell's run directory holds.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunProgress {
    /// It holds files of a run (see [`RunDir::holds_a_run`]).
    pub holds_a_run: bool,
    /// Env step of the last `metrics.csv` row.
    pub last_step: Option<u64>,
    /// `train.steps` of the run (its `config.toml`, else the sweep's plan).
    pub steps: u64,
    /// Env step of the newest checkpoint file.
    pub checkpoint: Option<u64>,
}

impl RunProgress {
    /// Reads the run directory `dir` (a missing directory is an empty run); `planned_steps`
    /// is used when it has no `config.toml` yet.
    pub fn read(dir: &Path, planned_steps: u64) -> Self {
        Self::read_with_last_row(dir, planned_steps).0
    }

    /// As [`RunProgress::read`], with the last `metrics.csv` row (read once for both).
    pub fn read_with_last_row(dir: &Path, planned_steps: u64) -> (Self, Option<MetricsRow>) {
        let steps = std::fs::read_to_string(dir.join("config.toml"))
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .and_then(|t| t.get("train")?.get("steps")?.as_integer())
            .and_then(|s| u64::try_from(s).ok())
            .unwrap_or(planned_steps);
        let last = RunDir::read_metrics(dir).ok().and_then(|mut rows| rows.pop());
        let checkpoint = std::fs::read_dir(dir.join("checkpoints")).ok().and_then(|rd| {
            rd.filter_map(|e| e.ok())
                .filter_map(|e| {
                    let name = e.file_name().into_string().ok()?;
                    name.strip_prefix("step_")?.strip_suffix(".ckpt")?.parse::<u64>().ok()
                })
                .max()
        });
        let last_step = last.as_ref().map(|r| r.env_step);
        (Self { holds_a_run: RunDir::holds_a_run(dir), last_step, steps, checkpoint }, last)
    }

    /// The same progress judged against a plan's `train.steps` (which may exceed the run's own,
    /// when a sweep is extended), as `--resume` and a local `--status` judge it.
    pub fn planned(self, steps: u64) -> Self {
        Self { steps, ..self }
    }

    /// The run reached its last evaluation.
    pub fn done(&self) -> bool {
        self.last_step.is_some_and(|s| s >= self.steps)
    }

    fn at(&self) -> String {
        match self.last_step {
            Some(s) => format!("at env step {s} of {}", self.steps),
            None if self.holds_a_run => "before its first evaluation".into(),
            None => "before its run started".into(),
        }
    }

    fn next(&self) -> String {
        match self.checkpoint {
            Some(c) => format!("checkpoint at env step {c}: --resubmit resumes it"),
            None => "no checkpoint: --resubmit starts it over".into(),
        }
    }
}

/// What the scheduler says of a cell's latest job.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SchedulerView<'a> {
    /// No submission of the cell was accepted.
    NotSubmitted {
        /// `sbatch` refused the latest one (its message is in [`Submission::error`]).
        refused: bool,
    },
    /// Submitted, but the scheduler no longer knows the job (it ended over `MinJobAge` ago).
    Forgotten {
        /// The task started (its log file exists).
        started: bool,
    },
    /// The scheduler's record of the cell's array task.
    Known(&'a TaskRecord),
}

/// The state of one cell and a line saying why.
pub fn classify(view: SchedulerView, run: &RunProgress) -> (CellState, String) {
    match view {
        SchedulerView::Known(r) if r.phase() == JobPhase::Queued => (
            CellState::Queued,
            r.reason.as_ref().map_or_else(|| r.state.clone(), |w| format!("{} ({w})", r.state)),
        ),
        SchedulerView::Known(r) if r.phase() == JobPhase::Running => {
            let at =
                run.last_step.map_or_else(|| "starting".into(), |s| format!("env step {s} of {}", run.steps));
            (CellState::Running, at)
        }
        _ if run.done() => (CellState::Done, format!("{} env steps", run.steps)),
        SchedulerView::Known(r) => {
            let why = if r.phase() == (JobPhase::Ended { ok: true }) {
                format!("the job completed but the run stopped {}", run.at())
            } else {
                format!("{} {}", r.describe(), run.at())
            };
            (CellState::Failed, format!("{why}; {}", run.next()))
        }
        SchedulerView::Forgotten { started } if started || run.holds_a_run => (
            CellState::Failed,
            format!("the job ended (the scheduler has forgotten it) {}; {}", run.at(), run.next()),
        ),
        SchedulerView::Forgotten { .. } => (
            CellState::Missing,
            "the job never started (cancelled while queued?) and the scheduler has forgotten it".into(),
        ),
        SchedulerView::NotSubmitted { refused: true } => {
            (CellState::Missing, "sbatch refused its submission".into())
        }
        SchedulerView::NotSubmitted { refused: false } => (CellState::Missing, "not submitted".into()),
    }
}

/// One cell's line of `--status`.
#[derive(Debug, Clone, PartialEq)]
pub struct CellStatus {
    /// Index of the cell (= its array task id).
    pub cell: usize,
    /// Algorithm name.
    pub algorithm: String,
    /// Run seed.
    pub seed: u64,
    /// Where it is.
    pub state: CellState,
    /// Its latest job as `<array>_<task>`, if one was accepted.
    pub job: Option<String>,
    /// Why, in words.
    pub detail: String,
    /// What its run directory holds.
    pub run: RunProgress,
}

/// The aggregation job of the latest submission.
#[derive(Debug, Clone, PartialEq)]
pub struct AggregationStatus {
    /// Its job id, if one was accepted.
    pub job: Option<String>,
    /// Its scheduler record, if the scheduler still knows it.
    pub record: Option<TaskRecord>,
    /// `summary.csv` exists in the sweep directory.
    pub summary: bool,
}

/// Every cell of a sweep and its aggregation.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepStatus {
    /// The sweep directory.
    pub dir: PathBuf,
    /// The manifest read.
    pub manifest: SweepManifest,
    /// One per cell, in manifest order.
    pub cells: Vec<CellStatus>,
    /// The latest aggregation job.
    pub aggregation: AggregationStatus,
}

impl SweepStatus {
    /// Number of cells in `state`.
    pub fn count(&self, state: CellState) -> usize {
        self.cells.iter().filter(|c| c.state == state).count()
    }
}

/// The array job of the cell's latest accepted submission, if any.
fn latest_job(m: &SweepManifest, i: usize) -> (Option<&Submission>, Option<&str>) {
    match m.latest_submission(i) {
        Some((_, s)) => (Some(s), s.array_job.as_deref()),
        None => (None, None),
    }
}

/// Reads the manifest of `dir` and asks `scheduler` about every cell whose run is not done and
/// about the latest aggregation job.
pub fn sweep_status(dir: &Path, scheduler: &dyn Scheduler) -> Result<SweepStatus, PluginError> {
    let manifest = SweepManifest::load(dir)?;
    let runs: Vec<RunProgress> =
        manifest.cells.iter().map(|c| RunProgress::read(&dir.join(&c.run), c.steps)).collect();
    // One `scontrol` per array job still needed, whatever its number of tasks.
    let mut jobs: BTreeMap<String, Option<Vec<TaskRecord>>> = BTreeMap::new();
    for (i, run) in runs.iter().enumerate() {
        if let (_, Some(id)) = latest_job(&manifest, i)
            && !run.done()
            && !jobs.contains_key(id)
        {
            jobs.insert(id.to_string(), scheduler.job(id)?);
        }
    }
    let mut cells = vec![];
    for (i, (c, run)) in manifest.cells.iter().zip(runs).enumerate() {
        let (submission, id) = latest_job(&manifest, i);
        let view = match id {
            None => SchedulerView::NotSubmitted { refused: submission.is_some_and(|s| s.error.is_some()) },
            Some(id) => {
                let forgotten = SchedulerView::Forgotten { started: dir.join(cell_log(i, id)).is_file() };
                match jobs.get(id) {
                    // Done runs were not asked about.
                    None | Some(None) => forgotten,
                    Some(Some(records)) => {
                        records.iter().find(|r| r.task == Some(i)).map_or(forgotten, SchedulerView::Known)
                    }
                }
            }
        };
        let (state, mut detail) = classify(view, &run);
        if let (CellState::Failed, Some(id)) = (state, id) {
            detail.push_str(&format!(" (log: {})", cell_log(i, id)));
        }
        cells.push(CellStatus {
            cell: i,
            algorithm: c.algorithm.clone(),
            seed: c.seed,
            state,
            job: id.map(|id| format!("{id}_{i}")),
            detail,
            run,
        });
    }
    let job = manifest.submissions.last().and_then(|s| s.aggregate_job.clone());
    // A sweep whose cells are all done reads without a scheduler (say, on a laptop after
    // copying the directory): the aggregation job is then simply not looked up.
    let record =
        job.as_deref().and_then(|id| scheduler.job(id).ok().flatten()).and_then(|r| r.into_iter().next());
    let aggregation = AggregationStatus { job, record, summary: dir.join("summary.csv").is_file() };
    Ok(SweepStatus { dir: dir.to_path_buf(), manifest, cells, aggregation })
}
