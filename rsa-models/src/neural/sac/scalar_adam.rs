//! Adam on the scalar `log alpha` (the temperature), in f64.

use serde::{Deserialize, Serialize};

/// Adam's moments of one scalar (betas 0.9 / 0.999, eps 1e-8, PyTorch's bias correction).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct ScalarAdam {
    t: u64,
    m: f64,
    v: f64,
}

impl ScalarAdam {
    /// One step on `x` with gradient `g` and learning rate `lr`.
    pub(crate) fn step(&mut self, x: &mut f32, g: f64, lr: f32) {
        self.t += 1;
        self.m = 0.9 * self.m + 0.1 * g;
        self.v = 0.999 * self.v + 0.001 * g * g;
        let mh = self.m / (1.0 - 0.9f64.powi(self.t as i32));
        let vh = self.v / (1.0 - 0.999f64.powi(self.t as i32));
        *x -= (f64::from(lr) * mh / (vh.sqrt() + 1e-8)) as f32;
    }
}
