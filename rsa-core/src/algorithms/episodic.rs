//! EARL's oracle, the episodic protocol of ordinary RL: one goal-conditioned policy, a reset to
//! rho_0 and a new goal from rho_g every `horizon` env steps (GR's episode length), the resets
//! counted apart from manual ones ([`ResetCause::EpisodeEnd`]). Not a reset-free algorithm: the
//! yardstick a learner is checked against (e.g. SB3 + HER on GR's tasks, `../shared/PEERS.md`).

use serde::{Deserialize, Serialize};

use super::{GoalPolicy, GoalPolicyConfig};
use crate::{
    ActMode, Agent, Error, Feedback, GoalReward, Learner, Observation, Phase, ResetCause, Rng, StepRecord,
    TaskInfo, from_bytes, to_bytes,
};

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
        let reward = GoalReward::sparse(task.spec.success.clone());
        let policy =
            GoalPolicy::new(cfg.policy.clone(), learner, reward, crate::stream(seed, "episodic/policy"));
        let goal = vec![0.0; task.spec.goal_dim];
        Ok(Self { cfg, task, policy, rng: crate::stream(seed, "episodic"), goal, t: 0, k: 0 })
    }

    /// Episodes begun.
    pub fn episodes(&self) -> u64 {
        self.k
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
        self.policy.act(&obs.state, &self.goal, ActMode::Explore, action);
        Ok(())
    }
    fn observe(&mut self, s: StepRecord<'_>) -> Result<Feedback, Error> {
        let mut fb = Feedback::default();
        let (stats, _reached) = self.policy.learn_goal_step(&s, &self.goal)?;
        fb.stats = stats;
        self.t += 1;
        if self.t >= self.cfg.horizon {
            fb.phase_ended = true;
            fb.episode_reset = true;
        }
        Ok(fb)
    }
    /// Every reset (the episode clock's, the initial one, or a manual one after a trap) starts a
    /// new episode with a new goal from rho_g.
    fn on_manual_reset(&mut self, _obs: &Observation, _cause: &ResetCause) -> Result<(), Error> {
        self.policy.end_rollout();
        self.goal = self.task.sample_goal(&mut self.rng).to_vec();
        self.t = 0;
        self.k += 1;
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
