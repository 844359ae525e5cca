//! The naive reset-free baseline: one goal-conditioned policy chasing goals drawn from the task's
//! goal distribution, a new goal every `horizon` steps or on success; no reset policy, no
//! curriculum. It needs the supervisor whenever it falls into a trap.

use serde::{Deserialize, Serialize};

use super::GoalPolicyConfig;
use super::goal_chaser::GoalChaser;
use crate::{Agent, Error, Feedback, Learner, Observation, Phase, ResetCause, Rng, StepRecord, TaskInfo};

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
    chaser: GoalChaser,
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
        let policy_rng = crate::stream(rand_u64(&mut rng), "policy");
        let chaser = GoalChaser::new(cfg.policy.clone(), task, learner, policy_rng, rng);
        Ok(Self { cfg, chaser })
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
        self.chaser.act(obs, action);
        Ok(())
    }
    fn observe(&mut self, s: StepRecord<'_>) -> Result<Feedback, Error> {
        let mut fb = Feedback::default();
        let c = &mut self.chaser;
        let (stats, reached) = c.policy.learn_goal_step(&s, &c.goal)?;
        fb.stats = stats;
        c.t += 1;
        if reached || c.t >= self.cfg.horizon {
            c.policy.end_rollout();
            fb.phase_ended = true;
            fb.events.push(c.new_goal("random"));
        }
        Ok(fb)
    }
    fn on_manual_reset(&mut self, _obs: &Observation, _cause: &ResetCause) -> Result<(), Error> {
        self.chaser.policy.end_rollout();
        self.chaser.new_goal("random");
        Ok(())
    }
    fn act_greedy(&mut self, state: &[f32], goal: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.chaser.act_greedy(state, goal, action);
        Ok(())
    }
    fn save_state(&self) -> Result<Vec<u8>, Error> {
        self.chaser.save_state()
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), Error> {
        self.chaser.load_state(bytes)
    }
}
