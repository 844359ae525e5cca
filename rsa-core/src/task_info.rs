//! What an algorithm may know about its task without touching the env: the spec, a sample of
//! the goal distribution rho_g, and the nominal start (for baselines that assume one).

use rand::RngExt;

use crate::{Env, EnvSpec, Rng};

/// Task knowledge handed to algorithms at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskInfo {
    /// The task's spec.
    pub spec: EnvSpec,
    /// `n x goal_dim` goals drawn from rho_g once, with a fixed seed.
    pub goal_pool: Vec<f32>,
    /// The nominal start state.
    pub nominal_start: Vec<f32>,
    /// Achieved goal of the nominal start.
    pub nominal_goal: Vec<f32>,
}

impl TaskInfo {
    /// Draws `n` goals from `env`'s goal distribution.
    pub fn from_env(env: &dyn Env, n: usize, rng: &mut Rng) -> Self {
        let spec = env.spec().clone();
        let mut goal_pool = Vec::with_capacity(n * spec.goal_dim);
        for _ in 0..n.max(1) {
            goal_pool.extend(env.sample_goal(rng));
        }
        let nominal_start = env.nominal_start();
        let mut nominal_goal = vec![0.0; spec.goal_dim];
        env.achieved_goal_of(&nominal_start, &mut nominal_goal);
        Self { spec, goal_pool, nominal_start, nominal_goal }
    }

    /// A goal drawn uniformly from the pool.
    pub fn sample_goal(&self, rng: &mut Rng) -> &[f32] {
        let d = self.spec.goal_dim;
        let n = self.goal_pool.len() / d;
        let i = rng.random_range(0..n);
        &self.goal_pool[i * d..(i + 1) * d]
    }
}
