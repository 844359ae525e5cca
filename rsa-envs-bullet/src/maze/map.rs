//! [`MazeMap`]: the GR-style text map (`1` wall, `0` free, `t` trap), parsed and checked.

use super::Cell;
use crate::Error;

/// A rectangular grid of cells, row 0 at the top as written, surrounded by a ring of walls.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MazeMap {
    rows: usize,
    cols: usize,
    cells: Vec<Cell>,
}

impl MazeMap {
    /// Parses rows such as `"1000001"` (spaces and commas between cells are ignored, so
    /// `"1, 0, 0, 1"` works too). Rejects unknown symbols, ragged rows, a broken outer wall ring and
    /// maps without a free cell, naming the row and column (both from 0, row 0 = first row written).
    pub fn parse<S: AsRef<str>>(rows: &[S]) -> Result<Self, Error> {
        if rows.len() < 3 {
            return Err(Error::MapShape(format!(
                "needs at least 3 rows (a wall ring around at least one cell), got {}",
                rows.len()
            )));
        }
        let mut cells = Vec::new();
        let mut cols = 0;
        for (r, row) in rows.iter().enumerate() {
            let mut n = 0;
            for ch in row.as_ref().chars().filter(|c| !c.is_whitespace() && *c != ',') {
                let cell = Cell::from_char(ch).ok_or_else(|| Error::Map {
                    row: r,
                    column: n,
                    detail: format!("unknown symbol {ch:?}; use 1 (wall), 0 (free) or t (trap)"),
                })?;
                cells.push(cell);
                n += 1;
            }
            if r == 0 {
                cols = n;
                if cols < 3 {
                    return Err(Error::Map {
                        row: 0,
                        column: n,
                        detail: format!("needs at least 3 columns, got {n}"),
                    });
                }
            } else if n != cols {
                return Err(Error::Map {
                    row: r,
                    column: n.min(cols),
                    detail: format!("row has {n} cells but row 0 has {cols}; all rows must be equally long"),
                });
            }
        }
        let map = Self { rows: rows.len(), cols, cells };
        for r in 0..map.rows {
            for c in 0..map.cols {
                let on_ring = r == 0 || c == 0 || r + 1 == map.rows || c + 1 == map.cols;
                if on_ring && map.get(r, c) != Cell::Wall {
                    return Err(Error::Map {
                        row: r,
                        column: c,
                        detail: format!(
                            "the outer ring must be walls (1), found {}",
                            map.get(r, c).to_char()
                        ),
                    });
                }
            }
        }
        if !map.cells.contains(&Cell::Free) {
            return Err(Error::MapShape("has no free (0) cell to start or aim at".into()));
        }
        Ok(map)
    }

    /// Number of rows, wall ring included.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns, wall ring included.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// The cell at `(row, col)`; panics out of range (a caller bug).
    #[track_caller]
    pub fn get(&self, row: usize, col: usize) -> Cell {
        assert!(
            row < self.rows && col < self.cols,
            "cell ({row}, {col}) outside {}x{}",
            self.rows,
            self.cols
        );
        self.cells[row * self.cols + col]
    }

    /// The map written back as rows of `1`, `0`, `t`.
    pub fn to_rows(&self) -> Vec<String> {
        (0..self.rows).map(|r| (0..self.cols).map(|c| self.get(r, c).to_char()).collect()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_gr_style_rows_with_separators() {
        let m = MazeMap::parse(&["1 1 1", "1,t,1", "1 0 1", "111"]).expect("valid");
        assert_eq!((m.rows(), m.cols()), (4, 3));
        assert_eq!(m.get(1, 1), Cell::Trap);
        assert_eq!(m.get(2, 1), Cell::Free);
        assert_eq!(m.to_rows(), vec!["111", "1t1", "101", "111"]);
    }

    #[test]
    fn malformed_maps_name_row_and_column() {
        let e = MazeMap::parse(&["11111", "10x01", "11111"]).unwrap_err();
        assert_eq!(
            e,
            Error::Map {
                row: 1,
                column: 2,
                detail: "unknown symbol 'x'; use 1 (wall), 0 (free) or t (trap)".into()
            }
        );
        assert!(e.to_string().starts_with("map row 1, column 2:"), "{e}");
        let e = MazeMap::parse(&["11111", "1001", "11111"]).unwrap_err();
        assert!(matches!(e, Error::Map { row: 1, column: 4, .. }), "{e}");
        let e = MazeMap::parse(&["11111", "10000", "11111"]).unwrap_err();
        assert!(matches!(e, Error::Map { row: 1, column: 4, .. }), "{e}");
        let e = MazeMap::parse(&["111", "1t1", "111"]).unwrap_err();
        assert!(matches!(e, Error::MapShape(_)), "{e}");
        assert!(matches!(MazeMap::parse(&["111", "101"]), Err(Error::MapShape(_))));
    }
}
