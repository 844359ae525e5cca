//! [`hand_scene`]: the hand as world-space segments, a palm box and fingertip points (an
//! [`rsa_core::scene::Scene3d`], for `rsa render`); computed by forward kinematics, no physics.

use rsa_core::scene::{Cuboid, Scene3d, Segment};

use super::kinematics::{Frame, link_frames};
use super::{HandModel, LinkShape};

/// The hand at configuration `q` (24 angles) with its base at `base`: finger segments, the palm
/// as the scene's base and the fingertip sites.
pub fn hand_scene(model: &HandModel, base: Frame, q: &[f64]) -> Scene3d {
    let frames = link_frames(model, base, q);
    let mut scene = Scene3d::default();
    for (j, f) in model.joints.iter().zip(&frames) {
        match j.shape {
            LinkShape::Segment { length, radius } => {
                scene.segments.push(Segment { a: f.pos, b: f.point([0.0, 0.0, length]), radius });
            }
            LinkShape::Box { center, half } => {
                scene.base = Some(Cuboid::oriented(f.point(center), half, |v| f.rot.rotate(v)));
            }
            LinkShape::None => {}
        }
    }
    scene.sites = model.fingertips.iter().map(|t| frames[t.link].point(t.offset)).collect();
    scene
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::{HAND_JOINTS, HandConfig, Quat};
    use approx::assert_abs_diff_eq;

    #[test]
    fn the_scene_has_every_segment_the_palm_and_five_tips() {
        let m = HandModel::new(&HandConfig::default());
        let s = hand_scene(&m, Frame { pos: [0.0; 3], rot: Quat::IDENTITY }, &[0.0; HAND_JOINTS]);
        assert_eq!((s.segments.len(), s.sites.len()), (15, 5));
        let palm = s.base.expect("palm");
        let top = palm.corners.iter().map(|c| c[2]).fold(f64::MIN, f64::max);
        assert_abs_diff_eq!(top, 0.034 + 0.084, epsilon = 1e-6);
        // The index distal ends at its tip.
        assert_abs_diff_eq!(s.segments[2].b[2], s.sites[0][2], epsilon = 1e-12);
    }
}
