//! LNT's configuration: horizons, the early-abort threshold `q_min`, the reset-attempt budget
//! `N`, the reset reward's scale and the goal schedule (single goal or `-MG`).

use serde::{Deserialize, Serialize};

use super::GoalSchedule;
use crate::algorithms::GoalPolicyConfig;
use crate::{Error, Relabel};

/// Configuration of [`Lnt`](super::Lnt). Defaults are for the point maze.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LntConfig {
    /// Forward episode horizon (default: 100).
    pub t_forward: u64,
    /// Env steps of one reset attempt (default: 100).
    pub t_reset: u64,
    /// Early abort: a forward action `a` in `s` is aborted when the reset critic
    /// `Q_reset(s, g_0, a) < q_min`, in units of the reset reward (default: -20.0). With the
    /// default reward an agent stuck at normalised distance `d` from the start has
    /// `Q ~ -scale * d / (1 - gamma)`, i.e. -40 for `d = 0.4`, `gamma = 0.99`.
    pub q_min: f32,
    /// Env steps before the reset critic may abort anything (default: 2000).
    pub q_warmup: u64,
    /// Failed reset attempts in a row before LNT asks for a manual reset, its `N` (default: 2).
    pub max_reset_attempts: u32,
    /// Scale of the task-specific reset reward `-scale * min(1, ||m(s') - m(s_0)|| / d_max)`,
    /// `d_max` the diagonal of the goal box (default: 1.0).
    pub reset_reward_scale: f32,
    /// Where forward goals come from (default: a single goal; `lnt-mg`: buffer goals).
    pub goals: GoalSchedule,
    /// Forward policy buffer and updates (HER future, k = 4).
    pub forward: GoalPolicyConfig,
    /// Reset policy buffer and updates (no relabelling: its goal is the fixed start).
    pub reset: GoalPolicyConfig,
}

impl Default for LntConfig {
    fn default() -> Self {
        Self {
            t_forward: 100,
            t_reset: 100,
            q_min: -20.0,
            q_warmup: 2000,
            max_reset_attempts: 2,
            reset_reward_scale: 1.0,
            goals: GoalSchedule::single(),
            forward: GoalPolicyConfig::default(),
            reset: GoalPolicyConfig { relabel: Relabel::None, ..GoalPolicyConfig::default() },
        }
    }
}

impl LntConfig {
    /// The multi-goal variant's defaults (LNT-MG).
    pub fn multi_goal() -> Self {
        Self { goals: GoalSchedule::buffer(), ..Self::default() }
    }

    /// Range checks; errors name the field (under `section`) and the allowed values.
    pub fn validate(&self, section: &str) -> Result<(), Error> {
        let bad = |f: &str, v: String, allowed: &str| {
            Err(Error::Config { field: format!("{section}.{f}"), value: v, allowed: allowed.into() })
        };
        if self.t_forward == 0 {
            return bad("t_forward", "0".into(), "a positive integer");
        }
        if self.t_reset == 0 {
            return bad("t_reset", "0".into(), "a positive integer");
        }
        if self.max_reset_attempts == 0 {
            return bad("max_reset_attempts", "0".into(), "a positive integer");
        }
        if !self.q_min.is_finite() {
            return bad("q_min", self.q_min.to_string(), "a finite number");
        }
        if !(self.reset_reward_scale.is_finite() && self.reset_reward_scale > 0.0) {
            return bad("reset_reward_scale", self.reset_reward_scale.to_string(), "a number > 0");
        }
        self.goals.validate(&format!("{section}.goals"), None)?;
        self.forward.validate(&format!("{section}.forward"))?;
        self.reset.validate(&format!("{section}.reset"))
    }
}
