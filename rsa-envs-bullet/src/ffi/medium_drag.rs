//! [`MediumDrag`]: the drag coefficients of a viscous medium in a multibody world.

use super::Real;

/// The drag coefficients of a viscous medium ([`World::add_medium`](super::World::add_medium)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MediumDrag {
    /// Linear drag per unit mass of a submerged body part, in 1/s.
    pub linear: Real,
    /// Angular drag per unit of principal inertia, in 1/s.
    pub angular: Real,
    /// Viscous torque per joint speed on the joint that moves a submerged link, in N m s/rad.
    pub joint: Real,
}
