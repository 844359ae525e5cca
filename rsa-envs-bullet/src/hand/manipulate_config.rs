//! [`HandManipulateConfig`]: every number of the HandManipulate task, with the ENV_SPECS defaults.

use super::hand_config::field_err;
use super::reach_config::check_pose;
use super::{GoalMode, HAND_JOINTS, HandConfig, HandModel};
use crate::Error;
use serde::{Deserialize, Serialize};

/// Parameters of HandManipulate: turn (and, in `full` mode, place) a cube resting on the upturned
/// palm. Every field may be set from TOML; unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandManipulateConfig {
    /// The hand (geometry, motors, physics rate).
    pub hand: HandConfig,
    /// What a goal asks for: `rotate_z` (default), `rotate_xyz` or `full`.
    pub goal_mode: GoalMode,
    /// Edge length of the cube in metres (default: 0.05).
    pub cube_size: f32,
    /// Mass of the cube in kg (default: 0.1).
    pub cube_mass: f32,
    /// Friction coefficient of the cube; contacts use the product with the hand's 1.0, so the cube
    /// slides off a palm tilted beyond atan(0.4) = 22 degrees (default: 0.4).
    pub cube_friction: f32,
    /// Stiffness of each of the cube's contact points in N/m (a face resting flat has four); with
    /// `cube_contact_damping`, both > 0, a soft spring-damper contact like MuJoCo's (GR's `solref`
    /// 0.02 s on the 0.071 kg block is about 200 N/m and 7.5 N s/m for the whole contact); both 0
    /// (default): Bullet's rigid contact.
    pub cube_contact_stiffness: f32,
    /// Damping of the cube's contacts in N s/m (default: 0; see `cube_contact_stiffness`).
    pub cube_contact_damping: f32,
    /// Rest position of the cube's centre on the palm, as (x, z) in the palm frame (x across the
    /// palm towards the thumb, z from the wrist towards the fingers) in metres (default: [-0.014, 0.045]: towards the little finger, so that even a cube turned
    /// by 45 degrees clears the thumb).
    pub cube_palm_position: [f32; 2],
    /// Success: position within this many metres, judged in `full` mode only (default: 0.01, GR).
    pub position_eps: f32,
    /// Success: rotation within this many radians (default: 0.1, GR).
    pub rotation_eps: f32,
    /// `full` mode: the goal position is the rest position plus a uniform offset in these world
    /// ranges `[[x0, x1], [y0, y1], [z0, z1]]` in metres (default: x +-0.01, y +-0.02, z 0 .. 0.02).
    pub target_position_range: [[f32; 2]; 3],
    /// The nominal joint angles, WRJ1 .. THJ0 in radians (default: wrist level, fingers extended,
    /// thumb slightly flexed: the palm is a flat table).
    pub initial_pose: [f32; HAND_JOINTS],
    /// rho_0: each joint of the nominal pose perturbed uniformly by up to this many radians (default: 0.02).
    pub initial_noise: f32,
    /// rho_0: the cube's rest position perturbed uniformly by up to this many metres along the palm
    /// (default: 0.003); its yaw is uniform in [-pi, pi].
    pub cube_position_noise: f32,
    /// Dropped (irreversible): the cube's centre is more than this far below the lowest corner of
    /// the palm's face, in metres (default: 0.05, one cube size).
    pub drop_depth: f32,
    /// Depth of the static floor below the palm's face in metres; a dropped cube lands there, out
    /// of the fingers' reach (default: 0.35).
    pub floor_depth: f32,
    /// Minimum pose distance (angle, plus position in `full` mode) between start and goal of
    /// evaluation episodes (default: 0.2).
    pub min_episode_separation: f32,
    /// Bound of the cube's linear speed in m/s in the state box (default: 5).
    pub cube_speed_bound: f32,
    /// Bound of the cube's angular speed in rad/s in the state box (default: 100).
    pub cube_spin_bound: f32,
}

/// The default HandManipulate pose: wrist level, fingers straight, thumb along the palm.
pub const MANIPULATE_INITIAL_POSE: [f32; HAND_JOINTS] = [
    0.0, 0.0, // wrist
    0.0, 0.0, 0.0, 0.0, // index
    0.0, 0.0, 0.0, 0.0, // middle
    0.0, 0.0, 0.0, 0.0, // ring
    0.0, 0.0, 0.0, 0.0, 0.0, // little
    0.0, 0.1, 0.0, 0.0, 0.0, // thumb
];

impl Default for HandManipulateConfig {
    fn default() -> Self {
        Self {
            hand: HandConfig::default(),
            goal_mode: GoalMode::RotateZ,
            cube_size: 0.05,
            cube_mass: 0.1,
            cube_friction: 0.4,
            cube_contact_stiffness: 0.0,
            cube_contact_damping: 0.0,
            cube_palm_position: [-0.014, 0.045],
            position_eps: 0.01,
            rotation_eps: 0.1,
            target_position_range: [[-0.01, 0.01], [-0.02, 0.02], [0.0, 0.02]],
            initial_pose: MANIPULATE_INITIAL_POSE,
            initial_noise: 0.02,
            cube_position_noise: 0.003,
            drop_depth: 0.05,
            floor_depth: 0.35,
            min_episode_separation: 0.2,
            cube_speed_bound: 5.0,
            cube_spin_bound: 100.0,
        }
    }
}

impl HandManipulateConfig {
    /// Checks every field; errors name the field (and any field it conflicts with) and the allowed values.
    pub fn validate(&self) -> Result<(), Error> {
        self.hand.validate()?;
        let positive = [
            ("cube_mass", self.cube_mass),
            ("position_eps", self.position_eps),
            ("rotation_eps", self.rotation_eps),
            ("drop_depth", self.drop_depth),
            ("cube_speed_bound", self.cube_speed_bound),
            ("cube_spin_bound", self.cube_spin_bound),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(field_err(field, v, "must be a finite number > 0".into()));
            }
        }
        if !(self.cube_size.is_finite() && (0.01..=0.1).contains(&self.cube_size)) {
            return Err(field_err("cube_size", self.cube_size, "must be in [0.01, 0.1] m".into()));
        }
        if !(self.cube_friction.is_finite() && (0.0..=10.0).contains(&self.cube_friction)) {
            return Err(field_err("cube_friction", self.cube_friction, "must be in [0, 10]".into()));
        }
        let (k, d) = (self.cube_contact_stiffness, self.cube_contact_damping);
        let soft = k.is_finite() && d.is_finite() && k > 0.0 && d > 0.0;
        if !(soft || (k == 0.0 && d == 0.0)) {
            return Err(field_err(
                "cube_contact_stiffness",
                format!("{k} (cube_contact_damping = {d})"),
                "`cube_contact_stiffness` and `cube_contact_damping` must both be finite and > 0 (a soft contact) or both 0 (rigid)".into(),
            ));
        }
        let non_negative = [
            ("initial_noise", self.initial_noise),
            ("cube_position_noise", self.cube_position_noise),
            ("min_episode_separation", self.min_episode_separation),
        ];
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(field_err(field, v, "must be a finite number >= 0".into()));
            }
        }
        if self.initial_noise > 0.2 {
            return Err(field_err("initial_noise", self.initial_noise, "must be <= 0.2 rad".into()));
        }
        let [px, pz] = self.cube_palm_position;
        let half = self.hand.palm_half_extents;
        let palm_x = [0.011 - half[0], 0.011 + half[0]];
        if !(px.is_finite()
            && pz.is_finite()
            && px > palm_x[0]
            && px < palm_x[1]
            && pz > 0.0
            && pz < 2.0 * half[2])
        {
            return Err(Error::Field {
                field: "cube_palm_position",
                value: format!("[{px}, {pz}]"),
                allowed: format!(
                    "must lie on the palm (`hand.palm_half_extents`): x in ({}, {}), z in (0, {})",
                    palm_x[0],
                    palm_x[1],
                    2.0 * half[2]
                ),
            });
        }
        for (axis, [lo, hi]) in ["x", "y", "z"].iter().zip(self.target_position_range) {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi && lo.abs() <= 0.1 && hi.abs() <= 0.1) {
                return Err(Error::Field {
                    field: "target_position_range",
                    value: format!("{axis}: [{lo}, {hi}]"),
                    allowed: "each range [lo, hi] must have lo <= hi within +-0.1 m".into(),
                });
            }
        }
        if !(self.floor_depth.is_finite() && self.floor_depth > self.drop_depth + self.cube_size) {
            return Err(field_err(
                "floor_depth",
                self.floor_depth,
                format!(
                    "must exceed drop_depth + cube_size = {} so a dropped cube counts as dropped",
                    self.drop_depth + self.cube_size
                ),
            ));
        }
        check_pose("initial_pose", &self.initial_pose, &HandModel::new(&self.hand))
    }

    /// The success criterion's position threshold: `Some(position_eps)` in `full` mode, else `None`.
    pub fn judged_position_eps(&self) -> Option<f32> {
        self.goal_mode.judges_position().then_some(self.position_eps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_env_specs_and_conflicts_are_named() {
        let c = HandManipulateConfig::default();
        c.validate().expect("valid");
        assert_eq!(
            (c.cube_size, c.position_eps, c.rotation_eps, c.goal_mode),
            (0.05, 0.01, 0.1, GoalMode::RotateZ)
        );
        assert_eq!(c.judged_position_eps(), None);
        let c: HandManipulateConfig = toml::from_str("goal_mode = \"full\"").expect("parse");
        assert_eq!(c.judged_position_eps(), Some(0.01));
        let bad = HandManipulateConfig { floor_depth: 0.05, ..HandManipulateConfig::default() };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("floor_depth") && e.contains("drop_depth"), "{e}");
        let bad = HandManipulateConfig { cube_palm_position: [0.2, 0.04], ..HandManipulateConfig::default() };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "cube_palm_position", .. })));
        assert!(toml::from_str::<HandManipulateConfig>("goal = 1").is_err());
    }
}
