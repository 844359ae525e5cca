//! Free rigid boxes ([`BoxDesc`]) and the full pose of any rigid body ([`BodyPose`]).

use super::bindings as sys;
use super::world::check;
use super::{BodyId, Real, World};

/// A dynamic box to add with [`World::add_box`] (e.g. an object to manipulate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxDesc {
    /// Half extents in metres (each > 0).
    pub half: [Real; 3],
    /// Mass in kg (> 0).
    pub mass: Real,
    /// Initial centre.
    pub pos: [Real; 3],
    /// Initial orientation `(x, y, z, w)`.
    pub rot: [Real; 4],
    /// Friction coefficient.
    pub friction: Real,
    /// Restitution.
    pub restitution: Real,
    /// Stiffness of this box's contacts in N/m: with `contact_damping`, both > 0, a soft contact
    /// (Bullet's `setContactStiffnessAndDamping`, a spring-damper instead of the rigid
    /// constraint); both 0: Bullet's rigid contact. Anything else is an error.
    pub contact_stiffness: Real,
    /// Damping of this box's contacts in N s/m (see `contact_stiffness`).
    pub contact_damping: Real,
}

/// Pose and velocity of a rigid body, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyPose {
    /// Centre of mass.
    pub pos: [Real; 3],
    /// Orientation `(x, y, z, w)`.
    pub rot: [Real; 4],
    /// Linear velocity.
    pub lin_vel: [Real; 3],
    /// Angular velocity.
    pub ang_vel: [Real; 3],
}

impl BodyPose {
    fn to_flat(self) -> [Real; 13] {
        let mut f = [0.0; 13];
        f[..3].copy_from_slice(&self.pos);
        f[3..7].copy_from_slice(&self.rot);
        f[7..10].copy_from_slice(&self.lin_vel);
        f[10..].copy_from_slice(&self.ang_vel);
        f
    }

    fn from_flat(f: &[Real; 13]) -> Self {
        Self {
            pos: [f[0], f[1], f[2]],
            rot: [f[3], f[4], f[5], f[6]],
            lin_vel: [f[7], f[8], f[9]],
            ang_vel: [f[10], f[11], f[12]],
        }
    }
}

impl World {
    /// Adds a dynamic box (never sleeps).
    pub fn add_box(&mut self, desc: &BoxDesc) -> Result<BodyId, crate::Error> {
        let raw_desc = sys::rsa_box_desc {
            half: desc.half,
            mass: desc.mass,
            pos: desc.pos,
            rot: desc.rot,
            friction: desc.friction,
            restitution: desc.restitution,
            contact_stiffness: desc.contact_stiffness,
            contact_damping: desc.contact_damping,
        };
        let mut id = -1;
        // SAFETY: live, exclusively borrowed world; `raw_desc` and `id` are valid for the call.
        let code = unsafe { sys::rsa_world_add_box(self.raw(), &raw_desc, &mut id) };
        check("rsa_world_add_box", code)?;
        Ok(BodyId(id))
    }

    /// Full pose and velocity of a rigid body.
    pub fn body_pose(&self, id: BodyId) -> Result<BodyPose, crate::Error> {
        let mut flat: [Real; 13] = [0.0; 13];
        // SAFETY: live world (read only); `flat` has room for the 13 reals written.
        let code = unsafe { sys::rsa_body_get_pose(self.raw(), id.0, flat.as_mut_ptr()) };
        check("rsa_body_get_pose", code)?;
        Ok(BodyPose::from_flat(&flat))
    }

    /// Sets a rigid body's pose and velocity; its forces and cached contacts are cleared.
    pub fn set_body_pose(&mut self, id: BodyId, pose: &BodyPose) -> Result<(), crate::Error> {
        let flat = pose.to_flat();
        // SAFETY: live, exclusively borrowed world; `flat` holds 13 readable reals.
        let code = unsafe { sys::rsa_body_set_pose(self.raw(), id.0, flat.as_ptr()) };
        check("rsa_body_set_pose", code)
    }
}
