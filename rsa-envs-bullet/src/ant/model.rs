//! The ant as a Featherstone multibody: GR's torso, four legs on the diagonals, 8 torque-driven hinges.

use super::AntConfig;
use crate::{Actuation, Axis, BodyDesc, IDENTITY_ROT, Joint, LinkDesc, MultiBodyDesc, Real, ShapeDesc};

/// The legs in GR's order (front-left, front-right, back-left, back-right): the diagonal
/// direction `(sx, sy)` and the sign of the ankle axis and range (GR mirrors them per leg).
pub(crate) const LEGS: [(f32, f32, f32); 4] =
    [(1.0, 1.0, 1.0), (-1.0, 1.0, -1.0), (-1.0, -1.0, -1.0), (1.0, -1.0, 1.0)];

/// Joint coordinates: hip and ankle of each leg, legs in [`LEGS`] order (GR's qpos order).
pub const ANT_JOINTS: usize = 8;

/// The ant's geometry derived from a config (lengths along each leg's diagonal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AntGeometry {
    /// Aux capsule length (torso centre to hip pivot).
    pub aux: f32,
    /// Thigh capsule length (hip to ankle pivot).
    pub thigh: f32,
    /// Shin capsule length (ankle pivot to the foot's cap centre).
    pub shin: f32,
}

impl AntGeometry {
    pub(crate) fn of(cfg: &AntConfig) -> Self {
        let s = std::f32::consts::SQRT_2;
        Self { aux: cfg.aux_length * s, thigh: cfg.thigh_length * s, shin: cfg.shin_length * s }
    }
}

/// Joint limits in rad `(lo, hi)` of joint `j` (hips even, ankles odd).
pub(crate) fn joint_limits(cfg: &AntConfig, j: usize) -> (f32, f32) {
    let [lo, hi] = if j.is_multiple_of(2) { cfg.hip_range } else { cfg.ankle_range };
    let sign = if j.is_multiple_of(2) { 1.0 } else { LEGS[j / 2].2 };
    let (a, b) = (sign * lo.to_radians(), sign * hi.to_radians());
    (a.min(b), a.max(b))
}

/// The multibody description of the ant with its torso centre at `pos`, upright, joints at rest.
pub(crate) fn ant_desc(cfg: &AntConfig, pos: [Real; 3]) -> MultiBodyDesc {
    let g = AntGeometry::of(cfg);
    let r = Real::from(cfg.capsule_radius);
    let density = Real::from(cfg.density);
    let friction = Real::from(cfg.friction);
    let mut torso = vec![ShapeDesc::sphere(Real::from(cfg.torso_radius))];
    for &(sx, sy, _) in &LEGS {
        let tip = [Real::from(sx * cfg.aux_length), Real::from(sy * cfg.aux_length), 0.0];
        torso.push(ShapeDesc::capsule_between([0.0; 3], tip, r));
    }
    let mut desc =
        MultiBodyDesc::floating(BodyDesc::from_shapes(density, torso).with_friction(friction), pos);
    desc.self_collision = cfg.self_collision;
    let act = Actuation::Torque { max: Real::from(cfg.gear) };
    let (damping, armature) = (Real::from(cfg.joint_damping), Real::from(cfg.armature));
    for (k, &(sx, sy, sign)) in LEGS.iter().enumerate() {
        // Each leg's frames have x along the leg's diagonal, z up: a rotation about z.
        let half = 0.5 * sy.atan2(sx);
        let leg_rot = [0.0, 0.0, Real::from(half.sin()), Real::from(half.cos())];
        let segment = |len: f32| {
            BodyDesc::from_shapes(density, vec![ShapeDesc::capsule(r, Real::from(len), Axis::X)])
                .with_friction(friction)
        };
        let (hip_lo, hip_hi) = joint_limits(cfg, 2 * k);
        let hip = Joint::revolute([0.0, 0.0, 1.0])
            .with_limits(Real::from(hip_lo), Real::from(hip_hi))
            .with_actuation(act)
            .with_damping(damping, armature);
        let pivot = [Real::from(sx * cfg.aux_length), Real::from(sy * cfg.aux_length), 0.0];
        desc.links.push(
            LinkDesc::new(None, hip, segment(g.thigh))
                .with_frame_rot(leg_rot)
                .with_offsets(pivot, [Real::from(0.5 * g.thigh), 0.0, 0.0]),
        );
        // GR's ankle axis is perpendicular to the leg in the horizontal plane: +-y of the thigh frame.
        let (ank_lo, ank_hi) = joint_limits(cfg, 2 * k + 1);
        let ankle = Joint::revolute([0.0, Real::from(sign), 0.0])
            .with_limits(Real::from(ank_lo), Real::from(ank_hi))
            .with_actuation(act)
            .with_damping(damping, armature);
        desc.links.push(
            LinkDesc::new(Some(2 * k), ankle, segment(g.shin))
                .with_frame_rot(IDENTITY_ROT)
                .with_offsets([Real::from(0.5 * g.thigh), 0.0, 0.0], [Real::from(0.5 * g.shin), 0.0, 0.0]),
        );
    }
    desc
}

/// The foot of leg `k` (the centre of the shin's end cap) in the shin's frame.
pub(crate) fn foot_local(cfg: &AntConfig) -> [Real; 3] {
    [Real::from(0.5 * AntGeometry::of(cfg).shin), 0.0, 0.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_description_is_valid_with_eight_joints_and_gr_masses() {
        let cfg = AntConfig::default();
        let d = ant_desc(&cfg, [0.0, 0.0, 0.75]);
        d.validate().expect("valid");
        assert_eq!((d.dof(), d.links.len()), (ANT_JOINTS, 8));
        // Ankle ranges are mirrored as in GR: legs 1 and 4 positive, legs 2 and 3 negative.
        let deg = |j| {
            let (a, b) = joint_limits(&cfg, j);
            (a.to_degrees().round(), b.to_degrees().round())
        };
        assert_eq!(
            [deg(1), deg(3), deg(5), deg(7)],
            [(30.0, 70.0), (-70.0, -30.0), (-70.0, -30.0), (30.0, 70.0)]
        );
        assert_eq!(deg(0), (-30.0, 30.0));
    }
}
