//! The palm's pose from the two wrist angles alone (cheap enough to run every step).

use super::kinematics::Frame;
use super::rotation::Quat;
use super::{HandModel, LinkShape};

/// The palm link's frame (at the WRJ0 joint) for wrist angles `q[0]`, `q[1]`.
pub fn palm_frame(model: &HandModel, base: Frame, q: &[f64]) -> Frame {
    let mut f = base;
    for (j, &angle) in model.joints[..=model.palm].iter().zip(q) {
        f = Frame {
            pos: f.point(j.origin),
            rot: f.rot.compose(j.frame).compose(Quat::from_axis_angle(j.axis, angle)),
        };
    }
    f
}

/// World height of the lowest corner of the palm's face (the palm-side face, local -y) for wrist
/// angles `q[0]`, `q[1]`.
pub fn palm_face_lowest_z(model: &HandModel, base: Frame, q: &[f64]) -> f64 {
    let f = palm_frame(model, base, q);
    let LinkShape::Box { center, half } = model.joints[model.palm].shape else {
        return f.pos[2];
    };
    let mut lowest = f64::INFINITY;
    for sx in [-1.0, 1.0] {
        for sz in [-1.0, 1.0] {
            let p = [center[0] + sx * half[0], center[1] - half[1], center[2] + sz * half[2]];
            lowest = lowest.min(f.point(p)[2]);
        }
    }
    lowest
}
