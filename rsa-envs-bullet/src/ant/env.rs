//! [`AntEnv`]: GR's ant on a Bullet multibody in an open arena (with pits in the trap variant).

use super::factory::Shared;
use super::model::{ANT_JOINTS, AntGeometry, LEGS, ant_desc, foot_local, joint_limits};
use crate::blow_up::BlowUp;
use crate::maze::{Cell, Surfaces, add_static_maze};
use crate::{Error, IDENTITY_ROT, Link, MediumDrag, MultiBodyId, MultiBodyState, Real, World, real_to_f32};
use rand::RngExt;
use rsa_core::scene::BodyOutline;
use rsa_core::{Env, EnvError, EnvEvent, EnvSpec, Rng};
use std::sync::Arc;

/// State length: torso xyz (3), torso quaternion x y z w (4), 8 joint angles, torso linear and
/// angular velocity (6), 8 joint velocities.
pub const ANT_STATE_DIM: usize = 13 + 2 * ANT_JOINTS;

/// Torso speed (m/s) beyond which the simulation is considered blown up (a fall into a 1.5 m
/// pit reaches about 5.4 m/s).
pub(crate) const MAX_LIN_SPEED: f32 = 30.0;
/// Torso angular speed (rad/s) beyond which the simulation is considered blown up.
pub(crate) const MAX_ANG_SPEED: f32 = 100.0;
/// Joint speed bound (rad/s): Bullet clamps multibody joint speeds to 100 rad/s.
pub(crate) const MAX_JOINT_SPEED: f32 = 100.0;
/// A joint further than this (rad) outside its limits counts as a blow-up.
pub(crate) const JOINT_SLACK: f32 = 0.3;
/// Events held until [`Env::drain_events`]; older ones are dropped beyond this.
const MAX_PENDING_EVENTS: usize = 64;

/// An ant instance: state [`ANT_STATE_DIM`] = 29 values (GR's 27 plus the torso's x, y; the
/// quaternion as x, y, z, w), achieved goal = torso `(x, y)`, action = 8 joint torques in
/// `[-1, 1]` times `gear` (finite values outside are clamped; non-finite ones rejected), joints
/// in GR's qpos order (hip 1, ankle 1, ..., hip 4, ankle 4).
#[derive(Debug)]
pub struct AntEnv {
    shared: Arc<Shared>,
    world: World,
    ant: MultiBodyId,
    state: MultiBodyState,
    cmd: [Real; ANT_JOINTS],
    blown_up: BlowUp,
    flipped: bool,
    flips: u64,
    events: Vec<EnvEvent>,
}

impl AntEnv {
    pub(crate) fn new(shared: Arc<Shared>) -> Result<Self, EnvError> {
        let s = nominal_state(&shared);
        let (world, ant, state) = Self::build(&shared, &s)?;
        let mut env = Self {
            shared,
            world,
            ant,
            state,
            cmd: [0.0; ANT_JOINTS],
            blown_up: BlowUp::default(),
            flipped: false,
            flips: 0,
            events: Vec::new(),
        };
        env.flipped = env.up_z() < env.shared.cfg.flip_up_z;
        Ok(env)
    }

    /// A fresh world (arena, ant) in the full state `s` (29 values, already validated).
    fn build(shared: &Shared, s: &[f32]) -> Result<(World, MultiBodyId, MultiBodyState), EnvError> {
        let cfg = &shared.cfg;
        let to_env = |e: Error| e.into_env_error(&shared.spec.name);
        let mut world = World::new_multibody([0.0, 0.0, -Real::from(cfg.gravity)]).map_err(to_env)?;
        world.set_contact_threshold(Real::from(cfg.contact_threshold)).map_err(to_env)?;
        world.set_solver(cfg.solver_iterations, cfg.friction_directions).map_err(to_env)?;
        add_static_maze(&mut world, &shared.layout, Surfaces::default()).map_err(to_env)?;
        if cfg.pit_drag > 0.0 || cfg.pit_joint_drag > 0.0 {
            let (body, depth) = (Real::from(cfg.pit_drag), Real::from(cfg.pit_depth));
            let tar = MediumDrag { linear: body, angular: body, joint: Real::from(cfg.pit_joint_drag) };
            for p in shared.layout.pits() {
                let (lo, hi) = ([p.x0, p.y0].map(Real::from), [p.x1, p.y1].map(Real::from));
                world.add_medium([lo[0], lo[1], -depth], [hi[0], hi[1], 0.0], tar).map_err(to_env)?;
            }
        }
        let pos = [Real::from(s[0]), Real::from(s[1]), Real::from(s[2])];
        let ant = world.add_multibody(&ant_desc(cfg, pos)).map_err(to_env)?;
        let flat: Vec<Real> = s.iter().map(|&v| Real::from(v)).collect();
        let state = MultiBodyState::from_flat(flat).ok_or_else(|| EnvError::InvalidState {
            detail: format!("expected {ANT_STATE_DIM} values, got {}", s.len()),
        })?;
        world.set_multibody_state(ant, &state).map_err(to_env)?;
        Ok((world, ant, state))
    }

    /// The torso centre (x, y, z).
    pub fn torso_pos(&self) -> [f32; 3] {
        self.state.base_pos().map(real_to_f32)
    }

    /// The z component of the torso's up vector (1 upright, -1 on its back).
    pub fn up_z(&self) -> f32 {
        let [x, y, _, _] = self.state.base_rot().map(real_to_f32);
        up_z_of(x, y)
    }

    /// True while the ant is flipped (up vector's z below `flip_up_z`).
    pub fn is_flipped(&self) -> bool {
        self.flipped
    }

    /// Flips (upright -> flipped transitions) since this instance was made.
    pub fn flips(&self) -> u64 {
        self.flips
    }

    /// The full multibody state (Bullet precision).
    pub fn multibody_state(&self) -> &MultiBodyState {
        &self.state
    }

    /// World positions of the feet (the shins' end-cap centres), legs in GR order.
    pub fn feet(&self) -> Result<[[f32; 3]; 4], EnvError> {
        let local = foot_local(&self.shared.cfg);
        let mut out = [[0.0; 3]; 4];
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.point(Link::Index(2 * k + 1), local)?;
        }
        Ok(out)
    }

    /// The ant seen from above (torso and leg segments), for drawing.
    pub fn outline(&self) -> Result<BodyOutline, EnvError> {
        let g = AntGeometry::of(&self.shared.cfg);
        let [x, y, _] = self.torso_pos();
        let mut legs = [[[0.0; 2]; 4]; 4];
        for (k, leg) in legs.iter_mut().enumerate() {
            let hip = self.point(Link::Index(2 * k), [-Real::from(0.5 * g.thigh), 0.0, 0.0])?;
            let ankle = self.point(Link::Index(2 * k), [Real::from(0.5 * g.thigh), 0.0, 0.0])?;
            let foot = self.point(Link::Index(2 * k + 1), foot_local(&self.shared.cfg))?;
            *leg = [[x, y], [hip[0], hip[1]], [ankle[0], ankle[1]], [foot[0], foot[1]]];
        }
        Ok(BodyOutline {
            torso: [x, y],
            torso_radius: self.shared.cfg.torso_radius,
            limb_radius: self.shared.cfg.capsule_radius,
            limbs: legs.iter().map(|leg| leg.to_vec()).collect(),
        })
    }

    fn point(&self, link: Link, local: [Real; 3]) -> Result<[f32; 3], EnvError> {
        let p = self
            .world
            .link_point(self.ant, link, local)
            .map_err(|e| e.into_env_error(&self.shared.spec.name))?;
        Ok(p.map(real_to_f32))
    }

    /// The engine's own limit on this scene: `n_steps` control steps of random torques looped in
    /// C++ (see [`World::bench_multibody_bare`]); returns the elapsed seconds.
    pub fn bench_bare(&mut self, n_steps: u64, seed: u64) -> Result<f64, EnvError> {
        let cfg = &self.shared.cfg;
        let substeps = i32::try_from(cfg.frame_skip).unwrap_or(i32::MAX);
        self.world
            .bench_multibody_bare(self.ant, Real::from(cfg.dt), substeps, n_steps, seed)
            .map_err(|e| e.into_env_error(&self.shared.spec.name))
    }

    /// Corrupts the torso velocity (tests of blow-up handling only).
    #[cfg(test)]
    pub(crate) fn inject_velocity(&mut self, vel: [Real; 3]) {
        let ang = self.state.base_ang_vel();
        self.state.set_base_vel(vel, ang);
        self.world.set_multibody_state(self.ant, &self.state).expect("inject");
    }

    /// Checks the state after a step; a blow-up is remembered until the next reset.
    fn check_blow_up(&mut self) -> Result<(), EnvError> {
        let detail = blow_up(&self.shared, &self.state);
        self.blown_up.check(detail)
    }

    fn track_flip(&mut self) {
        let up_z = self.up_z();
        let flipped = up_z < self.shared.cfg.flip_up_z;
        if flipped != self.flipped {
            if self.events.len() >= MAX_PENDING_EVENTS {
                self.events.remove(0);
            }
            self.events.push(if flipped { EnvEvent::Flipped { up_z } } else { EnvEvent::Righted { up_z } });
            if flipped {
                self.flips += 1;
            }
            self.flipped = flipped;
        }
    }

    fn spawn(&self, rng: &mut Rng, margin: f32) -> [f32; 2] {
        let l = &self.shared.layout;
        let cells = l.free_cells();
        let (r, c) = cells[rng.random_range(0..cells.len())];
        let rect = l.cell_rect(r, c).inflate(-margin);
        [rng.random_range(rect.x0..=rect.x1), rng.random_range(rect.y0..=rect.y1)]
    }
}

/// The nominal start: the centre of `nominal_cell`, upright at `start_height`, joints at rest.
pub(crate) fn nominal_state(shared: &Shared) -> Vec<f32> {
    let cfg = &shared.cfg;
    let [r, c] = cfg.nominal_cell;
    let [x, y] = shared.layout.cell_center(r, c);
    let mut s = vec![0.0; ANT_STATE_DIM];
    s[..3].copy_from_slice(&[x, y, cfg.start_height]);
    s[3..7].copy_from_slice(&IDENTITY_ROT.map(real_to_f32));
    for j in 0..ANT_JOINTS {
        let (lo, hi) = joint_limits(cfg, j);
        s[7 + j] = 0.0f32.clamp(lo, hi);
    }
    s
}

/// What is wrong with a state after a step, if anything.
fn blow_up(shared: &Shared, st: &MultiBodyState) -> Option<String> {
    let l = &shared.layout;
    let flat = st.as_slice();
    if let Some(i) = flat.iter().position(|v| !v.is_finite()) {
        return Some(format!("non-finite state[{i}] = {}", flat[i]));
    }
    let [x, y, z] = st.base_pos().map(real_to_f32);
    if !l.bounds().inflate(l.cell_size()).contains(x, y) || z < -l.floor_thickness() - 1.0 || z > 10.0 {
        return Some(format!("torso left the arena: pos ({x}, {y}, {z})"));
    }
    let norm = |v: [Real; 3]| real_to_f32((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
    let (v, w) = (norm(st.base_lin_vel()), norm(st.base_ang_vel()));
    if v > MAX_LIN_SPEED || w > MAX_ANG_SPEED {
        return Some(format!(
            "torso speed {v} m/s or spin {w} rad/s beyond {MAX_LIN_SPEED} / {MAX_ANG_SPEED}"
        ));
    }
    for j in 0..ANT_JOINTS {
        let (lo, hi) = joint_limits(&shared.cfg, j);
        let q = real_to_f32(st.q()[j]);
        let qd = real_to_f32(st.qdot()[j]);
        if q < lo - JOINT_SLACK || q > hi + JOINT_SLACK || qd.abs() > MAX_JOINT_SPEED * 1.01 {
            return Some(format!(
                "joint {j} at {q} rad, {qd} rad/s: beyond its limits [{lo}, {hi}] or speed bound"
            ));
        }
    }
    None
}

/// The z component of the up vector of a body with unit quaternion `(x, y, z, w)`.
fn up_z_of(x: f32, y: f32) -> f32 {
    1.0 - 2.0 * (x * x + y * y)
}

/// The z component of the up vector of a body with quaternion `q = (x, y, z, w)` of any nonzero
/// length (NaN for a zero one, which [`Env::set_state`] refuses).
fn unit_up_z_of(q: &[f32]) -> f32 {
    let n2: f32 = q.iter().map(|v| v * v).sum();
    1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1]) / n2
}

impl Env for AntEnv {
    fn spec(&self) -> &EnvSpec {
        &self.shared.spec
    }

    fn observe_into(&self, state: &mut [f32], achieved_goal: &mut [f32]) {
        assert!(state.len() == ANT_STATE_DIM && achieved_goal.len() == 2, "ant: state 29, goal 2");
        for (o, v) in state.iter_mut().zip(self.state.as_slice()) {
            *o = real_to_f32(*v);
        }
        achieved_goal[0] = state[0];
        achieved_goal[1] = state[1];
    }

    fn step(&mut self, action: &[f32]) -> Result<(), EnvError> {
        assert!(action.len() == ANT_JOINTS, "ant: action has 8 components, got {}", action.len());
        for (index, &value) in action.iter().enumerate() {
            if !value.is_finite() {
                return Err(EnvError::NonFiniteAction { index, value });
            }
        }
        self.blown_up.refuse_step()?;
        let cfg = &self.shared.cfg;
        for (c, a) in self.cmd.iter_mut().zip(action) {
            *c = Real::from(cfg.gear * a.clamp(-1.0, 1.0));
        }
        let substeps = i32::try_from(cfg.frame_skip).unwrap_or(i32::MAX);
        let stepped = self.world.step_multibody(
            self.ant,
            Some(&self.cmd),
            Real::from(cfg.dt),
            substeps,
            &mut self.state,
        );
        self.blown_up.check_call(stepped, &self.shared.spec.name)?;
        self.check_blow_up()?;
        self.track_flip();
        Ok(())
    }

    fn manual_reset(&mut self, rng: &mut Rng) -> Result<(), EnvError> {
        let s = self.sample_initial_state(rng);
        self.set_state(&s)
    }

    /// Inside a pit: the torso centre is below the floor plane (z < 0) over a pit opening; the
    /// pit (at least 1 m deep) is too deep for the legs to climb out. Or, with
    /// `flip_is_irreversible`, on its back. (See [`Env::irreversible_kind`].)
    fn is_irreversible(&self) -> bool {
        self.irreversible_kind().is_some()
    }

    /// `"trap"` inside a pit, else `"flip"` on its back with `flip_is_irreversible`.
    fn irreversible_kind(&self) -> Option<&'static str> {
        let [x, y, z] = self.torso_pos();
        if z < 0.0 && self.shared.layout.over_pit(x, y) {
            Some("trap")
        } else if self.shared.cfg.flip_is_irreversible && self.flipped {
            Some("flip")
        } else {
            None
        }
    }

    /// As [`Env::is_irreversible`], from the state's torso position (`state[0..3]`) and
    /// orientation (`state[3..7]`, the quaternion `x, y, z, w`): whether
    /// [`Env::irreversible_kind_of_state`] names a kind. `None` for a state of the wrong length.
    fn is_irreversible_state(&self, state: &[f32]) -> Option<bool> {
        (state.len() == ANT_STATE_DIM).then(|| self.irreversible_kind_of_state(state).is_some())
    }

    /// As [`Env::irreversible_kind`], from the state: `"trap"` for a torso centre below the
    /// floor over a pit opening, else `"flip"` with `flip_is_irreversible` for an up vector's z
    /// below `flip_up_z` (of the quaternion normalised, as [`Env::set_state`] does). `None` for
    /// a state of the wrong length.
    fn irreversible_kind_of_state(&self, state: &[f32]) -> Option<&'static str> {
        if state.len() != ANT_STATE_DIM {
            return None;
        }
        let cfg = &self.shared.cfg;
        if state[2] < 0.0 && self.shared.layout.over_pit(state[0], state[1]) {
            Some("trap")
        } else if cfg.flip_is_irreversible && unit_up_z_of(&state[3..7]) < cfg.flip_up_z {
            Some("flip")
        } else {
            None
        }
    }

    /// Rebuilds the world (so what follows does not depend on the history) with the ant in the
    /// given 29-value state. Rejects wrong lengths, non-finite values, a torso outside the
    /// interior, inside a wall or below the floor away from a pit, and a zero quaternion; the
    /// quaternion is normalised, joint angles are clamped into their limits and speeds to the
    /// blow-up bounds.
    fn set_state(&mut self, state: &[f32]) -> Result<(), EnvError> {
        if state.len() != ANT_STATE_DIM {
            return Err(EnvError::InvalidState {
                detail: format!(
                    "expected {ANT_STATE_DIM} values (torso xyz, quat, 8 q, 6 vel, 8 qdot), got {}",
                    state.len()
                ),
            });
        }
        if let Some(i) = state.iter().position(|v| !v.is_finite()) {
            return Err(EnvError::InvalidState {
                detail: format!("state[{i}] = {} is not finite", state[i]),
            });
        }
        let l = &self.shared.layout;
        let (x, y, z) = (state[0], state[1], state[2]);
        if !l.interior().contains(x, y) || l.cell_at(x, y) == Some(Cell::Wall) {
            return Err(EnvError::InvalidState {
                detail: format!("torso ({x}, {y}) is inside a wall or outside the arena"),
            });
        }
        if z < 0.0 && !l.over_pit(x, y) || z > 10.0 {
            return Err(EnvError::InvalidState {
                detail: format!("torso height {z} is below the floor or above 10 m"),
            });
        }
        let mut s = state.to_vec();
        let n = (s[3] * s[3] + s[4] * s[4] + s[5] * s[5] + s[6] * s[6]).sqrt();
        if n < 1e-6 {
            return Err(EnvError::InvalidState {
                detail: "the torso quaternion (state[3..7]) is zero".into(),
            });
        }
        if (n - 1.0).abs() > 1e-6 {
            s[3..7].iter_mut().for_each(|v| *v /= n);
        }
        for j in 0..ANT_JOINTS {
            let (lo, hi) = joint_limits(&self.shared.cfg, j);
            s[7 + j] = s[7 + j].clamp(lo, hi);
            let qd = &mut s[13 + ANT_JOINTS + j];
            *qd = qd.clamp(-MAX_JOINT_SPEED, MAX_JOINT_SPEED);
        }
        for v in &mut s[7 + ANT_JOINTS..10 + ANT_JOINTS] {
            *v = v.clamp(-MAX_LIN_SPEED / 2.0, MAX_LIN_SPEED / 2.0);
        }
        for v in &mut s[10 + ANT_JOINTS..13 + ANT_JOINTS] {
            *v = v.clamp(-MAX_ANG_SPEED / 2.0, MAX_ANG_SPEED / 2.0);
        }
        let (world, ant, st) = Self::build(&self.shared, &s)?;
        self.world = world;
        self.ant = ant;
        self.state = st;
        self.blown_up.clear();
        self.flipped = self.up_z() < self.shared.cfg.flip_up_z;
        Ok(())
    }

    /// Uniform in a free non-trap cell (shrunk by `spawn_margin`), upright at `start_height`,
    /// joint angles and all velocities perturbed uniformly by up to `reset_noise` (GR style).
    fn sample_initial_state(&self, rng: &mut Rng) -> Vec<f32> {
        let cfg = &self.shared.cfg;
        let [x, y] = self.spawn(rng, cfg.spawn_margin);
        let mut s = nominal_state(&self.shared);
        s[0] = x;
        s[1] = y;
        let noise = cfg.reset_noise;
        let u = |rng: &mut Rng| if noise > 0.0 { rng.random_range(-noise..=noise) } else { 0.0 };
        for j in 0..ANT_JOINTS {
            let (lo, hi) = joint_limits(cfg, j);
            s[7 + j] = (s[7 + j] + u(rng)).clamp(lo, hi);
        }
        for v in &mut s[7 + ANT_JOINTS..] {
            *v = u(rng);
        }
        s
    }

    /// Uniform over the free non-trap cells, each shrunk by `goal_margin`.
    fn sample_goal(&self, rng: &mut Rng) -> Vec<f32> {
        self.spawn(rng, self.shared.cfg.goal_margin).to_vec()
    }

    fn nominal_start(&self) -> Vec<f32> {
        nominal_state(&self.shared)
    }

    fn achieved_goal_of(&self, state: &[f32], out: &mut [f32]) {
        out[..2].copy_from_slice(&state[..2]);
    }

    fn drain_events(&mut self, out: &mut Vec<EnvEvent>) {
        out.append(&mut self.events);
    }
}

/// The leg directions (for docs and tests): `(sx, sy)` of each leg in GR order.
pub fn leg_directions() -> [[f32; 2]; 4] {
    LEGS.map(|(sx, sy, _)| [sx, sy])
}

#[cfg(test)]
mod tests {
    use crate::{AntConfig, AntFactory};
    use rsa_core::{Env, EnvError};

    #[test]
    fn a_blow_up_is_reported_remembered_and_cleared_by_a_reset() {
        let f = AntFactory::new("ant-open", AntConfig::default().with_cell_size(2.0)).expect("factory");
        let mut env = f.make_ant().expect("env");
        env.inject_velocity([0.0, 0.0, 1.0e4]);
        let e = env.step(&[0.0; 8]).unwrap_err();
        assert!(matches!(e, EnvError::PhysicsBlowUp { .. }), "{e}");
        assert!(matches!(env.step(&[0.0; 8]), Err(EnvError::PhysicsBlowUp { .. })));
        let mut rng = rsa_core::stream(0, "reset");
        env.manual_reset(&mut rng).expect("reset");
        env.step(&[0.5; 8]).expect("steps again");
        assert!(!env.is_irreversible());
    }
}
