//! [`TopDownLayout`]: a 2-D task seen from above (walls, floor, pits, the agent), which `rsa
//! render`, `rsa viz` and `rsa diagnose` draw and measure.

use serde::{Deserialize, Serialize};

use super::{BodyOutline, Rect};

/// A planar task seen from above, in world metres (x right, y up). What a task returns from
/// [`crate::EnvFactory::layout`]: the pictures draw the floor tiles, trap floor, pits, walls and
/// the body in that order; `rsa viz` maps the agent's models over the interior's floor; `rsa
/// diagnose` measures distances to the pits and keeps probe points clear of the walls.
///
/// Only `bounds` and `cell_size` are required ([`TopDownLayout::new`]); the rest is set with the
/// `with_*` methods.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopDownLayout {
    /// The whole picture (wall ring included).
    pub bounds: Rect,
    /// Where the agent's `(x, y)` can lie; `rsa viz` draws its maps over it (default: `bounds`).
    pub interior: Rect,
    /// The task's length scale in metres: its grid cells, the spacing of `rsa viz`'s fixed goals
    /// and of `rsa diagnose`'s grids (the paper's maze: 1.0).
    pub cell_size: f32,
    /// The state indices of the agent's `x` and `y` (default: `[0, 1]`); the achieved goal `m(s)`
    /// is expected to be this `(x, y)`.
    pub xy: [usize; 2],
    /// Floor tiles the agent can stand on, traps included, outlined as a grid; `(x, y)` is on the
    /// floor when it lies in one (`[x0, x1) x [y0, y1)`). Empty (default): the whole interior.
    pub floor: Vec<Rect>,
    /// Tiles drawn as the floor around a pit (default: none).
    pub trap_floor: Vec<Rect>,
    /// Openings the agent falls into irreversibly (default: none).
    pub pits: Vec<Rect>,
    /// Wall blocks (default: none).
    pub walls: Vec<Rect>,
    /// The agent's radius where it is a disc (default: `None`); `rsa diagnose` keeps its probe
    /// states this far from the walls.
    pub agent_radius: Option<f32>,
    /// The largest distance `(x, y)` covers in one control step by the task's own speed bound,
    /// where it has one (default: `None`: `rsa diagnose` measures it from the replay buffers).
    pub step_reach: Option<f32>,
    /// The agent's body at its nominal start, drawn over the layout (default: none).
    pub body: Option<BodyOutline>,
}

impl TopDownLayout {
    /// A layout covering `bounds` with length scale `cell_size`: no walls, no pits, the agent's
    /// `(x, y)` at state indices 0 and 1.
    pub fn new(bounds: Rect, cell_size: f32) -> Self {
        Self {
            bounds,
            interior: bounds,
            cell_size,
            xy: [0, 1],
            floor: vec![],
            trap_floor: vec![],
            pits: vec![],
            walls: vec![],
            agent_radius: None,
            step_reach: None,
            body: None,
        }
    }

    /// Sets [`TopDownLayout::interior`].
    #[must_use]
    pub fn with_interior(mut self, interior: Rect) -> Self {
        self.interior = interior;
        self
    }

    /// Sets [`TopDownLayout::xy`].
    #[must_use]
    pub fn with_xy(mut self, xy: [usize; 2]) -> Self {
        self.xy = xy;
        self
    }

    /// Sets [`TopDownLayout::floor`].
    #[must_use]
    pub fn with_floor(mut self, floor: Vec<Rect>) -> Self {
        self.floor = floor;
        self
    }

    /// Sets [`TopDownLayout::trap_floor`].
    #[must_use]
    pub fn with_trap_floor(mut self, trap_floor: Vec<Rect>) -> Self {
        self.trap_floor = trap_floor;
        self
    }

    /// Sets [`TopDownLayout::pits`].
    #[must_use]
    pub fn with_pits(mut self, pits: Vec<Rect>) -> Self {
        self.pits = pits;
        self
    }

    /// Sets [`TopDownLayout::walls`].
    #[must_use]
    pub fn with_walls(mut self, walls: Vec<Rect>) -> Self {
        self.walls = walls;
        self
    }

    /// Sets [`TopDownLayout::agent_radius`].
    #[must_use]
    pub fn with_agent_radius(mut self, radius: f32) -> Self {
        self.agent_radius = Some(radius);
        self
    }

    /// Sets [`TopDownLayout::step_reach`].
    #[must_use]
    pub fn with_step_reach(mut self, reach: f32) -> Self {
        self.step_reach = Some(reach);
        self
    }

    /// Sets [`TopDownLayout::body`].
    #[must_use]
    pub fn with_body(mut self, body: BodyOutline) -> Self {
        self.body = Some(body);
        self
    }

    /// Checks that every rectangle is finite and ordered, the scale and radii positive and the
    /// body finite; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |v: f32| v.is_finite() && v > 0.0;
        if !(self.bounds.is_valid() && positive(self.bounds.width()) && positive(self.bounds.height())) {
            return Err(format!("layout.bounds = {:?} must be finite with x0 < x1 and y0 < y1", self.bounds));
        }
        if !positive(self.cell_size) {
            return Err(format!("layout.cell_size = {} must be a finite number > 0", self.cell_size));
        }
        let lists = [
            ("interior", std::slice::from_ref(&self.interior)),
            ("floor", &self.floor[..]),
            ("trap_floor", &self.trap_floor[..]),
            ("pits", &self.pits[..]),
            ("walls", &self.walls[..]),
        ];
        for (name, rects) in lists {
            if let Some(r) = rects.iter().find(|r| !r.is_valid()) {
                return Err(format!("layout.{name}: {r:?} must be finite with x0 <= x1 and y0 <= y1"));
            }
        }
        for (name, v) in [("agent_radius", self.agent_radius), ("step_reach", self.step_reach)] {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(format!("layout.{name} = {v} must be a finite number >= 0"));
            }
        }
        if self.body.as_ref().is_some_and(|b| !b.is_valid()) {
            return Err("layout.body has a coordinate or radius that is not finite (or < 0)".into());
        }
        Ok(())
    }

    /// The agent's `(x, y)` in a full state (`None` if the state is too short).
    pub fn xy_of(&self, state: &[f32]) -> Option<[f32; 2]> {
        Some([*state.get(self.xy[0])?, *state.get(self.xy[1])?])
    }

    /// True if `(x, y)` lies on a floor tile (on the interior when there are no tiles).
    pub fn is_floor(&self, x: f32, y: f32) -> bool {
        if self.floor.is_empty() {
            return self.interior.contains_half_open(x, y);
        }
        self.floor.iter().any(|t| t.contains_half_open(x, y))
    }

    /// Distance from `(x, y)` to the nearest pit opening (0 over one); `None` without pits.
    pub fn distance_to_pit(&self, x: f32, y: f32) -> Option<f32> {
        self.pits.iter().map(|p| p.distance_to(x, y)).min_by(f32::total_cmp)
    }

    /// `(x, y)` moved out of any wall's reach by the agent's radius (plus 1 mm), so that the agent
    /// placed there touches the wall instead of overlapping it; unchanged without a radius.
    pub fn clear_of_walls(&self, p: [f32; 2]) -> [f32; 2] {
        let Some(r) = self.agent_radius.map(|r| r + 1e-3) else { return p };
        let [mut x, mut y] = p;
        // Twice over the walls: a corner pushes out of one wall, then the other.
        for _ in 0..2 {
            for w in &self.walls {
                let (qx, qy) = (x.clamp(w.x0, w.x1), y.clamp(w.y0, w.y1));
                let d = (x - qx).hypot(y - qy);
                if d > 0.0 && d < r {
                    x = qx + (x - qx) * r / d;
                    y = qy + (y - qy) * r / d;
                }
            }
        }
        [x, y]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// A 3 x 3 cell room of 1 m cells whose ring is wall: the interior is the middle cell.
    fn room() -> TopDownLayout {
        let walls = vec![
            Rect::new(-1.0, -1.0, 2.0, 0.0),
            Rect::new(-1.0, 1.0, 2.0, 2.0),
            Rect::new(-1.0, 0.0, 0.0, 1.0),
            Rect::new(1.0, 0.0, 2.0, 1.0),
        ];
        TopDownLayout::new(Rect::new(-1.0, -1.0, 2.0, 2.0), 1.0)
            .with_interior(Rect::new(0.0, 0.0, 1.0, 1.0))
            .with_floor(vec![Rect::new(0.0, 0.0, 1.0, 1.0)])
            .with_walls(walls)
            .with_agent_radius(0.1)
    }

    #[test]
    fn points_by_a_wall_move_out_to_touch_it() {
        let g = room();
        assert_eq!(g.clear_of_walls([0.5, 0.5]), [0.5, 0.5], "clear already");
        let [x, y] = g.clear_of_walls([0.05, 0.5]);
        assert_abs_diff_eq!(x, 0.101, epsilon = 1e-5);
        assert_eq!(y, 0.5);
        let [x, y] = g.clear_of_walls([0.95, 0.95]);
        // The corner.
        assert_abs_diff_eq!(x, 0.899, epsilon = 1e-5);
        assert_abs_diff_eq!(y, 0.899, epsilon = 1e-5);
        let no_radius = TopDownLayout { agent_radius: None, ..g };
        assert_eq!(no_radius.clear_of_walls([0.05, 0.5]), [0.05, 0.5]);
    }

    #[test]
    fn floor_pits_and_validation() {
        let g = room().with_pits(vec![Rect::new(0.4, 0.4, 0.6, 0.6)]).with_xy([2, 0]);
        assert!(g.is_floor(0.5, 0.5) && !g.is_floor(1.0, 0.5) && !g.is_floor(-0.5, 0.5));
        assert_eq!(g.distance_to_pit(0.5, 0.5), Some(0.0));
        assert_abs_diff_eq!(g.distance_to_pit(0.0, 0.5).expect("pit"), 0.4, epsilon = 1e-6);
        assert_eq!(g.xy_of(&[1.0, 2.0, 3.0]), Some([3.0, 1.0]));
        assert_eq!(g.xy_of(&[1.0, 2.0]), None);
        assert!(g.validate().is_ok());
        let open = TopDownLayout::new(Rect::new(0.0, 0.0, 2.0, 1.0), 0.5);
        assert!(
            open.is_floor(1.9, 0.9) && !open.is_floor(2.0, 0.5) && open.distance_to_pit(0.0, 0.0).is_none()
        );
        let bad = TopDownLayout { cell_size: 0.0, ..open.clone() };
        assert!(bad.validate().expect_err("zero scale").contains("cell_size"));
        let bad = open.clone().with_walls(vec![Rect::new(0.0, f32::NAN, 1.0, 1.0)]);
        assert!(bad.validate().expect_err("NaN wall").contains("walls"));
        let bad = open.with_agent_radius(-1.0);
        assert!(bad.validate().expect_err("radius").contains("agent_radius"));
    }
}
