//! RSA (Robust and Scalable Autonomous RL), Algorithm 1 of the paper, as an [`Agent`].
//!
//! One iteration k: pick `g_k` with `get_informative_goal` (Eq. 1, [`goals`]); run the reset
//! policy until `lambda1 <= I(s_t, g_k) <= lambda2` (Eq. 2) or `T_reset` ([`reset_phase`]); run
//! the forward policy until success, `T_forward`, or the abort `psi(s_t, a_t) <= lambda3`
//! ([`forward_phase`]); label the rollout for `I` (Eq. 3) and train `psi` by TD (Eq. 4,
//! [`training`]). The trainer drives this one env step at a time: [`Agent::act`] is Algorithm 1's
//! control flow in one place (it settles the phase for `s_t`, begins iterations, aborts, and
//! draws `a_t`, with no learning), [`Agent::observe`] learns from the step, including what the
//! decisions of `act` owe ([`owed`]). `README.md` beside this file maps Algorithm 1's lines to the code;
//! docs/algorithm.md maps the whole algorithm to the paper, file by file.

pub mod bench;
mod candidates;
mod config;
mod forward_phase;
mod goals;
mod labels;
mod owed;
mod probe;
mod reset_phase;
#[cfg(all(test, feature = "testing"))]
mod tests;
mod training;

pub use candidates::Candidates;
pub use config::{AbortThreshold, RsaConfig};
pub use labels::LabelledPairs;

use serde::{Deserialize, Serialize};

use super::GoalPolicy;
use super::outbox::Outbox;
use crate::{
    ActMode, Agent, AgentProbe, Error, Explorer, Feedback, GoalReward, Learner, Observation, Phase,
    ReachabilityEstimator, ReplayBuffer, ResetCause, Rng, StepRecord, SuccessorFeatures, TaskInfo,
    TransitionDims, from_bytes, stream, to_bytes,
};

/// The pluggable parts of RSA.
pub struct RsaParts {
    /// `pi_f(a | s, g)`.
    pub forward: Box<dyn Learner>,
    /// `pi_r(a | s, g)`.
    pub reset: Box<dyn Learner>,
    /// `I(s, g)`.
    pub estimator: Box<dyn ReachabilityEstimator>,
    /// `psi^{pi_r}(s, a)`.
    pub successor_features: Box<dyn SuccessorFeatures>,
    /// The reset policy's intrinsic reward.
    pub explorer: Box<dyn Explorer>,
}

/// How the last forward rollout ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Outcome {
    /// Reached `g_k`.
    Reached,
    /// Ran out of `T_forward`, ending at this achieved goal.
    Failed { final_achieved: Vec<f32> },
    /// Aborted by `psi`, or ended by a manual reset.
    Aborted,
}

/// The loop state that is not a model: phase, goal, counters.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Cursor {
    phase: Phase,
    g_k: Vec<f32>,
    k: u64,
    /// Env steps in the current phase.
    t: u64,
    env_steps: u64,
    /// States of the running forward rollout (labelled for `I` at its end).
    rollout: Vec<f32>,
    /// Achieved goals `m(s_{t+1})` after each step of the running forward rollout (hindsight
    /// pairs for `I`).
    rollout_ag: Vec<f32>,
    last: Option<Outcome>,
    /// Running quantile of psi on `B_r` (for the relative `lambda3`).
    psi_ref: Option<f32>,
    /// Ablation without SIE: the reset phase's drawn length.
    reset_len: u64,
    out: Outbox,
    /// Model refits skipped after a numeric failure.
    numeric_failures: u64,
}

/// The RSA agent.
pub struct Rsa {
    cfg: RsaConfig,
    task: TaskInfo,
    pi_f: GoalPolicy,
    pi_r: GoalPolicy,
    sie: Box<dyn ReachabilityEstimator>,
    psi: Box<dyn SuccessorFeatures>,
    explorer: Box<dyn Explorer>,
    /// Labelled pairs for `I` (Eq. 3).
    b_f: LabelledPairs,
    /// Every transition with `phi = ||m(s') - m(s)||` as its reward, for `psi` (Eq. 4).
    sf_data: ReplayBuffer,
    candidates: Candidates,
    rng: Rng,
    cur: Cursor,
    /// The running reset rollout (kept only with `sie_reset_hindsight`).
    reset_rollout: ResetRollout,
    /// Learning decided by `act`, paid by the next `observe` (empty between steps).
    owed: owed::OwedLearning,
    scratch: training::Scratch,
}

/// The saved state: the layout of checkpoints written before `sie_reset_hindsight` existed, then
/// the running reset rollout. Postcard writes a nested struct as its fields in order, so `v1`
/// costs no bytes and an older checkpoint is exactly an [`RsaStateV1`].
#[derive(Serialize, Deserialize)]
struct RsaState {
    v1: RsaStateV1,
    reset_rollout: ResetRollout,
}

/// Everything of the saved state but the running reset rollout.
#[derive(Serialize, Deserialize)]
struct RsaStateV1 {
    #[serde(with = "crate::checkpoint::bytes_b64")]
    pi_f: Vec<u8>,
    #[serde(with = "crate::checkpoint::bytes_b64")]
    pi_r: Vec<u8>,
    #[serde(with = "crate::checkpoint::bytes_b64")]
    sie: Vec<u8>,
    #[serde(with = "crate::checkpoint::bytes_b64")]
    psi: Vec<u8>,
    #[serde(with = "crate::checkpoint::bytes_b64")]
    explorer: Vec<u8>,
    b_f: LabelledPairs,
    sf_data: ReplayBuffer,
    candidates: Candidates,
    rng: Rng,
    cur: Cursor,
    /// Visited states buffered for the next explorer update (up to its batch; lost before, so a
    /// resumed run's counts drifted from the uninterrupted run's).
    visited: Vec<f32>,
}

/// States of the running reset rollout and `m(s_{t+1})` after each of its steps, row-major.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct ResetRollout {
    states: Vec<f32>,
    achieved: Vec<f32>,
}

impl Rsa {
    /// RSA for `task` with the given parts; `seed` drives its own random choices.
    pub fn new(cfg: RsaConfig, task: TaskInfo, parts: RsaParts, seed: u64) -> Result<Self, Error> {
        cfg.validate("algorithm")?;
        let spec = &task.spec;
        let reward = GoalReward::sparse(spec.success.clone());
        let pi_f =
            GoalPolicy::new(cfg.forward.clone(), parts.forward, reward.clone(), stream(seed, "rsa/pi_f"))
                .scoped("forward");
        let pi_r =
            GoalPolicy::new(cfg.reset.clone(), parts.reset, reward, stream(seed, "rsa/pi_r")).scoped("reset");
        let dims = TransitionDims { state: spec.state_dim, goal: spec.goal_dim, action: spec.action_dim };
        let sf_data = ReplayBuffer::new(cfg.forward.buffer_capacity.min(100_000), dims);
        let cur = Cursor {
            phase: Phase::Reset,
            g_k: vec![0.0; spec.goal_dim],
            k: 0,
            t: 0,
            env_steps: 0,
            rollout: vec![],
            rollout_ag: vec![],
            last: None,
            psi_ref: None,
            reset_len: cfg.t_reset,
            out: Outbox::default(),
            numeric_failures: 0,
        };
        Ok(Self {
            b_f: LabelledPairs::new(spec.state_dim, spec.goal_dim, cfg.sie_capacity),
            candidates: Candidates::new(spec.goal_dim, cfg.candidate_capacity),
            scratch: training::Scratch::new(dims),
            sie: parts.estimator,
            psi: parts.successor_features,
            explorer: parts.explorer,
            rng: stream(seed, "rsa"),
            cfg,
            task,
            pi_f,
            pi_r,
            sf_data,
            cur,
            reset_rollout: ResetRollout::default(),
            owed: owed::OwedLearning::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &RsaConfig {
        &self.cfg
    }

    /// The goal `g_k` being pursued.
    pub fn goal(&self) -> &[f32] {
        &self.cur.g_k
    }

    /// Iterations begun.
    pub fn iteration(&self) -> u64 {
        self.cur.k
    }

    /// The estimator `I(s, g)` (for heatmaps).
    pub fn estimator_mut(&mut self) -> &mut dyn ReachabilityEstimator {
        self.sie.as_mut()
    }

    /// The successor features `psi` (for maps of irreversibility).
    pub fn successor_features_mut(&mut self) -> &mut dyn SuccessorFeatures {
        self.psi.as_mut()
    }

    /// The candidate goal reservoir `G`.
    pub fn candidates(&self) -> &Candidates {
        &self.candidates
    }

    /// Alg. 1 line 5: a new iteration begins with `g_k <- get_informative_goal(B_r, G, I)`.
    fn begin_iteration(&mut self, state: &[f32]) {
        self.cur.k += 1;
        let (g_k, score, how) = self.get_informative_goal(state);
        self.cur.g_k = g_k;
        self.cur.phase = Phase::Reset;
        self.cur.t = 0;
        // An exploration iteration pursues its goal from where the agent stands: the reset
        // phase would otherwise carry it to where `I` rates the goal informative, near the goal.
        // Under `episodic_resets` it starts from rho_0, where the clock put the agent.
        self.cur.reset_len =
            if how == "explore" || self.cfg.episodic_resets { 0 } else { self.draw_reset_len() };
        self.cur.out.goal_selected(self.cur.k, &self.cur.g_k, score, how);
    }

    /// Switches to phase `to` at `state`; `reported`: the phase's end already went to the
    /// trainer with the step that ended it.
    fn switch(&mut self, to: Phase, reason: &str, state: &[f32], reported: bool) {
        self.cur.out.switch_at(&mut self.cur.phase, &mut self.cur.t, to, reason, state, reported);
    }
}

impl Agent for Rsa {
    fn name(&self) -> &str {
        match (self.cfg.use_sie, self.cfg.use_sf) {
            (true, true) => "rsa",
            (false, true) => "rsa-no-sie",
            (true, false) => "rsa-no-sf",
            (false, false) => "rsa-no-sie-no-sf",
        }
    }

    fn phase(&self) -> Phase {
        self.cur.phase
    }

    /// Algorithm 1 for one env step: settle the phase for `s_t`, then draw `a_t`. Every phase
    /// change and new iteration is decided here; what they owe the models (labels for `I`, the
    /// aborted action for `pi_f`) is paid by the next [`Agent::observe`].
    fn act(&mut self, obs: &Observation, action: &mut [f32]) -> Result<(), Error> {
        // Line 25: the last step ended the forward rollout (success or T_forward); line 5: the
        // next iteration begins with `g_k <- get_informative_goal(B_r, G, I)`.
        if self.cur.phase == Phase::Forward
            && let Some((outcome, reason)) = self.forward_outcome(&obs.achieved_goal)
        {
            self.close_ended_rollout(outcome, reason, obs);
            self.begin_iteration(&obs.state);
        }
        // Lines 8-9: an informative initial state (Eq. 2) or T_reset: go forward.
        if self.cur.phase == Phase::Reset && self.reset_phase_done(&obs.state) {
            let reason = if self.cur.t >= self.cfg.t_reset {
                "t_reset"
            } else if self.cur.t >= self.cur.reset_len {
                "reset_len" // drawn (without SIE) or 0 (an exploration iteration)
            } else {
                "informative_state"
            };
            self.owed.reset_rollout_ended = true;
            self.switch(Phase::Forward, reason, &obs.state, false);
            // The previous rollout's endpoint led to no manual reset before this rollout began.
            self.candidates.confirm_last();
        }
        if self.cur.phase == Phase::Forward {
            // Line 17: a_t ~ pi_f(a | s_t, g_k).
            self.pi_f.act(&obs.state, &self.cur.g_k, ActMode::Explore, action);
            // Lines 18-19: abort if psi(s_t, a_t) <= lambda3 (then line 5: a new iteration).
            if !self.abort_if_irreversible(obs, action)? {
                return Ok(());
            }
            if self.cfg.episodic_resets {
                // The control: the clock resets the agent after this step; the next iteration
                // begins there (`on_manual_reset`).
                self.cur.out.end_episode();
            } else {
                self.begin_iteration(&obs.state);
            }
        }
        // Line 7: a_t ~ pi_r(a | s_t, g_k).
        self.pi_r.act(&obs.state, &self.cur.g_k, ActMode::Explore, action);
        Ok(())
    }

    /// Learns from the step `act` chose: first what its decisions owe, then Alg. 1 lines 11-14
    /// (reset) or 21-24 (forward), then the periodic trainings of `I`, `psi` and the explorer.
    fn observe(&mut self, step: StepRecord<'_>) -> Result<Feedback, Error> {
        self.pay_owed_learning();
        self.cur.env_steps += 1;
        self.record_for_psi(&step);
        let mut stats = match self.cur.phase {
            Phase::Reset => self.reset_step(&step)?,
            _ => self.forward_step(&step)?,
        };
        // The rollout is over with this step (success, T_forward): the supervisor hears it now;
        // the next `act` ends it and begins the next iteration.
        if self.cur.phase == Phase::Forward
            && let Some((outcome, reason)) = self.forward_outcome(&step.next_obs.achieved_goal)
        {
            self.cur.out.phase_over();
            if self.cfg.episodic_resets {
                // The control: the rollout ends here, as the next `act` would end it, and the
                // clock resets the agent; the next iteration begins after the reset.
                self.close_ended_rollout(outcome, reason, step.next_obs);
                self.cur.out.end_episode();
            }
        }
        stats.extend(&self.train_models()?);
        Ok(self.cur.out.feedback(stats))
    }

    fn on_manual_reset(&mut self, obs: &Observation, cause: &ResetCause) -> Result<(), Error> {
        // A reset by the clock (the control `episodic_resets`) follows a rollout that already
        // ended as usual; only a manual one cuts a stretch short.
        if !matches!(cause, ResetCause::Initial | ResetCause::EpisodeEnd) {
            // The stretch that ended in this reset (the running forward rollout, or the last one
            // and the reset phase after it) ended where the supervisor had to step in: its
            // endpoint is never a goal, neither as a candidate of G nor as the failure endpoint.
            if self.cur.phase == Phase::Forward {
                // Its last step may have ended it anyway (success, T_forward): labelled as such.
                let gd = self.task.spec.goal_dim;
                let n = self.cur.rollout_ag.len();
                let ended = (n >= gd).then(|| self.forward_outcome(&self.cur.rollout_ag[n - gd..])).flatten();
                let rollout = match ended {
                    Some((outcome, _)) => self.take_rollout(&outcome, true, None),
                    None => self.take_rollout(&Outcome::Aborted, false, None),
                };
                self.owed.rollouts.push(rollout);
            } else {
                self.candidates.retract_last();
                self.reset_rollout = ResetRollout::default();
            }
            self.cur.last = Some(Outcome::Aborted);
        }
        self.pay_owed_learning();
        self.pi_r.end_rollout();
        self.pi_f.end_rollout();
        self.begin_iteration(&obs.state);
        Ok(())
    }

    fn act_greedy(&mut self, state: &[f32], goal: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.pi_f.act(state, goal, ActMode::Greedy, action);
        Ok(())
    }

    fn save_state(&self) -> Result<Vec<u8>, Error> {
        Ok(to_bytes(&RsaState {
            v1: RsaStateV1 {
                pi_f: self.pi_f.save_state()?,
                pi_r: self.pi_r.save_state()?,
                sie: self.sie.save_state()?,
                psi: self.psi.save_state()?,
                explorer: self.explorer.save_state()?,
                b_f: self.b_f.clone(),
                sf_data: self.sf_data.clone(),
                candidates: self.candidates.clone(),
                rng: self.rng.clone(),
                cur: self.cur.clone(),
                visited: self.scratch.visited.clone(),
            },
            reset_rollout: self.reset_rollout.clone(),
        })?)
    }

    fn probe(&mut self) -> Option<&mut dyn AgentProbe> {
        Some(self)
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), Error> {
        // Checkpoints from before `sie_reset_hindsight` lack `reset_rollout`: read them as such.
        let RsaState { v1: s, reset_rollout } = match from_bytes(bytes) {
            Ok(s) => s,
            Err(e) => from_bytes::<RsaStateV1>(bytes)
                .map(|v1| RsaState { v1, reset_rollout: ResetRollout::default() })
                .map_err(|_| e)?,
        };
        self.pi_f.load_state(&s.pi_f)?;
        self.pi_r.load_state(&s.pi_r)?;
        self.sie.load_state(&s.sie)?;
        self.psi.load_state(&s.psi)?;
        self.explorer.load_state(&s.explorer)?;
        self.b_f = s.b_f;
        self.sf_data = s.sf_data;
        self.candidates = s.candidates;
        self.rng = s.rng;
        self.cur = s.cur;
        self.owed = owed::OwedLearning::default();
        self.scratch.visited = s.visited;
        self.reset_rollout = reset_rollout;
        Ok(())
    }
}
