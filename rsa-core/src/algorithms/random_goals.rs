//! The naive reset-free baseline: one goal-conditioned policy chasing goals drawn from the task's
//! goal distribution, a new goal every `horizon` steps or on success; no reset policy, no
//! curriculum. It needs the supervisor whenever it falls into a trap.

use serde::{Deserialize, Serialize};

use super::{GoalPolicy, GoalPolicyConfig};
use crate::{
    ActMode, Agent, AgentEvent, Error, Feedback, GoalReward, Learner, Observation, Phase, ResetCause, Rng,
    StepRecord, TaskInfo, from_bytes, to_bytes,
};

/// Configuration of [`RandomGoals`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomGoalsConfig {
    /// Env steps per goal (default: 100).
    pub horizon: u64,
    /// The policy's buffer and update schedule.
    pub policy: GoalPolicyConfig,
}

impl Default for RandomGoalsConfig {
    fn default() -> Self {
        Self { horizon: 100, policy: GoalPolicyConfig::default() }
    }
}

/// See the module docs.
pub struct RandomGoals {
    cfg: RandomGoalsConfig,
    task: TaskInfo,
    policy: GoalPolicy,
    rng: Rng,
    goal: Vec<f32>,
    t: u64,
    k: u64,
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

impl RandomGoals {
    /// A new agent for `spec` with `learner`; `rng` draws goals and batches.
    pub fn new(
        cfg: RandomGoalsConfig,
        task: TaskInfo,
        learner: Box<dyn Learner>,
        mut rng: Rng,
    ) -> Result<Self, Error> {
        cfg.policy.validate("algorithm.policy")?;
        if cfg.horizon == 0 {
            return Err(Error::Config {
                field: "algorithm.horizon".into(),
                value: "0".into(),
                allowed: "a positive integer".into(),
            });
        }
        let policy = GoalPolicy::new(
            cfg.policy.clone(),
            learner,
            GoalReward::sparse(task.spec.success.clone()),
            crate::stream(rand_u64(&mut rng), "policy"),
        );
        Ok(Self { goal: vec![0.0; task.spec.goal_dim], cfg, task, policy, rng, t: 0, k: 0 })
    }

    fn new_goal(&mut self, fb: &mut Feedback) {
        self.goal = self.task.sample_goal(&mut self.rng).to_vec();
        self.k += 1;
        self.t = 0;
        fb.events.push(AgentEvent::GoalSelected {
            iteration: self.k,
            goal: self.goal.clone(),
            score: None,
            how: "random".into(),
        });
    }
}

fn rand_u64(rng: &mut Rng) -> u64 {
    use rand::Rng as _;
    rng.next_u64()
}

impl Agent for RandomGoals {
    fn name(&self) -> &str {
        "random-goals"
    }
    fn phase(&self) -> Phase {
        Phase::Forward
    }
    fn act(&mut self, obs: &Observation, action: &mut [f32]) -> Result<(), Error> {
        self.policy.act(&obs.state, &self.goal, ActMode::Explore, action);
        Ok(())
    }
    fn observe(&mut self, s: StepRecord<'_>) -> Result<Feedback, Error> {
        let mut fb = Feedback::default();
        let (stats, reached) = self.policy.learn_goal_step(&s, &self.goal)?;
        fb.stats = stats;
        self.t += 1;
        if reached || self.t >= self.cfg.horizon {
            self.policy.end_rollout();
            fb.phase_ended = true;
            self.new_goal(&mut fb);
        }
        Ok(fb)
    }
    fn on_manual_reset(&mut self, _obs: &Observation, _cause: &ResetCause) -> Result<(), Error> {
        self.policy.end_rollout();
        let mut fb = Feedback::default();
        self.new_goal(&mut fb);
        Ok(())
    }
    fn act_greedy(&mut self, state: &[f32], goal: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.policy.act(state, goal, ActMode::Greedy, action);
        Ok(())
    }
    fn save_state(&self) -> Result<Vec<u8>, Error> {
        Ok(to_bytes(&State {
            policy: self.policy.save_state()?,
            rng: self.rng.clone(),
            goal: self.goal.clone(),
            t: self.t,
            k: self.k,
        })?)
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let s: State = from_bytes(bytes)?;
        self.policy.load_state(&s.policy)?;
        (self.rng, self.goal, self.t, self.k) = (s.rng, s.goal, s.t, s.k);
        Ok(())
    }
}
