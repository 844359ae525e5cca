//! Deliberately broken plugins, so the conformance kit itself can be tested.

use crate::testing::{PointRoom, PointRoomConfig};
use crate::{
    Checkpoint, DataRequest, Env, EnvError, EnvFactory, EnvSpec, ModelError, PairBatch,
    ReachabilityEstimator, Rng, Stats,
};

/// Which rule a broken plugin violates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Breakage {
    /// Env: traps release the point again after a few steps.
    EscapableTrap,
    /// Env: each instance drifts by its own seed (not deterministic).
    Nondeterministic,
    /// Env: the observation has one value too few.
    WrongDims,
    /// Env: NaN actions are accepted silently.
    AcceptsNan,
    /// Estimator: outputs values above 1.
    OutOfRange,
    /// Estimator: the batched and single predictions differ.
    BatchDependent,
}

/// A trap room with one [`Breakage`].
#[derive(Debug, Clone)]
pub struct BrokenEnvFactory {
    breakage: Breakage,
    spec: EnvSpec,
}

impl BrokenEnvFactory {
    /// A factory of rooms with a trap, broken as told.
    pub fn new(breakage: Breakage) -> Self {
        let room = PointRoom::new(PointRoomConfig::with_corner_trap()).expect("valid default config");
        Self { breakage, spec: room.spec().clone() }
    }
}

impl EnvFactory for BrokenEnvFactory {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn make(&self, seed: u64) -> Result<Box<dyn Env>, EnvError> {
        let room = PointRoom::new(PointRoomConfig::with_corner_trap())?;
        // A process-wide instance counter: two instances of one seed still differ.
        let id = INSTANCES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Ok(Box::new(BrokenEnv { room, breakage: self.breakage, stuck_for: 0, seed: seed ^ id, steps: 0 }))
    }
}

static INSTANCES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

struct BrokenEnv {
    room: PointRoom,
    breakage: Breakage,
    stuck_for: usize,
    seed: u64,
    steps: u64,
}

impl Env for BrokenEnv {
    fn spec(&self) -> &EnvSpec {
        self.room.spec()
    }
    fn observe_into(&self, state: &mut [f32], achieved_goal: &mut [f32]) {
        self.room.observe_into(state, achieved_goal);
        if self.breakage == Breakage::Nondeterministic {
            state[0] = (state[0] - 1e-3 * ((self.seed.wrapping_add(self.steps) % 7) as f32)).max(0.0);
        }
    }
    fn observe(&self) -> crate::Observation {
        let mut o = crate::Observation::zeros(self.spec());
        self.observe_into(&mut o.state, &mut o.achieved_goal);
        if self.breakage == Breakage::WrongDims {
            o.state.pop();
        }
        o
    }
    fn step(&mut self, action: &[f32]) -> Result<(), EnvError> {
        self.steps += 1;
        if self.breakage == Breakage::AcceptsNan && action.iter().any(|a| !a.is_finite()) {
            return Ok(());
        }
        self.room.step(action)?;
        if self.breakage == Breakage::EscapableTrap && self.room.is_irreversible() {
            self.stuck_for += 1;
            if self.stuck_for > 3 {
                let s = [0.5, 0.5];
                self.room.set_state(&s)?;
                self.stuck_for = 0;
            }
        }
        Ok(())
    }
    fn manual_reset(&mut self, rng: &mut Rng) -> Result<(), EnvError> {
        self.room.manual_reset(rng)
    }
    fn is_irreversible(&self) -> bool {
        self.room.is_irreversible()
    }
    fn set_state(&mut self, state: &[f32]) -> Result<(), EnvError> {
        self.room.set_state(state)
    }
    fn sample_initial_state(&self, rng: &mut Rng) -> Vec<f32> {
        self.room.sample_initial_state(rng)
    }
    fn sample_goal(&self, rng: &mut Rng) -> Vec<f32> {
        self.room.sample_goal(rng)
    }
    fn nominal_start(&self) -> Vec<f32> {
        self.room.nominal_start()
    }
    fn achieved_goal_of(&self, state: &[f32], out: &mut [f32]) {
        self.room.achieved_goal_of(state, out)
    }
}

/// An estimator `I(s, g) = sigmoid(-|s_0 - g_0|)`-like rule, broken as told.
#[derive(Debug, Clone)]
pub struct BrokenEstimator {
    breakage: Breakage,
    state_dim: usize,
    goal_dim: usize,
}

impl BrokenEstimator {
    /// A broken estimator for the given dimensions.
    pub fn new(breakage: Breakage, state_dim: usize, goal_dim: usize) -> Self {
        Self { breakage, state_dim, goal_dim }
    }
}

impl Checkpoint for BrokenEstimator {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        Ok(vec![])
    }
    fn load_state(&mut self, _bytes: &[u8]) -> Result<(), ModelError> {
        Ok(())
    }
}

impl ReachabilityEstimator for BrokenEstimator {
    fn state_dim(&self) -> usize {
        self.state_dim
    }
    fn goal_dim(&self) -> usize {
        self.goal_dim
    }
    fn predict(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]) {
        let n = out.len();
        for i in 0..n {
            let d = (states[i * self.state_dim] - goals[i * self.goal_dim]).abs();
            out[i] = (-d).exp();
            match self.breakage {
                Breakage::OutOfRange => out[i] += 0.5,
                Breakage::BatchDependent => out[i] *= 1.0 - 0.001 * n as f32,
                _ => {}
            }
        }
    }
    fn fit(&mut self, _data: PairBatch<'_>) -> Result<Stats, ModelError> {
        Ok(Stats::new())
    }
    fn data_request(&self) -> DataRequest {
        DataRequest::Minibatch { size: 32 }
    }
}
