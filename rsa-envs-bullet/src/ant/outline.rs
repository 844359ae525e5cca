//! [`AntOutline`]: the ant seen from above, for `rsa render`.

/// Torso and legs projected on the floor plane (world x, y in metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AntOutline {
    /// Torso centre.
    pub torso: [f32; 2],
    /// Torso sphere radius.
    pub torso_radius: f32,
    /// Leg capsule radius.
    pub capsule_radius: f32,
    /// Per leg (GR order): torso centre, hip, ankle, foot.
    pub legs: [[[f32; 2]; 4]; 4],
}
