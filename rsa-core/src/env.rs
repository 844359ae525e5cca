//! The reset-free, goal-conditioned environment interface and its factory.

use crate::scene::{Scene3d, TopDownLayout};
use crate::{AchievedGoalMap, BareLoop, EnvError, EnvSpec, Rng};

/// What the agent sees: the state `s` and the achieved goal `m(s)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Observation {
    /// State vector, length `spec().state_dim`.
    pub state: Vec<f32>,
    /// Achieved goal `m(s)`, length `spec().goal_dim`.
    pub achieved_goal: Vec<f32>,
}

impl Observation {
    /// A zeroed observation for a task's dimensions.
    pub fn zeros(spec: &EnvSpec) -> Self {
        Self { state: vec![0.0; spec.state_dim], achieved_goal: vec![0.0; spec.goal_dim] }
    }
}

/// Something notable a task reports about its own physics, such as an ant turning over. The
/// trainer logs it to `events.jsonl` (`{"event": "env", "env_event": ...}`); it is never a reset
/// cause and no algorithm sees it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EnvEvent {
    /// The body turned over: the z component of its up vector fell below the task's threshold.
    Flipped {
        /// The up vector's z component after the step.
        up_z: f32,
    },
    /// A flipped body is upright again.
    Righted {
        /// The up vector's z component after the step.
        up_z: f32,
    },
}

/// One evaluation episode: where to start and what to reach.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Episode {
    /// Full initial state (for `Env::set_state`).
    pub initial_state: Vec<f32>,
    /// Goal to reach.
    pub goal: Vec<f32>,
}

/// A reset-free, goal-conditioned task.
///
/// Only the trainer calls [`Env::step`]; only the supervisor calls [`Env::manual_reset`] (the human
/// intervention) and reads [`Env::is_irreversible`] (ground truth, hidden from every algorithm).
pub trait Env: Send {
    /// Dimensions, bounds and success criterion.
    fn spec(&self) -> &EnvSpec;

    /// Writes the current state and achieved goal into the given slices (no allocation).
    ///
    /// # Shapes
    /// `state`: `state_dim`; `achieved_goal`: `goal_dim`.
    fn observe_into(&self, state: &mut [f32], achieved_goal: &mut [f32]);

    /// Advances the task by one control step with an action inside the spec's bounds.
    /// Non-finite actions are rejected with [`EnvError::NonFiniteAction`].
    fn step(&mut self, action: &[f32]) -> Result<(), EnvError>;

    /// The human intervention: puts the system into a state drawn from rho_0 (never a trap).
    fn manual_reset(&mut self, rng: &mut Rng) -> Result<(), EnvError>;

    /// Ground truth: the system is in an irreversible state (pit, dropped object).
    fn is_irreversible(&self) -> bool;

    /// Ground truth, for tasks with more than one kind of irreversible state: which kind the
    /// system is in now (the ant's `"trap"` or `"flip"`), so that manual resets are counted by
    /// kind (`irreversible:KIND`). `None` (the default) when it is not irreversible or the task
    /// has a single kind. For the supervisor and metrics only.
    fn irreversible_kind(&self) -> Option<&'static str> {
        None
    }

    /// Ground truth for an arbitrary full state: what [`Env::is_irreversible`] would say with the
    /// system in `state`, where the task can tell from the state alone. `None` (the default) when
    /// it cannot; diagnostics then put the system there and step it (`rsa diagnose`). Like
    /// `is_irreversible`, for the supervisor, metrics and diagnostics only.
    fn is_irreversible_state(&self, state: &[f32]) -> Option<bool> {
        let _ = state;
        None
    }

    /// Ground truth for an arbitrary full state, for tasks with more than one kind of
    /// irreversible state: what [`Env::irreversible_kind`] would say with the system in `state`,
    /// where the task can tell from the state alone (so that `rsa diagnose` scores `psi` per
    /// kind). `None` (the default) when `state` is not irreversible, the task has a single kind,
    /// or it cannot tell. Like `is_irreversible`, for the supervisor, metrics and diagnostics only.
    fn irreversible_kind_of_state(&self, state: &[f32]) -> Option<&'static str> {
        let _ = state;
        None
    }

    /// Puts the system into a full state (used for evaluation episodes and tests).
    fn set_state(&mut self, state: &[f32]) -> Result<(), EnvError>;

    /// A full state drawn from the initial distribution rho_0 (diverse, excluding traps).
    fn sample_initial_state(&self, rng: &mut Rng) -> Vec<f32>;

    /// A goal drawn from the task's goal distribution rho_g.
    fn sample_goal(&self, rng: &mut Rng) -> Vec<f32>;

    /// The narrow nominal start that baselines such as LNT assume.
    fn nominal_start(&self) -> Vec<f32>;

    /// The achieved goal `m(s)` of an arbitrary full state.
    fn achieved_goal_of(&self, state: &[f32], out: &mut [f32]);

    /// Moves the events of the steps since the last call into `out` (appending). Tasks without
    /// events keep this no-op; tasks with events hold a bounded number until drained.
    fn drain_events(&mut self, out: &mut Vec<EnvEvent>) {
        let _ = out;
    }

    /// The current observation (allocates; use [`Env::observe_into`] on hot paths).
    fn observe(&self) -> Observation {
        let mut o = Observation::zeros(self.spec());
        self.observe_into(&mut o.state, &mut o.achieved_goal);
        o
    }

    /// An evaluation episode from rho_0 x rho_g whose goal lies at least
    /// `spec().min_episode_separation` from the initial achieved goal.
    fn sample_episode(&self, rng: &mut Rng) -> Episode {
        let spec = self.spec();
        let mut ag = vec![0.0; spec.goal_dim];
        let mut last = None;
        for _ in 0..1000 {
            let initial_state = self.sample_initial_state(rng);
            let goal = self.sample_goal(rng);
            self.achieved_goal_of(&initial_state, &mut ag);
            let far = spec.success.distance(&ag, &goal) >= spec.min_episode_separation;
            last = Some(Episode { initial_state, goal });
            if far {
                break;
            }
        }
        last.unwrap_or_else(|| Episode {
            initial_state: self.nominal_start(),
            goal: vec![0.0; spec.goal_dim],
        })
    }
}

/// Builds independent instances of one task (training and evaluation each get their own).
///
/// Besides the required [`EnvFactory::spec`] and [`EnvFactory::make`], a task may describe itself
/// through optional capabilities, each `None` by default: `rsa render`, `rsa viz` and `rsa
/// diagnose` ask [`EnvFactory::layout`] (a 2-D task seen from above) and [`EnvFactory::scene`] (a
/// 3-D picture); `rsa bench env` asks [`EnvFactory::bare_loop`]. Nothing above the task matches
/// its name.
pub trait EnvFactory: Send + Sync {
    /// The spec every instance shares.
    fn spec(&self) -> &EnvSpec;
    /// A fresh instance; `seed` drives any randomness inside the env (none is required).
    fn make(&self, seed: u64) -> Result<Box<dyn Env>, EnvError>;

    /// The task seen from above (walls, floor, pits, the agent's `(x, y)` indices and body), for
    /// planar tasks; `Ok(None)` (the default) for a task that does not describe one.
    fn layout(&self) -> Result<Option<TopDownLayout>, EnvError> {
        Ok(None)
    }

    /// The task at its nominal start in three dimensions, for a two-view picture; `Ok(None)` (the
    /// default) for a task that does not describe one.
    fn scene(&self) -> Result<Option<Scene3d>, EnvError> {
        Ok(None)
    }

    /// The engine's own step loop for this task's scene, timed by `rsa bench env` beside the env;
    /// `None` (the default): only the env's rate is measured.
    fn bare_loop(&self) -> Option<Box<dyn BareLoop + '_>> {
        None
    }

    /// `m(s)` as a value plugins keep (through [`crate::TaskInfo`]): the projection
    /// [`EnvSpec::achieved_goal_indices`] when the spec has one (checked against the
    /// dimensions), else a dedicated instance's [`Env::achieved_goal_of`] behind a lock.
    /// Override it with a [`AchievedGoalMap::Computed`] that needs no env for a cheaper one.
    fn achieved_goal_map(&self) -> Result<AchievedGoalMap, EnvError> {
        self.spec().check_achieved_goal_indices()?;
        match AchievedGoalMap::from_spec(self.spec()) {
            Some(m) => Ok(m),
            None => Ok(AchievedGoalMap::from_env(self.make(0)?)),
        }
    }
}
