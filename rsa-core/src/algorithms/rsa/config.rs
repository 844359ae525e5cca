//! RSA's configuration: the paper's thresholds and horizons plus our documented decisions.

use serde::{Deserialize, Serialize};

use crate::algorithms::GoalPolicyConfig;
use crate::{Error, Relabel};

/// The irreversibility threshold `lambda3` of Alg. 1 line 18.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum AbortThreshold {
    /// Abort when `psi(s, a) <= value`.
    Absolute {
        /// The threshold.
        value: f32,
    },
    /// Abort when `psi(s, a) <= fraction * q`, `q` a running quantile of `psi` on the reset
    /// buffer (the scale of `psi` depends on the task).
    Relative {
        /// Fraction of the quantile (default: 0.1).
        fraction: f32,
        /// Which quantile (default: 0.5, the median).
        quantile: f32,
    },
}

/// Configuration of [`Rsa`](super::Rsa). Defaults are for the point maze.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RsaConfig {
    /// Lower edge of the informative band (default: 0.2).
    pub lambda1: f32,
    /// Upper edge of the informative band (default: 0.8).
    pub lambda2: f32,
    /// Irreversibility threshold (default: relative, 0.1 x running median of psi).
    pub lambda3: AbortThreshold,
    /// Forward phase horizon `T_forward` (default: 100).
    pub t_forward: u64,
    /// Reset phase horizon `T_reset` (default: 100).
    pub t_reset: u64,
    /// Capacity of the reservoir of achieved goals `G` (default: 1024).
    pub candidate_capacity: usize,
    /// Candidates scored per goal selection, drawn from the reservoir (default: 128).
    pub candidates_scored: usize,
    /// Goals from the task's distribution added to each scoring round (default: 32).
    pub task_goals_scored: usize,
    /// States from `B_r` averaged in the Eq. 1 score (default: 64).
    pub score_states: usize,
    /// Probability of an exploration iteration (after the failure-endpoint rule): a goal drawn
    /// uniformly among the scored candidates instead of from the informative set, pursued from
    /// where the agent stands, with no reset phase (default: 0.0, the paper's Eq. 1 and 2). Our
    /// addition: pairs `I` rates below `lambda1` are otherwise never tried, so `I` never learns
    /// that they have become reachable (docs/algorithm.md).
    pub goal_exploration: f32,
    /// A control, not RSA (default: false): whenever a forward rollout ends (success,
    /// `T_forward` or a `psi` abort), the env is reset to rho_0 by the clock, as the episodic
    /// oracle's are (counted apart from manual resets), and the next rollout starts there with
    /// no reset phase. Goals, `I`, `psi` and its aborts stay RSA's, so a run with it tells the
    /// reset-free starts apart from the curriculum's goals when RSA learns less than the oracle.
    pub episodic_resets: bool,
    /// Upper bound of `psi`'s feature: `phi = min(||m(s') - m(s)||, phi_clip)` (default: unset,
    /// the paper's `phi`). A variant, not RSA's default: unbounded, the one large move into a
    /// trap (the hand's cube falling 0.35 m) raises `psi` just before the trap, so `psi` can only
    /// mark the trap once inside; bounded, every step that moves `m` counts alike and a state a
    /// few steps from the trap has a short future of movement, i.e. low `psi` (docs/algorithm.md).
    /// Measured once (HandManipulate, 0.01 with SF gamma 0.99): the LSTD fit broke; off by default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi_clip: Option<f32>,
    /// Reward penalty of an aborted forward action and of reset actions judged irreversible
    /// (default: 5.0).
    pub penalty: f32,
    /// The penalty of reset actions judged irreversible, when it should differ from `penalty`
    /// (default: unset, i.e. `penalty`; 0 leaves the reset policy's reward to the explorer).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reset_penalty: Option<f32>,
    /// Env steps before `psi` may abort anything (default: 2000).
    pub sf_warmup: u64,
    /// Env steps between SF trainings (default: 1 for minibatch models; window models refit
    /// at `sf_refit_every`).
    pub sf_train_every: u64,
    /// Env steps between window refits of SF models that ask for a window (default: 500).
    pub sf_refit_every: u64,
    /// Env steps between re-estimates of the psi quantile (default: 500).
    pub psi_quantile_every: u64,
    /// Capacity of the labelled `(s, g, e)` set `B_f` for `I` (default: 50000).
    pub sie_capacity: usize,
    /// Env steps between SIE trainings (default: 1 for minibatch models).
    pub sie_train_every: u64,
    /// Env steps between window refits of SIE models that ask for a window (default: 500).
    pub sie_refit_every: u64,
    /// Labelled pairs before the SIE is first trained (default: 500).
    pub sie_warmup: usize,
    /// Hindsight pairs `(s_t, m(s_{t'}), 1)`, `t' >= t`, added to `B_f` per state of a forward
    /// rollout (default: 1; 0 = the paper's labels only). See `end_forward`.
    pub sie_hindsight: usize,
    /// How far ahead a hindsight pair's goal may lie: `t' <= t + sie_hindsight_window` (default:
    /// 0 = anywhere in the rest of the rollout). A short window keeps early, meandering rollouts
    /// from calling far goals reachable.
    pub sie_hindsight_window: usize,
    /// Hindsight pairs `(s_t, m(s_{t'}), 1)`, `t' >= t`, per state of a reset rollout (default: 0;
    /// our addition, an option). The reset policy's exploration crosses pairs of places the
    /// curriculum never pairs; that they were crossed within `T_reset` says they are reachable.
    /// Not for a reset rollout the supervisor had to end. Window as `sie_hindsight_window`.
    pub sie_reset_hindsight: usize,
    /// Negative pairs `(s_t, g, 0)` per state of a forward rollout, `g` drawn uniformly from the
    /// candidate goals `G` (default: 0; our addition, an option): contrastive negative sampling, so
    /// that a pair of places no rollout ever connected gets the prior "unreachable" instead of
    /// the model's mean label.
    pub sie_random_negatives: usize,
    /// Share of a timed-out forward rollout's states, from its start, labelled `e = 0` for `I`
    /// (default: 1.0, the paper's Eq. 3: every state). A state late in a failed rollout had only
    /// the rest of the horizon left, so its failure says little about reaching `g_k` from it
    /// within a whole horizon, which is what `I` estimates; 0.5 labels only the first half.
    /// Reached and aborted rollouts label every state.
    pub sie_failure_prefix: f32,
    /// Whether a rollout `psi` aborted gives its states `e = 0` for `I` (default: true, an
    /// abort is a failure to reach `g_k`). With `false` it gives no Eq. 3 labels (its hindsight
    /// pairs stay): the abort stopped the policy, so whether it would have reached `g_k` is unknown.
    pub sie_label_aborts: bool,
    /// Scale of the explorer bonus in the reset reward (default: 1.0).
    pub bonus_scale: f32,
    /// Ablation switch: with `false`, goals and initial states are drawn uniformly (RSA w/o SIE).
    /// Set by the algorithm's name (`rsa-no-sie`), never read from or written to a config file,
    /// so that changing `kind` can never leave a component switched on or off by a stale key.
    #[serde(skip)]
    pub use_sie: bool,
    /// Ablation switch: with `false`, no abort and no penalty (RSA w/o SF). Set by the
    /// algorithm's name (`rsa-no-sf`), like `use_sie`.
    #[serde(skip)]
    pub use_sf: bool,
    /// Forward policy buffer and updates (HER future, k = 4).
    pub forward: GoalPolicyConfig,
    /// Reset policy buffer and updates (no relabelling: its reward is not goal-based).
    pub reset: GoalPolicyConfig,
}

impl Default for RsaConfig {
    fn default() -> Self {
        Self {
            lambda1: 0.2,
            lambda2: 0.8,
            lambda3: AbortThreshold::Relative { fraction: 0.1, quantile: 0.5 },
            t_forward: 100,
            t_reset: 100,
            candidate_capacity: 1024,
            candidates_scored: 128,
            task_goals_scored: 32,
            score_states: 64,
            goal_exploration: 0.0,
            episodic_resets: false,
            phi_clip: None,
            penalty: 5.0,
            reset_penalty: None,
            sf_warmup: 2000,
            sf_train_every: 1,
            sf_refit_every: 500,
            psi_quantile_every: 500,
            sie_capacity: 50_000,
            sie_train_every: 1,
            sie_refit_every: 500,
            sie_warmup: 500,
            sie_hindsight: 1,
            sie_hindsight_window: 0,
            sie_reset_hindsight: 0,
            sie_random_negatives: 0,
            sie_failure_prefix: 1.0,
            sie_label_aborts: true,
            bonus_scale: 1.0,
            use_sie: true,
            use_sf: true,
            forward: GoalPolicyConfig::default(),
            reset: GoalPolicyConfig { relabel: Relabel::None, ..GoalPolicyConfig::default() },
        }
    }
}

impl RsaConfig {
    /// Range checks; errors name the field (under `section`) and the allowed values.
    pub fn validate(&self, section: &str) -> Result<(), Error> {
        let bad = |f: &str, v: String, allowed: &str| {
            Err(Error::Config { field: format!("{section}.{f}"), value: v, allowed: allowed.into() })
        };
        if !(0.0 <= self.lambda1 && self.lambda1 < self.lambda2 && self.lambda2 <= 1.0) {
            return bad(
                "lambda1",
                format!("{} (lambda2 = {})", self.lambda1, self.lambda2),
                "0 <= lambda1 < lambda2 <= 1",
            );
        }
        match self.lambda3 {
            AbortThreshold::Absolute { value } if !value.is_finite() => {
                return bad("lambda3.value", value.to_string(), "a finite number");
            }
            AbortThreshold::Relative { fraction, quantile } => {
                if !(fraction.is_finite() && fraction >= 0.0) {
                    return bad("lambda3.fraction", fraction.to_string(), "a number >= 0");
                }
                if !(0.0..=1.0).contains(&quantile) {
                    return bad("lambda3.quantile", quantile.to_string(), "a number in [0, 1]");
                }
            }
            _ => {}
        }
        for (f, v) in [
            ("t_forward", self.t_forward),
            ("t_reset", self.t_reset),
            ("sf_train_every", self.sf_train_every),
            ("sf_refit_every", self.sf_refit_every),
            ("psi_quantile_every", self.psi_quantile_every),
            ("sie_train_every", self.sie_train_every),
            ("sie_refit_every", self.sie_refit_every),
        ] {
            if v == 0 {
                return bad(f, "0".into(), "a positive integer");
            }
        }
        for (f, v) in [
            ("candidate_capacity", self.candidate_capacity),
            ("candidates_scored", self.candidates_scored),
            ("score_states", self.score_states),
            ("sie_capacity", self.sie_capacity),
        ] {
            if v == 0 {
                return bad(f, "0".into(), "a positive integer");
            }
        }
        if !(self.penalty.is_finite() && self.penalty >= 0.0) {
            return bad("penalty", self.penalty.to_string(), "a number >= 0");
        }
        if let Some(c) = self.phi_clip.filter(|c| !(c.is_finite() && *c > 0.0)) {
            return bad("phi_clip", c.to_string(), "a number > 0 (or leave it out: the unbounded phi)");
        }
        if let Some(p) = self.reset_penalty.filter(|p| !(p.is_finite() && *p >= 0.0)) {
            return bad("reset_penalty", p.to_string(), "a number >= 0 (or leave it out: penalty)");
        }
        if !(self.sie_failure_prefix > 0.0 && self.sie_failure_prefix <= 1.0) {
            return bad("sie_failure_prefix", self.sie_failure_prefix.to_string(), "a number in (0, 1]");
        }
        if !(0.0..=1.0).contains(&self.goal_exploration) {
            return bad("goal_exploration", self.goal_exploration.to_string(), "a probability in [0, 1]");
        }
        if !(self.bonus_scale.is_finite() && self.bonus_scale >= 0.0) {
            return bad("bonus_scale", self.bonus_scale.to_string(), "a number >= 0");
        }
        self.forward.validate(&format!("{section}.forward"))?;
        self.reset.validate(&format!("{section}.reset"))
    }
}
