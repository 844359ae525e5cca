//! [`AntFactory`]: validates an [`AntConfig`] once and builds independent [`AntEnv`]s.

use super::env::{ANT_STATE_DIM, JOINT_SLACK, MAX_ANG_SPEED, MAX_JOINT_SPEED, MAX_LIN_SPEED};
use super::model::{ANT_JOINTS, joint_limits};
use super::{AntConfig, AntEnv};
use crate::bench::{BulletLoop, GR_ANT_MAZE};
use crate::maze::MazeLayout;
use rsa_core::scene::TopDownLayout;
use rsa_core::{Env, EnvError, EnvFactory, EnvSpec, SuccessCriterion};
use std::sync::Arc;

/// Everything instances of one task share (immutable after construction).
#[derive(Debug)]
pub(crate) struct Shared {
    pub(crate) cfg: AntConfig,
    pub(crate) layout: MazeLayout,
    pub(crate) spec: EnvSpec,
}

/// Builds ant instances of one task; each has its own Bullet multibody world.
#[derive(Debug, Clone)]
pub struct AntFactory {
    shared: Arc<Shared>,
}

impl AntFactory {
    /// Validates `cfg` and prepares task `name` (e.g. `ant-open-trap`). A bad config becomes
    /// [`EnvError::InvalidTask`] naming the field, or the map row and column.
    pub fn new(name: &str, cfg: AntConfig) -> Result<Self, EnvError> {
        let layout = cfg.layout().map_err(|e| e.into_env_error(name))?;
        let interior = layout.interior();
        let mut state_low = vec![interior.x0, interior.y0, -layout.floor_thickness() - 1.0];
        let mut state_high = vec![interior.x1, interior.y1, 10.0];
        state_low.extend([-1.0; 4]);
        state_high.extend([1.0; 4]);
        for j in 0..ANT_JOINTS {
            let (lo, hi) = joint_limits(&cfg, j);
            state_low.push(lo - JOINT_SLACK);
            state_high.push(hi + JOINT_SLACK);
        }
        state_low.extend([-MAX_LIN_SPEED; 3].into_iter().chain([-MAX_ANG_SPEED; 3]));
        state_high.extend([MAX_LIN_SPEED; 3].into_iter().chain([MAX_ANG_SPEED; 3]));
        state_low.extend([-1.01 * MAX_JOINT_SPEED; ANT_JOINTS]);
        state_high.extend([1.01 * MAX_JOINT_SPEED; ANT_JOINTS]);
        let spec = EnvSpec {
            name: name.to_string(),
            state_dim: ANT_STATE_DIM,
            goal_dim: 2,
            action_dim: ANT_JOINTS,
            action_low: vec![-1.0; ANT_JOINTS],
            action_high: vec![1.0; ANT_JOINTS],
            goal_low: vec![interior.x0, interior.y0],
            goal_high: vec![interior.x1, interior.y1],
            state_low,
            state_high,
            success: SuccessCriterion::L2 { eps: cfg.eps },
            min_episode_separation: cfg.min_episode_separation,
            // Pits, or a flip once it counts as irreversible.
            has_irreversible_states: !layout.trap_cells().is_empty() || cfg.flip_is_irreversible,
            // m(s) = the torso's (x, y), the state's first two components.
            achieved_goal_indices: Some(vec![0, 1]),
        };
        let factory = Self { shared: Arc::new(Shared { cfg, layout, spec }) };
        // Build one world now so a backend failure shows up here, not at the first `make`.
        factory.make_ant()?;
        Ok(factory)
    }

    /// The arena geometry in world coordinates.
    pub fn maze(&self) -> &MazeLayout {
        &self.shared.layout
    }

    /// The validated config.
    pub fn config(&self) -> &AntConfig {
        &self.shared.cfg
    }

    /// A fresh instance as its concrete type (at the nominal start).
    pub fn make_ant(&self) -> Result<AntEnv, EnvError> {
        AntEnv::new(Arc::clone(&self.shared))
    }
}

impl EnvFactory for AntFactory {
    fn spec(&self) -> &EnvSpec {
        &self.shared.spec
    }

    /// The ant has no internal randomness; `seed` is unused.
    fn make(&self, _seed: u64) -> Result<Box<dyn Env>, EnvError> {
        Ok(Box::new(self.make_ant()?))
    }

    /// The arena from above with the ant's body at its nominal start (built once to read it). The
    /// ant has no speed bound: `rsa diagnose` measures its step reach from the replay buffers.
    fn layout(&self) -> Result<Option<TopDownLayout>, EnvError> {
        let body = self.make_ant()?.outline()?;
        Ok(Some(self.shared.layout.top_down().with_body(body)))
    }

    /// The same scene stepped in C++ (random commands), compared with GR_ANT_MAZE.
    fn bare_loop(&self) -> Option<Box<dyn rsa_core::BareLoop + '_>> {
        let c = &self.shared.cfg;
        let run = Box::new(|steps, seed| self.make_ant()?.bench_bare(steps, seed));
        Some(Box::new(BulletLoop { frame_skip: c.frame_skip, dt: c.dt, peer: GR_ANT_MAZE, run }))
    }
}
