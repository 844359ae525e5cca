//! R3L's configuration: the forward horizon, the perturbation horizon, the bonus scale, the
//! optional "fixed number of episodes" manual-reset rule and the goal schedule.

use serde::{Deserialize, Serialize};

use crate::algorithms::GoalPolicyConfig;
use crate::algorithms::lnt::GoalSchedule;
use crate::{Error, Relabel};

/// Configuration of [`R3l`](super::R3l). Defaults are for the point maze.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct R3lConfig {
    /// Forward episode horizon (default: 100).
    pub t_forward: u64,
    /// Perturbation horizon: env steps the perturbation controller acts between two forward
    /// episodes (default: 100).
    pub t_perturb: u64,
    /// Forward episodes between two perturbation phases; 1 = strict alternation (default: 1).
    pub forward_episodes_per_perturb: u64,
    /// Scale of the explorer's novelty bonus, the perturbation controller's reward (default: 1.0).
    pub bonus_scale: f32,
    /// The paper's "fixed number of episodes" rule: a manual reset after this many forward
    /// episodes; 0 = never (default: 0; the supervisor still resets irreversible states).
    pub manual_reset_every: u64,
    /// Where forward goals come from (default: a single goal; `r3l-mg`: buffer goals).
    pub goals: GoalSchedule,
    /// Forward policy buffer and updates (HER future, k = 4).
    pub forward: GoalPolicyConfig,
    /// Perturbation controller buffer and updates (no relabelling: its reward is novelty).
    pub perturb: GoalPolicyConfig,
}

impl Default for R3lConfig {
    fn default() -> Self {
        Self {
            t_forward: 100,
            t_perturb: 100,
            forward_episodes_per_perturb: 1,
            bonus_scale: 1.0,
            manual_reset_every: 0,
            goals: GoalSchedule::single(),
            forward: GoalPolicyConfig::default(),
            perturb: GoalPolicyConfig { relabel: Relabel::None, ..GoalPolicyConfig::default() },
        }
    }
}

impl R3lConfig {
    /// The multi-goal variant's defaults (R3L-MG).
    pub fn multi_goal() -> Self {
        Self { goals: GoalSchedule::buffer(), ..Self::default() }
    }

    /// Range checks; errors name the field (under `section`) and the allowed values.
    pub fn validate(&self, section: &str) -> Result<(), Error> {
        let bad = |f: &str, v: String, allowed: &str| {
            Err(Error::Config { field: format!("{section}.{f}"), value: v, allowed: allowed.into() })
        };
        for (f, v) in [
            ("t_forward", self.t_forward),
            ("t_perturb", self.t_perturb),
            ("forward_episodes_per_perturb", self.forward_episodes_per_perturb),
        ] {
            if v == 0 {
                return bad(f, "0".into(), "a positive integer");
            }
        }
        if !(self.bonus_scale.is_finite() && self.bonus_scale > 0.0) {
            return bad("bonus_scale", self.bonus_scale.to_string(), "a number > 0");
        }
        self.goals.validate(&format!("{section}.goals"), None)?;
        self.forward.validate(&format!("{section}.forward"))?;
        self.perturb.validate(&format!("{section}.perturb"))
    }
}
