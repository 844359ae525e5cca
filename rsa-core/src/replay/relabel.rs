//! Goal relabelling strategies and the goal-reaching reward they recompute.

use crate::SuccessCriterion;

/// How sampled transitions get their goals.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(from = "RelabelSpec", into = "RelabelSpec")]
pub enum Relabel {
    /// Keep the stored goal and reward.
    None,
    /// HER "future": with probability `k / (k + 1)` replace the goal by the achieved goal of a
    /// transition later in the same rollout (or the same one), then recompute the reward.
    Future {
        /// Relabelled goals per real goal (HER's k; default 4).
        k: usize,
    },
}

/// The config form of [`Relabel`] (`strategy = "none" | "future"`): `none` as an empty struct
/// variant, since serde ignores `deny_unknown_fields` on the unit variants of an internally tagged
/// enum (`{ strategy = "none", kk = 4 }` would pass).
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(tag = "strategy", rename_all = "snake_case", deny_unknown_fields)]
enum RelabelSpec {
    None {},
    Future { k: usize },
}

impl From<RelabelSpec> for Relabel {
    fn from(s: RelabelSpec) -> Self {
        match s {
            RelabelSpec::None {} => Relabel::None,
            RelabelSpec::Future { k } => Relabel::Future { k },
        }
    }
}

impl From<Relabel> for RelabelSpec {
    fn from(r: Relabel) -> Self {
        match r {
            Relabel::None => RelabelSpec::None {},
            Relabel::Future { k } => RelabelSpec::Future { k },
        }
    }
}

/// The goal-reaching reward: `success_reward` when `m(s')` reaches `g`, else `step_reward`
/// (the Gymnasium-Robotics sparse convention is 0 / -1), plus the stored extra reward (penalties
/// such as RSA's abort penalty are not goal-dependent and survive relabelling).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GoalReward {
    /// Success criterion of the task.
    pub success: SuccessCriterion,
    /// Reward of a successful transition (default 0).
    pub success_reward: f32,
    /// Reward of every other transition (default -1).
    pub step_reward: f32,
    /// Whether reaching the goal ends the return (done = 1).
    pub terminal_on_success: bool,
}

impl GoalReward {
    /// Sparse 0 / -1 reward, terminal on success.
    pub fn sparse(success: SuccessCriterion) -> Self {
        Self { success, success_reward: 0.0, step_reward: -1.0, terminal_on_success: true }
    }

    /// `(reward, done)` for reaching `goal` with `achieved`.
    pub fn evaluate(&self, achieved: &[f32], goal: &[f32]) -> (f32, f32) {
        if self.success.is_success(achieved, goal) {
            (self.success_reward, if self.terminal_on_success { 1.0 } else { 0.0 })
        } else {
            (self.step_reward, 0.0)
        }
    }
}
