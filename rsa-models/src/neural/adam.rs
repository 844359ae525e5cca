//! Adam (Kingma & Ba) on parameter tensors, with bias correction as in PyTorch.

use serde::{Deserialize, Serialize};

use super::backend::{self, T3};
use rsa_core::ModelError;

/// Adam's moments for one parameter list.
#[derive(Clone)]
pub(crate) struct Adam {
    lr: f32,
    beta1: f32,
    beta2: f32,
    eps: f32,
    t: u64,
    m: Vec<T3>,
    v: Vec<T3>,
}

/// Serialisable Adam state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct AdamState {
    t: u64,
    m: Vec<Vec<f32>>,
    v: Vec<Vec<f32>>,
}

impl Adam {
    /// Zero moments shaped like `params`, betas (0.9, 0.999), eps 1e-8.
    pub(crate) fn new(lr: f32, params: &[T3]) -> Self {
        let zeros: Vec<T3> = params.iter().map(|p| backend::zeros(p.dims())).collect();
        Self { lr, beta1: 0.9, beta2: 0.999, eps: 1e-8, t: 0, m: zeros.clone(), v: zeros }
    }

    /// One step `params -= lr * m_hat / (sqrt(v_hat) + eps)`.
    #[track_caller]
    pub(crate) fn step(&mut self, params: &mut [T3], grads: Vec<T3>) {
        assert_eq!(params.len(), grads.len(), "adam: one gradient per parameter");
        self.t += 1;
        let t = self.t as i32;
        let bc1 = 1.0 - self.beta1.powi(t);
        let bc2 = 1.0 - self.beta2.powi(t);
        let step = self.lr * bc2.sqrt() / bc1;
        let eps_hat = self.eps * bc2.sqrt();
        for (i, g) in grads.into_iter().enumerate() {
            let m = self.m[i].clone().mul_scalar(self.beta1) + g.clone().mul_scalar(1.0 - self.beta1);
            let v = self.v[i].clone().mul_scalar(self.beta2) + g.square().mul_scalar(1.0 - self.beta2);
            let upd = m.clone() / v.clone().sqrt().add_scalar(eps_hat);
            params[i] = params[i].clone() - upd.mul_scalar(step);
            self.m[i] = m;
            self.v[i] = v;
        }
    }

    /// The moments as plain vectors.
    pub(crate) fn state(&self) -> AdamState {
        AdamState {
            t: self.t,
            m: self.m.iter().map(backend::to_vec).collect(),
            v: self.v.iter().map(backend::to_vec).collect(),
        }
    }

    /// Restores [`Adam::state`].
    pub(crate) fn load(&mut self, s: &AdamState) -> Result<(), ModelError> {
        if s.m.len() != self.m.len() || s.v.len() != self.v.len() {
            return Err(ModelError::Checkpoint("adam: moment count differs from the model".into()));
        }
        for (dst, src) in self.m.iter_mut().chain(self.v.iter_mut()).zip(s.m.iter().chain(&s.v)) {
            let shape = dst.dims();
            if src.len() != shape.iter().product::<usize>() {
                return Err(ModelError::Checkpoint("adam: moment shape differs from the model".into()));
            }
            *dst = backend::tensor(src, shape);
        }
        self.t = s.t;
        Ok(())
    }
}
