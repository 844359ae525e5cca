//! The supervisor: the stand-in for the human, the only caller of `Env::manual_reset`.

use serde::{Deserialize, Serialize};

use crate::{Env, EnvError, ResetCause, Rng};

/// Configuration of the [`Supervisor`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupervisorConfig {
    /// Env steps the agent may stay irreversible before a manual reset (default: 50).
    pub patience: u64,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        Self { patience: 50 }
    }
}

/// Watches ground-truth irreversibility and performs, counts and reports manual resets.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Supervisor {
    cfg: SupervisorConfig,
    rng: Rng,
    irreversible_for: u64,
    manual_resets: u64,
    by_cause: Vec<(String, u64)>,
    /// Resets by an episodic algorithm's clock ([`ResetCause::EpisodeEnd`]), not manual resets.
    episode_resets: u64,
}

impl Supervisor {
    /// A supervisor drawing reset states from `rng`.
    pub fn new(cfg: SupervisorConfig, rng: Rng) -> Self {
        Self { cfg, rng, irreversible_for: 0, manual_resets: 0, by_cause: vec![], episode_resets: 0 }
    }

    /// Manual resets performed so far (the initial placement is not counted).
    pub fn manual_resets(&self) -> u64 {
        self.manual_resets
    }

    /// Resets at the end of an episodic algorithm's episodes (not counted as manual resets).
    pub fn episode_resets(&self) -> u64 {
        self.episode_resets
    }

    /// Counts per cause, e.g. `[("irreversible", 3)]`.
    pub fn by_cause(&self) -> &[(String, u64)] {
        &self.by_cause
    }

    /// Decides after an env step whether the human must step in: the env has been irreversible for
    /// `patience` steps, or the phase ended while irreversible.
    pub fn needs_reset(&mut self, env: &dyn Env, phase_ended: bool) -> bool {
        if env.is_irreversible() {
            self.irreversible_for += 1;
            self.irreversible_for >= self.cfg.patience || phase_ended
        } else {
            self.irreversible_for = 0;
            false
        }
    }

    /// The cause of a manual reset an agent's own rule asks for: a rule that fires while the agent
    /// is in a trap is a trap fall (the human had to step in anyway), so the count by cause stays
    /// the same for every algorithm.
    pub fn cause_of_rule(&self, env: &dyn Env, rule: String) -> ResetCause {
        if env.is_irreversible() { ResetCause::Irreversible } else { ResetCause::AlgorithmRule(rule) }
    }

    /// Performs a manual reset; counts it unless it is the initial placement. Returns the key it
    /// was counted under ([`cause_key`], with the env's [`Env::irreversible_kind`] before the
    /// reset for an irreversible one).
    pub fn manual_reset(&mut self, env: &mut dyn Env, cause: &ResetCause) -> Result<String, EnvError> {
        let key = cause_key(cause, env.irreversible_kind());
        env.manual_reset(&mut self.rng)?;
        self.irreversible_for = 0;
        if *cause == ResetCause::EpisodeEnd {
            self.episode_resets += 1;
        } else if *cause != ResetCause::Initial {
            self.manual_resets += 1;
            match self.by_cause.iter_mut().find(|(k, _)| *k == key) {
                Some(e) => e.1 += 1,
                None => self.by_cause.push((key.clone(), 1)),
            }
        }
        Ok(key)
    }
}

/// Short name of a cause for counters and logs: `irreversible`, or `irreversible:KIND` when the
/// task names the kind (`kind`, from [`Env::irreversible_kind`]; ignored for other causes).
pub fn cause_key(cause: &ResetCause, kind: Option<&str>) -> String {
    match cause {
        ResetCause::Irreversible => {
            kind.map_or_else(|| "irreversible".into(), |k| format!("irreversible:{k}"))
        }
        ResetCause::PhysicsBlowUp => "physics_blow_up".into(),
        ResetCause::AlgorithmRule(r) => format!("rule:{r}"),
        ResetCause::Initial => "initial".into(),
        ResetCause::EpisodeEnd => "episode_end".into(),
    }
}

/// True for the key of a reset from an irreversible state, whatever its kind ([`cause_key`]).
pub fn is_irreversible_cause(key: &str) -> bool {
    key == "irreversible" || key.starts_with("irreversible:")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_irreversible_cause_is_keyed_by_its_kind_and_still_reads_as_irreversible() {
        assert_eq!(cause_key(&ResetCause::Irreversible, None), "irreversible");
        assert_eq!(cause_key(&ResetCause::Irreversible, Some("flip")), "irreversible:flip");
        let rule = ResetCause::AlgorithmRule("lnt_reset_failed".into());
        assert_eq!(
            cause_key(&rule, Some("flip")),
            "rule:lnt_reset_failed",
            "the kind is the trap's, not the rule's"
        );
        assert!(is_irreversible_cause("irreversible") && is_irreversible_cause("irreversible:trap"));
        assert!(
            !is_irreversible_cause("rule:lnt_reset_failed") && !is_irreversible_cause("irreversible_ish")
        );
    }
}
