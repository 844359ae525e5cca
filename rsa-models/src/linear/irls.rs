//! Newton / IRLS for L2-regularised, weighted logistic regression (Cholesky of the Hessian).

use faer::Mat;
use rsa_core::ModelError;

use super::dense::{gram_lower, solve_spd};
use super::util::sigmoid;

/// What one IRLS run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IrlsReport {
    /// Newton iterations taken.
    pub iterations: usize,
    /// Whether the step tolerance was met before the iteration cap.
    pub converged: bool,
    /// Final objective `sum_i w_i BCE_i + l2 / 2 |beta|^2`.
    pub objective: f64,
    /// Weighted mean cross-entropy at the solution.
    pub mean_bce: f64,
    /// Largest absolute gradient component at the last iterate.
    pub grad_max: f64,
}

/// Rows per block when forming the weighted Hessian (bounds the scratch to `BLOCK x d`).
const BLOCK: usize = 4096;

fn softplus(z: f64) -> f64 {
    z.max(0.0) + (-z.abs()).exp().ln_1p()
}

fn objective(eta: &[f64], y: &[f64], w: &[f64], l2: f64, beta: &[f64]) -> f64 {
    let data: f64 = eta.iter().zip(y).zip(w).map(|((&e, &yi), &wi)| wi * (softplus(e) - yi * e)).sum();
    data + 0.5 * l2 * beta.iter().map(|b| b * b).sum::<f64>()
}

fn linear(x: &[f32], d: usize, beta: &[f64], eta: &mut [f64]) {
    for (row, e) in x.chunks_exact(d).zip(eta.iter_mut()) {
        *e = row.iter().zip(beta).map(|(&a, b)| f64::from(a) * b).sum();
    }
}

/// Minimises `sum_i w_i [softplus(x_i . beta) - y_i x_i . beta] + l2 / 2 |beta|^2` by Newton's
/// method with Armijo backtracking, starting from (and updating) `beta`. On error `beta` is left
/// unchanged.
///
/// # Shapes
/// `x`: `n x d` row-major (features as mapped, in f32; all arithmetic on them is f64 except the
/// Hessian), `y`, `w`: `n`, `beta`: `d`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn irls(
    x: &[f32],
    y: &[f64],
    w: &[f64],
    d: usize,
    l2: f64,
    max_iter: usize,
    tol: f64,
    beta: &mut [f64],
) -> Result<IrlsReport, ModelError> {
    let n = y.len();
    assert_eq!(x.len(), n * d, "irls: x must be n x d");
    assert_eq!(w.len(), n, "irls: w must be n");
    assert_eq!(beta.len(), d, "irls: beta must be d");
    let mut b = beta.to_vec();
    let mut eta = vec![0.0; n];
    let mut eta_new = vec![0.0; n];
    let mut grad = vec![0.0; d];
    // The Hessian is only a search direction: it is accumulated in f32 (twice the gemm speed),
    // while the gradient, objective and line search stay in f64, so the fixed point is exact.
    let mut xw = vec![0f32; BLOCK.min(n.max(1)) * d];
    let mut h32 = Mat::<f32>::zeros(d, d);
    let mut h = Mat::<f64>::zeros(d, d);
    linear(x, d, &b, &mut eta);
    let mut obj = objective(&eta, y, w, l2, &b);
    if !obj.is_finite() {
        return Err(ModelError::NonFinite { what: "irls objective", index: 0, value: obj });
    }
    let (mut iterations, mut converged, mut grad_max) = (0, false, f64::INFINITY);
    while iterations < max_iter {
        iterations += 1;
        // Gradient X^T (w (p - y)) + l2 beta and Hessian X^T diag(w p (1 - p)) X, blockwise.
        grad.iter_mut().zip(&b).for_each(|(g, bi)| *g = l2 * bi);
        for (start, block) in (0..n).step_by(BLOCK).map(|s| (s, BLOCK.min(n - s))) {
            for r in 0..block {
                let i = start + r;
                let p = sigmoid(eta[i]);
                let xi = &x[i * d..(i + 1) * d];
                let gi = w[i] * (p - y[i]);
                let si = (w[i] * p * (1.0 - p)).sqrt();
                for (k, (g, &xv)) in grad.iter_mut().zip(xi).enumerate() {
                    let xv = f64::from(xv);
                    *g += gi * xv;
                    xw[r * d + k] = (si * xv) as f32;
                }
            }
            gram_lower(&xw[..block * d], block, d, start > 0, &mut h32);
        }
        for j in 0..d {
            for i in j..d {
                h[(i, j)] = f64::from(h32[(i, j)]);
            }
        }
        grad_max = grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
        if n == 0 {
            h.fill(0.0);
            h32.fill(0.0);
        }
        let step = solve_spd("irls hessian", &mut h, l2, &grad)?;
        // Armijo backtracking on the objective.
        let decrease: f64 = grad.iter().zip(&step).map(|(g, s)| g * s).sum();
        let mut t = 1.0;
        let mut trial = vec![0.0; d];
        let mut accepted = false;
        for _ in 0..30 {
            for k in 0..d {
                trial[k] = b[k] - t * step[k];
            }
            linear(x, d, &trial, &mut eta_new);
            let o = objective(&eta_new, y, w, l2, &trial);
            if o.is_finite() && o <= obj - 1e-4 * t * decrease {
                obj = o;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        let scale = 1.0 + b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let step_max = step.iter().fold(0.0f64, |m, s| m.max(s.abs())) * t;
        if !accepted {
            // No decrease possible at machine precision: we are at the optimum.
            converged = step_max <= tol.sqrt() * scale || decrease.abs() <= 1e-12 * (1.0 + obj.abs());
            break;
        }
        std::mem::swap(&mut b, &mut trial);
        std::mem::swap(&mut eta, &mut eta_new);
        if step_max <= tol * scale {
            converged = true;
            break;
        }
    }
    let wsum: f64 = w.iter().sum();
    let data_obj = obj - 0.5 * l2 * b.iter().map(|v| v * v).sum::<f64>();
    let mean_bce = if wsum > 0.0 { data_obj / wsum } else { 0.0 };
    beta.copy_from_slice(&b);
    Ok(IrlsReport { iterations, converged, objective: obj, mean_bce, grad_max })
}
