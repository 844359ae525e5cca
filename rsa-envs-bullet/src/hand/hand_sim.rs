//! [`HandSim`]: one Bullet world holding the hand multibody (and, for HandManipulate, a cube and a
//! floor), stepped one control step per FFI call.

use super::hand_body::{from_xyzw, hand_desc, real_to_f64, real3, site_in_link_frame, to_xyzw};
use super::kinematics::Frame;
use super::rotation::{Quat, Vec3};
use super::{HAND_FINGERTIPS, HAND_JOINTS, HandConfig, HandModel};
use crate::{BodyId, BodyPose, BoxDesc, Error, Link, MultiBodyId, MultiBodyState, Real, World};

/// The cube and the floor under the hand (HandManipulate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CubeScene {
    /// The cube as added (its pose is overwritten by [`HandSim::set`]).
    pub cube: BoxDesc,
    /// Height of the top of the static floor.
    pub floor_top: f64,
}

/// A world with the hand at `base`; see the module doc.
#[derive(Debug)]
pub(crate) struct HandSim {
    world: World,
    hand: MultiBodyId,
    cube: Option<BodyId>,
    state: MultiBodyState,
    targets: [Real; HAND_JOINTS],
    dt: Real,
    substeps: i32,
}

impl HandSim {
    /// A fresh world: the hand at rest at q, holding q (targets = q), and the cube (if any) at `cube_pose`.
    pub(crate) fn new(
        model: &HandModel,
        cfg: &HandConfig,
        base: Frame,
        scene: Option<&CubeScene>,
        q: &[f64],
        qdot: &[f64],
        cube_pose: Option<&BodyPose>,
    ) -> Result<Self, Error> {
        let mut world = World::new_multibody([0.0, 0.0, -Real::from(cfg.gravity)])?;
        world.set_solver_iterations(cfg.solver_iterations)?;
        let hand = world.add_multibody(&hand_desc(model, cfg, base))?;
        let mut cube = None;
        if let Some(s) = scene {
            let h = super::manipulate_factory::CUBE_FLOOR_HALF as Real;
            let floor_half = [h, h, 0.05];
            let center = [s.cube.pos[0], s.cube.pos[1], (s.floor_top - 0.05) as Real];
            world.add_static_box(floor_half, center, 1.0, 0.0)?;
            cube = Some(world.add_box(&s.cube)?);
        }
        let mut sim = Self {
            world,
            hand,
            cube,
            state: MultiBodyState::new(HAND_JOINTS),
            targets: [0.0; HAND_JOINTS],
            dt: Real::from(cfg.dt),
            substeps: i32::try_from(cfg.substeps).unwrap_or(i32::MAX),
        };
        sim.world.multibody_state(hand, &mut sim.state)?;
        for (k, (&qk, &vk)) in q.iter().zip(qdot).enumerate() {
            sim.state.q_mut()[k] = qk as Real;
            sim.state.qdot_mut()[k] = vk as Real;
            sim.targets[k] = qk as Real;
        }
        sim.world.set_multibody_state(hand, &sim.state)?;
        sim.world.set_joint_targets(hand, &sim.targets)?;
        if let (Some(id), Some(p)) = (cube, cube_pose) {
            sim.world.set_body_pose(id, p)?;
        }
        Ok(sim)
    }

    /// One control step towards joint `targets` (24, radians) in one FFI call: `substeps`
    /// physics steps, the PD torques (or the motors) acting at each.
    pub(crate) fn step(&mut self, targets: &[f64]) -> Result<(), Error> {
        for (t, &v) in self.targets.iter_mut().zip(targets) {
            *t = v as Real;
        }
        self.world.step_multibody(self.hand, Some(&self.targets), self.dt, self.substeps, &mut self.state)
    }

    /// Joint angle `k`.
    pub(crate) fn q(&self, k: usize) -> f64 {
        real_to_f64(self.state.q()[k])
    }

    /// Joint speed `k`.
    pub(crate) fn qdot(&self, k: usize) -> f64 {
        real_to_f64(self.state.qdot()[k])
    }

    /// All joint angles.
    pub(crate) fn q_all(&self) -> [f64; HAND_JOINTS] {
        std::array::from_fn(|k| self.q(k))
    }

    /// The 15 fingertip coordinates as Bullet places the sites.
    pub(crate) fn fingertips(&self, model: &HandModel) -> Result<[f64; 3 * HAND_FINGERTIPS], Error> {
        let mut out = [0.0; 3 * HAND_FINGERTIPS];
        for (k, tip) in model.fingertips.iter().enumerate() {
            let local = site_in_link_frame(model, tip.link, tip.offset);
            let p = self.world.link_point(self.hand, Link::Index(tip.link), local)?;
            for d in 0..3 {
                out[3 * k + d] = real_to_f64(p[d]);
            }
        }
        Ok(out)
    }

    /// The cube's pose and velocity (HandManipulate only).
    pub(crate) fn cube_pose(&self) -> Result<Option<BodyPose>, Error> {
        self.cube.map(|id| self.world.body_pose(id)).transpose()
    }

    /// The engine's own limit on this scene (see [`World::bench_multibody_bare`]).
    pub(crate) fn bench_bare(&mut self, n_steps: u64, seed: u64) -> Result<f64, Error> {
        self.world.bench_multibody_bare(self.hand, self.dt, self.substeps, n_steps, seed)
    }
}

/// A cube pose at rest with position `pos` and orientation `rot`.
pub(crate) fn resting_pose(pos: Vec3, rot: Quat) -> BodyPose {
    BodyPose { pos: real3(pos), rot: to_xyzw(rot), lin_vel: [0.0; 3], ang_vel: [0.0; 3] }
}

/// Position and orientation `(w, x, y, z)` of a body pose.
pub(crate) fn pose_parts(p: &BodyPose) -> (Vec3, Quat) {
    (p.pos.map(real_to_f64), from_xyzw(p.rot))
}
