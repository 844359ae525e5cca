//! The run directory: `config.toml` as resolved, `metrics.csv` (one row per evaluation),
//! `events.jsonl` (phase switches, aborts, manual resets) and `checkpoints/`.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::{AgentEvent, Error};

/// One row of `metrics.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricsRow {
    /// Env steps done.
    pub env_step: u64,
    /// Wall time since the start of the run, seconds.
    pub wall_time_s: f64,
    /// Evaluation success rate.
    pub success_rate: f64,
    /// Mean final distance to the goal in evaluation.
    pub final_distance: f64,
    /// Cumulative manual resets.
    pub manual_resets: u64,
    /// Iterations (goals) begun so far.
    pub iterations: u64,
    /// Forward-phase aborts so far.
    pub aborts: u64,
}

/// CSV header of [`MetricsRow`].
pub const METRICS_HEADER: &str =
    "env_step,wall_time_s,success_rate,final_distance,manual_resets,iterations,aborts";

/// A line of `events.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainerEvent {
    /// Env step at which it happened.
    pub step: u64,
    /// What happened.
    #[serde(flatten)]
    pub kind: EventKind,
}

/// The kinds of logged events.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum EventKind {
    /// From the agent.
    Agent(AgentEvent),
    /// From the trainer and supervisor.
    Loop(LoopEvent),
}

/// Events of the loop itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum LoopEvent {
    /// The supervisor reset the task.
    ManualReset {
        /// Why (`irreversible`, `physics_blow_up`, `rule:...`).
        cause: String,
        /// Cumulative count after this reset.
        total: u64,
        /// State before the reset.
        state: Vec<f32>,
    },
    /// The physics blew up.
    PhysicsBlowUp {
        /// The env's report.
        detail: String,
    },
    /// The task reported an event of its physics (e.g. the ant flipped over).
    Env {
        /// What happened.
        env_event: crate::EnvEvent,
    },
    /// An evaluation ran.
    Evaluation {
        /// Success rate.
        success_rate: f64,
    },
    /// A checkpoint was written.
    Checkpoint {
        /// Path.
        path: String,
    },
}

/// Writers of a run directory.
pub struct RunDir {
    path: PathBuf,
    metrics: BufWriter<File>,
    events: BufWriter<File>,
}

impl RunDir {
    /// Creates (or, with `resume`, reopens for appending) the run directory at `path` and writes
    /// the resolved config.
    pub fn create(path: &Path, resolved_config: &str, resume: bool) -> Result<Self, Error> {
        std::fs::create_dir_all(path.join("checkpoints")).map_err(|e| Error::io(path, e))?;
        let cfg = path.join("config.toml");
        if !resume {
            std::fs::write(&cfg, resolved_config).map_err(|e| Error::io(&cfg, e))?;
        }
        let open = |name: &str| -> Result<File, Error> {
            let p = path.join(name);
            OpenOptions::new()
                .create(true)
                .append(resume)
                .write(true)
                .truncate(!resume)
                .open(&p)
                .map_err(|e| Error::io(&p, e))
        };
        let mut metrics = BufWriter::new(open("metrics.csv")?);
        if !resume {
            writeln!(metrics, "{METRICS_HEADER}").map_err(|e| Error::io(path.join("metrics.csv"), e))?;
        }
        let events = BufWriter::new(open("events.jsonl")?);
        Ok(Self { path: path.to_path_buf(), metrics, events })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends a metrics row and flushes.
    pub fn write_metrics(&mut self, r: &MetricsRow) -> Result<(), Error> {
        let p = self.path.join("metrics.csv");
        writeln!(
            self.metrics,
            "{},{:.3},{:.4},{:.4},{},{},{}",
            r.env_step,
            r.wall_time_s,
            r.success_rate,
            r.final_distance,
            r.manual_resets,
            r.iterations,
            r.aborts
        )
        .and_then(|()| self.metrics.flush())
        .map_err(|e| Error::io(&p, e))
    }

    /// Appends an event line.
    pub fn write_event(&mut self, e: &TrainerEvent) -> Result<(), Error> {
        let p = self.path.join("events.jsonl");
        let line = serde_json::to_string(e).map_err(|err| Error::Checkpoint(err.to_string()))?;
        writeln!(self.events, "{line}").map_err(|err| Error::io(&p, err))
    }

    /// Flushes the event log.
    pub fn flush(&mut self) -> Result<(), Error> {
        let p = self.path.clone();
        self.events.flush().and_then(|()| self.metrics.flush()).map_err(|e| Error::io(p, e))
    }

    /// Reads `metrics.csv` of a run directory.
    pub fn read_metrics(path: &Path) -> Result<Vec<MetricsRow>, Error> {
        let p = path.join("metrics.csv");
        let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
        let mut rows = vec![];
        for (i, line) in text.lines().enumerate().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let bad = || Error::Checkpoint(format!("{}: line {} is malformed", p.display(), i + 1));
            if f.len() != 7 {
                return Err(bad());
            }
            rows.push(MetricsRow {
                env_step: f[0].parse().map_err(|_| bad())?,
                wall_time_s: f[1].parse().map_err(|_| bad())?,
                success_rate: f[2].parse().map_err(|_| bad())?,
                final_distance: f[3].parse().map_err(|_| bad())?,
                manual_resets: f[4].parse().map_err(|_| bad())?,
                iterations: f[5].parse().map_err(|_| bad())?,
                aborts: f[6].parse().map_err(|_| bad())?,
            });
        }
        Ok(rows)
    }
}
