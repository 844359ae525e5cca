//! Where a baseline's forward goals come from: one fixed goal (LNT, R3L) or goals drawn randomly
//! and periodically from the achieved goals in its buffers (the `-MG` variants).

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
    /// reservoir of the achieved goals visited so far (the task's goal pool while it is empty).
    Buffer {
        /// Forward episodes per goal (default: 1).
        period: u64,
        /// Size of the reservoir of visited achieved goals (default: 4096).
        reservoir: usize,
    },
}

impl GoalSchedule {
    /// The single-goal default.
    pub fn single() -> Self {
        GoalSchedule::Single { goal: vec![] }
    }

    /// The multi-goal default: a new buffer goal every forward episode.
    pub fn buffer() -> Self {
        GoalSchedule::Buffer { period: 1, reservoir: 4096 }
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
            GoalSchedule::Buffer { period, reservoir } => {
                if *period == 0 {
                    return bad("period", "0".into(), "a positive integer");
                }
                if *reservoir == 0 {
                    return bad("reservoir", "0".into(), "a positive integer");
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
        Self { schedule, reservoir: Candidates::new(d, cap), goal, episodes: 0 }
    }

    /// Offers a visited achieved goal to the reservoir (multi-goal only; O(1)).
    pub fn offer(&mut self, achieved: &[f32], rng: &mut Rng) {
        if self.schedule.is_multi_goal() {
            self.reservoir.offer(achieved, rng);
        }
    }

    /// The goal of the next forward episode and how it was chosen (`single`, `buffer`, `pool`,
    /// `keep`).
    pub fn next_goal(&mut self, task: &TaskInfo, rng: &mut Rng) -> (&[f32], &'static str) {
        let how = match self.schedule {
            GoalSchedule::Single { .. } => "single",
            GoalSchedule::Buffer { period, .. } => {
                let due = self.episodes.is_multiple_of(period);
                self.episodes += 1;
                if !due {
                    "keep"
                } else if self.reservoir.is_empty() {
                    self.goal = task.sample_goal(rng).to_vec();
                    "pool"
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
