//! Adam (Kingma & Ba) on host parameter vectors, with bias correction as in PyTorch.

use serde::{Deserialize, Serialize};

use super::simd::simd;
use rsa_core::ModelError;

/// Adam's moments for one parameter list: one fused pass per parameter updates `m`, `v` and the
/// parameter.
#[derive(Clone)]
pub(crate) struct Adam {
    lr: f32,
    beta1: f32,
    beta2: f32,
    eps: f32,
    t: u64,
    m: Vec<Vec<f32>>,
    v: Vec<Vec<f32>>,
}

/// Serialisable Adam state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct AdamState {
    t: u64,
    m: Vec<Vec<f32>>,
    v: Vec<Vec<f32>>,
}

/// The step size and offset of one Adam step (bias correction folded in).
#[derive(Debug, Clone, Copy)]
pub(crate) struct AdamStep {
    step: f32,
    eps_hat: f32,
}

impl Adam {
    /// Zero moments shaped like `params`, betas (0.9, 0.999), eps 1e-8.
    pub(crate) fn new(lr: f32, params: &[Vec<f32>]) -> Self {
        let zeros: Vec<Vec<f32>> = params.iter().map(|p| vec![0.0; p.len()]).collect();
        Self { lr, beta1: 0.9, beta2: 0.999, eps: 1e-8, t: 0, m: zeros.clone(), v: zeros }
    }

    /// Advances the step count; returns `(step, eps_hat)` of this step's update
    /// `p -= step * m / (sqrt(v) + eps_hat)` (PyTorch's bias correction folded in).
    fn tick(&mut self) -> (f32, f32) {
        self.t += 1;
        let t = self.t as i32;
        let bc1 = 1.0 - self.beta1.powi(t);
        let bc2 = 1.0 - self.beta2.powi(t);
        (self.lr * bc2.sqrt() / bc1, self.eps * bc2.sqrt())
    }

    /// The fused pass over one parameter: moments, then parameter (vectorised for the CPU found
    /// at run time, see [`simd`](super::simd::simd)).
    #[inline(always)]
    fn apply(
        b: (f32, f32),
        (step, eps_hat): (f32, f32),
        p: &mut [f32],
        g: &[f32],
        m: &mut [f32],
        v: &mut [f32],
    ) {
        for (((p, &g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
            Self::element(b, (step, eps_hat), p, g, m, v);
        }
    }

    /// Adam on one element. The moments are flushed to zero below `f32::MIN_POSITIVE`: a
    /// gradient that stays zero (a dead ReLU unit) decays `m` geometrically into the subnormal
    /// range, where every vector instruction touching it takes a microcode assist (measured: ~11k
    /// subnormal moments per SAC update after 3000 updates, Adam ~2x slower). What is flushed is
    /// below `1.2e-38`, so the parameter step changes by less than `lr * 1e-38 / eps`.
    #[inline(always)]
    fn element(
        (b1, b2): (f32, f32),
        (step, eps_hat): (f32, f32),
        p: &mut f32,
        g: f32,
        m: &mut f32,
        v: &mut f32,
    ) {
        let flush = |x: f32| if x.abs() < f32::MIN_POSITIVE { 0.0 } else { x };
        *m = flush(b1 * *m + (1.0 - b1) * g);
        *v = flush(b2 * *v + (1.0 - b2) * g * g);
        *p -= step * *m / (v.sqrt() + eps_hat);
    }

    /// Starts one step: advances the step count; then call
    /// [`Adam::update_param`] once per parameter (in any order, e.g. as each gradient is ready).
    pub(crate) fn begin_step(&mut self) -> AdamStep {
        let (step, eps_hat) = self.tick();
        AdamStep { step, eps_hat }
    }

    /// Updates parameter `i` in place with gradient `g`, `p -= lr m_hat / (sqrt(v_hat) + eps)`
    /// (PyTorch's bias correction, moments flushed as in [`Adam::element`]); with `target`, also
    /// Polyak-averages it towards the new values, `target <- (1 - tau) target + tau p`, in the
    /// same pass (the parameter is read once).
    #[track_caller]
    pub(crate) fn update_param(
        &mut self,
        s: AdamStep,
        i: usize,
        p: &mut [f32],
        g: &[f32],
        target: Option<(&mut [f32], f32)>,
    ) {
        let (b1, b2, AdamStep { step, eps_hat }) = (self.beta1, self.beta2, s);
        let (m, v) = (&mut self.m[i], &mut self.v[i]);
        assert!(
            p.len() == g.len() && p.len() == m.len(),
            "adam: parameter {i}: gradient or moment shape differs"
        );
        match target {
            None => simd(|| Self::apply((b1, b2), (step, eps_hat), p, g, m, v)),
            Some((t, tau)) => {
                assert_eq!(t.len(), p.len(), "adam: parameter {i}: target shape differs");
                simd(|| {
                    let all = p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()).zip(t);
                    for ((((p, &g), m), v), t) in all {
                        Self::element((b1, b2), (step, eps_hat), p, g, m, v);
                        *t = *t * (1.0 - tau) + *p * tau;
                    }
                })
            }
        }
    }

    /// The moments as plain vectors.
    pub(crate) fn state(&self) -> AdamState {
        AdamState { t: self.t, m: self.m.clone(), v: self.v.clone() }
    }

    /// Restores [`Adam::state`].
    pub(crate) fn load(&mut self, s: &AdamState) -> Result<(), ModelError> {
        let same = |a: &[Vec<f32>], b: &[Vec<f32>]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.len() == y.len())
        };
        if !same(&self.m, &s.m) || !same(&self.v, &s.v) {
            return Err(ModelError::Checkpoint("adam: moment shapes differ from the model".into()));
        }
        self.m.clone_from(&s.m);
        self.v.clone_from(&s.v);
        self.t = s.t;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gradient_that_stops_leaves_zero_moments_never_subnormal_ones() {
        let mut adam = Adam::new(1e-3, &[vec![0.0; 3]]);
        let mut p = vec![0.5f32; 3];
        let g_on = [1e-3f32, -2.0, 0.0];
        for t in 0..3000 {
            let g = if t == 0 { g_on } else { [0.0; 3] };
            let s = adam.begin_step();
            adam.update_param(s, 0, &mut p, &g, None);
            let st = adam.state();
            for x in st.m[0].iter().chain(&st.v[0]) {
                assert!(!x.is_subnormal(), "step {t}: subnormal moment {x:e}");
            }
        }
        // 0.9^3000 and 0.999^3000 underflow: the moments have decayed to exactly zero.
        let st = adam.state();
        assert!(st.m[0].iter().all(|&m| m == 0.0), "m {:?}", st.m[0]);
        assert!(st.v[0][1] > 0.0 && st.v[0][1] < 1e-1, "v still decaying: {:e}", st.v[0][1]);
        assert!(p.iter().all(|x| x.is_finite()));
    }
}
