//! What the diagnostics know of a maze or arena task's geometry: its layout (pits, free cells)
//! and how far the agent's `m(s)` can move in one control step.

use rsa_envs_bullet::{MazeLayout, POINT_IMAZE, POINT_IMAZE_TRAP, PointMazeConfig, Rect};
use rsa_plugins::{ExperimentConfig, PluginKind, Registry};

use crate::viz::maze_of;

/// A 2-D maze or arena task (point maze, ant) as the diagnostics see it.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskGeometry {
    /// Walls, free cells and pit openings.
    pub layout: MazeLayout,
    /// The largest distance `m(s)` can cover in one control step by the task's own speed bound,
    /// where it has one: the point maze clips each horizontal velocity component to
    /// `speed_bound`, so `sqrt(2) x speed_bound x dt x frame_skip` (0.21 m by default). `None`
    /// for the ant (no such bound; the diagnostics measure it from the replay buffers).
    pub speed_reach: Option<f32>,
    /// The agent's radius where it is a sphere (point maze: `agent_radius`), else `None`.
    pub agent_radius: Option<f32>,
}

impl TaskGeometry {
    /// The geometry of the run's task, or `None` if it is not a maze or arena task.
    pub fn of(cfg: &ExperimentConfig, registry: &Registry) -> Option<Self> {
        let layout = maze_of(cfg, registry).ok()?;
        let kind = cfg.task.kind.as_str();
        let point: Option<PointMazeConfig> = if kind == POINT_IMAZE || kind == POINT_IMAZE_TRAP {
            registry.resolve(PluginKind::Task, "task", &cfg.task).ok()?.try_into().ok()
        } else {
            None
        };
        Some(Self {
            layout,
            speed_reach: point
                .as_ref()
                .map(|pm| std::f32::consts::SQRT_2 * pm.speed_bound * pm.dt * pm.frame_skip as f32),
            agent_radius: point.map(|pm| pm.agent_radius),
        })
    }

    /// `(x, y)` moved out of any wall's reach by the agent's radius (plus 1 mm), so that the agent
    /// placed there touches the wall instead of overlapping it; unchanged without a radius.
    pub fn clear_of_walls(&self, p: [f32; 2]) -> [f32; 2] {
        let Some(r) = self.agent_radius.map(|r| r + 1e-3) else { return p };
        let [mut x, mut y] = p;
        // Twice over the walls: a corner pushes out of one wall, then the other.
        for _ in 0..2 {
            for w in self.layout.walls() {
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

    /// Distance from `(x, y)` to the nearest pit opening (0 over one); `None` without pits.
    pub fn distance_to_trap(&self, x: f32, y: f32) -> Option<f32> {
        self.layout.pits().iter().map(|p| distance_to_rect(p, x, y)).min_by(f32::total_cmp)
    }
}

/// Euclidean distance from `(x, y)` to the closed rectangle `r` (0 inside).
pub fn distance_to_rect(r: &Rect, x: f32, y: f32) -> f32 {
    let dx = (r.x0 - x).max(0.0).max(x - r.x1);
    let dy = (r.y0 - y).max(0.0).max(y - r.y1);
    dx.hypot(dy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rsa_envs_bullet::MazeMap;

    #[test]
    fn points_by_a_wall_move_out_to_touch_it() {
        let map = MazeMap::parse(&["111", "101", "111"]).expect("map");
        let g = TaskGeometry {
            layout: MazeLayout::new(map, 1.0, 0.4, 0.6, 0.3),
            speed_reach: None,
            agent_radius: Some(0.1),
        };
        assert_eq!(g.clear_of_walls([0.5, 0.5]), [0.5, 0.5], "clear already");
        let [x, y] = g.clear_of_walls([0.05, 0.5]);
        assert!((x - 0.101).abs() < 1e-5 && y == 0.5, "({x}, {y})");
        let [x, y] = g.clear_of_walls([0.95, 0.95]);
        assert!((x - 0.899).abs() < 1e-5 && (y - 0.899).abs() < 1e-5, "corner: ({x}, {y})");
        let ant = TaskGeometry { agent_radius: None, ..g };
        assert_eq!(ant.clear_of_walls([0.05, 0.5]), [0.05, 0.5]);
    }

    #[test]
    fn distance_to_a_rectangle_is_zero_inside_and_euclidean_outside() {
        let r = Rect::new(1.0, 1.0, 2.0, 2.0);
        assert_eq!(distance_to_rect(&r, 1.5, 1.5), 0.0);
        assert!((distance_to_rect(&r, 0.5, 1.5) - 0.5).abs() < 1e-6);
        assert!((distance_to_rect(&r, 3.0, 3.0) - std::f32::consts::SQRT_2).abs() < 1e-6);
    }
}
