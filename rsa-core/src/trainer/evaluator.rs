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
        let (mut successes, mut dist_sum) = (0usize, 0.0f64);
        for ep in &self.episodes {
            let end = greedy_episode(self.env.as_mut(), agent, &ep.initial_state, &ep.goal, self.horizon)?;
            successes += usize::from(end.reached);
            dist_sum += f64::from(end.final_distance);
        }
        let n = self.episodes.len().max(1) as f64;
        Ok(EvalResult { success_rate: successes as f64 / n, final_distance: dist_sum / n })
    }
}

/// How one [`greedy_episode`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeEnd {
    /// The goal was reached (before a step, or at the end).
    pub reached: bool,
    /// Distance from the final achieved goal to the goal.
    pub final_distance: f32,
}

/// One episode of the deployed forward policy: `env` put into `initial_state`, then up to
/// `horizon` steps of `agent.act_greedy` toward `goal` (actions mapped by `EnvSpec::map_action`),
/// stopping once the goal is reached or the physics blows up. The evaluator's episode, also used
/// by diagnostics (`rsa diagnose`) on their own env instance.
pub fn greedy_episode(
    env: &mut dyn Env,
    agent: &mut dyn Agent,
    initial_state: &[f32],
    goal: &[f32],
    horizon: usize,
) -> Result<EpisodeEnd, Error> {
    let spec = env.spec().clone();
    let mut obs = crate::Observation::zeros(&spec);
    let (mut unit, mut action) = (vec![0.0; spec.action_dim], vec![0.0; spec.action_dim]);
    env.set_state(initial_state)?;
    let mut reached = false;
    for _ in 0..horizon {
        env.observe_into(&mut obs.state, &mut obs.achieved_goal);
        if spec.success.is_success(&obs.achieved_goal, goal) {
            reached = true;
            break;
        }
        agent.act_greedy(&obs.state, goal, &mut unit)?;
        spec.map_action(&unit, &mut action);
        if env.step(&action).is_err() {
            break;
        }
    }
    env.observe_into(&mut obs.state, &mut obs.achieved_goal);
    reached |= spec.success.is_success(&obs.achieved_goal, goal);
    Ok(EpisodeEnd { reached, final_distance: spec.success.distance(&obs.achieved_goal, goal) })
}
