//! Gaussian radial basis functions centred on a regular grid over a box.

use rsa_core::FeatureMap;

/// RBF features on a grid: centre `c` per cell of a `centres[0] x centres[1] x ...` grid over
/// `[low, high]` (cell centres), `f_c(x) = exp(-sum_d (x_d - c_d)^2 / (2 sigma_d^2))` with
/// `sigma_d = width * spacing_d`. Optionally normalised to sum to one (a soft partition of unity,
/// which extrapolates to the nearest centre instead of to zero).
#[derive(Debug, Clone, PartialEq)]
pub struct RbfGrid {
    low: Vec<f32>,
    spacing: Vec<f32>,
    centres: Vec<usize>,
    /// `1 / (2 sigma_d^2)` per dimension.
    inv_two_var: Vec<f32>,
    normalize: bool,
    out_dim: usize,
}

/// Largest input dimension an RBF grid supports (per-dimension tables live on the stack).
pub const RBF_MAX_DIM: usize = 8;
/// Largest number of centres along one dimension.
pub const RBF_MAX_CENTRES: usize = 64;

/// `-ln` of the smallest normal f32 (`f32::MIN_POSITIVE = exp(-87.34)`), rounded down.
const UNDERFLOW_EXPONENT: f32 = 87.0;

/// `v`, or zero where `v` would be a subnormal f32.
fn flush_subnormal(v: f32) -> f32 {
    if v.abs() < f32::MIN_POSITIVE { 0.0 } else { v }
}

impl RbfGrid {
    /// A grid with `centres[d]` centres along dimension `d` of `[low, high]`; `width` is sigma in
    /// units of the centre spacing. Arguments are assumed validated by [`crate::linear::FeatureMapConfig`].
    #[track_caller]
    pub fn new(low: &[f32], high: &[f32], centres: &[usize], width: f32, normalize: bool) -> Self {
        assert!(low.len() == high.len() && low.len() == centres.len(), "RbfGrid: low/high/centres lengths");
        assert!(low.len() <= RBF_MAX_DIM && centres.iter().all(|&c| (1..=RBF_MAX_CENTRES).contains(&c)));
        let spacing: Vec<f32> = (0..low.len()).map(|d| (high[d] - low[d]) / centres[d] as f32).collect();
        let inv_two_var = spacing.iter().map(|s| 1.0 / (2.0 * (width * s) * (width * s))).collect();
        Self {
            low: low.to_vec(),
            spacing,
            centres: centres.to_vec(),
            inv_two_var,
            normalize,
            out_dim: centres.iter().product(),
        }
    }

    /// Maps one row: per-dimension Gaussian factors, then their tensor product.
    fn map_row(&self, x: &[f32], out: &mut [f32]) {
        let dims = self.low.len();
        // A factor below `exp(-UNDERFLOW_EXPONENT / dims)` is flushed to zero, so that every
        // product of `dims` factors is zero or a normal f32: subnormal features make every later
        // multiply on them (the IRLS Hessian, the scores) take a microcode assist, ~40x slower.
        let cut = UNDERFLOW_EXPONENT / dims as f32;
        let mut factors = [[0f32; RBF_MAX_CENTRES]; RBF_MAX_DIM];
        for d in 0..dims {
            for (k, f) in factors[d][..self.centres[d]].iter_mut().enumerate() {
                let c = self.low[d] + (k as f32 + 0.5) * self.spacing[d];
                let z = x[d] - c;
                let e = z * z * self.inv_two_var[d];
                *f = if e < cut { (-e).exp() } else { 0.0 };
            }
        }
        // Last dimension varies fastest.
        let mut sum = 0.0;
        for (j, o) in out.iter_mut().enumerate() {
            let mut rest = j;
            let mut v = 1.0;
            for d in (0..dims).rev() {
                v *= factors[d][rest % self.centres[d]];
                rest /= self.centres[d];
            }
            *o = v;
            sum += v;
        }
        if self.normalize {
            if sum > 1e-30 {
                let inv = 1.0 / sum;
                out.iter_mut().for_each(|o| *o = flush_subnormal(*o * inv));
            } else {
                // Far outside the box every factor underflows: fall back to the nearest centre.
                out.iter_mut().for_each(|o| *o = 0.0);
                let mut j = 0;
                for (d, &xd) in x.iter().enumerate().take(dims) {
                    let k = ((xd - self.low[d]) / self.spacing[d]).floor();
                    let k =
                        if k.is_finite() { k.clamp(0.0, (self.centres[d] - 1) as f32) as usize } else { 0 };
                    j = j * self.centres[d] + k;
                }
                out[j] = 1.0;
            }
        }
    }
}

impl FeatureMap for RbfGrid {
    fn input_dim(&self) -> usize {
        self.low.len()
    }
    fn output_dim(&self) -> usize {
        self.out_dim
    }
    #[track_caller]
    fn map(&self, inputs: &[f32], out: &mut [f32]) {
        let (i, o) = (self.input_dim(), self.out_dim);
        assert_eq!(inputs.len() % i, 0, "RbfGrid::map: inputs must be n x {i}");
        assert_eq!(out.len(), inputs.len() / i * o, "RbfGrid::map: out must be n x {o}");
        for (x, y) in inputs.chunks_exact(i).zip(out.chunks_exact_mut(o)) {
            self.map_row(x, y);
        }
    }
}
