//! The evaluator: a fixed, seeded set of `(initial, goal)` episodes on its own env instance.

use serde::{Deserialize, Serialize};

use crate::{Agent, Env, Episode, Error, stream};

/// Configuration of the [`Evaluator`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluatorConfig {
    /// Number of fixed episodes (default: 50).
    pub episodes: usize,
    /// Env steps per episode (default: 100).
    pub horizon: usize,
    /// Seed drawing the episodes, independent of the run seed (default: 12345).
    pub seed: u64,
}

impl Default for EvaluatorConfig {
    fn default() -> Self {
        Self { episodes: 50, horizon: 100, seed: 12345 }
    }
}

/// Outcome of one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvalResult {
    /// Fraction of episodes that reached their goal.
    pub success_rate: f64,
    /// Mean distance to the goal at episode end.
    pub final_distance: f64,
}

/// Runs the deployed forward policy greedily on the fixed episode set.
pub struct Evaluator {
    env: Box<dyn Env>,
    episodes: Vec<Episode>,
    horizon: usize,
}

impl Evaluator {
    /// Draws the fixed episode set from `env`'s distributions with `cfg.seed`.
    pub fn new(env: Box<dyn Env>, cfg: &EvaluatorConfig) -> Self {
        let mut rng = stream(cfg.seed, "evaluator/episodes");
        let episodes = (0..cfg.episodes).map(|_| env.sample_episode(&mut rng)).collect();
        Self { env, episodes, horizon: cfg.horizon }
    }

    /// The fixed episodes.
    pub fn episodes(&self) -> &[Episode] {
        &self.episodes
    }

    /// Runs every episode once with `agent.act_greedy`. A physics blow-up fails the episode.
    pub fn evaluate(&mut self, agent: &mut dyn Agent) -> Result<EvalResult, Error> {
        let spec = self.env.spec().clone();
        let mut obs = crate::Observation::zeros(&spec);
        let (mut unit, mut action) = (vec![0.0; spec.action_dim], vec![0.0; spec.action_dim]);
        let (mut successes, mut dist_sum) = (0usize, 0.0f64);
        for ep in &self.episodes {
            self.env.set_state(&ep.initial_state)?;
            let mut reached = false;
            for _ in 0..self.horizon {
                self.env.observe_into(&mut obs.state, &mut obs.achieved_goal);
                if spec.success.is_success(&obs.achieved_goal, &ep.goal) {
                    reached = true;
                    break;
                }
                agent.act_greedy(&obs.state, &ep.goal, &mut unit)?;
                spec.map_action(&unit, &mut action);
                if self.env.step(&action).is_err() {
                    break;
                }
            }
            self.env.observe_into(&mut obs.state, &mut obs.achieved_goal);
            reached |= spec.success.is_success(&obs.achieved_goal, &ep.goal);
            successes += usize::from(reached);
            dist_sum += f64::from(spec.success.distance(&obs.achieved_goal, &ep.goal));
        }
        let n = self.episodes.len().max(1) as f64;
        Ok(EvalResult { success_rate: successes as f64 / n, final_distance: dist_sum / n })
    }
}
