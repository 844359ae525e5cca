//! [`MultiBodyState`]: the flat state buffer of a multibody (base pose, joint positions, velocities).

use super::Real;

/// The state of a multibody with `dof` joint coordinates, `13 + 2 dof` reals laid out as the
/// shim's buffer: base position (3), base orientation `(x, y, z, w)` (4), joint positions (dof),
/// base linear velocity (3, world), base angular velocity (3, world), joint velocities (dof).
#[derive(Debug, Clone, PartialEq)]
pub struct MultiBodyState {
    dof: usize,
    flat: Vec<Real>,
}

impl MultiBodyState {
    /// A zero state (identity orientation) for `dof` joints; allocate once, reuse every step.
    pub fn new(dof: usize) -> Self {
        let mut flat = vec![0.0; 13 + 2 * dof];
        flat[6] = 1.0;
        Self { dof, flat }
    }

    /// From a flat buffer of `13 + 2 dof` reals; `None` if the length does not fit any dof.
    pub fn from_flat(flat: Vec<Real>) -> Option<Self> {
        let n = flat.len();
        (n >= 13 && (n - 13).is_multiple_of(2)).then_some(Self { dof: (n - 13) / 2, flat })
    }

    /// Number of joint coordinates.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The whole buffer.
    pub fn as_slice(&self) -> &[Real] {
        &self.flat
    }

    /// The whole buffer, writable.
    pub fn as_mut_slice(&mut self) -> &mut [Real] {
        &mut self.flat
    }

    /// Base position (centre of mass) in the world.
    pub fn base_pos(&self) -> [Real; 3] {
        [self.flat[0], self.flat[1], self.flat[2]]
    }

    /// Base orientation `(x, y, z, w)`.
    pub fn base_rot(&self) -> [Real; 4] {
        [self.flat[3], self.flat[4], self.flat[5], self.flat[6]]
    }

    /// Joint positions in rad (revolute joints in link order).
    pub fn q(&self) -> &[Real] {
        &self.flat[7..7 + self.dof]
    }

    /// Base linear velocity in the world frame.
    pub fn base_lin_vel(&self) -> [Real; 3] {
        let o = 7 + self.dof;
        [self.flat[o], self.flat[o + 1], self.flat[o + 2]]
    }

    /// Base angular velocity in the world frame.
    pub fn base_ang_vel(&self) -> [Real; 3] {
        let o = 10 + self.dof;
        [self.flat[o], self.flat[o + 1], self.flat[o + 2]]
    }

    /// Joint velocities in rad/s.
    pub fn qdot(&self) -> &[Real] {
        &self.flat[13 + self.dof..]
    }

    /// Sets the base position.
    pub fn set_base_pos(&mut self, p: [Real; 3]) {
        self.flat[..3].copy_from_slice(&p);
    }

    /// Sets the base orientation `(x, y, z, w)` (pass a unit quaternion).
    pub fn set_base_rot(&mut self, r: [Real; 4]) {
        self.flat[3..7].copy_from_slice(&r);
    }

    /// Joint positions, writable.
    pub fn q_mut(&mut self) -> &mut [Real] {
        &mut self.flat[7..7 + self.dof]
    }

    /// Sets the base linear and angular velocity (world frame).
    pub fn set_base_vel(&mut self, lin: [Real; 3], ang: [Real; 3]) {
        let o = 7 + self.dof;
        self.flat[o..o + 3].copy_from_slice(&lin);
        self.flat[o + 3..o + 6].copy_from_slice(&ang);
    }

    /// Joint velocities, writable.
    pub fn qdot_mut(&mut self) -> &mut [Real] {
        let o = 13 + self.dof;
        &mut self.flat[o..]
    }
}
