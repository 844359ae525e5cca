//! The grid of points over a maze's interior at which `rsa viz` queries `I` and `psi`.

use rsa_envs_bullet::{Cell, MazeLayout};

/// Default grid cell side in metres (the paper's figures are about this fine).
pub const DEFAULT_RESOLUTION: f32 = 0.1;

/// A `rows x cols` grid of cells over the maze interior; row 0 at the bottom. Cells whose centre
/// lies in a wall are masked out (their values are `NaN`).
#[derive(Debug, Clone, PartialEq)]
pub struct StateGrid {
    /// Covered box `[x0, y0, x1, y1]` (the interior).
    pub area: [f32; 4],
    /// Cells along x.
    pub cols: usize,
    /// Cells along y.
    pub rows: usize,
    /// Centres `(x, y)` of the free cells, row-major over the grid.
    pub centres: Vec<[f32; 2]>,
    /// For every grid cell (row-major), the index into `centres`, or `None` for a wall.
    pub index: Vec<Option<usize>>,
}

impl StateGrid {
    /// A grid of about `resolution`-metre cells over the interior of `layout` (at least 1 x 1).
    pub fn new(layout: &MazeLayout, resolution: f32) -> Self {
        let b = layout.interior();
        let res = if resolution.is_finite() && resolution > 0.0 { resolution } else { DEFAULT_RESOLUTION };
        let cols = ((b.width() / res).round() as usize).max(1);
        let rows = ((b.height() / res).round() as usize).max(1);
        let (dx, dy) = (b.width() / cols as f32, b.height() / rows as f32);
        let (mut centres, mut index) = (vec![], Vec::with_capacity(rows * cols));
        for r in 0..rows {
            for c in 0..cols {
                let (x, y) = (b.x0 + (c as f32 + 0.5) * dx, b.y0 + (r as f32 + 0.5) * dy);
                if matches!(layout.cell_at(x, y), Some(Cell::Free | Cell::Trap)) {
                    index.push(Some(centres.len()));
                    centres.push([x, y]);
                } else {
                    index.push(None);
                }
            }
        }
        Self { area: [b.x0, b.y0, b.x1, b.y1], cols, rows, centres, index }
    }

    /// Spreads one value per free cell over the whole grid (`NaN` at walls).
    ///
    /// # Shapes
    /// `free`: `centres.len()`; returns `rows x cols`.
    #[track_caller]
    pub fn scatter(&self, free: &[f32]) -> Vec<f32> {
        assert_eq!(free.len(), self.centres.len(), "scatter: one value per free cell");
        self.index.iter().map(|i| i.map_or(f32::NAN, |i| free[i])).collect()
    }

    /// `template` (a full state at rest, e.g. the task's nominal start) moved to every free centre:
    /// its `(x, y)` replaced, everything else (velocities, the ant's height, orientation and joint
    /// angles) kept.
    ///
    /// # Shapes
    /// `template`: `state_dim >= 2`; returns `centres.len() x state_dim`.
    #[track_caller]
    pub fn states(&self, template: &[f32]) -> Vec<f32> {
        assert!(template.len() >= 2, "states: the template must start with (x, y)");
        let mut s = Vec::with_capacity(self.centres.len() * template.len());
        for p in &self.centres {
            s.extend_from_slice(&p[..]);
            s.extend_from_slice(&template[2..]);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rsa_envs_bullet::MazeMap;

    #[test]
    fn query_states_keep_the_resting_state_beyond_x_and_y() {
        let map = MazeMap::parse(&["11111", "10001", "11111"]).expect("map");
        let layout = MazeLayout::new(map, 4.0, 2.0, 2.0, 1.0);
        let grid = StateGrid::new(&layout, 1.0);
        assert!(grid.centres.len() >= 3, "{} free cells", grid.centres.len());
        // An ant-like resting state: height 0.75, unit quaternion, joint angles, zero velocity.
        let rest = [9.0, 9.0, 0.75, 1.0, 0.0, 0.0, 0.0, 0.3, -0.5, 0.0];
        let s = grid.states(&rest);
        assert_eq!(s.len(), grid.centres.len() * rest.len());
        for (row, c) in s.chunks_exact(rest.len()).zip(&grid.centres) {
            assert_eq!(&row[..2], &c[..]);
            assert_eq!(&row[2..], &rest[2..]);
        }
    }
}
