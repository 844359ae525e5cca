//! [`MazeLayout`]: a map placed in world coordinates (walls, free cells, pits), for physics and drawing.

use rsa_core::scene::TopDownLayout;

use super::{Cell, MazeMap, Rect};

/// The geometry of a maze in metres. The origin is the bottom-left corner of the interior (inside
/// the wall ring); x grows to the right along a map row, y grows upwards (towards map row 0).
#[derive(Debug, Clone, PartialEq)]
pub struct MazeLayout {
    map: MazeMap,
    cell_size: f32,
    wall_height: f32,
    pit_size: f32,
    pit_depth: f32,
    walls: Vec<Rect>,
    pits: Vec<Rect>,
    free_cells: Vec<(usize, usize)>,
    trap_cells: Vec<(usize, usize)>,
}

impl MazeLayout {
    /// Places `map` with square cells of `cell_size`; trap cells get a centred `pit_size` square pit
    /// `pit_depth` deep. Sizes are checked by the task config, not here.
    pub fn new(map: MazeMap, cell_size: f32, wall_height: f32, pit_size: f32, pit_depth: f32) -> Self {
        let mut layout = Self {
            map,
            cell_size,
            wall_height,
            pit_size,
            pit_depth,
            walls: Vec::new(),
            pits: Vec::new(),
            free_cells: Vec::new(),
            trap_cells: Vec::new(),
        };
        for r in 0..layout.map.rows() {
            for c in 0..layout.map.cols() {
                match layout.map.get(r, c) {
                    Cell::Free => layout.free_cells.push((r, c)),
                    Cell::Trap => {
                        layout.trap_cells.push((r, c));
                        let inset = 0.5 * (cell_size - pit_size);
                        layout.pits.push(layout.cell_rect(r, c).inflate(-inset));
                    }
                    Cell::Wall => {}
                }
            }
        }
        layout.walls = merge_runs(&layout, |cell| cell == Cell::Wall);
        layout
    }

    /// The map this layout was built from.
    pub fn map(&self) -> &MazeMap {
        &self.map
    }

    /// Side of a square cell in metres.
    pub fn cell_size(&self) -> f32 {
        self.cell_size
    }

    /// Height of the wall blocks above the floor (z = 0).
    pub fn wall_height(&self) -> f32 {
        self.wall_height
    }

    /// Depth of each pit's lower floor below the floor.
    pub fn pit_depth(&self) -> f32 {
        self.pit_depth
    }

    /// Side of each square pit.
    pub fn pit_size(&self) -> f32 {
        self.pit_size
    }

    /// Wall blocks, adjacent wall cells merged into rectangles.
    pub fn walls(&self) -> &[Rect] {
        &self.walls
    }

    /// The pit openings (one per trap cell).
    pub fn pits(&self) -> &[Rect] {
        &self.pits
    }

    /// `(row, col)` of every free, non-trap cell, row-major from the top.
    pub fn free_cells(&self) -> &[(usize, usize)] {
        &self.free_cells
    }

    /// `(row, col)` of every trap cell.
    pub fn trap_cells(&self) -> &[(usize, usize)] {
        &self.trap_cells
    }

    /// The square of cell `(row, col)` in world coordinates.
    pub fn cell_rect(&self, row: usize, col: usize) -> Rect {
        let s = self.cell_size;
        let x0 = (col as f32 - 1.0) * s;
        let y0 = (self.map.rows() as f32 - 2.0 - row as f32) * s;
        Rect::new(x0, y0, x0 + s, y0 + s)
    }

    /// Centre of cell `(row, col)`.
    pub fn cell_center(&self, row: usize, col: usize) -> [f32; 2] {
        self.cell_rect(row, col).center()
    }

    /// The whole map, wall ring included.
    pub fn bounds(&self) -> Rect {
        let s = self.cell_size;
        Rect::new(-s, -s, (self.map.cols() as f32 - 1.0) * s, (self.map.rows() as f32 - 1.0) * s)
    }

    /// The interior inside the wall ring (origin at its bottom-left corner).
    pub fn interior(&self) -> Rect {
        self.bounds().inflate(-self.cell_size)
    }

    /// `(row, col)` of the cell containing `(x, y)`, if it lies on the map.
    pub fn cell_of(&self, x: f32, y: f32) -> Option<(usize, usize)> {
        let s = self.cell_size;
        let col = (x / s).floor() + 1.0;
        let row = self.map.rows() as f32 - 2.0 - (y / s).floor();
        let in_range =
            col >= 0.0 && row >= 0.0 && col < self.map.cols() as f32 && row < self.map.rows() as f32;
        // Both are whole numbers inside the map here, so the casts are exact.
        in_range.then_some((row as usize, col as usize))
    }

    /// The cell kind at `(x, y)` (`None` off the map).
    pub fn cell_at(&self, x: f32, y: f32) -> Option<Cell> {
        self.cell_of(x, y).map(|(r, c)| self.map.get(r, c))
    }

    /// True if `(x, y)` lies over a pit opening.
    pub fn over_pit(&self, x: f32, y: f32) -> bool {
        self.pits.iter().any(|p| p.contains(x, y))
    }

    /// The maze seen from above: bounds, interior and cell size; every non-wall cell a floor
    /// tile, trap cells as trap floor with their pits, the merged wall blocks. The agent's
    /// radius, speed and body are the task's to add.
    pub fn top_down(&self) -> TopDownLayout {
        let (rows, cols) = (self.map.rows(), self.map.cols());
        let floor = (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (r, c)))
            .filter(|&(r, c)| self.map.get(r, c) != Cell::Wall)
            .map(|(r, c)| self.cell_rect(r, c))
            .collect();
        TopDownLayout::new(self.bounds(), self.cell_size)
            .with_interior(self.interior())
            .with_floor(floor)
            .with_trap_floor(self.trap_cells.iter().map(|&(r, c)| self.cell_rect(r, c)).collect())
            .with_pits(self.pits.clone())
            .with_walls(self.walls.clone())
    }

    /// The floor slab's thickness below z = 0 (pits are cut into it).
    pub fn floor_thickness(&self) -> f32 {
        self.pit_depth + 0.5
    }
}

/// Rectangles covering the cells where `pick` holds: runs along each row, then identical runs of
/// adjacent rows merged.
fn merge_runs(layout: &MazeLayout, pick: impl Fn(Cell) -> bool) -> Vec<Rect> {
    let map = layout.map();
    let mut out: Vec<Rect> = Vec::new();
    // Open rectangles of the previous row, by (first col, last col).
    let mut open: Vec<(usize, usize, usize)> = Vec::new(); // (c0, c1, index in out)
    for r in (0..map.rows()).rev() {
        let mut runs = Vec::new();
        let mut c = 0;
        while c < map.cols() {
            if pick(map.get(r, c)) {
                let c0 = c;
                while c + 1 < map.cols() && pick(map.get(r, c + 1)) {
                    c += 1;
                }
                runs.push((c0, c));
            }
            c += 1;
        }
        let mut next_open = Vec::new();
        for (c0, c1) in runs {
            let top = layout.cell_rect(r, c1).y1;
            if let Some(&(_, _, i)) = open.iter().find(|(a, b, _)| *a == c0 && *b == c1) {
                out[i].y1 = top;
                next_open.push((c0, c1, i));
            } else {
                let lo = layout.cell_rect(r, c0);
                out.push(Rect::new(lo.x0, lo.y0, layout.cell_rect(r, c1).x1, top));
                next_open.push((c0, c1, out.len() - 1));
            }
        }
        open = next_open;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn imaze_trap() -> MazeLayout {
        let map = MazeMap::parse(&["1111111", "1t00001", "1110111", "10000t1", "1111111"]).expect("map");
        MazeLayout::new(map, 1.0, 0.4, 0.6, 0.3)
    }

    #[test]
    fn origin_is_the_bottom_left_interior_corner() {
        let l = imaze_trap();
        assert_eq!(l.interior(), Rect::new(0.0, 0.0, 5.0, 3.0));
        assert_eq!(l.cell_of(0.8, 0.8), Some((3, 1)));
        assert_eq!(l.cell_of(2.8, 1.8), Some((2, 3)));
        assert_eq!(l.cell_of(4.8, 2.8), Some((1, 5)));
        assert_eq!(l.cell_at(2.8, 1.8), Some(Cell::Free));
        assert_eq!(l.cell_at(1.5, 1.5), Some(Cell::Wall));
        assert_eq!(l.cell_at(-5.0, 0.5), None);
        assert_eq!(l.cell_center(3, 1), [0.5, 0.5]);
    }

    #[test]
    fn pits_are_centred_in_trap_cells_and_walls_are_merged() {
        let l = imaze_trap();
        assert_eq!(l.trap_cells(), &[(1, 1), (3, 5)]);
        let p = l.pits()[1];
        assert_abs_diff_eq!(p.x0, 4.2, epsilon = 1e-6);
        assert_abs_diff_eq!(p.x1, 4.8, epsilon = 1e-6);
        assert_abs_diff_eq!(p.y0, 0.2, epsilon = 1e-6);
        assert!(l.over_pit(4.5, 0.5) && l.over_pit(0.5, 2.5) && !l.over_pit(4.9, 0.5));
        // 35 cells, 11 of them free or trap: 24 wall cells in at most 8 rectangles, none overlapping.
        let area: f32 = l.walls().iter().map(|w| w.width() * w.height()).sum();
        assert_abs_diff_eq!(area, 24.0, epsilon = 1e-4);
        assert!(l.walls().len() <= 8, "{:?}", l.walls());
    }

    #[test]
    fn seen_from_above_the_floor_is_every_free_or_trap_cell() {
        let l = imaze_trap();
        let t = l.top_down();
        assert_eq!((t.floor.len(), t.trap_floor.len(), t.pits.len()), (11, 2, 2));
        assert_eq!((t.bounds, t.interior, t.cell_size), (l.bounds(), l.interior(), 1.0));
        for (x, y) in [(0.8, 0.8), (2.8, 1.8), (1.5, 1.5), (4.5, 0.5), (-0.5, 0.5), (2.2, 2.9)] {
            let on_floor = matches!(l.cell_at(x, y), Some(Cell::Free | Cell::Trap));
            assert_eq!(t.is_floor(x, y), on_floor, "({x}, {y})");
        }
        assert!(t.validate().is_ok());
    }
}
