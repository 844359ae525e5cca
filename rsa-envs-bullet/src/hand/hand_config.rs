//! [`HandConfig`]: geometry, masses, motors and physics rate of the dexterous hand (shared by both hand tasks).

use super::HandDrive;
use crate::Error;
use serde::{Deserialize, Serialize};

/// The hand's numbers. Lengths after Gymnasium-Robotics' Shadow hand (ENV_SPECS.md); every field may
/// be set from TOML under `[task.hand]`, unknown keys are rejected, omitted keys keep their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandConfig {
    /// Proximal segment length of the four fingers in metres (default: 0.045).
    pub proximal_length: f32,
    /// Middle segment length of the four fingers in metres (default: 0.025).
    pub middle_length: f32,
    /// Distal segment length (joint to fingertip site) of the four fingers in metres (default: 0.026).
    pub distal_length: f32,
    /// Thumb proximal segment length in metres (default: 0.038).
    pub thumb_proximal_length: f32,
    /// Thumb middle segment length in metres (default: 0.032).
    pub thumb_middle_length: f32,
    /// Thumb distal segment length (joint to fingertip site) in metres (default: 0.0275).
    pub thumb_distal_length: f32,
    /// Radius of the finger segment capsules in metres (default: 0.009).
    pub segment_radius: f32,
    /// Half extents of the palm box in the palm frame (x across, y through, z along the fingers)
    /// in metres (default: [0.033, 0.011, 0.042]).
    pub palm_half_extents: [f32; 3],
    /// Density of palm and finger segments in kg/m^3 (default: 1000).
    pub density: f32,
    /// Mass of the shapeless links between two joints at one point (knuckles, thumb hub) in kg
    /// (default: 0.005).
    pub hub_mass: f32,
    /// How targets drive the joints and limits are held: `pd_torque` (default) or `bullet_motor`.
    pub drive: HandDrive,
    /// `pd_torque`: finger position gain in N m/rad (default: 5.0).
    pub finger_kp: f32,
    /// `pd_torque`: finger damping in N m s/rad (default: 0.15, near critical with the armature).
    pub finger_kd: f32,
    /// `pd_torque`: wrist position gain in N m/rad (default: 100.0; the wrist carries the hand).
    pub wrist_kp: f32,
    /// `pd_torque`: wrist damping in N m s/rad (default: 2.0).
    pub wrist_kd: f32,
    /// Rotor inertia added about every finger joint axis in kg m^2 (MuJoCo's `armature`; default: 0.001).
    pub finger_armature: f32,
    /// Rotor inertia added about the wrist joint axes in kg m^2 (default: 0.02).
    pub wrist_armature: f32,
    /// `bullet_motor`: Bullet's motor kp, the fraction of the position error corrected per physics
    /// step (default: 0.04).
    pub bullet_motor_kp: f32,
    /// `bullet_motor`: Bullet's motor kd (default: 1.0).
    pub bullet_motor_kd: f32,
    /// `pd_torque`: soft-limit stiffness beyond a joint's range in N m/rad (default: 100.0).
    pub limit_stiffness: f32,
    /// `pd_torque`: soft-limit damping beyond a joint's range in N m s/rad (default: 0.1).
    pub limit_damping: f32,
    /// Largest torque of a finger joint in N m (default: 1.0).
    pub finger_max_torque: f32,
    /// Largest torque of a wrist joint in N m (default: 10.0).
    pub wrist_max_torque: f32,
    /// Target of a distal joint J0 per radian of its actuator's J1 target (the coupling of GR's
    /// tendons; default: 1.0, J0 follows J1).
    pub distal_coupling: f32,
    /// Friction coefficient of the hand's shapes (default: 1.0).
    pub friction: f32,
    /// Physics time step in seconds (default: 0.002, GR).
    pub dt: f32,
    /// Physics steps per env step (default: 20, i.e. 25 Hz control as GR).
    pub substeps: u32,
    /// Bullet solver iterations per physics step for the contacts (and, with `bullet_motor`, the
    /// motors and limits) (default: 4; Bullet's 10 costs 6% more instructions on HandManipulate,
    /// docs/benchmarks.md, for no difference the tests can see).
    pub solver_iterations: u32,
    /// Gravity in m/s^2, pointing down -z (default: 9.81).
    pub gravity: f32,
    /// Bound of every joint speed in rad/s in the state box; a speed beyond 10 x this is a blow-up
    /// (default: 60).
    pub joint_speed_bound: f32,
}

impl Default for HandConfig {
    fn default() -> Self {
        Self {
            proximal_length: 0.045,
            middle_length: 0.025,
            distal_length: 0.026,
            thumb_proximal_length: 0.038,
            thumb_middle_length: 0.032,
            thumb_distal_length: 0.0275,
            segment_radius: 0.009,
            palm_half_extents: [0.033, 0.011, 0.042],
            density: 1000.0,
            hub_mass: 0.005,
            drive: HandDrive::PdTorque,
            finger_kp: 5.0,
            finger_kd: 0.15,
            wrist_kp: 100.0,
            wrist_kd: 2.0,
            finger_armature: 0.001,
            wrist_armature: 0.02,
            bullet_motor_kp: 0.04,
            bullet_motor_kd: 1.0,
            limit_stiffness: 100.0,
            limit_damping: 0.1,
            finger_max_torque: 1.0,
            wrist_max_torque: 10.0,
            distal_coupling: 1.0,
            friction: 1.0,
            dt: 0.002,
            substeps: 20,
            solver_iterations: 4,
            gravity: 9.81,
            joint_speed_bound: 60.0,
        }
    }
}

impl HandConfig {
    /// Checks every field; errors name the field and the allowed values.
    pub fn validate(&self) -> Result<(), Error> {
        let lengths = [
            ("hand.proximal_length", self.proximal_length),
            ("hand.middle_length", self.middle_length),
            ("hand.distal_length", self.distal_length),
            ("hand.thumb_proximal_length", self.thumb_proximal_length),
            ("hand.thumb_middle_length", self.thumb_middle_length),
            ("hand.thumb_distal_length", self.thumb_distal_length),
        ];
        for (field, v) in lengths {
            in_range(field, v, 0.005, 0.2, "a length in [0.005, 0.2] m")?;
        }
        let shortest = lengths.iter().map(|l| l.1).fold(f32::INFINITY, f32::min);
        if !(self.segment_radius.is_finite()
            && self.segment_radius > 0.0
            && self.segment_radius < 0.5 * shortest)
        {
            return Err(field_err(
                "hand.segment_radius",
                self.segment_radius,
                format!("must be in (0, {}) m, half the shortest segment length", 0.5 * shortest),
            ));
        }
        for (i, h) in self.palm_half_extents.iter().enumerate() {
            if !(h.is_finite() && (0.002..=0.2).contains(h)) {
                return Err(Error::Field {
                    field: "hand.palm_half_extents",
                    value: format!("{:?}", self.palm_half_extents),
                    allowed: format!("component {i} must be in [0.002, 0.2] m"),
                });
            }
        }
        let positive = [
            ("hand.density", self.density),
            ("hand.hub_mass", self.hub_mass),
            ("hand.finger_max_torque", self.finger_max_torque),
            ("hand.wrist_max_torque", self.wrist_max_torque),
            ("hand.dt", self.dt),
            ("hand.gravity", self.gravity),
            ("hand.joint_speed_bound", self.joint_speed_bound),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(field_err(field, v, "must be a finite number > 0".into()));
            }
        }
        in_range("hand.bullet_motor_kp", self.bullet_motor_kp, 0.0, 1.0, "a fraction in [0, 1]")?;
        in_range("hand.bullet_motor_kd", self.bullet_motor_kd, 0.0, 10.0, "in [0, 10]")?;
        let gains = [
            ("hand.finger_kp", self.finger_kp),
            ("hand.finger_kd", self.finger_kd),
            ("hand.wrist_kp", self.wrist_kp),
            ("hand.wrist_kd", self.wrist_kd),
            ("hand.finger_armature", self.finger_armature),
            ("hand.wrist_armature", self.wrist_armature),
            ("hand.limit_stiffness", self.limit_stiffness),
            ("hand.limit_damping", self.limit_damping),
        ];
        for (field, v) in gains {
            if !(v.is_finite() && v >= 0.0) {
                return Err(field_err(field, v, "must be a finite number >= 0".into()));
            }
        }
        if self.drive == HandDrive::PdTorque && self.finger_armature.min(self.wrist_armature) <= 0.0 {
            return Err(field_err(
                "hand.finger_armature",
                self.finger_armature.min(self.wrist_armature),
                "`hand.finger_armature` and `hand.wrist_armature` must be > 0 with `hand.drive = \"pd_torque\"` (the explicit PD is unstable on the bare finger inertias)".into(),
            ));
        }
        in_range("hand.distal_coupling", self.distal_coupling, 0.0, 2.0, "in [0, 2]")?;
        in_range("hand.friction", self.friction, 0.0, 10.0, "in [0, 10]")?;
        if self.dt > 0.02 {
            return Err(field_err(
                "hand.dt",
                self.dt,
                "must be <= 0.02 s for a stable multibody solve".into(),
            ));
        }
        if self.solver_iterations == 0 || self.solver_iterations > 1000 {
            return Err(field_err(
                "hand.solver_iterations",
                self.solver_iterations,
                "must be in 1..=1000".into(),
            ));
        }
        if self.substeps == 0 || self.substeps > 10_000 {
            return Err(field_err("hand.substeps", self.substeps, "must be in 1..=10000".into()));
        }
        Ok(())
    }
}

fn in_range(field: &'static str, v: f32, lo: f32, hi: f32, what: &str) -> Result<(), Error> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(field_err(field, v, format!("must be {what}")))
    }
}

pub(crate) fn field_err(field: &'static str, value: impl std::fmt::Display, allowed: String) -> Error {
    Error::Field { field, value: value.to_string(), allowed }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_fields_are_named() {
        let c = HandConfig::default();
        c.validate().expect("valid");
        assert_eq!((c.dt, c.substeps, c.proximal_length, c.middle_length), (0.002, 20, 0.045, 0.025));
        let bad = HandConfig { segment_radius: 0.02, ..HandConfig::default() };
        assert!(matches!(bad.validate(), Err(Error::Field { field: "hand.segment_radius", .. })));
        let bad = HandConfig { substeps: 0, ..HandConfig::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("hand.substeps"));
        let c: HandConfig = toml::from_str("substeps = 10").expect("parse");
        assert_eq!(c, HandConfig { substeps: 10, ..HandConfig::default() });
        assert!(toml::from_str::<HandConfig>("substep = 10").unwrap_err().to_string().contains("substep"));
    }
}
