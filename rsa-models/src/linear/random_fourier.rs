//! Seeded random Fourier features approximating a Gaussian kernel.

use rsa_core::FeatureMap;

/// `f_k(x) = scale * cos(w_k . x + b_k)` with `w_k ~ N(0, I / lengthscale^2)`, `b_k ~ U[0, 2 pi)`
/// and `scale = sqrt(2 / n_features)`, so `f(x) . f(y)` approximates `exp(-|x - y|^2 / (2 l^2))`.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomFourier {
    input_dim: usize,
    /// `n_features x input_dim`, row-major.
    w: Vec<f32>,
    b: Vec<f32>,
    scale: f32,
}

impl RandomFourier {
    /// Draws the frequencies from `rng` (the caller owns the stream, so the map is reproducible).
    pub fn new(input_dim: usize, n_features: usize, lengthscale: f32, rng: &mut rsa_core::Rng) -> Self {
        let w = (0..n_features * input_dim).map(|_| rsa_core::normal(rng) / lengthscale).collect();
        let b = (0..n_features).map(|_| rsa_core::uniform(rng, 0.0, std::f32::consts::TAU)).collect();
        Self { input_dim, w, b, scale: (2.0 / n_features as f32).sqrt() }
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
            for (k, yk) in y.iter_mut().enumerate() {
                let wk = &self.w[k * i..(k + 1) * i];
                let z: f32 = wk.iter().zip(x).map(|(a, b)| a * b).sum::<f32>() + self.b[k];
                *yk = self.scale * z.cos();
            }
        }
    }
}
