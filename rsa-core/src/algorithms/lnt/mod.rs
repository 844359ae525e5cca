//! LNT (Leave No Trace, Eysenbach et al. 2018) and LNT-MG as an [`Agent`]: a forward and a reset
//! policy take turns; the reset policy learns a task-specific reset reward (distance to the
//! nominal start, privileged knowledge); forward actions whose reset value falls below `q_min` are
//! aborted early; after `N` failed reset attempts LNT asks for a manual reset. docs/baselines.md
//! describes both variants as run here (the reset reward is privileged knowledge, and named so).

mod config;
mod forward_phase;
mod goal_schedule;
mod reset_phase;

pub use config::{LntConfig, QMin};
pub use goal_schedule::{GoalSchedule, GoalSource};

use serde::{Deserialize, Serialize};

use super::GoalPolicy;
use super::outbox::Outbox;
use crate::{
    ActMode, Agent, Error, Feedback, GoalReward, Learner, Observation, Phase, ResetCause, Rng, StepRecord,
    TaskInfo, from_bytes, l2, stream, to_bytes,
};

/// The manual-reset rule name LNT reports (`rule:lnt_reset_failed` in the counters).
pub const RESET_FAILED_RULE: &str = "lnt_reset_failed";

/// The pluggable parts of LNT.
pub struct LntParts {
    /// The forward policy `pi_f(a | s, g)`.
    pub forward: Box<dyn Learner>,
    /// The reset policy `pi_r(a | s, g_0)` and its critic `Q_reset` (used by the abort rule).
    pub reset: Box<dyn Learner>,
}

/// The loop state that is not a model.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Cursor {
    phase: Phase,
    /// The forward goal of the current episode.
    g_k: Vec<f32>,
    /// Forward episodes begun.
    k: u64,
    /// Env steps in the current phase (or reset attempt).
    t: u64,
    env_steps: u64,
    /// Failed reset attempts in a row.
    attempts: u32,
    /// False once the reset learner said it has no critic (then nothing is ever aborted).
    q_supported: bool,
    aborts: u64,
    out: Outbox,
    /// Privileged ground truth for the step being observed: its next state is irreversible
    /// (the trap term of the reset reward; see `LntConfig::privileged_trap_penalty`).
    next_irreversible: bool,
    /// Running quantile of `Q_reset` on the reset buffer (the relative `q_min`).
    q_ref: Option<f32>,
}

/// The LNT agent (LNT-MG with a [`GoalSchedule::Buffer`]).
pub struct Lnt {
    cfg: LntConfig,
    task: TaskInfo,
    pi_f: GoalPolicy,
    pi_r: GoalPolicy,
    /// The reset target `g_0 = m(s_0)`, the achieved goal of the nominal start.
    g_0: Vec<f32>,
    /// Diagonal of the goal box, normalising the reset reward.
    d_max: f32,
    goals: GoalSource,
    rng: Rng,
    cur: Cursor,
}

#[derive(Serialize, Deserialize)]
struct LntState {
    #[serde(with = "crate::checkpoint::bytes_b64")]
    pi_f: Vec<u8>,
    #[serde(with = "crate::checkpoint::bytes_b64")]
    pi_r: Vec<u8>,
    goals: GoalSource,
    rng: Rng,
    cur: Cursor,
}

impl Lnt {
    /// LNT for `task` with the given parts; `seed` drives its own random choices.
    pub fn new(cfg: LntConfig, task: TaskInfo, parts: LntParts, seed: u64) -> Result<Self, Error> {
        cfg.validate("algorithm")?;
        cfg.goals.validate("algorithm.goals", Some(task.spec.goal_dim))?;
        let spec = &task.spec;
        let reward = GoalReward::sparse(spec.success.clone());
        let pi_f =
            GoalPolicy::new(cfg.forward.clone(), parts.forward, reward.clone(), stream(seed, "lnt/pi_f"))
                .scoped("forward");
        let pi_r =
            GoalPolicy::new(cfg.reset.clone(), parts.reset, reward, stream(seed, "lnt/pi_r")).scoped("reset");
        let d_max = l2(&spec.goal_low, &spec.goal_high).max(f32::MIN_POSITIVE);
        let goals = GoalSource::new(cfg.goals.clone(), &task);
        let cur = Cursor {
            phase: Phase::Forward,
            g_k: goals.goal().to_vec(),
            k: 0,
            t: 0,
            env_steps: 0,
            attempts: 0,
            q_supported: true,
            next_irreversible: false,
            q_ref: None,
            aborts: 0,
            out: Outbox::default(),
        };
        Ok(Self {
            g_0: task.nominal_goal.clone(),
            d_max,
            goals,
            rng: stream(seed, "lnt"),
            cfg,
            task,
            pi_f,
            pi_r,
            cur,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LntConfig {
        &self.cfg
    }

    /// The goal of the current forward episode.
    pub fn goal(&self) -> &[f32] {
        &self.cur.g_k
    }

    /// The reset target `m(s_0)`.
    pub fn reset_target(&self) -> &[f32] {
        &self.g_0
    }

    /// Failed reset attempts in a row so far.
    pub fn failed_attempts(&self) -> u32 {
        self.cur.attempts
    }

    /// Forward episodes aborted by `q_min` so far.
    pub fn aborts(&self) -> u64 {
        self.cur.aborts
    }

    /// Begins a forward episode: the next goal from the schedule.
    fn begin_forward(&mut self) {
        self.cur.k += 1;
        let (g, how) = self.goals.next_goal(&self.task, &mut self.rng);
        self.cur.g_k = g.to_vec();
        self.cur.phase = Phase::Forward;
        self.cur.t = 0;
        self.cur.out.goal_selected(self.cur.k, &self.cur.g_k, None, how);
    }

    fn switch(&mut self, to: Phase, reason: &str) {
        self.cur.out.switch(&mut self.cur.phase, &mut self.cur.t, to, reason);
    }
}

impl Lnt {
    /// The achieved goals the multi-goal schedule may draw from, row-major (for tests).
    pub fn goal_reservoir(&self) -> &[f32] {
        self.goals.reservoir_goals()
    }
}

impl Agent for Lnt {
    fn name(&self) -> &str {
        if self.cfg.goals.is_multi_goal() { "lnt-mg" } else { "lnt" }
    }

    fn phase(&self) -> Phase {
        self.cur.phase
    }

    fn act(&mut self, obs: &Observation, action: &mut [f32]) -> Result<(), Error> {
        if self.cur.phase == Phase::Forward && self.cur.t == 0 {
            // The stretch before this episode ended without a manual reset: its goals count.
            self.goals.commit_pending(&mut self.rng);
        }
        if self.cur.phase == Phase::Forward {
            self.pi_f.act(&obs.state, &self.cur.g_k, ActMode::Explore, action);
            // Early abort: the reset critic says this action leads where the start is lost.
            if !self.abort_if_unsafe(obs, action)? {
                return Ok(());
            }
        }
        self.pi_r.act(&obs.state, &self.g_0, ActMode::Explore, action);
        Ok(())
    }

    fn observe(&mut self, step: StepRecord<'_>) -> Result<Feedback, Error> {
        self.cur.env_steps += 1;
        self.goals.offer(&step.next_obs.achieved_goal, &mut self.rng);
        let stats = match self.cur.phase {
            Phase::Reset => self.reset_step(&step)?,
            _ => self.forward_step(&step)?,
        };
        self.update_q_quantile()?;
        Ok(self.cur.out.feedback(stats))
    }

    fn uses_privileged_irreversibility(&self) -> bool {
        self.cfg.privileged_trap_penalty > 0.0
    }

    fn privileged_irreversible(&mut self, next_irreversible: bool) {
        self.cur.next_irreversible = next_irreversible;
    }

    fn on_manual_reset(&mut self, _obs: &Observation, cause: &ResetCause) -> Result<(), Error> {
        // The human put the system into a start state: a fresh forward episode from there.
        self.pi_f.end_rollout();
        self.pi_r.end_rollout();
        self.cur.attempts = 0;
        self.cur.out.cancel_reset();
        if *cause != ResetCause::Initial {
            // The stretch that ended here ended where the supervisor had to step in.
            self.goals.discard_pending();
        }
        self.begin_forward();
        Ok(())
    }

    fn act_greedy(&mut self, state: &[f32], goal: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.pi_f.act(state, goal, ActMode::Greedy, action);
        Ok(())
    }

    fn save_state(&self) -> Result<Vec<u8>, Error> {
        Ok(to_bytes(&LntState {
            pi_f: self.pi_f.save_state()?,
            pi_r: self.pi_r.save_state()?,
            goals: self.goals.clone(),
            rng: self.rng.clone(),
            cur: self.cur.clone(),
        })?)
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let s: LntState = from_bytes(bytes)?;
        self.pi_f.load_state(&s.pi_f)?;
        self.pi_r.load_state(&s.pi_r)?;
        self.goals = s.goals;
        self.rng = s.rng;
        self.cur = s.cur;
        Ok(())
    }
}
