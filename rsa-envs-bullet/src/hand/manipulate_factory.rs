//! [`HandManipulateFactory`]: validates a [`HandManipulateConfig`] once and builds independent
//! [`HandManipulate`]s.

use super::hand_sim::CubeScene;
use super::kinematics::Frame;
use super::palm::{palm_face_lowest_z, palm_frame};
use super::reach_factory::JOINT_RANGE_SLACK;
use super::rotation::{Quat, Vec3};
use super::{HAND_ACTUATORS, HAND_JOINTS, HandManipulate, HandManipulateConfig, HandModel, LinkShape};
use crate::bench::{BulletLoop, GR_HAND_MANIPULATE};
use crate::{BoxDesc, IDENTITY_ROT, Real};
use rsa_core::{Env, EnvError, EnvFactory, EnvSpec, SuccessCriterion};
use std::sync::Arc;

/// State length of HandManipulate: 24 q, 24 qdot, cube velocity (6), cube pose (7) (GR: 61).
pub const HAND_MANIPULATE_STATE_DIM: usize = 2 * HAND_JOINTS + 13;

/// Half size of the box around the rest position that bounds the cube's position in the goal
/// and state boxes, in metres (the cube can be tossed, but then it is usually dropped).
const CUBE_BOX_HALF: f32 = 0.25;

/// Half side of the square floor under the hand in metres: a dropped cube stays on it.
pub(crate) const CUBE_FLOOR_HALF: f64 = 1.0;

/// Everything instances of one task share (immutable after construction).
#[derive(Debug)]
pub(crate) struct ManipulateShared {
    pub(crate) cfg: HandManipulateConfig,
    pub(crate) model: HandModel,
    pub(crate) base: Frame,
    pub(crate) scene: CubeScene,
    /// The cube's centre resting on the palm at the nominal pose.
    pub(crate) rest: Vec3,
    pub(crate) spec: EnvSpec,
}

/// Builds HandManipulate instances; each has its own Bullet world.
#[derive(Debug, Clone)]
pub struct HandManipulateFactory {
    shared: Arc<ManipulateShared>,
}

impl HandManipulateFactory {
    /// Validates `cfg` and prepares task `name`. A bad config becomes [`EnvError::InvalidTask`]
    /// naming the field.
    pub fn new(name: &str, cfg: HandManipulateConfig) -> Result<Self, EnvError> {
        cfg.validate().map_err(|e| e.into_env_error(name))?;
        let model = HandModel::new(&cfg.hand);
        // Palm up: the palm side (-y of the palm frame) faces world +z, the fingers point to +y.
        let base = Frame {
            pos: [0.0; 3],
            rot: Quat::from_axis_angle([1.0, 0.0, 0.0], -std::f64::consts::FRAC_PI_2),
        };
        let nominal: Vec<f64> = cfg.initial_pose.iter().map(|&v| f64::from(v)).collect();
        let palm = palm_frame(&model, base, &nominal);
        let half_y = match model.joints[model.palm].shape {
            LinkShape::Box { half, .. } => half[1],
            _ => 0.0,
        };
        let c = f64::from(cfg.cube_size);
        let [px, pz] = cfg.cube_palm_position.map(f64::from);
        let rest = palm.point([px, -(half_y + 0.5 * c), pz]);
        let face = palm_face_lowest_z(&model, base, &nominal);
        let h = (0.5 * c) as Real;
        let scene = CubeScene {
            cube: BoxDesc {
                half: [h; 3],
                mass: Real::from(cfg.cube_mass),
                pos: rest.map(|v| v as Real),
                rot: IDENTITY_ROT,
                friction: Real::from(cfg.cube_friction),
                restitution: 0.0,
                contact_stiffness: Real::from(cfg.cube_contact_stiffness),
                contact_damping: Real::from(cfg.cube_contact_damping),
            },
            floor_top: face - f64::from(cfg.floor_depth),
        };
        let r = rest.map(|v| v as f32);
        // Quaternions are observed with w >= 0 (q and -q are one rotation).
        let goal_low =
            vec![r[0] - CUBE_BOX_HALF, r[1] - CUBE_BOX_HALF, r[2] - CUBE_BOX_HALF, 0.0, -1.0, -1.0, -1.0];
        let goal_high =
            vec![r[0] + CUBE_BOX_HALF, r[1] + CUBE_BOX_HALF, r[2] + CUBE_BOX_HALF, 1.0, 1.0, 1.0, 1.0];
        let v = cfg.hand.joint_speed_bound;
        let mut state_low = Vec::with_capacity(HAND_MANIPULATE_STATE_DIM);
        let mut state_high = Vec::with_capacity(HAND_MANIPULATE_STATE_DIM);
        for j in &model.joints {
            state_low.push(j.range[0] as f32 - JOINT_RANGE_SLACK);
            state_high.push(j.range[1] as f32 + JOINT_RANGE_SLACK);
        }
        state_low.extend([-v; HAND_JOINTS]);
        state_high.extend([v; HAND_JOINTS]);
        let (lin, ang) = (cfg.cube_speed_bound, cfg.cube_spin_bound);
        state_low.extend([-lin, -lin, -lin, -ang, -ang, -ang]);
        state_high.extend([lin, lin, lin, ang, ang, ang]);
        // Below the rest position the cube can fall to the floor (then it is dropped).
        let floor_z = scene.floor_top as f32;
        let reach = CUBE_FLOOR_HALF as f32;
        state_low.extend([r[0] - reach, r[1] - reach, floor_z, 0.0, -1.0, -1.0, -1.0]);
        state_high.extend([r[0] + reach, r[1] + reach, goal_high[2], 1.0, 1.0, 1.0, 1.0]);
        let spec = EnvSpec {
            name: name.to_string(),
            state_dim: HAND_MANIPULATE_STATE_DIM,
            goal_dim: 7,
            action_dim: HAND_ACTUATORS,
            action_low: vec![-1.0; HAND_ACTUATORS],
            action_high: vec![1.0; HAND_ACTUATORS],
            goal_low,
            goal_high,
            state_low,
            state_high,
            success: SuccessCriterion::Pose { pos_eps: cfg.judged_position_eps(), rot_eps: cfg.rotation_eps },
            min_episode_separation: cfg.min_episode_separation,
            has_irreversible_states: true,
            // m(s) = the object's pose (position, quaternion w x y z), the state's last 7 values.
            achieved_goal_indices: Some((HAND_MANIPULATE_STATE_DIM - 7..HAND_MANIPULATE_STATE_DIM).collect()),
        };
        let factory = Self { shared: Arc::new(ManipulateShared { cfg, model, base, scene, rest, spec }) };
        factory.make_manipulate()?;
        Ok(factory)
    }

    /// The validated config.
    pub fn config(&self) -> &HandManipulateConfig {
        &self.shared.cfg
    }

    /// The hand's kinematic model.
    pub fn model(&self) -> &HandModel {
        &self.shared.model
    }

    /// The cube's centre resting on the palm at the nominal pose (world coordinates).
    pub fn rest_position(&self) -> Vec3 {
        self.shared.rest
    }

    /// A fresh instance as its concrete type (nominal pose, cube at rest on the palm).
    pub fn make_manipulate(&self) -> Result<HandManipulate, EnvError> {
        HandManipulate::new(Arc::clone(&self.shared))
    }
}

impl EnvFactory for HandManipulateFactory {
    fn spec(&self) -> &EnvSpec {
        &self.shared.spec
    }

    /// HandManipulate has no internal randomness; `seed` is unused.
    fn make(&self, _seed: u64) -> Result<Box<dyn Env>, EnvError> {
        Ok(Box::new(self.make_manipulate()?))
    }

    /// The hand at its nominal pose with the cube on the palm.
    fn scene(&self) -> Result<Option<rsa_core::scene::Scene3d>, EnvError> {
        Ok(Some(self.make_manipulate()?.scene()))
    }

    /// The same scene stepped in C++ (random commands), compared with GR_HAND_MANIPULATE.
    fn bare_loop(&self) -> Option<Box<dyn rsa_core::BareLoop + '_>> {
        let c = &self.shared.cfg;
        let run = Box::new(|steps, seed| self.make_manipulate()?.bench_bare(steps, seed));
        Some(Box::new(BulletLoop {
            frame_skip: c.hand.substeps,
            dt: c.hand.dt,
            peer: GR_HAND_MANIPULATE,
            run,
        }))
    }
}
