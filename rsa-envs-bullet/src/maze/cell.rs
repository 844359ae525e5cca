//! One cell of a maze map.

use serde::{Deserialize, Serialize};

/// What a map cell holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Cell {
    /// `1`: a wall block of the configured height.
    Wall,
    /// `0` (GR's `r`, `g`, `c` are read as free too): floor.
    Free,
    /// `t`: a pit in the middle of the cell, with a lower floor the agent cannot climb out of.
    Trap,
}

impl Cell {
    /// Reads one map character; `None` if it is not a cell symbol.
    pub fn from_char(c: char) -> Option<Self> {
        match c {
            '1' => Some(Cell::Wall),
            '0' | 'r' | 'g' | 'c' | 'R' | 'G' | 'C' => Some(Cell::Free),
            't' | 'T' => Some(Cell::Trap),
            _ => None,
        }
    }

    /// The canonical map character.
    pub fn to_char(self) -> char {
        match self {
            Cell::Wall => '1',
            Cell::Free => '0',
            Cell::Trap => 't',
        }
    }
}
