//! [`HandScene`]: the hand (and cube, and goal points) as world-space segments, boxes and points,
//! for pictures (`rsa render`); computed by forward kinematics, no physics.

use super::kinematics::{Frame, link_frames};
use super::rotation::{Quat, Vec3};
use super::{HandModel, LinkShape};

/// A capsule between two world points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneSegment {
    /// One cap centre.
    pub a: Vec3,
    /// The other cap centre.
    pub b: Vec3,
    /// Radius in metres.
    pub radius: f64,
}

/// An oriented box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneBox {
    /// Centre in world coordinates.
    pub center: Vec3,
    /// Orientation.
    pub rot: Quat,
    /// Half extents.
    pub half: Vec3,
}

impl SceneBox {
    /// The 8 corners, index bits (x, y, z) = signs.
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            let s = |bit: usize, h: f64| if i & (1 << bit) != 0 { h } else { -h };
            let local = [s(0, self.half[0]), s(1, self.half[1]), s(2, self.half[2])];
            super::rotation::add(self.center, self.rot.rotate(local))
        })
    }

    /// The 12 edges as corner index pairs of [`SceneBox::corners`].
    pub const EDGES: [(usize, usize); 12] =
        [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)];
}

/// What a picture of a hand task shows, in world coordinates.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HandScene {
    /// Finger segments.
    pub segments: Vec<SceneSegment>,
    /// The palm.
    pub palm: Option<SceneBox>,
    /// The cube (HandManipulate).
    pub cube: Option<SceneBox>,
    /// Fingertip sites.
    pub fingertips: Vec<Vec3>,
    /// Goal points (e.g. HandReach goal fingertips).
    pub goals: Vec<Vec3>,
}

impl HandScene {
    /// The hand at configuration `q` (24 angles) with its base at `base`.
    pub fn of_hand(model: &HandModel, base: Frame, q: &[f64]) -> HandScene {
        let frames = link_frames(model, base, q);
        let mut scene = HandScene::default();
        for (j, f) in model.joints.iter().zip(&frames) {
            match j.shape {
                LinkShape::Segment { length, radius } => {
                    scene.segments.push(SceneSegment { a: f.pos, b: f.point([0.0, 0.0, length]), radius });
                }
                LinkShape::Box { center, half } => {
                    scene.palm = Some(SceneBox { center: f.point(center), rot: f.rot, half });
                }
                LinkShape::None => {}
            }
        }
        scene.fingertips = model.fingertips.iter().map(|t| frames[t.link].point(t.offset)).collect();
        scene
    }

    /// Every point that should be in view (segment ends, box corners, tips, goals).
    pub fn points(&self) -> Vec<Vec3> {
        let mut p: Vec<Vec3> = self.segments.iter().flat_map(|s| [s.a, s.b]).collect();
        for b in self.palm.iter().chain(&self.cube) {
            p.extend(b.corners());
        }
        p.extend(&self.fingertips);
        p.extend(&self.goals);
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::{HAND_JOINTS, HandConfig};

    #[test]
    fn the_scene_has_every_segment_the_palm_and_five_tips() {
        let m = HandModel::new(&HandConfig::default());
        let s = HandScene::of_hand(&m, Frame { pos: [0.0; 3], rot: Quat::IDENTITY }, &[0.0; HAND_JOINTS]);
        assert_eq!((s.segments.len(), s.fingertips.len()), (15, 5));
        let palm = s.palm.expect("palm");
        let top = palm.corners().iter().map(|c| c[2]).fold(f64::MIN, f64::max);
        assert!((top - (0.034 + 0.084)).abs() < 1e-6, "{top}");
        assert!((s.segments[2].b[2] - s.fingertips[0][2]).abs() < 1e-12, "the index distal ends at its tip");
    }
}
