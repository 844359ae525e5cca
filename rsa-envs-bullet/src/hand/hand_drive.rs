//! [`HandDrive`]: how the joint targets become torques and how the joint ranges are held (the
//! strategy chosen in [`super::HandConfig`]).

use serde::{Deserialize, Serialize};

/// How the position targets drive the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandDrive {
    /// An explicit PD torque `kp (target - q) - kd qdot`, clamped to the joint's torque bound and
    /// recomputed every physics step in the shim (MuJoCo's position actuator plus joint damping);
    /// soft limits: a stiff spring-damper torque beyond the range (`limit_stiffness`,
    /// `limit_damping`, MuJoCo-like). Cheap: no constraint rows. Needs the armature for stability
    /// at dt 0.002.
    #[default]
    PdTorque,
    /// The layer's position motor ([`crate::Actuation::Position`]: a joint motor row with
    /// `btMultiBodyJointMotor`'s law, `bullet_motor_kp`, `bullet_motor_kd`) and hard speculative
    /// limit rows: stiff, no steady-state error, but constraint rows per joint in the solver
    /// (about 3.7x slower than `pd_torque` on hand-reach, docs/benchmarks.md).
    BulletMotor,
}
