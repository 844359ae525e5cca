//! Features of a (state, goal) pair for the estimator `I(s, g)`: features of `m(s)`, of `g`,
//! their tensor product and optionally of `m(s) - g`.

use std::sync::Arc;

use rsa_core::FeatureMap;

/// Largest goal dimension the pair map handles (per-row goal vectors live on the stack).
pub const PAIR_MAX_GOAL_DIM: usize = 64;

/// Pair features of `[s, g]` rows. With `f` the base map on goal space and `m(s) = s[state_indices]`,
/// a row is laid out as
/// `[1 (bias) | f(m(s)) | f(g) (marginals) | f(m(s)) (x) f(g) (product) | h(m(s) - g) (difference)]`,
/// each block present when enabled. With an RBF grid as `f`, the product block is a soft indicator
/// of the (cell of `s`, cell of `g`) pair, which lets a linear model express "g is reachable from s"
/// for any maze topology, where a function of `m(s) - g` alone cannot (walls break translation
/// invariance).
#[derive(Clone)]
pub struct PairFeatures {
    state_dim: usize,
    goal_dim: usize,
    state_indices: Vec<usize>,
    /// Shared by clones, as `difference` (fixed maps have no state).
    base: Arc<dyn FeatureMap>,
    difference: Option<Arc<dyn FeatureMap>>,
    bias: bool,
    marginals: bool,
    product: bool,
}

impl std::fmt::Debug for PairFeatures {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PairFeatures")
            .field("state_dim", &self.state_dim)
            .field("goal_dim", &self.goal_dim)
            .field("state_indices", &self.state_indices)
            .field("output_dim", &self.output_dim())
            .finish()
    }
}

/// Which blocks a [`PairFeatures`] map emits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PairBlocks {
    /// Constant 1.
    pub bias: bool,
    /// `f(m(s))` and `f(g)`.
    pub marginals: bool,
    /// `f(m(s)) (x) f(g)`.
    pub product: bool,
}

impl PairFeatures {
    /// Builds the map; `base` and `difference` take `goal_dim` inputs.
    #[track_caller]
    pub fn new(
        state_dim: usize,
        state_indices: Vec<usize>,
        base: Box<dyn FeatureMap>,
        difference: Option<Box<dyn FeatureMap>>,
        blocks: PairBlocks,
    ) -> Self {
        let goal_dim = state_indices.len();
        assert!(goal_dim <= PAIR_MAX_GOAL_DIM && state_indices.iter().all(|&i| i < state_dim));
        assert_eq!(base.input_dim(), goal_dim, "PairFeatures: base map must take goal_dim inputs");
        if let Some(d) = &difference {
            assert_eq!(d.input_dim(), goal_dim, "PairFeatures: difference map must take goal_dim inputs");
        }
        let PairBlocks { bias, marginals, product } = blocks;
        let (base, difference) = (base.into(), difference.map(Arc::from));
        Self { state_dim, goal_dim, state_indices, base, difference, bias, marginals, product }
    }

    /// The indices of `m(s)` in the state: `m(s) = s[state_indices]`.
    pub fn state_indices(&self) -> &[usize] {
        &self.state_indices
    }
    /// State length.
    pub fn state_dim(&self) -> usize {
        self.state_dim
    }
    /// Goal length.
    pub fn goal_dim(&self) -> usize {
        self.goal_dim
    }

    fn k(&self) -> usize {
        self.base.output_dim()
    }

    /// Offsets of the blocks: `(f_s, f_g, product, difference)`; `None` for absent blocks.
    fn offsets(&self) -> (Option<usize>, Option<usize>, Option<usize>, Option<usize>) {
        let k = self.k();
        let mut at = usize::from(self.bias);
        let (fs, fg) = if self.marginals {
            at += 2 * k;
            (Some(at - 2 * k), Some(at - k))
        } else {
            (None, None)
        };
        let prod = self.product.then(|| {
            at += k * k;
            at - k * k
        });
        let diff = self.difference.as_ref().map(|_| at);
        (fs, fg, prod, diff)
    }

    fn m_of(&self, s: &[f32], out: &mut [f32]) {
        for (o, &i) in out.iter_mut().zip(&self.state_indices) {
            *o = s[i];
        }
    }

    /// Maps one pair; `fs`, `fg` are scratch rows of length `k`.
    fn map_one(&self, s: &[f32], g: &[f32], fs: &mut [f32], fg: &mut [f32], out: &mut [f32]) {
        let gd = self.goal_dim;
        let mut m = [0f32; PAIR_MAX_GOAL_DIM];
        self.m_of(s, &mut m[..gd]);
        let (o_fs, o_fg, o_prod, o_diff) = self.offsets();
        if self.bias {
            out[0] = 1.0;
        }
        self.base.map(&m[..gd], fs);
        self.base.map(g, fg);
        let k = fs.len();
        if let (Some(a), Some(b)) = (o_fs, o_fg) {
            out[a..a + k].copy_from_slice(fs);
            out[b..b + k].copy_from_slice(fg);
        }
        if let Some(p) = o_prod {
            for (a, &x) in fs.iter().enumerate() {
                for (b, &y) in fg.iter().enumerate() {
                    out[p + a * k + b] = x * y;
                }
            }
        }
        if let (Some(d), Some(h)) = (o_diff, &self.difference) {
            for (mi, gi) in m[..gd].iter_mut().zip(g) {
                *mi -= gi;
            }
            let dd = h.output_dim();
            h.map(&m[..gd], &mut out[d..d + dd]);
        }
    }

    /// Maps `n` pairs given as separate state and goal arrays.
    ///
    /// # Shapes
    /// `states`: `n x state_dim`, `goals`: `n x goal_dim`, `out`: `n x output_dim`.
    #[track_caller]
    pub fn map_pairs(&self, states: &[f32], goals: &[f32], out: &mut [f32]) {
        let (sd, gd, o) = (self.state_dim, self.goal_dim, self.output_dim());
        let n = states.len() / sd;
        assert_eq!(states.len(), n * sd, "map_pairs: states must be n x {sd}");
        assert_eq!(goals.len(), n * gd, "map_pairs: goals must be n x {gd}");
        assert_eq!(out.len(), n * o, "map_pairs: out must be n x {o}");
        self.with_rows(|fs, fg| {
            for i in 0..n {
                let (s, g) = (&states[i * sd..(i + 1) * sd], &goals[i * gd..(i + 1) * gd]);
                self.map_one(s, g, fs, fg, &mut out[i * o..(i + 1) * o]);
            }
        });
    }

    /// Runs `f` with two base-feature scratch rows (on the stack when small).
    fn with_rows<R>(&self, f: impl FnOnce(&mut [f32], &mut [f32]) -> R) -> R {
        let k = self.k();
        if k <= 512 {
            let (mut a, mut b) = ([0f32; 512], [0f32; 512]);
            f(&mut a[..k], &mut b[..k])
        } else {
            let (mut a, mut b) = (vec![0f32; k], vec![0f32; k]);
            f(&mut a, &mut b)
        }
    }

    /// Linear scores `beta . features(s_i, g_j)` of every state against every goal, sharing the
    /// base features across rows: `out[j * n_s + i]`. Cost `O((n_s + n_g) k^2 + n_s n_g k)` instead
    /// of `O(n_s n_g k^2)`; a difference block adds its per-pair cost.
    ///
    /// `scratch` grows as needed and may be reused across calls.
    ///
    /// # Shapes
    /// `states`: `n_s x state_dim`, `goals`: `n_g x goal_dim`, `beta`: `output_dim`, `out`: `n_g x n_s`.
    #[track_caller]
    pub fn cross_scores(
        &self,
        states: &[f32],
        goals: &[f32],
        beta: &[f64],
        scratch: &mut Vec<f32>,
        out: &mut [f64],
    ) {
        let (sd, gd, k) = (self.state_dim, self.goal_dim, self.k());
        let (n_s, n_g) = (states.len() / sd, goals.len() / gd);
        assert_eq!(states.len(), n_s * sd, "cross_scores: states must be n_s x {sd}");
        assert_eq!(goals.len(), n_g * gd, "cross_scores: goals must be n_g x {gd}");
        assert_eq!(beta.len(), self.output_dim(), "cross_scores: beta length");
        assert_eq!(out.len(), n_s * n_g, "cross_scores: out must be n_g x n_s");
        let (o_fs, o_fg, o_prod, o_diff) = self.offsets();
        let need = 2 * n_s * k + n_g * k + n_s.max(n_g) * gd;
        if scratch.len() < need {
            scratch.resize(need, 0.0);
        }
        let buf = &mut scratch[..need];
        let (f_s, rest) = buf.split_at_mut(n_s * k);
        let (a_s, rest) = rest.split_at_mut(n_s * k);
        let (f_g, m_buf) = rest.split_at_mut(n_g * k);
        for i in 0..n_s {
            self.m_of(&states[i * sd..(i + 1) * sd], &mut m_buf[i * gd..(i + 1) * gd]);
        }
        self.base.map(&m_buf[..n_s * gd], f_s);
        self.base.map(goals, f_g);
        // a_s = F_S W (W is k x k row-major in beta) plus the per-state constant.
        let c0 = if self.bias { beta[0] } else { 0.0 };
        for i in 0..n_s {
            let fs = &f_s[i * k..(i + 1) * k];
            let a = &mut a_s[i * k..(i + 1) * k];
            a.iter_mut().for_each(|x| *x = 0.0);
            if let Some(p) = o_prod {
                for (aa, &x) in fs.iter().enumerate() {
                    if x == 0.0 {
                        continue;
                    }
                    let w = &beta[p + aa * k..p + (aa + 1) * k];
                    for (ab, &wv) in a.iter_mut().zip(w) {
                        *ab += x * wv as f32;
                    }
                }
            }
            // Row 0 of `out` holds the per-state constants until it is written last.
            out[i] = o_fs.map_or(0.0, |a| dot64(fs, &beta[a..a + k]));
        }
        for j in (0..n_g).rev() {
            let fg = &f_g[j * k..(j + 1) * k];
            let g_const = c0 + o_fg.map_or(0.0, |b| dot64(fg, &beta[b..b + k]));
            for i in 0..n_s {
                let inter = if o_prod.is_some() { dot32(&a_s[i * k..(i + 1) * k], fg) } else { 0.0 };
                out[j * n_s + i] = g_const + out[i] + inter;
            }
        }
        if let (Some(d), Some(h)) = (o_diff, &self.difference) {
            let dd = h.output_dim();
            let mut stack = [0f32; 512];
            let mut heap = Vec::new();
            let hv: &mut [f32] = if dd <= stack.len() {
                &mut stack[..dd]
            } else {
                heap.resize(dd, 0.0);
                &mut heap
            };
            let mut diff = [0f32; PAIR_MAX_GOAL_DIM];
            for j in 0..n_g {
                let g = &goals[j * gd..(j + 1) * gd];
                for i in 0..n_s {
                    let m = &m_buf[i * gd..(i + 1) * gd];
                    for t in 0..gd {
                        diff[t] = m[t] - g[t];
                    }
                    h.map(&diff[..gd], hv);
                    out[j * n_s + i] += dot64(hv, &beta[d..d + dd]);
                }
            }
        }
    }
}

fn dot64(x: &[f32], w: &[f64]) -> f64 {
    x.iter().zip(w).map(|(&a, &b)| f64::from(a) * b).sum()
}

fn dot32(x: &[f32], y: &[f32]) -> f64 {
    f64::from(x.iter().zip(y).map(|(a, b)| a * b).sum::<f32>())
}

impl FeatureMap for PairFeatures {
    fn input_dim(&self) -> usize {
        self.state_dim + self.goal_dim
    }
    fn output_dim(&self) -> usize {
        let k = self.k();
        usize::from(self.bias)
            + if self.marginals { 2 * k } else { 0 }
            + if self.product { k * k } else { 0 }
            + self.difference.as_ref().map_or(0, |d| d.output_dim())
    }
    #[track_caller]
    fn map(&self, inputs: &[f32], out: &mut [f32]) {
        let (i, o, sd) = (self.input_dim(), self.output_dim(), self.state_dim);
        assert_eq!(inputs.len() % i, 0, "PairFeatures::map: inputs must be n x {i}");
        assert_eq!(out.len(), inputs.len() / i * o, "PairFeatures::map: out must be n x {o}");
        self.with_rows(|fs, fg| {
            for (x, y) in inputs.chunks_exact(i).zip(out.chunks_exact_mut(o)) {
                self.map_one(&x[..sd], &x[sd..], fs, fg, y);
            }
        });
    }
}
