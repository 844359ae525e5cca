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

    /// States `[x, y, 0, ..., 0]` (zero velocity) of length `state_dim` at every free centre.
    ///
    /// # Shapes
    /// Returns `centres.len() x state_dim`.
    pub fn states(&self, state_dim: usize) -> Vec<f32> {
        let mut s = vec![0.0; self.centres.len() * state_dim];
        for (row, p) in s.chunks_exact_mut(state_dim).zip(&self.centres) {
            row[..2].copy_from_slice(p);
        }
        s
    }
}
