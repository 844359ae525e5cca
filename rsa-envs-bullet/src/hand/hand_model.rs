//! [`HandModel`]: the hand's kinematic tree (24 revolute joints after GR's Shadow hand), its shapes,
//! fingertip sites and the 20 actuators with the distal couplings.

use super::HandConfig;
use super::rotation::{Quat, Vec3};

/// Number of joints (GR: wrist 2, index 4, middle 4, ring 4, little 5, thumb 5).
pub const HAND_JOINTS: usize = 24;
/// Number of actuators: one per joint except the distal J0s, which follow their J1 (GR: 20).
pub const HAND_ACTUATORS: usize = 20;
/// Number of fingertip sites (index, middle, ring, little, thumb).
pub const HAND_FINGERTIPS: usize = 5;

/// The collision shape of a link, in the link (joint) frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinkShape {
    /// No shape (a hub between two joints at one point); gets `hub_mass` and a small inertia.
    None,
    /// A capsule from the joint along local +z: `length` between the cap centres, `radius`.
    Segment {
        /// Distance between the two cap centres in metres.
        length: f64,
        /// Radius in metres.
        radius: f64,
    },
    /// A box centred at `center` with half extents `half` (the palm).
    Box {
        /// Centre in the link frame.
        center: Vec3,
        /// Half extents.
        half: Vec3,
    },
}

impl LinkShape {
    /// Mass in kg at `density`, or `hub_mass` for a shapeless link.
    pub fn mass(&self, density: f64, hub_mass: f64) -> f64 {
        match *self {
            LinkShape::None => hub_mass,
            LinkShape::Segment { length, radius } => {
                let pi = std::f64::consts::PI;
                density * (pi * radius * radius * length + 4.0 / 3.0 * pi * radius.powi(3))
            }
            LinkShape::Box { half, .. } => density * 8.0 * half[0] * half[1] * half[2],
        }
    }

    /// Centre of mass in the link frame.
    pub fn com(&self) -> Vec3 {
        match *self {
            LinkShape::None => [0.0; 3],
            LinkShape::Segment { length, .. } => [0.0, 0.0, 0.5 * length],
            LinkShape::Box { center, .. } => center,
        }
    }

    /// Principal moments of inertia about the centre of mass (axes of the link frame).
    pub fn inertia(&self, mass: f64) -> Vec3 {
        match *self {
            LinkShape::None => [1e-7; 3],
            LinkShape::Segment { length, radius } => {
                // Solid cylinder of the full capsule length: close enough for the dynamics.
                let l = length + 2.0 * radius;
                let across = mass * (3.0 * radius * radius + l * l) / 12.0;
                [across, across, 0.5 * mass * radius * radius]
            }
            LinkShape::Box { half, .. } => {
                let [a, b, c] = half.map(|h| 2.0 * h);
                [mass * (b * b + c * c) / 12.0, mass * (a * a + c * c) / 12.0, mass * (a * a + b * b) / 12.0]
            }
        }
    }
}

/// A revolute joint and the link it moves. Link `i` is the child of joint `i`.
#[derive(Debug, Clone, PartialEq)]
pub struct HandJoint {
    /// GR's name, e.g. `FFJ2`.
    pub name: &'static str,
    /// Parent link index, `None` for the fixed base (forearm).
    pub parent: Option<usize>,
    /// Joint position in the parent link frame (metres).
    pub origin: Vec3,
    /// Rotation of the joint frame relative to the parent link frame at q = 0.
    pub frame: Quat,
    /// Rotation axis in the joint frame (unit).
    pub axis: Vec3,
    /// Joint range `[lo, hi]` in radians.
    pub range: [f64; 2],
    /// The moved link's shape.
    pub shape: LinkShape,
    /// Whether this is a wrist joint (stronger motor).
    pub wrist: bool,
}

/// One actuator: a target in `range` sets the targets of its joints, each `ratio x target`
/// clipped to the joint's range.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// Name of the driven joint (GR's actuator `A_<name>`).
    pub name: &'static str,
    /// `(joint index, ratio)`: the first entry is the joint the actuator is named after (ratio 1).
    pub joints: Vec<(usize, f64)>,
    /// Target range in radians: the action `-1 .. 1` maps linearly onto it (GR, absolute control).
    pub range: [f64; 2],
}

/// A fingertip site: a point fixed in a link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fingertip {
    /// Finger name (`ff`, `mf`, `rf`, `lf`, `th`).
    pub name: &'static str,
    /// The distal link.
    pub link: usize,
    /// The site in that link's frame.
    pub offset: Vec3,
}

/// The whole hand: joints in tree order (parents before children), actuators, fingertips.
#[derive(Debug, Clone, PartialEq)]
pub struct HandModel {
    /// The 24 joints (and their links).
    pub joints: Vec<HandJoint>,
    /// The 20 actuators.
    pub actuators: Vec<Actuator>,
    /// The 5 fingertip sites.
    pub fingertips: [Fingertip; HAND_FINGERTIPS],
    /// Index of the palm link.
    pub palm: usize,
}

const X: Vec3 = [1.0, 0.0, 0.0];
const Y: Vec3 = [0.0, 1.0, 0.0];

impl HandModel {
    /// The Shadow-like hand of `cfg`: fingers along +z of the palm frame, flexing towards -y (the
    /// palm side), thumb on +x. Joint ranges and axes as GR's `shared.xml`.
    pub fn new(cfg: &HandConfig) -> HandModel {
        let r = f64::from(cfg.segment_radius);
        let seg = |l: f32| LinkShape::Segment { length: f64::from(l), radius: r };
        let (lp, lm, ld) = (cfg.proximal_length, cfg.middle_length, cfg.distal_length);
        let half = cfg.palm_half_extents.map(f64::from);
        let mut joints = Vec::with_capacity(HAND_JOINTS);
        let mut push = |name, parent, origin, frame, axis, range, shape, wrist| {
            joints.push(HandJoint { name, parent, origin, frame, axis, range, shape, wrist });
            joints.len() - 1
        };
        let id = Quat::IDENTITY;
        let wr1 = push("WRJ1", None, [0.0; 3], id, Y, [-0.489, 0.14], LinkShape::None, true);
        let palm_shape = LinkShape::Box { center: [0.011, 0.0, half[2]], half };
        let palm = push("WRJ0", Some(wr1), [0.0, 0.0, 0.034], id, X, [-0.698, 0.489], palm_shape, true);
        let mut actuators = Vec::with_capacity(HAND_ACTUATORS);
        let act = |name, j: usize, range| Actuator { name, joints: vec![(j, 1.0)], range };
        actuators.push(act("WRJ1", wr1, [-0.489, 0.14]));
        actuators.push(act("WRJ0", palm, [-0.698, 0.489]));
        let coupling = f64::from(cfg.distal_coupling);
        let flex = [0.0, 1.571];
        let mut tips = Vec::with_capacity(HAND_FINGERTIPS);
        // The four fingers: [J4 (little only)], J3 abduction, J2, J1, J0 flexion.
        let fingers: [(&str, [&'static str; 4], Vec3, Vec3, bool); 4] = [
            ("ff", ["FFJ3", "FFJ2", "FFJ1", "FFJ0"], [0.033, 0.0, 0.095], Y, false),
            ("mf", ["MFJ3", "MFJ2", "MFJ1", "MFJ0"], [0.011, 0.0, 0.099], Y, false),
            ("rf", ["RFJ3", "RFJ2", "RFJ1", "RFJ0"], [-0.011, 0.0, 0.095], [0.0, -1.0, 0.0], false),
            ("lf", ["LFJ3", "LFJ2", "LFJ1", "LFJ0"], [-0.017, 0.0, 0.044], [0.0, -1.0, 0.0], true),
        ];
        for (tip, names, knuckle, abduct_axis, little) in fingers {
            let (parent, origin) = if little {
                let j4 = push(
                    "LFJ4",
                    Some(palm),
                    knuckle,
                    id,
                    [0.571, 0.0, 0.821],
                    [0.0, 0.785],
                    LinkShape::None,
                    false,
                );
                actuators.push(act("LFJ4", j4, [0.0, 0.785]));
                (j4, [-0.017, 0.0, 0.044])
            } else {
                (palm, knuckle)
            };
            let j3 = push(
                names[0],
                Some(parent),
                origin,
                id,
                abduct_axis,
                [-0.349, 0.349],
                LinkShape::None,
                false,
            );
            let j2 = push(names[1], Some(j3), [0.0; 3], id, X, flex, seg(lp), false);
            let j1 = push(names[2], Some(j2), [0.0, 0.0, f64::from(lp)], id, X, flex, seg(lm), false);
            let j0 = push(names[3], Some(j1), [0.0, 0.0, f64::from(lm)], id, X, flex, seg(ld), false);
            actuators.push(act(names[0], j3, [-0.349, 0.349]));
            actuators.push(act(names[1], j2, flex));
            actuators.push(Actuator { name: names[2], joints: vec![(j1, 1.0), (j0, coupling)], range: flex });
            tips.push(Fingertip { name: tip, link: j0, offset: [0.0, 0.0, f64::from(ld)] });
        }
        let (tp, tm, td) = (cfg.thumb_proximal_length, cfg.thumb_middle_length, cfg.thumb_distal_length);
        let base = Quat::from_axis_angle(Y, 0.785);
        let th4 = push(
            "THJ4",
            Some(palm),
            [0.034, -0.009, 0.029],
            base,
            [0.0, 0.0, -1.0],
            [-1.047, 1.047],
            LinkShape::None,
            false,
        );
        let th3 = push("THJ3", Some(th4), [0.0; 3], id, X, [0.0, 1.222], seg(tp), false);
        let th2 = push(
            "THJ2",
            Some(th3),
            [0.0, 0.0, f64::from(tp)],
            id,
            X,
            [-0.209, 0.209],
            LinkShape::None,
            false,
        );
        let th1 = push("THJ1", Some(th2), [0.0; 3], id, Y, [-0.524, 0.524], seg(tm), false);
        let th0 = push("THJ0", Some(th1), [0.0, 0.0, f64::from(tm)], id, Y, [-1.571, 0.0], seg(td), false);
        for (name, j) in [("THJ4", th4), ("THJ3", th3), ("THJ2", th2), ("THJ1", th1), ("THJ0", th0)] {
            let range = joints[j].range;
            actuators.push(act(name, j, range));
        }
        tips.push(Fingertip { name: "th", link: th0, offset: [0.0, 0.0, f64::from(td)] });
        let fingertips = [tips[0], tips[1], tips[2], tips[3], tips[4]];
        debug_assert_eq!((joints.len(), actuators.len()), (HAND_JOINTS, HAND_ACTUATORS));
        HandModel { joints, actuators, fingertips, palm }
    }

    /// Joint targets for an action in `[-1, 1]^20` (clamped): each actuator's target is
    /// `center + a x half_range`, and each of its joints gets `ratio x target` clipped to its range.
    ///
    /// # Shapes
    /// `action`: 20; `targets`: 24.
    pub fn targets(&self, action: &[f32], targets: &mut [f64]) {
        assert!(
            action.len() == HAND_ACTUATORS && targets.len() == HAND_JOINTS,
            "hand: action 20, targets 24"
        );
        for (a, u) in self.actuators.iter().zip(action) {
            let [lo, hi] = a.range;
            let t = 0.5 * (lo + hi) + f64::from(u.clamp(-1.0, 1.0)) * 0.5 * (hi - lo);
            for &(j, ratio) in &a.joints {
                let [jl, jh] = self.joints[j].range;
                targets[j] = (ratio * t).clamp(jl, jh);
            }
        }
    }

    /// The action commanding configuration `q` (the inverse of [`HandModel::targets`] on each
    /// actuator's own joint), clamped to `[-1, 1]`.
    pub fn action_for(&self, q: &[f64]) -> Vec<f32> {
        self.actuators
            .iter()
            .map(|a| {
                let [lo, hi] = a.range;
                ((q[a.joints[0].0] - 0.5 * (lo + hi)) / (0.5 * (hi - lo))).clamp(-1.0, 1.0) as f32
            })
            .collect()
    }

    /// A configuration whose coupled joints obey their couplings: `q[J0] = ratio x q[J1]` clipped.
    pub fn couple(&self, q: &mut [f64]) {
        for a in &self.actuators {
            let t = q[a.joints[0].0];
            for &(j, ratio) in &a.joints[1..] {
                let [jl, jh] = self.joints[j].range;
                q[j] = (ratio * t).clamp(jl, jh);
            }
        }
    }

    /// Joint ranges as `(lo, hi)` per joint.
    pub fn ranges(&self) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.joints.iter().map(|j| j.range)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn the_hand_has_gr_counts_and_tree_order() {
        let m = HandModel::new(&HandConfig::default());
        assert_eq!((m.joints.len(), m.actuators.len()), (HAND_JOINTS, HAND_ACTUATORS));
        for (i, j) in m.joints.iter().enumerate() {
            assert!(j.parent.is_none_or(|p| p < i), "{} comes after its parent", j.name);
            assert!(j.range[0] < j.range[1]);
        }
        let coupled: Vec<_> = m.actuators.iter().filter(|a| a.joints.len() == 2).map(|a| a.name).collect();
        assert_eq!(coupled, ["FFJ1", "MFJ1", "RFJ1", "LFJ1"]);
        let names: Vec<_> = m.joints.iter().map(|j| j.name).collect();
        assert_eq!(&names[..6], ["WRJ1", "WRJ0", "FFJ3", "FFJ2", "FFJ1", "FFJ0"]);
        assert_eq!(&names[14..19], ["LFJ4", "LFJ3", "LFJ2", "LFJ1", "LFJ0"]);
    }

    #[test]
    fn actions_map_to_ranges_and_back_with_couplings() {
        let m = HandModel::new(&HandConfig::default());
        let mut t = [0.0; HAND_JOINTS];
        m.targets(&[1.0; HAND_ACTUATORS], &mut t);
        for (j, tj) in m.joints.iter().zip(t) {
            assert!((tj - j.range[1]).abs() < 1e-12, "{}: {tj}", j.name);
        }
        m.targets(&[-1.0; HAND_ACTUATORS], &mut t);
        assert_abs_diff_eq!(t[0], -0.489, epsilon = 1e-12);
        assert_eq!(t[5], 0.0);
        let a: Vec<f32> = (0..HAND_ACTUATORS).map(|i| (i as f32 / 10.0) - 1.0).collect();
        m.targets(&a, &mut t);
        let back = m.action_for(&t);
        assert_abs_diff_eq!(a.as_slice(), back.as_slice(), epsilon = 1e-6);
        assert_eq!(t[5], t[4], "FFJ0 follows FFJ1");
    }
}
