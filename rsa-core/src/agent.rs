//! Algorithms as agents: they choose actions and learn from what the trainer records, but never
//! touch the env (the trainer steps it, the supervisor resets it).

use crate::{AgentProbe, Error, Observation, Stats};
use serde::{Deserialize, Serialize};

/// Which policy is acting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The forward (task) policy pursues the goal `g_k`.
    Forward,
    /// The reset policy brings the agent to an informative initial state.
    Reset,
    /// A perturbation / exploration controller (R3L).
    Perturb,
}

/// Why a manual reset happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ResetCause {
    /// The agent was in an irreversible state (ground truth, seen by the supervisor only).
    Irreversible,
    /// The physics blew up.
    PhysicsBlowUp,
    /// The algorithm's own rule asked for it (e.g. LNT: reset policy failed N times).
    AlgorithmRule(String),
    /// An episodic algorithm's episode ended (EARL's oracle, `episodic`): a reset by the clock,
    /// the protocol of ordinary episodic RL, counted apart from manual resets.
    EpisodeEnd,
    /// The start of the run.
    Initial,
}

/// One recorded env step, as the trainer hands it to the agent.
#[derive(Debug, Clone, Copy)]
pub struct StepRecord<'a> {
    /// Observation before the step.
    pub obs: &'a Observation,
    /// Action taken, in policy units `[-1, 1]`.
    pub action: &'a [f32],
    /// Observation after the step.
    pub next_obs: &'a Observation,
    /// Env step count after this step.
    pub env_step: u64,
}

/// Something an agent wants logged to `events.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum AgentEvent {
    /// A new goal `g_k` was chosen.
    GoalSelected {
        /// Iteration k.
        iteration: u64,
        /// The goal.
        goal: Vec<f32>,
        /// Its informativeness score (mean I over reset-buffer states), if scored.
        score: Option<f32>,
        /// How it was chosen (`informative`, `nearest_band`, `reuse`, `failure_endpoint`, `uniform`, `explore`, `random`).
        how: String,
    },
    /// A phase ended and another began.
    PhaseSwitch {
        /// Phase that ended.
        from: Phase,
        /// Phase that begins.
        to: Phase,
        /// Why (`success`, `horizon`, `informative_state`, `t_reset`, `reset_len`, `abort`, ...).
        reason: String,
        /// The env state when the switch was reported (the trainer fills it in after the step in
        /// which the agent switched; empty from an agent, and in runs written before it was
        /// recorded). Where reset attempts end, for diagnostics.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        state: Vec<f32>,
    },
    /// The forward phase was aborted by the irreversibility test (`psi <= lambda3`).
    Abort {
        /// The predicted `psi(s_t, a_t)`.
        psi: f32,
        /// The threshold in force.
        lambda3: f32,
        /// The state `s_t` at which the test fired (for diagnostics such as `rsa diagnose`; empty
        /// in runs written before it was recorded).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        state: Vec<f32>,
    },
}

/// What an agent reports after each step.
#[derive(Debug, Clone, Default)]
pub struct Feedback {
    /// True when the current phase ended at this step.
    pub phase_ended: bool,
    /// The algorithm's own manual-reset rule fired (the supervisor performs and counts it).
    pub request_reset: Option<String>,
    /// An episodic algorithm's episode ended: the supervisor resets the env to rho_0 and counts it
    /// as an episode reset, not as a manual reset.
    pub episode_reset: bool,
    /// Events to log.
    pub events: Vec<AgentEvent>,
    /// Update statistics of this step (may be empty).
    pub stats: Stats,
}

/// A reset-free learning algorithm (RSA, LNT, R3L, ...).
pub trait Agent: Send {
    /// The algorithm's registered name.
    fn name(&self) -> &str;

    /// The phase currently acting.
    fn phase(&self) -> Phase;

    /// The action for the current observation, in policy units `[-1, 1]^A`.
    fn act(&mut self, obs: &Observation, action: &mut [f32]) -> Result<(), Error>;

    /// Learns from the step just taken and reports phase changes and requests.
    fn observe(&mut self, step: StepRecord<'_>) -> Result<Feedback, Error>;

    /// True for an agent that uses privileged knowledge of irreversible states: LNT's reset reward,
    /// the one exception the paper names ("privileged information about irreversible states in
    /// the form of reset reward functions"). Only for such an agent the trainer calls
    /// [`Agent::privileged_irreversible`] before each [`Agent::observe`]. No other algorithm may
    /// return true (default: false).
    fn uses_privileged_irreversibility(&self) -> bool {
        false
    }

    /// Ground truth for the step about to be observed: is the state after it irreversible? Called
    /// only when [`Agent::uses_privileged_irreversibility`] is true (default: ignored).
    fn privileged_irreversible(&mut self, next_irreversible: bool) {
        let _ = next_irreversible;
    }

    /// Told after every manual reset (including the initial one) with the new observation.
    fn on_manual_reset(&mut self, obs: &Observation, cause: &ResetCause) -> Result<(), Error>;

    /// The deployed forward policy, deterministic, for evaluation episodes.
    fn act_greedy(&mut self, state: &[f32], goal: &[f32], action: &mut [f32]) -> Result<(), Error>;

    /// Full state for checkpoints (models, buffers, RNG, curriculum).
    fn save_state(&self) -> Result<Vec<u8>, Error>;

    /// Restores [`Agent::save_state`].
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), Error>;

    /// Read access to the learnt models (`I`, `psi`) for pictures such as `rsa viz`; `None`
    /// (the default) when the agent has none to show.
    fn probe(&mut self) -> Option<&mut dyn AgentProbe> {
        None
    }
}

/// Compile-time check that a type meets the bounds the loop needs.
pub fn assert_send<T: Send + ?Sized>() {}
