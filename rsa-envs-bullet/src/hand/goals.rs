//! Goal and start sampling of the hand tasks: random reachable configurations (HandReach) and cube
//! poses on the palm (HandManipulate).

use super::rotation::Quat;
use super::{GoalMode, HAND_JOINTS, HandModel};
use rand::RngExt;
use rsa_core::Rng;

/// A random reachable configuration: every actuator target uniform in its range, coupled joints
/// following their actuator (so the configuration is one the motors can hold).
pub fn random_configuration(model: &HandModel, rng: &mut Rng) -> [f64; HAND_JOINTS] {
    let mut q = [0.0; HAND_JOINTS];
    for a in &model.actuators {
        let [lo, hi] = a.range;
        q[a.joints[0].0] = rng.random_range(lo..=hi);
    }
    model.couple(&mut q);
    q
}

/// `pose` with each joint perturbed uniformly by up to `noise` radians, clipped to its range and
/// re-coupled.
pub fn perturbed_pose(model: &HandModel, pose: &[f32], noise: f32, rng: &mut Rng) -> [f64; HAND_JOINTS] {
    let mut q = [0.0; HAND_JOINTS];
    let n = f64::from(noise);
    for ((qj, j), &p) in q.iter_mut().zip(&model.joints).zip(pose) {
        let d = if n > 0.0 { rng.random_range(-n..=n) } else { 0.0 };
        *qj = (f64::from(p) + d).clamp(j.range[0], j.range[1]);
    }
    model.couple(&mut q);
    q
}

/// A uniformly random rotation (Shoemake's method).
pub fn random_rotation(rng: &mut Rng) -> Quat {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    Quat([b * (tau * u3).cos(), a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin()])
}

/// A rotation about the world z axis by an angle uniform in `[-pi, pi]`.
pub fn random_yaw(rng: &mut Rng) -> Quat {
    let pi = std::f64::consts::PI;
    Quat::from_axis_angle([0.0, 0.0, 1.0], rng.random_range(-pi..=pi))
}

/// A HandManipulate goal `(x, y, z, w, qx, qy, qz)` for the cube resting at `rest` with
/// orientation `rest_rot`: `rotate_z` turns the rest orientation about world z, `rotate_xyz` draws
/// any rotation, `full` also offsets the position uniformly in `range`.
pub fn cube_goal(
    mode: GoalMode,
    rest: [f64; 3],
    rest_rot: Quat,
    range: &[[f32; 2]; 3],
    rng: &mut Rng,
) -> [f32; 7] {
    let (pos, rot) = match mode {
        GoalMode::RotateZ => (rest, random_yaw(rng).compose(rest_rot)),
        GoalMode::RotateXyz => (rest, random_rotation(rng)),
        GoalMode::Full => {
            let mut p = rest;
            for (pk, [lo, hi]) in p.iter_mut().zip(range) {
                *pk += f64::from(rng.random_range(*lo..=*hi));
            }
            (p, random_rotation(rng))
        }
    };
    let [w, x, y, z] = rot.normalized().canonical().to_f32();
    [pos[0] as f32, pos[1] as f32, pos[2] as f32, w, x, y, z]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::HandConfig;
    use approx::assert_abs_diff_eq;

    #[test]
    fn random_configurations_respect_ranges_and_couplings() {
        let m = HandModel::new(&HandConfig::default());
        let mut rng = rsa_core::stream(1, "t");
        for _ in 0..100 {
            let q = random_configuration(&m, &mut rng);
            for (j, v) in m.joints.iter().zip(q) {
                assert!(v >= j.range[0] && v <= j.range[1], "{}: {v}", j.name);
            }
            assert_eq!(q[5], q[4]);
        }
    }

    #[test]
    fn rotations_are_unit_and_goals_follow_the_mode() {
        let mut rng = rsa_core::stream(2, "t");
        let range = [[-0.01, 0.01], [-0.02, 0.02], [0.0, 0.02]];
        let rest = [0.1, 0.2, 0.3];
        let mut mean_w = 0.0;
        for _ in 0..2000 {
            let q = random_rotation(&mut rng);
            assert_abs_diff_eq!(q.0.iter().map(|v| v * v).sum::<f64>(), 1.0, epsilon = 1e-12);
            mean_w += q.0[0].abs() / 2000.0;
            let g = cube_goal(GoalMode::RotateZ, rest, Quat::IDENTITY, &range, &mut rng);
            assert_eq!(&g[..3], &[0.1f32, 0.2, 0.3]);
            // Only about z.
            assert_abs_diff_eq!(g[4], 0.0, epsilon = 1e-6);
            assert_abs_diff_eq!(g[5], 0.0, epsilon = 1e-6);
            let g = cube_goal(GoalMode::Full, rest, Quat::IDENTITY, &range, &mut rng);
            assert!(
                (g[2] - 0.3) >= -1e-6 && (g[2] - 0.3) <= 0.02 + 1e-6 && (g[0] - 0.1).abs() <= 0.01 + 1e-6
            );
        }
        // E|w| of a uniform rotation is 4 / (3 pi) = 0.424; a biased sampler drifts from it.
        assert_abs_diff_eq!(mean_w, 4.0 / (3.0 * std::f64::consts::PI), epsilon = 0.02);
    }
}
