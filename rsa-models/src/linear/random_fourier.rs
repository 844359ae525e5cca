//! Seeded random Fourier features approximating a Gaussian kernel.

use rsa_core::FeatureMap;

/// `f_k(x) = scale * cos(w_k . x + b_k)` with `w_k ~ N(0, I / lengthscale^2)`, `b_k ~ U[0, 2 pi)`
/// and `scale = sqrt(2 / n_features)`, so `f(x) . f(y)` approximates `exp(-|x - y|^2 / (2 l^2))`.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomFourier {
    input_dim: usize,
    /// `input_dim x n_features`, row-major: the frequencies of one input coordinate are contiguous,
    /// so `map` accumulates all `n_features` projections at once (vectorised, no reduction).
    w_t: Vec<f32>,
    b: Vec<f32>,
    scale: f32,
}

impl RandomFourier {
    /// Draws the frequencies from `rng` (the caller owns the stream, so the map is reproducible).
    pub fn new(input_dim: usize, n_features: usize, lengthscale: f32, rng: &mut rsa_core::Rng) -> Self {
        // Drawn frequency by frequency (w_k for k = 0, 1, ...), stored transposed.
        let mut w_t = vec![0.0; n_features * input_dim];
        for k in 0..n_features {
            for j in 0..input_dim {
                w_t[j * n_features + k] = rsa_core::normal(rng) / lengthscale;
            }
        }
        let b = (0..n_features).map(|_| rsa_core::uniform(rng, 0.0, std::f32::consts::TAU)).collect();
        Self { input_dim, w_t, b, scale: (2.0 / n_features as f32).sqrt() }
    }

    /// The same frequencies with another output scale (e.g. 1.0 for a random target function).
    #[must_use]
    pub fn with_scale(mut self, scale: f32) -> Self {
        self.scale = scale;
        self
    }
}

impl FeatureMap for RandomFourier {
    fn input_dim(&self) -> usize {
        self.input_dim
    }
    fn output_dim(&self) -> usize {
        self.b.len()
    }
    #[track_caller]
    fn map(&self, inputs: &[f32], out: &mut [f32]) {
        let (i, o) = (self.input_dim, self.b.len());
        assert_eq!(inputs.len() % i, 0, "RandomFourier::map: inputs must be n x {i}");
        assert_eq!(out.len(), inputs.len() / i * o, "RandomFourier::map: out must be n x {o}");
        for (x, y) in inputs.chunks_exact(i).zip(out.chunks_exact_mut(o)) {
            y.copy_from_slice(&self.b);
            for (&xj, wj) in x.iter().zip(self.w_t.chunks_exact(o)) {
                y.iter_mut().zip(wj).for_each(|(yk, &w)| *yk += w * xj);
            }
            y.iter_mut().for_each(|yk| *yk = self.scale * yk.cos());
        }
    }
}
