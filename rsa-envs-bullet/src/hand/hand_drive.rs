//! [`HandDrive`] and [`HandLimits`]: how the joint targets become torques, and how the joint
//! ranges are held (strategies chosen in [`super::HandConfig`]).

use serde::{Deserialize, Serialize};

/// How the position targets drive the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandDrive {
    /// An explicit PD torque `kp (target - q) - kd qdot`, clamped to the joint's torque bound and
    /// recomputed every physics step (MuJoCo's position actuator plus joint damping, as GR's hand).
    /// Cheap: no constraint rows. Needs the armature for stability at dt 0.002.
    #[default]
    PdTorque,
    /// Bullet's `btMultiBodyJointMotor` constraint (`bullet_motor_kp`, `bullet_motor_kd`): stiff,
    /// no steady-state error, but one constraint row per joint in the solver (several times slower).
    BulletMotor,
}

/// How the joint ranges are held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandLimits {
    /// A stiff spring-damper torque beyond the range (`limit_stiffness`, `limit_damping`; MuJoCo's
    /// soft limits). The targets never leave the ranges, so it only acts against contacts and
    /// gravity. Cheap.
    #[default]
    Penalty,
    /// Bullet's `btMultiBodyJointLimitConstraint` (hard, two constraint rows per joint).
    Constraint,
}
