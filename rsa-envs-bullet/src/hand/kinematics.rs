//! Forward kinematics of the [`HandModel`] in plain Rust: the reference the physics must agree with.

use super::rotation::{Quat, Vec3, add};
use super::{HAND_FINGERTIPS, HAND_JOINTS, HandModel};

/// A rigid frame: position and orientation in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Origin in world coordinates.
    pub pos: Vec3,
    /// Orientation.
    pub rot: Quat,
}

impl Frame {
    /// The world position of a point given in this frame.
    pub fn point(&self, local: Vec3) -> Vec3 {
        add(self.pos, self.rot.rotate(local))
    }
}

/// Link frames (each at its joint) for configuration `q` with the fixed base at `base`.
///
/// # Shapes
/// `q`: 24 joint angles in the order of `model.joints`; returns 24 frames.
pub fn link_frames(model: &HandModel, base: Frame, q: &[f64]) -> Vec<Frame> {
    assert!(q.len() == HAND_JOINTS, "hand: 24 joint angles, got {}", q.len());
    let mut frames: Vec<Frame> = Vec::with_capacity(HAND_JOINTS);
    for (j, &angle) in model.joints.iter().zip(q) {
        let parent = j.parent.map_or(base, |p| frames[p]);
        frames.push(Frame {
            pos: parent.point(j.origin),
            rot: parent.rot.compose(j.frame).compose(Quat::from_axis_angle(j.axis, angle)).normalized(),
        });
    }
    frames
}

/// The 15 fingertip coordinates (index, middle, ring, little, thumb; x y z each) for `q`.
///
/// # Shapes
/// `q`: 24; returns 15.
pub fn fingertips(model: &HandModel, base: Frame, q: &[f64]) -> [f64; 3 * HAND_FINGERTIPS] {
    let frames = link_frames(model, base, q);
    let mut out = [0.0; 3 * HAND_FINGERTIPS];
    for (k, tip) in model.fingertips.iter().enumerate() {
        out[3 * k..3 * k + 3].copy_from_slice(&frames[tip.link].point(tip.offset));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::HandConfig;
    use crate::hand::rotation::{norm, sub};
    use approx::assert_abs_diff_eq;

    fn base() -> Frame {
        Frame { pos: [0.0; 3], rot: Quat::IDENTITY }
    }

    #[test]
    fn straight_fingers_point_along_z_and_flexion_curls_towards_the_palm_side() {
        let cfg = HandConfig::default();
        let m = HandModel::new(&cfg);
        let q = [0.0; HAND_JOINTS];
        let t = fingertips(&m, base(), &q);
        // Index: wrist 0.034 + knuckle 0.095 + 0.045 + 0.025 + 0.026 along z, x = 0.033.
        assert!(norm(sub([t[0], t[1], t[2]], [0.033, 0.0, 0.034 + 0.095 + 0.096])) < 1e-6, "{t:?}");
        let mut bent = q;
        bent[3] = std::f64::consts::FRAC_PI_2; // FFJ2: the whole index finger points to -y
        let b = fingertips(&m, base(), &bent);
        assert!(norm(sub([b[0], b[1], b[2]], [0.033, -0.096, 0.129])) < 1e-6, "{b:?}");
        // The thumb leaves the palm on +x at 45 degrees.
        assert!(t[12] > 0.034 + 0.05, "{t:?}");
        assert_abs_diff_eq!(t[12] - 0.034, t[14] - 0.034 - 0.029, epsilon = 1e-3);
    }

    #[test]
    fn wrist_rotation_moves_every_tip_rigidly() {
        let m = HandModel::new(&HandConfig::default());
        let mut q = [0.2; HAND_JOINTS];
        q[0] = 0.0;
        let a = fingertips(&m, base(), &q);
        let turned = Frame { pos: [0.1, 0.2, 0.3], rot: Quat::from_axis_angle([1.0, 0.0, 0.0], -1.0) };
        let b = fingertips(&m, turned, &q);
        for k in 0..HAND_FINGERTIPS {
            let expect = turned.point([a[3 * k], a[3 * k + 1], a[3 * k + 2]]);
            assert!(norm(sub(expect, [b[3 * k], b[3 * k + 1], b[3 * k + 2]])) < 1e-12);
        }
    }
}
