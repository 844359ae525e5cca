//! [`HandReachConfig`]: every number of the HandReach task, with the ENV_SPECS defaults.

use super::hand_config::field_err;
use super::{HAND_JOINTS, HandConfig, HandModel};
use crate::Error;
use serde::{Deserialize, Serialize};

/// GR's HandReach initial joint angles (rounded; each J0 set equal to its J1, the default coupling).
pub const REACH_INITIAL_POSE: [f32; HAND_JOINTS] = [
    -0.165, -0.32, // wrist
    0.143, 0.32, 0.713, 0.713, // index
    0.0, 0.315, 0.766, 0.766, // middle
    0.0, 0.367, 0.712, 0.712, // ring
    0.053, -0.136, 0.399, 0.742, 0.742, // little
    0.004, 0.551, -0.015, -0.002, -0.789, // thumb
];

/// GR's meeting-point offset `(0, -0.09, 0.05)` (`reach.py`) is in MuJoCo's world axes, where the
/// hand mount is turned by euler (pi/2, 0, pi) (`robot.xml`): the fingers point along world -y and
/// the palm faces world +z. This hand stands upright (fingers +z, palm side -y), so the same point,
/// 9 cm along the fingers and 5 cm out of the palm, is `(0, -0.05, 0.09)` here.
pub const GR_MEETING_OFFSET: [f32; 3] = [0.0, -0.05, 0.09];

/// GR's offset read in this hand's axes unrotated (the default until issue #16's feasibility
/// check): 9 cm out of the palm and 5 cm along the fingers, beyond the thumb's and the fingers'
/// reach (the closest configuration misses the median goal by 0.035 m; docs/results.md).
pub const GR_WORLD_MEETING_OFFSET: [f32; 3] = [0.0, -0.09, 0.05];

/// HandReach's goal distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReachGoals {
    /// GR's `_sample_goal` (gymnasium_robotics `shadow_dexterous_hand/reach.py`): the thumb and one
    /// other finger drawn at random meet at `palm + meeting_offset` plus N(0, `meeting_noise`) per
    /// axis, each tip 0.005 m short of the point along its approach from the initial pose; the other
    /// three tips stay at the initial pose's; with `initial_goal_probability` all five do.
    Gr,
    /// The fingertips of a joint configuration drawn uniformly in the joint ranges (all five tips
    /// anywhere: a much harder task under the same threshold; the first build's default).
    RandomConfiguration,
}

/// Parameters of HandReach: move the five fingertips to 15 goal coordinates. Every field may be
/// set from TOML; unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandReachConfig {
    /// The hand (geometry, motors, physics rate).
    pub hand: HandConfig,
    /// Success threshold on the L2 norm of the 15 fingertip coordinates in metres (default: 0.01, GR).
    pub eps: f32,
    /// Probability that a goal is the initial pose's fingertips (default: 0.1, GR).
    pub initial_goal_probability: f32,
    /// The goal distribution rho_g (default: `gr`, GR's `_sample_goal`; see [`ReachGoals`]).
    pub goals: ReachGoals,
    /// GR's meeting point of the thumb and the chosen finger, relative to the palm frame's origin,
    /// in the hand's base axes (fingers +z, palm side -y), in metres (default:
    /// [`GR_MEETING_OFFSET`] = (0, -0.05, 0.09): GR's (0, -0.09, 0.05) in this frame;
    /// [`GR_WORLD_MEETING_OFFSET`] is the unrotated value of the first builds, out of reach).
    pub meeting_offset: [f32; 3],
    /// Standard deviation of the meeting point per axis in metres (default: 0.005, GR).
    pub meeting_noise: f32,
    /// The nominal joint angles, WRJ1 .. THJ0 in radians (default: GR's initial pose).
    pub initial_pose: [f32; HAND_JOINTS],
    /// rho_0: each joint of the nominal pose perturbed uniformly by up to this many radians, clipped
    /// to its range (default: 0.1).
    pub initial_noise: f32,
    /// Minimum fingertip distance (L2 of 15) between start and goal of evaluation episodes in
    /// metres (default: 0.02).
    pub min_episode_separation: f32,
}

impl Default for HandReachConfig {
    fn default() -> Self {
        Self {
            hand: HandConfig::default(),
            eps: 0.01,
            initial_goal_probability: 0.1,
            goals: ReachGoals::Gr,
            meeting_offset: GR_MEETING_OFFSET,
            meeting_noise: 0.005,
            initial_pose: REACH_INITIAL_POSE,
            initial_noise: 0.1,
            min_episode_separation: 0.02,
        }
    }
}

impl HandReachConfig {
    /// Checks every field; errors name the field and the allowed values.
    pub fn validate(&self) -> Result<(), Error> {
        self.hand.validate()?;
        if !(self.eps.is_finite() && self.eps > 0.0) {
            return Err(field_err("eps", self.eps, "must be a finite number > 0".into()));
        }
        if !(0.0..=1.0).contains(&self.initial_goal_probability) {
            return Err(field_err(
                "initial_goal_probability",
                self.initial_goal_probability,
                "must be a probability in [0, 1]".into(),
            ));
        }
        if let Some(v) = self.meeting_offset.iter().find(|v| !(v.is_finite() && v.abs() <= 1.0)) {
            return Err(field_err("meeting_offset", v, "3 finite numbers within 1 m of the palm".into()));
        }
        if !(self.meeting_noise.is_finite() && (0.0..=0.1).contains(&self.meeting_noise)) {
            return Err(field_err("meeting_noise", self.meeting_noise, "must be in [0, 0.1] m".into()));
        }
        if !(self.initial_noise.is_finite() && (0.0..=1.0).contains(&self.initial_noise)) {
            return Err(field_err("initial_noise", self.initial_noise, "must be in [0, 1] rad".into()));
        }
        if !(self.min_episode_separation.is_finite() && self.min_episode_separation >= 0.0) {
            return Err(field_err(
                "min_episode_separation",
                self.min_episode_separation,
                "must be a finite number >= 0".into(),
            ));
        }
        check_pose("initial_pose", &self.initial_pose, &HandModel::new(&self.hand))
    }
}

/// Checks that a pose lies inside the model's joint ranges, naming the first joint outside.
pub(crate) fn check_pose(field: &'static str, pose: &[f32], model: &HandModel) -> Result<(), Error> {
    for (j, &v) in model.joints.iter().zip(pose) {
        let [lo, hi] = j.range;
        if !(v.is_finite() && f64::from(v) >= lo - 1e-6 && f64::from(v) <= hi + 1e-6) {
            return Err(Error::Field {
                field,
                value: format!("{} = {v}", j.name),
                allowed: format!("joint {} must lie in its range [{lo}, {hi}] rad", j.name),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_env_specs_and_toml_sets_nested_fields() {
        let c = HandReachConfig::default();
        c.validate().expect("valid");
        assert_eq!((c.eps, c.hand.dt, c.hand.substeps), (0.01, 0.002, 20));
        let c: HandReachConfig = toml::from_str("eps = 0.02\n[hand]\nsubsteps = 10").expect("parse");
        assert_eq!((c.eps, c.hand.substeps, c.hand.dt), (0.02, 10, 0.002));
        assert!(
            toml::from_str::<HandReachConfig>("epsilon = 1").unwrap_err().to_string().contains("epsilon")
        );
        let mut bad = HandReachConfig::default();
        bad.initial_pose[3] = 2.0;
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("initial_pose") && e.contains("FFJ2"), "{e}");
    }
}
