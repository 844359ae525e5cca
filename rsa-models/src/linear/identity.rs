//! The identity map, optionally with a constant bias feature appended.

use rsa_core::FeatureMap;

/// `f(x) = x` (then `1` when `bias`).
#[derive(Debug, Clone, PartialEq)]
pub struct Identity {
    input_dim: usize,
    bias: bool,
}

impl Identity {
    /// Identity on `input_dim` inputs, with a trailing constant 1 when `bias`.
    pub fn new(input_dim: usize, bias: bool) -> Self {
        Self { input_dim, bias }
    }
}

impl FeatureMap for Identity {
    fn input_dim(&self) -> usize {
        self.input_dim
    }
    fn output_dim(&self) -> usize {
        self.input_dim + usize::from(self.bias)
    }
    #[track_caller]
    fn map(&self, inputs: &[f32], out: &mut [f32]) {
        let (i, o) = (self.input_dim, self.output_dim());
        assert!(i > 0, "Identity::map: input_dim must be positive");
        assert_eq!(inputs.len() % i, 0, "Identity::map: inputs must be n x {i}");
        assert_eq!(out.len(), inputs.len() / i * o, "Identity::map: out must be n x {o}");
        for (x, y) in inputs.chunks_exact(i).zip(out.chunks_exact_mut(o)) {
            y[..i].copy_from_slice(x);
            if self.bias {
                y[i] = 1.0;
            }
        }
    }
}
