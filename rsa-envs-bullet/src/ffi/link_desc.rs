//! [`LinkDesc`] and [`BodyDesc`]: one link of a multibody (joint, mass, shapes, limits, actuation).

use super::{IDENTITY_ROT, Real, ShapeDesc};

/// How the mass of a body is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mass {
    /// Density in kg/m^3 times the shapes' total volume (overlaps counted twice, as MuJoCo does).
    Density(Real),
    /// The total mass in kg, spread uniformly over the shapes for the inertia.
    Total(Real),
}

/// Mass properties, contact material and collision shapes of the base or of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyDesc {
    /// The mass.
    pub mass: Mass,
    /// Diagonal inertia in the body frame; `None` = computed from the shapes about the frame
    /// origin (off-diagonal terms dropped: align the frame with the body's principal axes).
    pub inertia: Option<[Real; 3]>,
    /// Contact friction coefficient (a contact uses the product with the other body's).
    pub friction: Real,
    /// Collision shapes in the body frame; empty = the body does not collide (then give `inertia`
    /// and a `Mass::Total`).
    pub shapes: Vec<ShapeDesc>,
}

impl BodyDesc {
    /// A body of density `density` made of `shapes`, friction 1.
    pub fn from_shapes(density: Real, shapes: Vec<ShapeDesc>) -> Self {
        Self { mass: Mass::Density(density), inertia: None, friction: 1.0, shapes }
    }

    /// The same body with friction coefficient `friction`.
    #[must_use]
    pub fn with_friction(mut self, friction: Real) -> Self {
        self.friction = friction;
        self
    }
}

/// How a revolute joint is driven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Actuation {
    /// Passive.
    None,
    /// The joint command is a torque in N m, clamped to `[-max, max]`.
    Torque {
        /// Torque bound in N m.
        max: Real,
    },
    /// The joint command is a position target in rad, tracked by an explicit PD torque
    /// `kp (target - q) - kd qdot` clamped to `[-max, max]` and recomputed every physics step
    /// (MuJoCo's position actuator with joint damping; no constraint row, so several times cheaper
    /// than [`Actuation::Position`], but explicit: give the joint an armature for stability). With
    /// limits, the range is soft: no limit row; beyond it the torque
    /// `-limit_stiffness (q - bound) - limit_damping qdot` is added, unclamped.
    Pd {
        /// Position gain in N m/rad.
        kp: Real,
        /// Velocity gain (damping) in N m s/rad.
        kd: Real,
        /// Torque bound of the PD part in N m.
        max: Real,
        /// Soft-limit stiffness in N m/rad.
        limit_stiffness: Real,
        /// Soft-limit damping in N m s/rad.
        limit_damping: Real,
    },
    /// The joint command is a position target in rad, tracked by a joint motor row with Bullet's
    /// `btMultiBodyJointMotor` law: velocity target `kp (target - q) / dt + (1 - kd) qdot`.
    Position {
        /// Position gain of Bullet's motor constraint (an ERP-like factor, typically in (0, 1]).
        kp: Real,
        /// Velocity gain of Bullet's motor constraint (1 = fully track zero velocity).
        kd: Real,
        /// Maximum motor torque in N m.
        max: Real,
    },
}

/// The joint between a link and its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Joint {
    /// A hinge: one coordinate.
    Revolute {
        /// Hinge axis in the PARENT frame (any length > 0).
        axis: [Real; 3],
        /// Joint limits `(lower, upper)` in rad, held by speculative limit rows (torque and passive
        /// joints with armature: by their rotor, see `armature`; [`Actuation::Pd`]: soft limits).
        limits: Option<(Real, Real)>,
        /// How the joint is driven.
        actuation: Actuation,
        /// Viscous damping in N m s/rad (torque `-damping * qdot` every physics step).
        damping: Real,
        /// Rotor inertia in kg m^2 (MuJoCo's `armature`; 0 = none). Torque and passive joints: a
        /// joint-space rotor `A w' = torque - damping w - (torque passed to the link)` that a
        /// velocity motor (at most the torque bound, at least 1 N m) makes the joint follow.
        /// [`Actuation::Pd`] and [`Actuation::Position`] joints: added to the link's inertia about
        /// the joint axis (what keeps the explicit PD stable on light links; no extra row).
        armature: Real,
    },
    /// Welded to the parent: no coordinate.
    Fixed,
}

impl Joint {
    /// A passive revolute joint about `axis` (parent frame) without limits, damping or armature.
    pub fn revolute(axis: [Real; 3]) -> Self {
        Joint::Revolute { axis, limits: None, actuation: Actuation::None, damping: 0.0, armature: 0.0 }
    }

    /// The same joint with limits `(lower, upper)` in rad (revolute joints only).
    #[must_use]
    pub fn with_limits(mut self, lower: Real, upper: Real) -> Self {
        if let Joint::Revolute { limits, .. } = &mut self {
            *limits = Some((lower, upper));
        }
        self
    }

    /// The same joint with `actuation` (revolute joints only).
    #[must_use]
    pub fn with_actuation(mut self, act: Actuation) -> Self {
        if let Joint::Revolute { actuation, .. } = &mut self {
            *actuation = act;
        }
        self
    }

    /// The same joint with viscous `damping` and rotor inertia `armature` (revolute joints only).
    #[must_use]
    pub fn with_damping(mut self, d: Real, a: Real) -> Self {
        if let Joint::Revolute { damping, armature, .. } = &mut self {
            *damping = d;
            *armature = a;
        }
        self
    }
}

/// One link. The link frame's origin is its centre of mass; at q = 0 the frame is the parent's
/// rotated by `frame_rot`, with its origin at `parent_to_joint` (parent frame) + `joint_to_com`
/// (link frame) from the parent's centre of mass.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkDesc {
    /// Index of the parent link (it must come earlier in the list); `None` = the base.
    pub parent: Option<usize>,
    /// The joint to the parent.
    pub joint: Joint,
    /// Mass, material and shapes.
    pub body: BodyDesc,
    /// Orientation of the link frame relative to the parent frame at q = 0, `(x, y, z, w)`.
    pub frame_rot: [Real; 4],
    /// From the parent's centre of mass to the joint pivot, in the parent frame.
    pub parent_to_joint: [Real; 3],
    /// From the joint pivot to this link's centre of mass, in this link's frame.
    pub joint_to_com: [Real; 3],
}

impl LinkDesc {
    /// A link on `parent` (None = base) with `joint` and `body`, frame unrotated, pivot and centre
    /// of mass offsets zero (set them with the fields or [`LinkDesc::with_offsets`]).
    pub fn new(parent: Option<usize>, joint: Joint, body: BodyDesc) -> Self {
        Self {
            parent,
            joint,
            body,
            frame_rot: IDENTITY_ROT,
            parent_to_joint: [0.0; 3],
            joint_to_com: [0.0; 3],
        }
    }

    /// The same link with its pivot at `parent_to_joint` (parent frame) and its centre of mass at
    /// `joint_to_com` from the pivot (link frame).
    #[must_use]
    pub fn with_offsets(mut self, parent_to_joint: [Real; 3], joint_to_com: [Real; 3]) -> Self {
        self.parent_to_joint = parent_to_joint;
        self.joint_to_com = joint_to_com;
        self
    }

    /// The same link with its frame rotated by `rot` `(x, y, z, w)` relative to the parent's at q = 0.
    #[must_use]
    pub fn with_frame_rot(mut self, rot: [Real; 4]) -> Self {
        self.frame_rot = rot;
        self
    }
}
