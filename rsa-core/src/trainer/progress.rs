//! Progress reporting through a trait, so rsa-core knows no terminal (the CLI draws it).

use serde::Serialize;

/// A snapshot of the run for progress displays.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct ProgressInfo {
    /// Env steps done.
    pub env_step: u64,
    /// Env steps planned.
    pub total_steps: u64,
    /// Env steps per second since the start (or resume).
    pub steps_per_s: f64,
    /// Latest evaluation success rate, if any.
    pub success_rate: Option<f64>,
    /// Manual resets so far.
    pub manual_resets: u64,
}

/// The end of a run.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Summary {
    /// Algorithm name.
    pub algorithm: String,
    /// Task name.
    pub task: String,
    /// Env steps done.
    pub env_steps: u64,
    /// Final evaluation success rate.
    pub final_success_rate: f64,
    /// Manual resets in total.
    pub manual_resets: u64,
    /// Manual resets per cause.
    pub resets_by_cause: Vec<(String, u64)>,
    /// Resets by an episodic algorithm's clock (`episodic`), not manual resets.
    pub episode_resets: u64,
    /// Wall time in seconds.
    pub wall_time_s: f64,
    /// Run directory, if any.
    pub run_dir: Option<String>,
    /// Stopped by a signal (SIGINT/SIGTERM) before `train.steps`.
    pub interrupted: bool,
    /// The last checkpoint written or resumed from, if any.
    pub last_checkpoint: Option<String>,
}

/// Receives progress; every method has a no-op default, and `()` reports nothing.
pub trait Progress {
    /// Called every few hundred env steps.
    fn update(&mut self, _info: &ProgressInfo) {}
    /// Called after each evaluation.
    fn evaluated(&mut self, _info: &ProgressInfo) {}
    /// Called once at the end.
    fn finish(&mut self, _summary: &Summary) {}
}

impl Progress for () {}
