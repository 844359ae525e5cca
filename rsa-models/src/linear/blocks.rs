//! A feature map made of blocks, each a map of some input coordinates, optionally multiplied
//! (tensor product) by a map of others: e.g. `psi(s, a)` features that resolve position finely and
//! let velocity and action act per region.

use rsa_core::FeatureMap;

use super::Selected;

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
        let (mut f, mut h) = (Vec::new(), Vec::new());
        for (x, y) in inputs.chunks_exact(i).zip(out.chunks_exact_mut(o)) {
            let mut at = 0;
            for b in &self.blocks {
                let k = b.map.output_dim();
                match &b.times {
                    None => b.map.map(x, &mut y[at..at + k]),
                    Some(t) => {
                        let m = t.output_dim();
                        f.resize(k, 0.0);
                        h.resize(m, 0.0);
                        b.map.map(x, &mut f);
                        t.map(x, &mut h);
                        for (r, fv) in f.iter().enumerate() {
                            for (c, hv) in h.iter().enumerate() {
                                y[at + r * m + c] = fv * hv;
                            }
                        }
                    }
                }
                at += b.output_dim();
            }
        }
    }
}
