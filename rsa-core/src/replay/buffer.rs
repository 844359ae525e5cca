//! The ring buffer: one array per field, rollout boundaries tracked for HER.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::{GoalReward, Relabel, TransitionBatch, TransitionDims};
use crate::Rng;

/// One transition as the recorder writes it.
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// State `s`.
    pub state: &'a [f32],
    /// Action in policy units.
    pub action: &'a [f32],
    /// Reward as stored (used when no relabelling happens).
    pub reward: f32,
    /// Goal-independent part of the reward (penalties), kept on relabelling.
    pub extra_reward: f32,
    /// Next state `s'`.
    pub next_state: &'a [f32],
    /// Goal pursued.
    pub goal: &'a [f32],
    /// Achieved goal `m(s')`.
    pub next_achieved: &'a [f32],
    /// Terminal (no bootstrap).
    pub done: bool,
    /// The ending does not depend on the goal (RSA's abort, whatever its penalty, even 0): a
    /// relabelled copy keeps `done`. Otherwise a relabelled copy is terminal only when it
    /// reaches its new goal.
    pub keep_done: bool,
}

/// `dones` entry of a transition that is terminal whatever its goal ([`Transition::keep_done`]).
const DONE_FOR_ANY_GOAL: f32 = 2.0;

/// A struct-of-arrays ring buffer of transitions grouped into rollouts.
///
/// Rollouts are the phases of the reset-free loop; [`ReplayBuffer::end_rollout`] closes one. HER's
/// "future" strategy draws relabelled goals from later transitions of the same rollout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "Stored", from = "Stored")]
pub struct ReplayBuffer {
    dims: TransitionDims,
    capacity: usize,
    /// Total transitions ever pushed (absolute index of the next one).
    total: u64,
    states: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    extra: Vec<f32>,
    next_states: Vec<f32>,
    goals: Vec<f32>,
    next_achieved: Vec<f32>,
    dones: Vec<f32>,
    /// Absolute index of the last transition of each slot's rollout; `u64::MAX` while open.
    rollout_end: Vec<u64>,
    /// Absolute index where the open rollout began.
    open_start: u64,
}

/// The checkpoint form: only the filled rows are written (a young buffer is mostly empty).
#[derive(Serialize, Deserialize)]
struct Stored {
    dims: TransitionDims,
    capacity: usize,
    total: u64,
    open_start: u64,
    states: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    extra: Vec<f32>,
    next_states: Vec<f32>,
    goals: Vec<f32>,
    next_achieved: Vec<f32>,
    dones: Vec<f32>,
    rollout_end: Vec<u64>,
}

impl From<ReplayBuffer> for Stored {
    fn from(mut b: ReplayBuffer) -> Self {
        let n = b.len();
        let d = b.dims;
        b.states.truncate(n * d.state);
        b.next_states.truncate(n * d.state);
        b.actions.truncate(n * d.action);
        b.goals.truncate(n * d.goal);
        b.next_achieved.truncate(n * d.goal);
        for v in [&mut b.rewards, &mut b.extra, &mut b.dones] {
            v.truncate(n);
        }
        b.rollout_end.truncate(n);
        Stored {
            dims: d,
            capacity: b.capacity,
            total: b.total,
            open_start: b.open_start,
            states: b.states,
            actions: b.actions,
            rewards: b.rewards,
            extra: b.extra,
            next_states: b.next_states,
            goals: b.goals,
            next_achieved: b.next_achieved,
            dones: b.dones,
            rollout_end: b.rollout_end,
        }
    }
}

impl From<Stored> for ReplayBuffer {
    fn from(mut s: Stored) -> Self {
        let (c, d) = (s.capacity.max(1), s.dims);
        s.states.resize(c * d.state, 0.0);
        s.next_states.resize(c * d.state, 0.0);
        s.actions.resize(c * d.action, 0.0);
        s.goals.resize(c * d.goal, 0.0);
        s.next_achieved.resize(c * d.goal, 0.0);
        for v in [&mut s.rewards, &mut s.extra, &mut s.dones] {
            v.resize(c, 0.0);
        }
        s.rollout_end.resize(c, u64::MAX);
        ReplayBuffer {
            dims: d,
            capacity: c,
            total: s.total,
            states: s.states,
            actions: s.actions,
            rewards: s.rewards,
            extra: s.extra,
            next_states: s.next_states,
            goals: s.goals,
            next_achieved: s.next_achieved,
            dones: s.dones,
            rollout_end: s.rollout_end,
            open_start: s.open_start,
        }
    }
}

impl ReplayBuffer {
    /// An empty buffer holding at most `capacity` transitions.
    #[track_caller]
    pub fn new(capacity: usize, dims: TransitionDims) -> Self {
        assert!(capacity > 0, "replay capacity must be positive");
        Self {
            dims,
            capacity,
            total: 0,
            states: vec![0.0; capacity * dims.state],
            actions: vec![0.0; capacity * dims.action],
            rewards: vec![0.0; capacity],
            extra: vec![0.0; capacity],
            next_states: vec![0.0; capacity * dims.state],
            goals: vec![0.0; capacity * dims.goal],
            next_achieved: vec![0.0; capacity * dims.goal],
            dones: vec![0.0; capacity],
            rollout_end: vec![u64::MAX; capacity],
            open_start: 0,
        }
    }

    /// Dimensions of stored transitions.
    pub fn dims(&self) -> TransitionDims {
        self.dims
    }
    /// Stored transitions.
    pub fn len(&self) -> usize {
        self.total.min(self.capacity as u64) as usize
    }
    /// True when nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }
    /// Maximum number of stored transitions.
    pub fn capacity(&self) -> usize {
        self.capacity
    }
    /// Transitions ever pushed.
    pub fn total_pushed(&self) -> u64 {
        self.total
    }

    /// Appends a transition to the open rollout, overwriting the oldest when full.
    #[track_caller]
    pub fn push(&mut self, t: &Transition<'_>) {
        let d = self.dims;
        assert_eq!(t.state.len(), d.state, "push: state length");
        assert_eq!(t.action.len(), d.action, "push: action length");
        assert_eq!(t.goal.len(), d.goal, "push: goal length");
        let i = (self.total % self.capacity as u64) as usize;
        self.states[i * d.state..(i + 1) * d.state].copy_from_slice(t.state);
        self.next_states[i * d.state..(i + 1) * d.state].copy_from_slice(t.next_state);
        self.actions[i * d.action..(i + 1) * d.action].copy_from_slice(t.action);
        self.goals[i * d.goal..(i + 1) * d.goal].copy_from_slice(t.goal);
        self.next_achieved[i * d.goal..(i + 1) * d.goal].copy_from_slice(t.next_achieved);
        self.rewards[i] = t.reward;
        self.extra[i] = t.extra_reward;
        self.dones[i] = match (t.done, t.keep_done) {
            (true, true) => DONE_FOR_ANY_GOAL,
            (true, false) => 1.0,
            (false, _) => 0.0,
        };
        self.rollout_end[i] = u64::MAX;
        self.total += 1;
    }

    /// Closes the open rollout (a phase ended). Cost is linear in the rollout's length, paid once.
    pub fn end_rollout(&mut self) {
        if self.total == self.open_start {
            return;
        }
        let last = self.total - 1;
        let first = self.open_start.max(self.total.saturating_sub(self.capacity as u64));
        for abs in first..=last {
            self.rollout_end[(abs % self.capacity as u64) as usize] = last;
        }
        self.open_start = self.total;
    }

    /// Fills `out` with `out.n` transitions drawn uniformly, relabelled as `relabel` says, with
    /// rewards recomputed by `reward` for relabelled rows.
    #[track_caller]
    pub fn sample(&self, rng: &mut Rng, relabel: Relabel, reward: &GoalReward, out: &mut TransitionBatch) {
        assert!(!self.is_empty(), "sample from an empty replay buffer");
        assert_eq!(out.dims, self.dims, "sample: batch dims differ from buffer dims");
        let len = self.len() as u64;
        let oldest = self.total - len;
        for row in 0..out.n {
            let abs = oldest + rng.random_range(0..len);
            let mut goal_abs = None;
            if let Relabel::Future { k } = relabel
                && rng.random_range(0..(k as u64 + 1)) < k as u64
            {
                let end = match self.rollout_end[self.slot(abs)] {
                    u64::MAX => self.total - 1,
                    e => e,
                };
                goal_abs = Some(rng.random_range(abs..=end));
            }
            self.copy_row(abs, goal_abs, reward, row, out);
        }
    }

    /// Copies transition `abs` into row `row` of `out`; with `goal_abs`, its goal becomes the
    /// achieved goal of transition `goal_abs` and the reward is recomputed.
    fn copy_row(
        &self,
        abs: u64,
        goal_abs: Option<u64>,
        reward: &GoalReward,
        row: usize,
        out: &mut TransitionBatch,
    ) {
        let d = self.dims;
        let i = self.slot(abs);
        out.states[row * d.state..(row + 1) * d.state]
            .copy_from_slice(&self.states[i * d.state..(i + 1) * d.state]);
        out.next_states[row * d.state..(row + 1) * d.state]
            .copy_from_slice(&self.next_states[i * d.state..(i + 1) * d.state]);
        out.actions[row * d.action..(row + 1) * d.action]
            .copy_from_slice(&self.actions[i * d.action..(i + 1) * d.action]);
        let ag = &self.next_achieved[i * d.goal..(i + 1) * d.goal];
        out.next_achieved[row * d.goal..(row + 1) * d.goal].copy_from_slice(ag);
        match goal_abs {
            None => {
                out.goals[row * d.goal..(row + 1) * d.goal]
                    .copy_from_slice(&self.goals[i * d.goal..(i + 1) * d.goal]);
                out.rewards[row] = self.rewards[i];
                out.dones[row] = self.dones[i].min(1.0);
            }
            Some(g_abs) => {
                let j = self.slot(g_abs);
                let g = &self.next_achieved[j * d.goal..(j + 1) * d.goal];
                out.goals[row * d.goal..(row + 1) * d.goal].copy_from_slice(g);
                let (r, done) = reward.evaluate(ag, g);
                out.rewards[row] = r + self.extra[i];
                // A transition whose ending does not depend on the goal (RSA's abort) keeps its
                // terminal flag under any goal.
                let hard = if self.dones[i] == DONE_FOR_ANY_GOAL { 1.0 } else { 0.0 };
                out.dones[row] = done.max(hard);
            }
        }
    }

    fn slot(&self, abs: u64) -> usize {
        (abs % self.capacity as u64) as usize
    }

    /// Copies the `out.n` most recent transitions (oldest first, as stored, no relabelling) into
    /// `out`; returns how many were available (rows beyond that are left untouched).
    pub fn recent(&self, out: &mut TransitionBatch) -> usize {
        let n = (out.n as u64).min(self.total.min(self.capacity as u64));
        let first = self.total - n;
        let none = GoalReward::sparse(crate::SuccessCriterion::L2 { eps: 0.0 });
        for (row, abs) in (first..self.total).enumerate() {
            self.copy_row(abs, None, &none, row, out);
        }
        n as usize
    }

    /// The state of the `back`-th most recent transition (0 = newest).
    pub fn recent_state(&self, back: usize) -> Option<&[f32]> {
        if back >= self.len() {
            return None;
        }
        let i = self.slot(self.total - 1 - back as u64);
        Some(&self.states[i * self.dims.state..(i + 1) * self.dims.state])
    }

    /// Writes `n` uniformly drawn stored states into `out` (`n x state`).
    #[track_caller]
    pub fn sample_states(&self, rng: &mut Rng, n: usize, out: &mut [f32]) {
        assert!(!self.is_empty(), "sample_states from an empty replay buffer");
        let d = self.dims.state;
        let len = self.len() as u64;
        let oldest = self.total - len;
        for row in 0..n {
            let i = self.slot(oldest + rng.random_range(0..len));
            out[row * d..(row + 1) * d].copy_from_slice(&self.states[i * d..(i + 1) * d]);
        }
    }
}
