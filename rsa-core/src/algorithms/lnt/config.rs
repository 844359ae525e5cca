//! LNT's configuration: horizons, the early-abort threshold `q_min`, the reset-attempt budget
//! `N`, the reset reward's scale and the goal schedule (single goal or `-MG`).

use serde::{Deserialize, Serialize};

use super::GoalSchedule;
use crate::algorithms::GoalPolicyConfig;
use crate::{Error, Relabel};

/// LNT's early-abort threshold on the reset critic `Q_reset(s, g_0, a)` (rewards <= 0, so `Q <= 0`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum QMin {
    /// Abort when `Q_reset < value`, in units of the reset reward.
    Absolute {
        /// The threshold.
        value: f32,
    },
    /// Abort when `Q_reset < factor x q`, `q` a running quantile of `Q_reset` over reset-buffer
    /// pairs (no abort while `q` is unknown or not negative).
    Relative {
        /// Multiple of the quantile (default: 2.0).
        factor: f32,
        /// Which quantile (default: 0.5, the median).
        quantile: f32,
    },
}

/// Configuration of [`Lnt`](super::Lnt). Defaults are for the point maze.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LntConfig {
    /// Forward episode horizon (default: 100).
    pub t_forward: u64,
    /// Env steps of one reset attempt (default: 100).
    pub t_reset: u64,
    /// Early abort: a forward action `a` in `s` is aborted when the reset critic
    /// `Q_reset(s, g_0, a) < q_min` (default: relative, 2 x the running median of `Q_reset` over
    /// reset-buffer pairs, calibrated as RSA's `lambda3`: the scale of `Q_reset` depends on the
    /// task, the reward and the discount; an absolute -20 never fired in the first build).
    pub q_min: QMin,
    /// Env steps between re-estimates of the `Q_reset` quantile (default: 500).
    pub q_quantile_every: u64,
    /// Env steps before the reset critic may abort anything (default: 2000).
    pub q_warmup: u64,
    /// Failed reset attempts in a row before LNT asks for a manual reset, its `N` (default: 2).
    pub max_reset_attempts: u32,
    /// Scale of the task-specific reset reward `-scale * min(1, ||m(s') - m(s_0)|| / d_max)`,
    /// `d_max` the diagonal of the goal box (default: 10.0). At 1.0 the reward a step closer earns
    /// is too small against SAC's entropy term: the reset policy crept toward the start and ran
    /// out of time, and 2/3 of LNT's manual resets on PointIMaze-Trap were its own rule (77.0
    /// resets per run against 15.6 at 10.0, 5 seeds; docs/results.md, "LNT's reset reward scale").
    pub reset_reward_scale: f32,
    /// **Privileged** trap term of the reset reward: `-privileged_trap_penalty` more per step
    /// whose next state is irreversible, read from the task's ground truth through
    /// `Agent::privileged_irreversible` (default: 1.0, what a practitioner would hand-write beside
    /// the start-distance reward; 0 = the reset reward knows nothing of the traps). The paper:
    /// LNT "leverages privileged information about irreversible states in the form of reset reward
    /// functions"; no other algorithm gets it.
    pub privileged_trap_penalty: f32,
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
            q_min: QMin::Relative { factor: 2.0, quantile: 0.5 },
            q_quantile_every: 500,
            q_warmup: 2000,
            max_reset_attempts: 2,
            reset_reward_scale: 10.0,
            privileged_trap_penalty: 1.0,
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
        match self.q_min {
            QMin::Absolute { value } if !value.is_finite() => {
                return bad("q_min.value", value.to_string(), "a finite number");
            }
            QMin::Relative { factor, quantile } => {
                if !(factor.is_finite() && factor >= 1.0) {
                    return bad(
                        "q_min.factor",
                        factor.to_string(),
                        "a number >= 1 (Q_reset <= 0: abort well below the typical value)",
                    );
                }
                if !(0.0..=1.0).contains(&quantile) {
                    return bad("q_min.quantile", quantile.to_string(), "a number in [0, 1]");
                }
            }
            QMin::Absolute { .. } => {}
        }
        if self.q_quantile_every == 0 {
            return bad("q_quantile_every", "0".into(), "a positive integer");
        }
        if !(self.privileged_trap_penalty.is_finite() && self.privileged_trap_penalty >= 0.0) {
            return bad("privileged_trap_penalty", self.privileged_trap_penalty.to_string(), "a number >= 0");
        }
        if !(self.reset_reward_scale.is_finite() && self.reset_reward_scale > 0.0) {
            return bad("reset_reward_scale", self.reset_reward_scale.to_string(), "a number > 0");
        }
        self.goals.validate(&format!("{section}.goals"), None)?;
        self.forward.validate(&format!("{section}.forward"))?;
        self.reset.validate(&format!("{section}.reset"))
    }
}
