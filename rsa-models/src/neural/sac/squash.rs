//! The tanh-squashed Gaussian policy head on host buffers: sampling, log-density and its
//! reparameterised gradient.

/// `ln(2 pi) / 2`.
pub(crate) const HALF_LN_2PI: f32 = 0.918_938_5;
/// Keeps `ln(1 - a^2)` finite at `|a| = 1` (as in SB3 and the SAC paper's code).
pub(crate) const SQUASH_EPS: f32 = 1e-6;

/// A sampled batch of squashed actions and what their gradient needs (buffers reused between
/// calls).
#[derive(Debug, Clone, Default)]
pub(crate) struct Squashed {
    n: usize,
    a_dim: usize,
    /// Actions `a = tanh(mu + sigma * eps)`, `[n, A]`.
    pub(crate) action: Vec<f32>,
    /// `ln pi(a | s)`, `[n]`.
    pub(crate) log_prob: Vec<f32>,
    eps: Vec<f32>,
    std: Vec<f32>,
    /// 1 where `log sigma` was inside its clamp range (gradient passes), else 0.
    in_range: Vec<f32>,
}

impl Squashed {
    /// Samples `a = tanh(mu + sigma eps)` from the actor output (means, then log-stds per row).
    ///
    /// # Shapes
    /// `head`: `[n, 2A]`; `eps`: `[n, A]`.
    #[track_caller]
    pub(crate) fn sample(
        &mut self,
        head: &[f32],
        eps: &[f32],
        a_dim: usize,
        log_std_min: f32,
        log_std_max: f32,
    ) {
        let n = eps.len() / a_dim;
        assert_eq!(eps.len(), n * a_dim, "squash: eps must be n x A");
        assert_eq!(head.len(), 2 * n * a_dim, "squash: head must be n x 2A");
        self.n = n;
        self.a_dim = a_dim;
        self.eps.clear();
        self.eps.extend_from_slice(eps);
        for v in [&mut self.action, &mut self.std, &mut self.in_range] {
            v.resize(n * a_dim, 0.0);
        }
        self.log_prob.resize(n, 0.0);
        for i in 0..n {
            let mut lp = 0.0f32;
            for j in 0..a_dim {
                let (mean, raw) = (head[i * 2 * a_dim + j], head[i * 2 * a_dim + a_dim + j]);
                let idx = i * a_dim + j;
                let inside = raw >= log_std_min && raw <= log_std_max;
                self.in_range[idx] = if inside { 1.0 } else { 0.0 };
                let log_std = raw.clamp(log_std_min, log_std_max);
                let std = log_std.exp();
                let e = eps[idx];
                let a = (mean + std * e).tanh();
                let gauss = (e * e * -0.5 - log_std) - HALF_LN_2PI;
                let squash = (-(a * a) + (1.0 + SQUASH_EPS)).ln();
                lp += gauss - squash;
                self.std[idx] = std;
                self.action[idx] = a;
            }
            self.log_prob[i] = lp;
        }
    }

    /// Gradient w.r.t. the actor output of `mean_b(alpha ln pi - Q)`, given `dq_da = dQ/da`.
    ///
    /// # Shapes
    /// `dq_da`: `[n, A]`; `out`: `[n, 2A]` (means, then log-stds per row).
    #[track_caller]
    pub(crate) fn head_grad(&self, dq_da: &[f32], alpha: f32, out: &mut [f32]) {
        let (n, a_dim) = (self.n, self.a_dim);
        assert_eq!(dq_da.len(), n * a_dim, "squash: dq_da must be n x A");
        assert_eq!(out.len(), 2 * n * a_dim, "squash: out must be n x 2A");
        let nf = n as f32;
        for i in 0..n {
            for j in 0..a_dim {
                let idx = i * a_dim + j;
                let a = self.action[idx];
                let a2 = a * a;
                let one_minus = -a2 + 1.0;
                // d/du of alpha * (-ln(1 - a^2 + eps)) through a = tanh(u), and of -Q.
                let d_squash = (a * 2.0 * one_minus) / (-a2 + (1.0 + SQUASH_EPS));
                let du = (d_squash * alpha - dq_da[idx] * one_minus) / nf;
                // u = mu + sigma eps: du/dmu = 1, du/dlog sigma = sigma eps; the Gaussian term adds -alpha.
                let dlog_std = (du * self.eps[idx] * self.std[idx] - alpha / nf) * self.in_range[idx];
                out[i * 2 * a_dim + j] = du;
                out[i * 2 * a_dim + a_dim + j] = dlog_std;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `L(head) = mean_b(alpha ln pi - Q(a))` with `Q(a) = sum_j w_j a_j^2` (so dQ/da = 2 w a).
    fn loss(head: &[f32], eps: &[f32], n: usize, a_dim: usize, alpha: f32, w: &[f32]) -> f64 {
        let mut s = Squashed::default();
        s.sample(head, eps, a_dim, -5.0, 2.0);
        let mut l = 0.0;
        for i in 0..n {
            let q: f64 =
                (0..a_dim).map(|j| f64::from(w[j]) * f64::from(s.action[i * a_dim + j]).powi(2)).sum();
            l += f64::from(alpha) * f64::from(s.log_prob[i]) - q;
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
        let mut s = Squashed::default();
        s.sample(&head, &eps, a_dim, -5.0, 2.0);
        let dq: Vec<f32> = (0..n * a_dim).map(|i| 2.0 * w[i % a_dim] * s.action[i]).collect();
        let mut g = vec![0.0; n * 2 * a_dim];
        s.head_grad(&dq, alpha, &mut g);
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
