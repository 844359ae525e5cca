//! [`Quat`]: unit quaternions (w, x, y, z) and 3-vectors in f64, enough for the hand's kinematics.

/// A 3-vector in metres or a direction.
pub type Vec3 = [f64; 3];

/// A rotation as a unit quaternion `(w, x, y, z)` (the order of rsa-core's pose goals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quat(pub [f64; 4]);

impl Quat {
    /// No rotation.
    pub const IDENTITY: Quat = Quat([1.0, 0.0, 0.0, 0.0]);

    /// Rotation by `angle` radians about `axis` (need not be normalised; a zero axis gives the identity).
    pub fn from_axis_angle(axis: Vec3, angle: f64) -> Quat {
        let n = norm(axis);
        if n == 0.0 {
            return Quat::IDENTITY;
        }
        let (s, c) = (0.5 * angle).sin_cos();
        Quat([c, s * axis[0] / n, s * axis[1] / n, s * axis[2] / n])
    }

    /// The Hamilton product `self * o` (apply `o` first, then `self`).
    pub fn compose(self, o: Quat) -> Quat {
        let [w1, x1, y1, z1] = self.0;
        let [w2, x2, y2, z2] = o.0;
        Quat([
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ])
    }

    /// The inverse rotation.
    pub fn conj(self) -> Quat {
        let [w, x, y, z] = self.0;
        Quat([w, -x, -y, -z])
    }

    /// Rotates `v`.
    pub fn rotate(self, v: Vec3) -> Vec3 {
        let [w, x, y, z] = self.0;
        let u = [x, y, z];
        let t = scale(cross(u, v), 2.0);
        add(add(v, scale(t, w)), cross(u, t))
    }

    /// The same rotation with unit norm (the identity for a zero quaternion).
    pub fn normalized(self) -> Quat {
        let n = self.0.iter().map(|v| v * v).sum::<f64>().sqrt();
        if n == 0.0 || !n.is_finite() {
            return Quat::IDENTITY;
        }
        Quat(self.0.map(|v| v / n))
    }

    /// The same rotation with `w >= 0` (q and -q are one rotation; observations use this sign).
    pub fn canonical(self) -> Quat {
        if self.0[0] < 0.0 { Quat(self.0.map(|v| -v)) } else { self }
    }

    /// Rotation angle in radians between `self` and `o`, in `[0, pi]`.
    pub fn angle_to(self, o: Quat) -> f64 {
        let d: f64 = self.0.iter().zip(o.0).map(|(a, b)| a * b).sum();
        2.0 * d.abs().clamp(0.0, 1.0).acos()
    }

    /// As `f32` `(w, x, y, z)`.
    pub fn to_f32(self) -> [f32; 4] {
        self.0.map(|v| v as f32)
    }
}

/// `a + b`.
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`.
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `s a`.
pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a x b`.
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// `|a|`.
pub fn norm(a: Vec3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn rotations_compose_and_invert() {
        let qz = Quat::from_axis_angle([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2);
        let v = qz.rotate([1.0, 0.0, 0.0]);
        assert!(norm(sub(v, [0.0, 1.0, 0.0])) < 1e-12, "{v:?}");
        let qx = Quat::from_axis_angle([1.0, 0.0, 0.0], 0.3);
        let back = qx.conj().rotate(qx.compose(qz).rotate([0.2, -0.5, 0.7]));
        assert!(norm(sub(back, qz.rotate([0.2, -0.5, 0.7]))) < 1e-12);
        assert_abs_diff_eq!(qz.angle_to(Quat::IDENTITY), std::f64::consts::FRAC_PI_2, epsilon = 1e-12);
    }
}
