//! The tanh-squashed Gaussian policy head: sampling, log-density and its reparameterised gradient.

use crate::neural::backend::T3;

/// `ln(2 pi) / 2`.
const HALF_LN_2PI: f32 = 0.918_938_5;
/// Keeps `ln(1 - a^2)` finite at `|a| = 1` (as in SB3 and the SAC paper's code).
const SQUASH_EPS: f32 = 1e-6;

/// A sampled batch of squashed actions and what their gradient needs.
pub(crate) struct Squashed {
    /// Actions `a = tanh(mu + sigma * eps)`, `[1, n, A]`.
    pub(crate) action: T3,
    /// `ln pi(a | s)`, `[1, n, 1]`.
    pub(crate) log_prob: T3,
    eps: T3,
    std: T3,
    /// 1 where `log sigma` was inside its clamp range (gradient passes), else 0.
    in_range: T3,
}

/// Samples `a = tanh(mu + sigma eps)` from the actor output `[1, n, 2A]` (means, then log-stds).
pub(crate) fn sample(head: T3, eps: T3, log_std_min: f32, log_std_max: f32) -> Squashed {
    let a_dim = head.dims()[2] / 2;
    let mean = head.clone().narrow(2, 0, a_dim);
    let log_std_raw = head.narrow(2, a_dim, a_dim);
    let in_range = log_std_raw
        .clone()
        .greater_equal_elem(log_std_min)
        .float()
        .mul(log_std_raw.clone().lower_equal_elem(log_std_max).float());
    let log_std = log_std_raw.clamp(log_std_min, log_std_max);
    let std = log_std.clone().exp();
    let action = (mean + std.clone() * eps.clone()).tanh();
    let gauss = (eps.clone().square().mul_scalar(-0.5) - log_std).sub_scalar(HALF_LN_2PI);
    let squash = action.clone().square().neg().add_scalar(1.0 + SQUASH_EPS).log();
    let log_prob = (gauss - squash).sum_dim(2);
    Squashed { action, log_prob, eps, std, in_range }
}

impl Squashed {
    /// Gradient w.r.t. the actor output `[1, n, 2A]` of `mean_b(alpha ln pi - Q)`, given
    /// `dq_da = dQ/da` `[1, n, A]`.
    pub(crate) fn head_grad(&self, dq_da: T3, alpha: f32) -> T3 {
        let n = self.action.dims()[1] as f32;
        let a2 = self.action.clone().square();
        let one_minus = a2.clone().neg().add_scalar(1.0);
        // d/du of alpha * (-ln(1 - a^2 + eps)) through a = tanh(u), and of -Q.
        let d_squash =
            (self.action.clone().mul_scalar(2.0) * one_minus.clone()) / a2.neg().add_scalar(1.0 + SQUASH_EPS);
        let du = (d_squash.mul_scalar(alpha) - dq_da * one_minus).div_scalar(n);
        // u = mu + sigma eps: du/dmu = 1, du/dlog sigma = sigma eps; the Gaussian term adds -alpha.
        let dlog_std = ((du.clone() * self.eps.clone() * self.std.clone()).sub_scalar(alpha / n))
            * self.in_range.clone();
        T3::cat(vec![du, dlog_std], 2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neural::backend;

    /// `L(head) = mean_b(alpha ln pi - Q(a))` with `Q(a) = sum_j w_j a_j^2` (so dQ/da = 2 w a).
    fn loss(head: &[f32], eps: &[f32], n: usize, a_dim: usize, alpha: f32, w: &[f32]) -> f64 {
        let s =
            sample(backend::tensor(head, [1, n, 2 * a_dim]), backend::tensor(eps, [1, n, a_dim]), -5.0, 2.0);
        let a = backend::to_vec(&s.action);
        let lp = backend::to_vec(&s.log_prob);
        let mut l = 0.0;
        for i in 0..n {
            let q: f64 = (0..a_dim).map(|j| f64::from(w[j]) * f64::from(a[i * a_dim + j]).powi(2)).sum();
            l += f64::from(alpha) * f64::from(lp[i]) - q;
        }
        l / n as f64
    }

    #[test]
    fn reparameterised_gradient_matches_finite_differences() {
        let (n, a_dim, alpha) = (4, 2, 0.3);
        let mut rng = rsa_core::stream(1, "squash");
        let mut head: Vec<f32> = (0..n * 2 * a_dim).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
        head[2 * a_dim - 1] = 3.0; // one log-std above the clamp: zero gradient there
        let eps: Vec<f32> = (0..n * a_dim).map(|_| rsa_core::normal(&mut rng)).collect();
        let w = [0.7f32, -0.4];
        let s = sample(
            backend::tensor(&head, [1, n, 2 * a_dim]),
            backend::tensor(&eps, [1, n, a_dim]),
            -5.0,
            2.0,
        );
        let a = backend::to_vec(&s.action);
        let dq: Vec<f32> = (0..n * a_dim).map(|i| 2.0 * w[i % a_dim] * a[i]).collect();
        let g = backend::to_vec(&s.head_grad(backend::tensor(&dq, [1, n, a_dim]), alpha));
        let h = 1e-3f32;
        for i in 0..head.len() {
            let mut p = head.clone();
            p[i] += h;
            let mut m = head.clone();
            m[i] -= h;
            let fd = (loss(&p, &eps, n, a_dim, alpha, &w) - loss(&m, &eps, n, a_dim, alpha, &w))
                / (2.0 * f64::from(h));
            let an = f64::from(g[i]);
            assert!((fd - an).abs() < 2e-3 + 2e-2 * fd.abs(), "head[{i}]: fd {fd} vs analytic {an}");
        }
        assert_eq!(g[2 * a_dim - 1], 0.0);
    }
}
