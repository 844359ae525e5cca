//! The [`HandModel`] as a Bullet multibody description: fixed base, one revolute PD-driven link
//! per joint, capsules for segments, a box for the palm, no self-collision.

use super::kinematics::Frame;
use super::rotation::{Quat, Vec3, sub};
use super::{HandConfig, HandDrive, HandModel, LinkShape};
use crate::{Actuation, Axis, BodyDesc, Joint, LinkDesc, Mass, MultiBodyDesc, Real, ShapeDesc};

/// `(w, x, y, z)` -> Bullet's `(x, y, z, w)`.
pub(crate) fn to_xyzw(q: Quat) -> [Real; 4] {
    let [w, x, y, z] = q.0;
    [x as Real, y as Real, z as Real, w as Real]
}

/// Bullet's `(x, y, z, w)` -> `(w, x, y, z)`.
pub(crate) fn from_xyzw(q: [Real; 4]) -> Quat {
    Quat([real_to_f64(q[3]), real_to_f64(q[0]), real_to_f64(q[1]), real_to_f64(q[2])])
}

/// A shim scalar as `f64`.
#[allow(clippy::useless_conversion)] // `Real` is `f32` or `f64` depending on the build
pub(crate) fn real_to_f64(v: Real) -> f64 {
    f64::from(v)
}

pub(crate) fn real3(v: Vec3) -> [Real; 3] {
    v.map(|x| x as Real)
}

/// The multibody of `model` welded to the world at `base`. Link `i` is joint `i`'s link; every
/// link frame has the orientation of the joint frame and its origin at the link's centre of mass.
/// Self-collision is off: the spec allows it, and the fingers' capsules would otherwise touch
/// their neighbours at the knuckles.
pub(crate) fn hand_desc(model: &HandModel, cfg: &HandConfig, base: Frame) -> MultiBodyDesc {
    let base_body = BodyDesc { mass: Mass::Total(0.0), inertia: None, friction: 0.0, shapes: Vec::new() };
    let mut desc = MultiBodyDesc::fixed(base_body, real3(base.pos));
    desc.base_rot = to_xyzw(base.rot);
    desc.self_collision = false;
    let (density, hub) = (f64::from(cfg.density), f64::from(cfg.hub_mass));
    for j in &model.joints {
        let mass = j.shape.mass(density, hub);
        let shapes = match j.shape {
            LinkShape::None => Vec::new(),
            LinkShape::Segment { length, radius } => {
                vec![ShapeDesc::capsule(radius as Real, length as Real, Axis::Z)]
            }
            LinkShape::Box { half, .. } => vec![ShapeDesc::cuboid(real3(half))],
        };
        let body = BodyDesc {
            mass: Mass::Total(mass as Real),
            inertia: Some(real3(j.shape.inertia(mass))),
            friction: Real::from(cfg.friction),
            shapes,
        };
        let max = Real::from(if j.wrist { cfg.wrist_max_torque } else { cfg.finger_max_torque });
        let actuation = match cfg.drive {
            HandDrive::PdTorque => {
                let (kp, kd) =
                    if j.wrist { (cfg.wrist_kp, cfg.wrist_kd) } else { (cfg.finger_kp, cfg.finger_kd) };
                Actuation::Pd {
                    kp: Real::from(kp),
                    kd: Real::from(kd),
                    max,
                    limit_stiffness: Real::from(cfg.limit_stiffness),
                    limit_damping: Real::from(cfg.limit_damping),
                }
            }
            HandDrive::BulletMotor => Actuation::Position {
                kp: Real::from(cfg.bullet_motor_kp),
                kd: Real::from(cfg.bullet_motor_kd),
                max,
            },
        };
        // The PD drive makes the limits soft (penalty); the Bullet motor holds them by constraints.
        let joint = Joint::revolute(real3(j.frame.rotate(j.axis)))
            .with_actuation(actuation)
            .with_damping(0.0, Real::from(if j.wrist { cfg.wrist_armature } else { cfg.finger_armature }))
            .with_limits(j.range[0] as Real, j.range[1] as Real);
        let parent_com = j.parent.map_or([0.0; 3], |p| model.joints[p].shape.com());
        let link = LinkDesc::new(j.parent, joint, body)
            .with_frame_rot(to_xyzw(j.frame))
            .with_offsets(real3(sub(j.origin, parent_com)), real3(j.shape.com()));
        desc.links.push(link);
    }
    desc
}

/// A fingertip site in its link's centre-of-mass frame (what [`crate::World::link_point`] takes).
pub(crate) fn site_in_link_frame(model: &HandModel, link: usize, offset: Vec3) -> [Real; 3] {
    real3(sub(offset, model.joints[link].shape.com()))
}
