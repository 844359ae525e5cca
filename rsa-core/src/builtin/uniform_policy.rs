//! The uniform random policy: actions uniform in `[-1, 1]^A`; greedy mode returns the mean, 0.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::{
    ActMode, Checkpoint, Learner, ModelError, Policy, Rng, Stats, TransitionBatch, from_bytes, stream,
    to_bytes,
};

/// Configuration of the [`UniformPolicy`] (it has no parameters of its own).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UniformPolicyConfig {}

impl UniformPolicyConfig {
    /// Builds the policy for the given dimensions.
    pub fn init(&self, state_dim: usize, goal_dim: usize, action_dim: usize, seed: u64) -> UniformPolicy {
        UniformPolicy { state_dim, goal_dim, action_dim, rng: stream(seed, "uniform_policy") }
    }
}

/// Uniform random actions. As a [`Learner`] it learns nothing (the random-walk baseline).
#[derive(Debug, Clone)]
pub struct UniformPolicy {
    state_dim: usize,
    goal_dim: usize,
    action_dim: usize,
    rng: Rng,
}

impl Checkpoint for UniformPolicy {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        to_bytes(&self.rng)
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        self.rng = from_bytes(bytes)?;
        Ok(())
    }
}

impl Policy for UniformPolicy {
    fn state_dim(&self) -> usize {
        self.state_dim
    }
    fn goal_dim(&self) -> usize {
        self.goal_dim
    }
    fn action_dim(&self) -> usize {
        self.action_dim
    }
    fn act_batch(&mut self, _states: &[f32], _goals: &[f32], mode: ActMode, actions: &mut [f32]) {
        match mode {
            ActMode::Explore => actions.iter_mut().for_each(|a| *a = self.rng.random_range(-1.0..=1.0)),
            ActMode::Greedy => actions.fill(0.0),
        }
    }
}

impl Learner for UniformPolicy {
    fn update(&mut self, _batch: &TransitionBatch) -> Result<Stats, ModelError> {
        Ok(Stats::new())
    }
    fn batch_size(&self) -> usize {
        1
    }
    fn q_value(&mut self, _s: &[f32], _g: &[f32], _a: &[f32], _out: &mut [f32]) -> Result<(), ModelError> {
        Err(ModelError::Unsupported("q_value of the uniform policy"))
    }
}
