//! The core shared by the one-policy algorithms (`random-goals`, `episodic`): a goal-conditioned
//! policy chasing goals drawn from the task's goal distribution, with its step and goal counters.

use serde::{Deserialize, Serialize};

use super::{GoalPolicy, GoalPolicyConfig};
use crate::{
    ActMode, AgentEvent, Error, GoalReward, Learner, Observation, Rng, TaskInfo, from_bytes, to_bytes,
};

/// One policy, its current goal from rho_g, env steps since that goal (`t`) and goals drawn (`k`).
pub(crate) struct GoalChaser {
    task: TaskInfo,
    pub(crate) policy: GoalPolicy,
    rng: Rng,
    pub(crate) goal: Vec<f32>,
    pub(crate) t: u64,
    pub(crate) k: u64,
}

#[derive(Serialize, Deserialize)]
struct State {
    #[serde(with = "crate::checkpoint::bytes_b64")]
    policy: Vec<u8>,
    rng: Rng,
    goal: Vec<f32>,
    t: u64,
    k: u64,
}

impl GoalChaser {
    /// A chaser for `task`; `policy_rng` drives the policy's batches, `rng` the goals.
    pub(crate) fn new(
        cfg: GoalPolicyConfig,
        task: TaskInfo,
        learner: Box<dyn Learner>,
        policy_rng: Rng,
        rng: Rng,
    ) -> Self {
        let policy = GoalPolicy::new(cfg, learner, GoalReward::sparse(task.spec.success.clone()), policy_rng)
            .scoped("forward");
        let goal = vec![0.0; task.spec.goal_dim];
        Self { task, policy, rng, goal, t: 0, k: 0 }
    }

    /// Draws the next goal from rho_g and restarts the step counter; returns its event.
    pub(crate) fn new_goal(&mut self, how: &str) -> AgentEvent {
        self.goal = self.task.sample_goal(&mut self.rng).to_vec();
        self.k += 1;
        self.t = 0;
        AgentEvent::GoalSelected { iteration: self.k, goal: self.goal.clone(), score: None, how: how.into() }
    }

    /// The exploring action for the current goal.
    pub(crate) fn act(&mut self, obs: &Observation, action: &mut [f32]) {
        self.policy.act(&obs.state, &self.goal, ActMode::Explore, action);
    }

    /// The deployed policy's action for any goal.
    pub(crate) fn act_greedy(&mut self, state: &[f32], goal: &[f32], action: &mut [f32]) {
        self.policy.act(state, goal, ActMode::Greedy, action);
    }

    /// Checkpoint bytes.
    pub(crate) fn save_state(&self) -> Result<Vec<u8>, Error> {
        Ok(to_bytes(&State {
            policy: self.policy.save_state()?,
            rng: self.rng.clone(),
            goal: self.goal.clone(),
            t: self.t,
            k: self.k,
        })?)
    }

    /// Restores [`GoalChaser::save_state`].
    pub(crate) fn load_state(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let s: State = from_bytes(bytes)?;
        self.policy.load_state(&s.policy)?;
        (self.rng, self.goal, self.t, self.k) = (s.rng, s.goal, s.t, s.k);
        Ok(())
    }
}
