//! Count-based exploration on a hashed grid: bonus `1 / sqrt(1 + n(cell))`.

use serde::{Deserialize, Serialize};

use crate::{Checkpoint, Explorer, ModelError, Stats, from_bytes, to_bytes};

/// Configuration of the [`CountExplorer`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CountExplorerConfig {
    /// Grid cell edge, per input dimension or one for all (default: [0.25]).
    pub cell_size: Vec<f32>,
    /// log2 of the hash table size (default: 16).
    pub table_bits: u32,
    /// Use only the first `dims` input components, e.g. the position (default: all).
    pub dims: Option<usize>,
}

impl Default for CountExplorerConfig {
    fn default() -> Self {
        Self { cell_size: vec![0.25], table_bits: 16, dims: None }
    }
}

impl CountExplorerConfig {
    /// Builds the explorer for inputs of length `input_dim`. Errors name the field.
    pub fn init(&self, input_dim: usize) -> Result<CountExplorer, crate::Error> {
        let bad = |field: &str, value: String, allowed: &str| {
            Err(crate::Error::Config { field: field.into(), value, allowed: allowed.into() })
        };
        if self.cell_size.is_empty() || self.cell_size.iter().any(|c| !(c.is_finite() && *c > 0.0)) {
            return bad(
                "explorer.cell_size",
                format!("{:?}", self.cell_size),
                "positive numbers, one or one per dimension",
            );
        }
        if self.cell_size.len() != 1 && self.cell_size.len() != input_dim {
            return bad(
                "explorer.cell_size",
                format!("{} values", self.cell_size.len()),
                "1 or input_dim values",
            );
        }
        if !(4..=26).contains(&self.table_bits) {
            return bad("explorer.table_bits", self.table_bits.to_string(), "4..=26");
        }
        let dims = self.dims.unwrap_or(input_dim);
        if dims == 0 || dims > input_dim {
            return bad("explorer.dims", dims.to_string(), "1..=input_dim");
        }
        Ok(CountExplorer {
            input_dim,
            dims,
            inv_cell: (0..dims).map(|i| 1.0 / self.cell_size[i.min(self.cell_size.len() - 1)]).collect(),
            counts: vec![0; 1 << self.table_bits],
            mask: (1u64 << self.table_bits) - 1,
        })
    }
}

/// Visit counts of grid cells in a hashed table.
#[derive(Debug, Clone)]
pub struct CountExplorer {
    input_dim: usize,
    dims: usize,
    inv_cell: Vec<f32>,
    counts: Vec<u32>,
    mask: u64,
}

impl CountExplorer {
    fn cell(&self, x: &[f32]) -> usize {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for (v, inv) in x[..self.dims].iter().zip(&self.inv_cell) {
            let c = (v * inv).floor() as i64;
            h ^= c as u64;
            h = h.wrapping_mul(0x0100_0000_01b3).rotate_left(17);
        }
        (h & self.mask) as usize
    }
}

impl Checkpoint for CountExplorer {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        to_bytes(&self.counts)
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        let counts: Vec<u32> = from_bytes(bytes)?;
        if counts.len() != self.counts.len() {
            return Err(ModelError::Checkpoint(format!(
                "table of {} cells, expected {}",
                counts.len(),
                self.counts.len()
            )));
        }
        self.counts = counts;
        Ok(())
    }
}

impl Explorer for CountExplorer {
    fn input_dim(&self) -> usize {
        self.input_dim
    }
    fn bonus(&mut self, states: &[f32], out: &mut [f32]) {
        for (row, o) in states.chunks_exact(self.input_dim).zip(out.iter_mut()) {
            *o = 1.0 / (1.0 + self.counts[self.cell(row)] as f32).sqrt();
        }
    }
    fn update(&mut self, states: &[f32]) -> Result<Stats, ModelError> {
        for row in states.chunks_exact(self.input_dim) {
            let c = self.cell(row);
            self.counts[c] = self.counts[c].saturating_add(1);
        }
        Ok(Stats::new())
    }
}
