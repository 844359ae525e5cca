//! A feature map made of blocks, each a map of some input coordinates, optionally multiplied
//! (tensor product) by a map of others: e.g. `psi(s, a)` features that resolve position finely and
//! let velocity and action act per region.

use rsa_core::FeatureMap;

use super::Selected;

/// Factor features kept on the stack (larger factors use one heap buffer per `map` call).
const FACTOR_STACK: usize = 64;

/// One block: `f(x[I])`, or `f(x[I]) (x) h(x[J])` with a factor.
#[derive(Clone, Debug)]
pub struct Block {
    /// `f` on its selected coordinates.
    pub map: Selected,
    /// `h` on its selected coordinates, if the block is a product.
    pub times: Option<Selected>,
}

impl Block {
    fn output_dim(&self) -> usize {
        self.map.output_dim() * self.times.as_ref().map_or(1, |t| t.output_dim())
    }
}

/// The concatenation of [`Block`]s over one input.
#[derive(Clone, Debug)]
pub struct Blocks {
    input_dim: usize,
    blocks: Vec<Block>,
    out_dim: usize,
}

impl Blocks {
    /// Blocks over inputs of length `input_dim` (every selected map must take that length).
    #[track_caller]
    pub fn new(input_dim: usize, blocks: Vec<Block>) -> Self {
        assert!(!blocks.is_empty(), "Blocks: at least one block");
        for b in &blocks {
            assert_eq!(b.map.input_dim(), input_dim, "Blocks: block input length");
            if let Some(t) = &b.times {
                assert_eq!(t.input_dim(), input_dim, "Blocks: factor input length");
            }
        }
        let out_dim = blocks.iter().map(Block::output_dim).sum();
        Self { input_dim, blocks, out_dim }
    }
}

impl FeatureMap for Blocks {
    fn input_dim(&self) -> usize {
        self.input_dim
    }
    fn output_dim(&self) -> usize {
        self.out_dim
    }
    #[track_caller]
    fn map(&self, inputs: &[f32], out: &mut [f32]) {
        let (i, o) = (self.input_dim, self.out_dim);
        assert_eq!(inputs.len() % i, 0, "Blocks::map: inputs must be n x {i}");
        assert_eq!(out.len(), inputs.len() / i * o, "Blocks::map: out must be n x {o}");
        // The factor's features on the stack when they fit (the hot path: psi at every env step).
        let mut stack = [0f32; FACTOR_STACK];
        let mut heap = Vec::new();
        for (x, y) in inputs.chunks_exact(i).zip(out.chunks_exact_mut(o)) {
            let mut at = 0;
            for b in &self.blocks {
                let k = b.map.output_dim();
                b.map.map(x, &mut y[at..at + k]);
                if let Some(t) = &b.times {
                    let m = t.output_dim();
                    let h = if m <= FACTOR_STACK {
                        &mut stack[..m]
                    } else {
                        heap.resize(m, 0.0);
                        &mut heap[..]
                    };
                    t.map(x, h);
                    // Expand f (in y[at..at + k]) into f (x) h in place, last row first: row r
                    // writes y[at + r m ..], at or after f's own slot r, which is read first.
                    for r in (0..k).rev() {
                        let fv = y[at + r];
                        for (c, hv) in h.iter().enumerate().rev() {
                            y[at + r * m + c] = fv * hv;
                        }
                    }
                }
                at += b.output_dim();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::{Identity, RbfGrid};

    #[test]
    fn a_product_block_is_the_tensor_product_of_its_maps() {
        let grid = RbfGrid::new(&[0.0, 0.0], &[1.0, 1.0], &[3, 2], 0.6, true);
        let id = Identity::new(2, true);
        let blocks = Blocks::new(
            4,
            vec![
                Block { map: Selected::new(4, vec![0, 1], Box::new(grid.clone())), times: None },
                Block {
                    map: Selected::new(4, vec![0, 1], Box::new(grid.clone())),
                    times: Some(Selected::new(4, vec![2, 3], Box::new(id.clone()))),
                },
            ],
        );
        assert_eq!(blocks.output_dim(), 6 + 6 * 3);
        let x = [0.3f32, 0.8, -0.5, 2.0, 0.9, 0.1, 1.5, -1.0];
        let mut out = vec![0.0; 2 * 24];
        blocks.map(&x, &mut out);
        for (row, y) in x.chunks_exact(4).zip(out.chunks_exact(24)) {
            let (mut f, mut h) = (vec![0.0; 6], vec![0.0; 3]);
            grid.map(&row[..2], &mut f);
            id.map(&row[2..], &mut h);
            assert_eq!(&y[..6], &f[..]);
            for r in 0..6 {
                for c in 0..3 {
                    assert_eq!(y[6 + r * 3 + c], f[r] * h[c], "row {r}, col {c}");
                }
            }
        }
    }
}
