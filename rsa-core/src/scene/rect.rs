//! Axis-aligned rectangles in world coordinates (metres).

use serde::{Deserialize, Serialize};

/// The rectangle `[x0, x1] x [y0, y1]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    /// Left edge.
    pub x0: f32,
    /// Bottom edge.
    pub y0: f32,
    /// Right edge.
    pub x1: f32,
    /// Top edge.
    pub y1: f32,
}

impl Rect {
    /// A rectangle from its corners.
    pub fn new(x0: f32, y0: f32, x1: f32, y1: f32) -> Self {
        Self { x0, y0, x1, y1 }
    }

    /// Width.
    pub fn width(&self) -> f32 {
        self.x1 - self.x0
    }

    /// Height.
    pub fn height(&self) -> f32 {
        self.y1 - self.y0
    }

    /// Centre `(x, y)`.
    pub fn center(&self) -> [f32; 2] {
        [0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1)]
    }

    /// True if `(x, y)` lies inside or on the border.
    pub fn contains(&self, x: f32, y: f32) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }

    /// True if `(x, y)` lies in `[x0, x1) x [y0, y1)`: tiles sharing an edge never both hold a point.
    pub fn contains_half_open(&self, x: f32, y: f32) -> bool {
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }

    /// The rectangle grown by `d` on every side (shrunk for negative `d`).
    pub fn inflate(&self, d: f32) -> Self {
        Self::new(self.x0 - d, self.y0 - d, self.x1 + d, self.y1 + d)
    }

    /// Euclidean distance from `(x, y)` to the closed rectangle (0 inside).
    pub fn distance_to(&self, x: f32, y: f32) -> f32 {
        let dx = (self.x0 - x).max(0.0).max(x - self.x1);
        let dy = (self.y0 - y).max(0.0).max(y - self.y1);
        dx.hypot(dy)
    }

    /// True if every edge is a finite number and `x0 <= x1`, `y0 <= y1`.
    pub fn is_valid(&self) -> bool {
        [self.x0, self.y0, self.x1, self.y1].iter().all(|v| v.is_finite())
            && self.x0 <= self.x1
            && self.y0 <= self.y1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn distance_is_zero_inside_and_euclidean_outside() {
        let r = Rect::new(1.0, 1.0, 2.0, 2.0);
        assert_eq!(r.distance_to(1.5, 1.5), 0.0);
        assert_abs_diff_eq!(r.distance_to(0.5, 1.5), 0.5, epsilon = 1e-6);
        assert_abs_diff_eq!(r.distance_to(3.0, 3.0), std::f32::consts::SQRT_2, epsilon = 1e-6);
        assert!(r.contains(2.0, 2.0) && !r.contains_half_open(2.0, 1.5) && r.contains_half_open(1.0, 1.0));
        assert!(!Rect::new(1.0, 0.0, 0.0, 1.0).is_valid() && !Rect::new(f32::NAN, 0.0, 1.0, 1.0).is_valid());
    }
}
