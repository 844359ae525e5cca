//! Where a baseline's forward goals come from: one fixed goal (LNT, R3L) or goals drawn randomly
//! and periodically from the achieved goals in its buffers (the `-MG` variants).

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::algorithms::rsa::Candidates;
use crate::{Error, Rng, TaskInfo};

/// The goal strategy of LNT / R3L and their multi-goal variants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum GoalSchedule {
    /// One goal for the whole run (the original single-task LNT and R3L).
    Single {
        /// The goal; empty = the first goal of the task's fixed goal pool (drawn from rho_g with
        /// a fixed seed) (default: empty).
        goal: Vec<f32>,
    },
    /// Multi-goal (`-MG`): every `period` forward episodes a new goal is drawn uniformly from a
    /// reservoir of the achieved goals visited so far (the task's goal pool while it is empty), or
    /// with probability `task_goals` from the task's goal distribution.
    Buffer {
        /// Forward episodes per goal (default: 1).
        period: u64,
        /// Size of the reservoir of visited achieved goals (default: 4096).
        reservoir: usize,
        /// Share of goals drawn from the task's goal distribution rho_g instead of the reservoir
        /// (default: 0.2, the share RSA's goal selection scores: 32 task goals beside 128 candidates,
        /// so every multi-goal algorithm has the same access to rho_g).
        #[serde(default = "default_task_goals")]
        task_goals: f32,
    },
}

fn default_task_goals() -> f32 {
    0.2
}

/// Pending achieved goals kept at most before the oldest are committed (bounds memory in a
/// stretch without phase ends).
const MAX_PENDING_GOALS: usize = 8192;

impl GoalSchedule {
    /// The single-goal default.
    pub fn single() -> Self {
        GoalSchedule::Single { goal: vec![] }
    }

    /// The multi-goal default: a new buffer goal every forward episode.
    pub fn buffer() -> Self {
        GoalSchedule::Buffer { period: 1, reservoir: 4096, task_goals: default_task_goals() }
    }

    /// True for the multi-goal variants.
    pub fn is_multi_goal(&self) -> bool {
        matches!(self, GoalSchedule::Buffer { .. })
    }

    /// Range checks naming the field under `section`.
    pub fn validate(&self, section: &str, goal_dim: Option<usize>) -> Result<(), Error> {
        let bad = |f: &str, v: String, allowed: &str| {
            Err(Error::Config { field: format!("{section}.{f}"), value: v, allowed: allowed.into() })
        };
        match self {
            GoalSchedule::Single { goal } => {
                if let Some(d) = goal_dim
                    && !goal.is_empty()
                    && goal.len() != d
                {
                    return bad("goal", format!("{goal:?}"), &format!("empty or {d} numbers (the goal dim)"));
                }
                if goal.iter().any(|v| !v.is_finite()) {
                    return bad("goal", format!("{goal:?}"), "finite numbers");
                }
            }
            GoalSchedule::Buffer { period, reservoir, task_goals } => {
                if *period == 0 {
                    return bad("period", "0".into(), "a positive integer");
                }
                if *reservoir == 0 {
                    return bad("reservoir", "0".into(), "a positive integer");
                }
                if !(0.0..=1.0).contains(task_goals) {
                    return bad("task_goals", task_goals.to_string(), "a share in [0, 1]");
                }
            }
        }
        Ok(())
    }
}

/// The running goal source of one agent: the schedule, the reservoir and the current goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoalSource {
    #[serde(with = "crate::checkpoint::as_json")]
    schedule: GoalSchedule,
    reservoir: Candidates,
    /// Achieved goals of the current stretch (the latest forward episode and the reset or
    /// perturbation phase after it), offered to the reservoir only once the next forward episode
    /// begins without a manual reset: goals from a stretch the supervisor had to end are never
    /// offered (one rule for every algorithm, as RSA's `Candidates::retract_last`).
    pending: Vec<f32>,
    goal: Vec<f32>,
    episodes: u64,
}

impl GoalSource {
    /// A source for `task`; the first goal is set by the first [`GoalSource::next_goal`].
    pub fn new(schedule: GoalSchedule, task: &TaskInfo) -> Self {
        let d = task.spec.goal_dim;
        let cap = match schedule {
            GoalSchedule::Buffer { reservoir, .. } => reservoir,
            GoalSchedule::Single { .. } => 1,
        };
        let goal = match &schedule {
            GoalSchedule::Single { goal } if !goal.is_empty() => goal.clone(),
            _ => task.goal_pool[..d].to_vec(),
        };
        Self { schedule, reservoir: Candidates::new(d, cap), pending: vec![], goal, episodes: 0 }
    }

    /// Offers a visited achieved goal (multi-goal only): it joins the pending goals of the current
    /// stretch, committed to the reservoir when the next forward episode begins.
    pub fn offer(&mut self, achieved: &[f32], rng: &mut Rng) {
        if self.schedule.is_multi_goal() {
            if self.pending.len() >= MAX_PENDING_GOALS * achieved.len() {
                let d = achieved.len();
                let old: Vec<f32> = self.pending.drain(..MAX_PENDING_GOALS / 2 * d).collect();
                for g in old.chunks_exact(d) {
                    self.reservoir.offer(g, rng);
                }
            }
            self.pending.extend_from_slice(achieved);
        }
    }

    /// The stretch ended in a manual reset: its pending goals are dropped, never offered.
    pub fn discard_pending(&mut self) {
        self.pending.clear();
    }

    /// Offers the pending goals of a stretch that ended without a manual reset. Call it when the
    /// next forward episode first acts, after the supervisor has had its say on the step that
    /// ended the stretch.
    pub fn commit_pending(&mut self, rng: &mut Rng) {
        let d = self.goal.len().max(1);
        for g in self.pending.chunks_exact(d) {
            self.reservoir.offer(g, rng);
        }
        self.pending.clear();
    }

    /// The goals held by the reservoir, row-major (for tests and diagnostics).
    pub fn reservoir_goals(&self) -> &[f32] {
        self.reservoir.goals()
    }

    /// The goal of the next forward episode and how it was chosen (`single`, `buffer`, `pool`,
    /// `task`, `keep`).
    pub fn next_goal(&mut self, task: &TaskInfo, rng: &mut Rng) -> (&[f32], &'static str) {
        let how = match self.schedule {
            GoalSchedule::Single { .. } => "single",
            GoalSchedule::Buffer { period, task_goals, .. } => {
                let due = self.episodes.is_multiple_of(period);
                self.episodes += 1;
                if !due {
                    "keep"
                } else if self.reservoir.is_empty() {
                    self.goal = task.sample_goal(rng).to_vec();
                    "pool"
                } else if task_goals > 0.0 && rng.random::<f32>() < task_goals {
                    self.goal = task.sample_goal(rng).to_vec();
                    "task"
                } else {
                    let mut g = Vec::with_capacity(self.goal.len());
                    self.reservoir.sample_into(1, rng, &mut g);
                    self.goal = g;
                    "buffer"
                }
            }
        };
        (&self.goal, how)
    }

    /// The current goal.
    pub fn goal(&self) -> &[f32] {
        &self.goal
    }
}
