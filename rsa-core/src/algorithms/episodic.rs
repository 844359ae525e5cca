//! EARL's oracle, the episodic protocol of ordinary RL: one goal-conditioned policy, a reset to
//! rho_0 and a new goal from rho_g every `horizon` env steps (GR's episode length), the resets
//! counted apart from manual ones ([`ResetCause::EpisodeEnd`]). Not a reset-free algorithm: the
//! yardstick a learner is checked against (e.g. SB3 + HER on GR's tasks, `../shared/PEERS.md`).

use serde::{Deserialize, Serialize};

use super::GoalPolicyConfig;
use super::goal_chaser::GoalChaser;
use crate::{Agent, Error, Feedback, Learner, Observation, Phase, ResetCause, StepRecord, TaskInfo};

/// Configuration of [`Episodic`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodicConfig {
    /// Env steps per episode; reaching the goal does not end it, as in GR (default: 50, GR's
    /// HandReach; 100 for the point maze's forward horizon).
    pub horizon: u64,
    /// The policy's buffer and update schedule (HER future, k = 4).
    pub policy: GoalPolicyConfig,
}

impl Default for EpisodicConfig {
    fn default() -> Self {
        Self { horizon: 50, policy: GoalPolicyConfig::default() }
    }
}

/// See the module docs.
pub struct Episodic {
    cfg: EpisodicConfig,
    chaser: GoalChaser,
}

impl Episodic {
    /// The oracle for `task` with `learner`; `seed` drives goals and batches.
    pub fn new(
        cfg: EpisodicConfig,
        task: TaskInfo,
        learner: Box<dyn Learner>,
        seed: u64,
    ) -> Result<Self, Error> {
        cfg.policy.validate("algorithm.policy")?;
        if cfg.horizon == 0 {
            return Err(Error::Config {
                field: "algorithm.horizon".into(),
                value: "0".into(),
                allowed: "a positive integer (env steps per episode)".into(),
            });
        }
        let (policy_rng, rng) = (crate::stream(seed, "episodic/policy"), crate::stream(seed, "episodic"));
        Ok(Self { chaser: GoalChaser::new(cfg.policy.clone(), task, learner, policy_rng, rng), cfg })
    }

    /// Episodes begun.
    pub fn episodes(&self) -> u64 {
        self.chaser.k
    }
}

impl Agent for Episodic {
    fn name(&self) -> &str {
        "episodic"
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
        let (stats, _reached) = c.policy.learn_goal_step(&s, &c.goal)?;
        fb.stats = stats;
        c.t += 1;
        if c.t >= self.cfg.horizon {
            fb.phase_ended = true;
            fb.episode_reset = true;
        }
        Ok(fb)
    }
    /// Every reset (the episode clock's, the initial one, or a manual one after a trap) starts a
    /// new episode with a new goal from rho_g.
    fn on_manual_reset(&mut self, _obs: &Observation, _cause: &ResetCause) -> Result<(), Error> {
        self.chaser.policy.end_rollout();
        self.chaser.new_goal("episode");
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
