//! [`ShapeDesc`]: one collision shape of a multibody's base or link, placed in that body's frame.

use super::Real;

/// A local axis of a body frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// The frame's x axis.
    X,
    /// The frame's y axis.
    Y,
    /// The frame's z axis.
    Z,
}

impl Axis {
    pub(crate) fn index(self) -> i32 {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// The geometry of a collision shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A sphere.
    Sphere {
        /// Radius in metres (> 0).
        radius: Real,
    },
    /// A capsule: a cylinder with hemispherical caps.
    Capsule {
        /// Radius in metres (> 0).
        radius: Real,
        /// Length of the cylinder part (between the two cap centres) in metres (>= 0).
        length: Real,
        /// The local axis the capsule runs along.
        axis: Axis,
    },
    /// A box.
    Box {
        /// Half extents in metres (each > 0).
        half: [Real; 3],
    },
}

/// A shape with its pose in the body frame (whose origin is the body's centre of mass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeDesc {
    /// The geometry.
    pub shape: Shape,
    /// Centre of the shape in the body frame.
    pub pos: [Real; 3],
    /// Orientation of the shape in the body frame, quaternion `(x, y, z, w)`.
    pub rot: [Real; 4],
}

/// The identity rotation `(x, y, z, w)`.
pub const IDENTITY_ROT: [Real; 4] = [0.0, 0.0, 0.0, 1.0];

impl ShapeDesc {
    /// A sphere centred at the frame origin.
    pub fn sphere(radius: Real) -> Self {
        Self { shape: Shape::Sphere { radius }, pos: [0.0; 3], rot: IDENTITY_ROT }
    }

    /// A capsule centred at the frame origin along `axis`, `length` between its cap centres.
    pub fn capsule(radius: Real, length: Real, axis: Axis) -> Self {
        Self { shape: Shape::Capsule { radius, length, axis }, pos: [0.0; 3], rot: IDENTITY_ROT }
    }

    /// A box of half extents `half` centred at the frame origin.
    pub fn cuboid(half: [Real; 3]) -> Self {
        Self { shape: Shape::Box { half }, pos: [0.0; 3], rot: IDENTITY_ROT }
    }

    /// A capsule whose cap centres are `from` and `to` (MuJoCo's `fromto`), in the body frame.
    pub fn capsule_between(from: [Real; 3], to: [Real; 3], radius: Real) -> Self {
        let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
        let length = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let mid = [0.5 * (from[0] + to[0]), 0.5 * (from[1] + to[1]), 0.5 * (from[2] + to[2])];
        let rot = if length > 0.0 {
            rotation_from_z([d[0] / length, d[1] / length, d[2] / length])
        } else {
            IDENTITY_ROT
        };
        Self { shape: Shape::Capsule { radius, length, axis: Axis::Z }, pos: mid, rot }
    }

    /// The same shape moved to `pos` in the body frame.
    #[must_use]
    pub fn at(mut self, pos: [Real; 3]) -> Self {
        self.pos = pos;
        self
    }

    /// The same shape with orientation `rot` `(x, y, z, w)` in the body frame.
    #[must_use]
    pub fn rotated(mut self, rot: [Real; 4]) -> Self {
        self.rot = rot;
        self
    }
}

/// The shortest rotation taking +z to the unit vector `d`, as `(x, y, z, w)`.
fn rotation_from_z(d: [Real; 3]) -> [Real; 4] {
    // q = (z x d, 1 + z . d) normalised; z x d = (-d_y, d_x, 0).
    let w = 1.0 + d[2];
    if w < 1e-6 {
        return [1.0, 0.0, 0.0, 0.0]; // d = -z: half a turn about x
    }
    let (x, y) = (-d[1], d[0]);
    let n = (x * x + y * y + w * w).sqrt();
    [x / n, y / n, 0.0, w / n]
}
