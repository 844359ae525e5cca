//! [`PointMaze`]: a sphere sliding on a maze floor under a horizontal force, one Bullet world each.

use super::factory::Shared;
use crate::blow_up::BlowUp;
use crate::maze::{MazeScene, build_scene};
use crate::{BodyId, BodyState, Error, PointParams, Real, SphereDesc, World, real_to_f32};
use rand::RngExt;
use rsa_core::{Env, EnvError, EnvSpec, Rng};
use std::sync::Arc;

/// Vertical speed (m/s) beyond which the simulation is considered blown up; a sphere falling
/// into a pit reaches about 2.5 m/s.
const BLOWUP_VERTICAL_SPEED: f32 = 50.0;

/// A point maze instance: state `[x, y, vx, vy]`, achieved goal `(x, y)`, action = horizontal
/// force in `[-1, 1]^2` (finite values outside are clamped to the bounds; non-finite ones are
/// rejected). The sphere's height is hidden from the state; it only decides `is_irreversible`.
#[derive(Debug)]
pub struct PointMaze {
    shared: Arc<Shared>,
    world: World,
    agent: BodyId,
    params: PointParams,
    body: BodyState,
    blown_up: BlowUp,
}

impl PointMaze {
    pub(crate) fn new(shared: Arc<Shared>) -> Result<Self, EnvError> {
        let cfg = &shared.cfg;
        let params = PointParams {
            force_scale: Real::from(cfg.force_scale),
            damping: Real::from(cfg.damping),
            speed_bound: Real::from(cfg.speed_bound),
            dt: Real::from(cfg.dt),
            substeps: i32::try_from(cfg.frame_skip).unwrap_or(i32::MAX),
        };
        let [x, y] = cfg.nominal_start;
        let (world, agent, body) = Self::build(&shared, [x, y, 0.0, 0.0])?;
        Ok(Self { shared, world, agent, params, body, blown_up: BlowUp::default() })
    }

    /// A fresh world with the agent resting at `(x, y)` on the floor with velocity `(vx, vy)`.
    fn build(shared: &Shared, s: [f32; 4]) -> Result<(World, BodyId, BodyState), EnvError> {
        let cfg = &shared.cfg;
        let pos = [s[0], s[1], cfg.agent_radius].map(Real::from);
        let desc = SphereDesc {
            radius: Real::from(cfg.agent_radius),
            mass: Real::from(cfg.agent_mass),
            pos,
            friction: Real::from(cfg.agent_friction),
            restitution: 0.0,
            no_rotation: true,
        };
        let to_env = |e: Error| e.into_env_error(&shared.spec.name);
        // Horizontal components are clipped to the bound each; the fall into a pit is slower.
        let max_motion = Real::from(cfg.speed_bound * std::f32::consts::SQRT_2 * cfg.dt);
        let MazeScene { mut world, agent } =
            build_scene(&shared.layout, cfg.surfaces(), Real::from(cfg.gravity), &desc, max_motion)
                .map_err(to_env)?;
        let body = BodyState { pos, vel: [Real::from(s[2]), Real::from(s[3]), 0.0] };
        world.set_body_state(agent, &body).map_err(to_env)?;
        Ok((world, agent, body))
    }

    /// Height of the sphere's centre above the floor plane (z = 0), in metres.
    pub fn height(&self) -> f32 {
        real_to_f32(self.body.pos[2])
    }

    /// The full Bullet state of the agent (position with height, velocity).
    pub fn body_state(&self) -> BodyState {
        self.body
    }

    /// Checks the state after a step; a blow-up is remembered until the next reset.
    fn check_blow_up(&mut self) -> Result<(), EnvError> {
        let l = &self.shared.layout;
        let [x, y, z] = self.body.pos_f32();
        let [vx, vy, vz] = self.body.vel_f32();
        let area = l.bounds().inflate(l.cell_size());
        let z_low = -l.floor_thickness() - 1.0;
        let z_high = l.wall_height() + 10.0;
        let bound = 1.01 * self.shared.cfg.speed_bound;
        let detail = if ![x, y, z, vx, vy, vz].iter().all(|v| v.is_finite()) {
            Some(format!("non-finite state pos ({x}, {y}, {z}) vel ({vx}, {vy}, {vz})"))
        } else if !area.contains(x, y) || z < z_low || z > z_high {
            Some(format!("agent left the maze: pos ({x}, {y}, {z})"))
        } else if vz.abs() > BLOWUP_VERTICAL_SPEED || vx.abs() > bound || vy.abs() > bound {
            Some(format!("speed ({vx}, {vy}, {vz}) beyond bounds"))
        } else {
            None
        };
        self.blown_up.check(detail)
    }

    /// The engine's own limit on this scene: `n_steps` control steps looped in C++ with
    /// pseudo-random actions, the agent put back at the nominal start when it falls into a pit
    /// (see [`World::bench_bare`]); returns the elapsed seconds.
    pub fn bench_bare(&mut self, n_steps: u64, seed: u64) -> Result<f64, EnvError> {
        let cfg = &self.shared.cfg;
        let start = [cfg.nominal_start[0], cfg.nominal_start[1], cfg.agent_radius].map(Real::from);
        let to_env = |e: Error| e.into_env_error(&self.shared.spec.name);
        self.world.bench_bare(self.agent, &self.params, n_steps, seed, start, 0.0).map_err(to_env)
    }

    /// Corrupts the agent's velocity (tests of blow-up handling only).
    #[cfg(test)]
    pub(crate) fn inject_velocity(&mut self, vel: [Real; 3]) {
        self.body.vel = vel;
        self.world.set_body_state(self.agent, &self.body).expect("inject");
    }

    fn spawn(&self, rng: &mut Rng) -> [f32; 2] {
        let l = &self.shared.layout;
        let cells = l.free_cells();
        let (r, c) = cells[rng.random_range(0..cells.len())];
        let rect = l.cell_rect(r, c).inflate(-self.shared.cfg.spawn_margin);
        [rng.random_range(rect.x0..=rect.x1), rng.random_range(rect.y0..=rect.y1)]
    }
}

impl Env for PointMaze {
    fn spec(&self) -> &EnvSpec {
        &self.shared.spec
    }

    fn observe_into(&self, state: &mut [f32], achieved_goal: &mut [f32]) {
        assert!(state.len() == 4 && achieved_goal.len() == 2, "point maze: state 4, goal 2");
        state[0] = real_to_f32(self.body.pos[0]);
        state[1] = real_to_f32(self.body.pos[1]);
        state[2] = real_to_f32(self.body.vel[0]);
        state[3] = real_to_f32(self.body.vel[1]);
        achieved_goal[0] = state[0];
        achieved_goal[1] = state[1];
    }

    fn step(&mut self, action: &[f32]) -> Result<(), EnvError> {
        assert!(action.len() == 2, "point maze: action has 2 components, got {}", action.len());
        for (index, &value) in action.iter().enumerate() {
            if !value.is_finite() {
                return Err(EnvError::NonFiniteAction { index, value });
            }
        }
        self.blown_up.refuse_step()?;
        let a = [Real::from(action[0].clamp(-1.0, 1.0)), Real::from(action[1].clamp(-1.0, 1.0))];
        let stepped = self.world.step_point(self.agent, a, &self.params, &mut self.body);
        self.blown_up.check_call(stepped, &self.shared.spec.name)?;
        self.check_blow_up()
    }

    fn manual_reset(&mut self, rng: &mut Rng) -> Result<(), EnvError> {
        let s = self.sample_initial_state(rng);
        self.set_state(&s)
    }

    /// Inside a pit: the centre is below the floor plane over a pit opening (the rim then stands
    /// above the centre and horizontal forces cannot lift the sphere out).
    fn is_irreversible(&self) -> bool {
        let [x, y, z] = self.body.pos_f32();
        z < 0.0 && self.shared.layout.over_pit(x, y)
    }

    /// The centre over a pit opening: the sphere is in the pit or falling into it (its height is
    /// not part of the state, and no floor holds a centre over the opening). `None` for a state
    /// of the wrong length.
    fn is_irreversible_state(&self, state: &[f32]) -> Option<bool> {
        (state.len() == 4).then(|| self.shared.layout.over_pit(state[0], state[1]))
    }

    /// Rebuilds the world (so what follows does not depend on the history) with the agent on the
    /// floor at `(x, y)`; velocities are clipped to the speed bound. Rejects wrong lengths,
    /// non-finite values and positions outside the interior or inside a wall.
    fn set_state(&mut self, state: &[f32]) -> Result<(), EnvError> {
        if state.len() != 4 {
            return Err(EnvError::InvalidState {
                detail: format!("expected [x, y, vx, vy] (4 values), got {}", state.len()),
            });
        }
        if let Some(i) = state.iter().position(|v| !v.is_finite()) {
            return Err(EnvError::InvalidState {
                detail: format!("state[{i}] = {} is not finite", state[i]),
            });
        }
        let l = &self.shared.layout;
        let (x, y) = (state[0], state[1]);
        if !l.interior().contains(x, y) || l.cell_at(x, y) == Some(crate::maze::Cell::Wall) {
            return Err(EnvError::InvalidState {
                detail: format!("position ({x}, {y}) is inside a wall or outside the maze"),
            });
        }
        let b = self.shared.cfg.speed_bound;
        let s = [x, y, state[2].clamp(-b, b), state[3].clamp(-b, b)];
        let (world, agent, body) = Self::build(&self.shared, s)?;
        self.world = world;
        self.agent = agent;
        self.body = body;
        self.blown_up.clear();
        Ok(())
    }

    fn sample_initial_state(&self, rng: &mut Rng) -> Vec<f32> {
        let [x, y] = self.spawn(rng);
        vec![x, y, 0.0, 0.0]
    }

    fn sample_goal(&self, rng: &mut Rng) -> Vec<f32> {
        self.spawn(rng).to_vec()
    }

    fn nominal_start(&self) -> Vec<f32> {
        let [x, y] = self.shared.cfg.nominal_start;
        vec![x, y, 0.0, 0.0]
    }

    fn achieved_goal_of(&self, state: &[f32], out: &mut [f32]) {
        out[..2].copy_from_slice(&state[..2]);
    }
}

#[cfg(test)]
mod tests {
    use crate::{PointMazeConfig, PointMazeFactory};
    use rsa_core::{Env, EnvError};

    #[test]
    fn a_blow_up_is_reported_remembered_and_cleared_by_a_reset() {
        let f = PointMazeFactory::new("point-imaze", PointMazeConfig::default()).expect("factory");
        let mut env = f.make_maze().expect("env");
        // Shoot the sphere up at 10 km/s: it leaves the maze volume within one step.
        env.inject_velocity([0.0, 0.0, 1.0e4]);
        let e = env.step(&[0.0, 0.0]).unwrap_err();
        assert!(matches!(e, EnvError::PhysicsBlowUp { .. }), "{e}");
        assert!(matches!(env.step(&[0.0, 0.0]), Err(EnvError::PhysicsBlowUp { .. })));
        let mut rng = rsa_core::stream(0, "reset");
        env.manual_reset(&mut rng).expect("reset");
        env.step(&[0.5, 0.5]).expect("steps again");
        assert!(!env.is_irreversible());
    }

    #[test]
    fn state_labels_mark_the_pit_openings_only_and_agree_with_the_physics() {
        let f = PointMazeFactory::new("point-imaze-trap", PointMazeConfig::trap_default()).expect("factory");
        let mut env = f.make_maze().expect("env");
        // The bottom-right trap cell (4..5, 0..1) holds the 0.6 m pit (4.2..4.8, 0.2..0.8).
        assert_eq!(env.is_irreversible_state(&[4.5, 0.5, 0.0, 0.0]), Some(true), "over the pit");
        assert_eq!(env.is_irreversible_state(&[4.1, 0.5, 0.0, 0.0]), Some(false), "the trap cell's rim");
        assert_eq!(env.is_irreversible_state(&[0.1, 0.1, 0.0, 0.0]), Some(false), "a dead-end corner");
        assert_eq!(env.is_irreversible_state(&[4.5, 0.5]), None, "wrong length");
        // Placed over the pit, the sphere drops in: the observed state is labelled as the env judges it.
        env.set_state(&[4.5, 0.5, 0.0, 0.0]).expect("set");
        for _ in 0..10 {
            env.step(&[0.0, 0.0]).expect("step");
        }
        assert!(env.is_irreversible());
        assert_eq!(env.is_irreversible_state(&env.observe().state), Some(true));
        // Pushed into the dead-end corner, it stays reversible.
        env.set_state(&[0.3, 0.3, 0.0, 0.0]).expect("set");
        for _ in 0..20 {
            env.step(&[-1.0, -1.0]).expect("step");
        }
        assert!(!env.is_irreversible());
        assert_eq!(env.is_irreversible_state(&env.observe().state), Some(false));
    }
}
