//! `HostMlp`: an ensemble of `K` MLPs in host memory with the hand-written backward pass on faer
//! matmuls, every intermediate in a reusable [`HostTrace`] (no allocation once warm): the network
//! of SAC, the MLP SIE, the MLP SF and RND.
//!
//! Parameters as [`MlpState`] lays them out (`[K, in, out]` weights, `[K, 1, out]` biases,
//! layer-norm gains and biases), the checkpoint format of every neural model.

use faer::Par;

use super::activation::Activation;
use super::matmul::{Op, matmul};
use super::mlp::{LN_EPS, LayerShape, MlpConfig, MlpState};
use rsa_core::{ModelError, Rng};

/// An optimiser step on one parameter: `(index, parameter, gradient)`.
pub(crate) type ParamUpdate<'a> = dyn FnMut(usize, &mut [f32], &[f32]) + 'a;

/// `K` MLPs with identical shapes, parameters as plain vectors in layer order.
#[derive(Debug, Clone)]
pub(crate) struct HostMlp {
    params: Vec<Vec<f32>>,
    layers: Vec<LayerShape>,
    /// Index of each layer's weight in `params`.
    offsets: Vec<usize>,
    activation: Activation,
    ensemble: usize,
}

/// The buffers of one forward pass (kept for the backward pass) and of the backward pass itself.
/// Sized on first use for a row count and reused while the row count stays.
#[derive(Debug, Clone, Default)]
pub(crate) struct HostTrace {
    n: usize,
    k_in: usize,
    /// `acts[0]`: the input `[k_in, n, in]`; `acts[l + 1]`: the output of layer `l` after its
    /// activation, `[K, n, width]` (the last is the network output).
    acts: Vec<Vec<f32>>,
    /// Per layer with layer norm: `x_hat` `[K, n, width]` (else empty).
    x_hat: Vec<Vec<f32>>,
    /// Per layer with layer norm: `1 / sigma` `[K, n]` (else empty).
    inv_std: Vec<Vec<f32>>,
    /// Two gradient buffers used in turn, `[K, n, widest]` each.
    grad: [Vec<f32>; 2],
    /// Row indices of one network in [`HostMlp::input_grad_routed`].
    rows: Vec<usize>,
}

impl HostTrace {
    /// The output of the last forward pass, `[K, n, output]`.
    pub(crate) fn output(&self) -> &[f32] {
        self.acts.last().map_or(&[], Vec::as_slice)
    }

    fn prepare(&mut self, mlp: &HostMlp, k_in: usize, n: usize) {
        let kk = mlp.ensemble;
        let n_layers = mlp.layers.len();
        self.n = n;
        self.k_in = k_in;
        self.acts.resize_with(n_layers + 1, Vec::new);
        self.x_hat.resize_with(n_layers, Vec::new);
        self.inv_std.resize_with(n_layers, Vec::new);
        self.acts[0].resize(k_in * n * mlp.layers[0].input, 0.0);
        let mut widest = mlp.layers[0].input;
        for (l, layer) in mlp.layers.iter().enumerate() {
            self.acts[l + 1].resize(kk * n * layer.output, 0.0);
            let ln = if layer.layer_norm { (kk * n * layer.output, kk * n) } else { (0, 0) };
            self.x_hat[l].resize(ln.0, 0.0);
            self.inv_std[l].resize(ln.1, 0.0);
            widest = widest.max(layer.output);
        }
        for g in &mut self.grad {
            g.resize(kk * n * widest, 0.0);
        }
    }
}

/// The layer norm's Jacobian on one row, in place: `row` enters as the gradient w.r.t. the
/// normalised output (before the gain) and leaves as the gradient w.r.t. the pre-norm input.
fn layer_norm_backward_row(row: &mut [f32], x_hat: &[f32], gain: &[f32], inv_std: f32) {
    let o = row.len();
    let (mut m1, mut m2) = (0.0f32, 0.0f32);
    for j in 0..o {
        let d = row[j] * gain[j];
        row[j] = d;
        m1 += d;
        m2 += d * x_hat[j];
    }
    let (m1, m2) = (m1 / o as f32, m2 / o as f32);
    for j in 0..o {
        row[j] = (row[j] - m1 - x_hat[j] * m2) * inv_std;
    }
}

impl MlpConfig {
    /// Builds `ensemble` host networks `input -> hidden.. -> output`, weights drawn from `rng`
    /// ([`MlpConfig::draw`]).
    pub(crate) fn init_host(&self, input: usize, output: usize, ensemble: usize, rng: &mut Rng) -> HostMlp {
        let drawn = self.draw(input, output, ensemble, rng);
        let mut offsets = Vec::with_capacity(drawn.layers.len());
        let mut p = 0;
        for l in &drawn.layers {
            offsets.push(p);
            p += if l.layer_norm { 4 } else { 2 };
        }
        HostMlp { params: drawn.values, layers: drawn.layers, offsets, activation: self.activation, ensemble }
    }
}

impl HostMlp {
    /// The parameter vectors, in a fixed order.
    pub(crate) fn params(&self) -> &[Vec<f32>] {
        &self.params
    }

    /// Mutable parameter vectors (optimiser steps, Polyak averaging).
    pub(crate) fn params_mut(&mut self) -> &mut [Vec<f32>] {
        &mut self.params
    }

    /// Zero vectors shaped like the parameters (gradient buffers).
    pub(crate) fn zeros_like(&self) -> Vec<Vec<f32>> {
        self.params.iter().map(|p| vec![0.0; p.len()]).collect()
    }

    /// Multiply-adds of one forward pass per row and network (for FLOP accounting).
    pub(crate) fn macs_per_row(&self) -> usize {
        self.layers.iter().map(|l| l.input * l.output).sum()
    }

    /// Forward pass of `n` rows; the output (and what [`HostMlp::backward`] needs) stays in `tr`.
    ///
    /// # Shapes
    /// `x`: `[k_in, n, input]` with `k_in` 1 (every network gets the same rows) or `K`;
    /// output ([`HostTrace::output`]): `[K, n, output]`.
    #[track_caller]
    pub(crate) fn forward<'t>(
        &self,
        x: &[f32],
        k_in: usize,
        n: usize,
        tr: &'t mut HostTrace,
        par: Par,
    ) -> &'t [f32] {
        let kk = self.ensemble;
        assert!(k_in == 1 || k_in == kk, "host mlp: input ensemble dim must be 1 or {kk}");
        assert_eq!(x.len(), k_in * n * self.layers[0].input, "host mlp: input must be k_in x n x input");
        tr.prepare(self, k_in, n);
        tr.acts[0].copy_from_slice(x);
        for (l, layer) in self.layers.iter().enumerate() {
            let (i, o, p) = (layer.input, layer.output, self.offsets[l]);
            let (before, after) = tr.acts.split_at_mut(l + 1);
            let (xin, z) = (&before[l], &mut after[0]);
            let (w, b) = (&self.params[p], &self.params[p + 1]);
            // One pass after each product: bias, and (without layer norm) the activation.
            let fuse_act = layer.hidden && !layer.layer_norm;
            for k in 0..kk {
                let xk = if l == 0 && k_in == 1 { &xin[..] } else { &xin[k * n * i..(k + 1) * n * i] };
                let zk = &mut z[k * n * o..(k + 1) * n * o];
                matmul(zk, xk, Op::N, &w[k * i * o..(k + 1) * i * o], Op::N, [n, o, i], false, par);
                let bk = &b[k * o..(k + 1) * o];
                if fuse_act {
                    self.activation.bias_forward_host(zk, bk);
                } else {
                    zk.chunks_exact_mut(o).for_each(|row| row.iter_mut().zip(bk).for_each(|(z, b)| *z += b));
                }
            }
            if layer.layer_norm {
                let (g, beta) = (&self.params[p + 2], &self.params[p + 3]);
                let (xh, inv) = (&mut tr.x_hat[l], &mut tr.inv_std[l]);
                for (r, row) in z.chunks_exact_mut(o).enumerate() {
                    let k = r / n;
                    let mean = row.iter().sum::<f32>() / o as f32;
                    let var = row.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / o as f32;
                    let is = 1.0 / (var + LN_EPS).sqrt();
                    inv[r] = is;
                    let xhr = &mut xh[r * o..(r + 1) * o];
                    let (gk, bk) = (&g[k * o..(k + 1) * o], &beta[k * o..(k + 1) * o]);
                    for j in 0..o {
                        let h = (row[j] - mean) * is;
                        xhr[j] = h;
                        row[j] = h * gk[j] + bk[j];
                    }
                }
            }
            if layer.hidden && layer.layer_norm {
                self.activation.forward_host(z);
            }
        }
        tr.output()
    }

    /// Backward pass of the last [`HostMlp::forward`] in `tr` from the output gradient `dy`.
    ///
    /// Writes the parameter gradients into `grads` (same order and shapes as [`HostMlp::params`])
    /// when given, and the input gradient into `dx` when given (summed over the networks when they
    /// share their input).
    ///
    /// With `update` (and `grads`), calls `update(index, parameter, gradient)` for each parameter
    /// as soon as its layer is done, while parameter and gradient are still in cache (the
    /// optimiser step; the layers below never read the parameters above them).
    ///
    /// # Shapes
    /// `dy`: `[K, n, output]`; `dx`: `[k_in, n, input]`.
    #[track_caller]
    pub(crate) fn backward(
        &mut self,
        tr: &mut HostTrace,
        dy: &[f32],
        mut grads: Option<&mut [Vec<f32>]>,
        mut dx: Option<&mut [f32]>,
        par: Par,
        mut update: Option<&mut ParamUpdate<'_>>,
    ) {
        let (kk, n, k_in) = (self.ensemble, tr.n, tr.k_in);
        let n_layers = self.layers.len();
        assert_eq!(
            dy.len(),
            kk * n * self.layers[n_layers - 1].output,
            "host mlp: dy must be K x n x output"
        );
        if let Some(g) = &grads {
            assert_eq!(g.len(), self.params.len(), "host mlp: one gradient buffer per parameter");
        }
        if let Some(d) = &dx {
            assert_eq!(d.len(), k_in * n * self.layers[0].input, "host mlp: dx must be k_in x n x input");
        }
        let HostTrace { acts, x_hat, inv_std, grad, .. } = tr;
        let [ga, gb] = grad;
        let (mut cur, mut other) = (ga, gb);
        cur[..dy.len()].copy_from_slice(dy);
        for l in (0..n_layers).rev() {
            let layer = self.layers[l];
            let (i, o, p) = (layer.input, layer.output, self.offsets[l]);
            let dz = &mut cur[..kk * n * o];
            // Without layer norm, the activation's derivative and the bias gradient share one pass.
            let mut bias_done = false;
            if layer.hidden && !layer.layer_norm {
                if let Some(gr) = grads.as_deref_mut() {
                    let y = &acts[l + 1];
                    for k in 0..kk {
                        let range = k * n * o..(k + 1) * n * o;
                        let gbk = &mut gr[p + 1][k * o..(k + 1) * o];
                        self.activation.backward_bias_host(&y[range.clone()], &mut dz[range], gbk);
                    }
                    bias_done = true;
                } else {
                    self.activation.backward_host(&acts[l + 1], dz);
                }
            } else if layer.hidden {
                self.activation.backward_host(&acts[l + 1], dz);
                // Layer norm: gain and bias gradients, then the normalisation's Jacobian.
                {
                    let g = &self.params[p + 2];
                    let (xh, inv) = (&x_hat[l], &inv_std[l]);
                    if let Some(gr) = grads.as_deref_mut() {
                        let (gg, gbeta) = gr[p + 2..p + 4].split_at_mut(1);
                        let (gg, gbeta) = (&mut gg[0], &mut gbeta[0]);
                        gg.fill(0.0);
                        gbeta.fill(0.0);
                        for (r, row) in dz.chunks_exact(o).enumerate() {
                            let k = r / n;
                            let xhr = &xh[r * o..(r + 1) * o];
                            for j in 0..o {
                                gg[k * o + j] += row[j] * xhr[j];
                                gbeta[k * o + j] += row[j];
                            }
                        }
                    }
                    for (r, row) in dz.chunks_exact_mut(o).enumerate() {
                        let k = r / n;
                        layer_norm_backward_row(row, &xh[r * o..(r + 1) * o], &g[k * o..(k + 1) * o], inv[r]);
                    }
                }
            }
            let xin = &acts[l];
            let x_k =
                |k: usize| if l == 0 && k_in == 1 { &xin[..] } else { &xin[k * n * i..(k + 1) * n * i] };
            if let Some(gr) = grads.as_deref_mut() {
                let (gw, gbias) = gr[p..p + 2].split_at_mut(1);
                let (gw, gbias) = (&mut gw[0], &mut gbias[0]);
                for k in 0..kk {
                    let dzk = &dz[k * n * o..(k + 1) * n * o];
                    matmul(
                        &mut gw[k * i * o..(k + 1) * i * o],
                        x_k(k),
                        Op::T,
                        dzk,
                        Op::N,
                        [i, o, n],
                        false,
                        par,
                    );
                    if !bias_done {
                        let gbk = &mut gbias[k * o..(k + 1) * o];
                        gbk.fill(0.0);
                        for row in dzk.chunks_exact(o) {
                            gbk.iter_mut().zip(row).for_each(|(g, d)| *g += d);
                        }
                    }
                }
            }
            let w = &self.params[p];
            if l > 0 {
                let next = &mut other[..kk * n * i];
                for k in 0..kk {
                    let dzk = &dz[k * n * o..(k + 1) * n * o];
                    let wk = &w[k * i * o..(k + 1) * i * o];
                    matmul(
                        &mut next[k * n * i..(k + 1) * n * i],
                        dzk,
                        Op::N,
                        wk,
                        Op::T,
                        [n, i, o],
                        false,
                        par,
                    );
                }
                std::mem::swap(&mut cur, &mut other);
            } else if let Some(d) = dx.as_deref_mut() {
                for k in 0..kk {
                    let dzk = &dz[k * n * o..(k + 1) * n * o];
                    let wk = &w[k * i * o..(k + 1) * i * o];
                    let (target, acc) = if k_in == 1 {
                        (&mut d[..], k > 0)
                    } else {
                        (&mut d[k * n * i..(k + 1) * n * i], false)
                    };
                    matmul(target, dzk, Op::N, wk, Op::T, [n, i, o], acc, par);
                }
            }
            if let (Some(f), Some(gr)) = (update.as_deref_mut(), grads.as_deref()) {
                let count = if layer.layer_norm { 4 } else { 2 };
                for (j, (param, g)) in self.params.iter_mut().zip(gr).enumerate().skip(p).take(count) {
                    f(j, param, g);
                }
            }
        }
    }

    /// Input gradient when each row's output gradient belongs to one network only: row `r`
    /// backpropagates `dy[r]` through network `route[r]` (SAC's actor step through
    /// `min_k Q_k`, where the other networks' gradients are zero). Each network's products then
    /// run on its own rows alone: `1 / K` of the work of [`HostMlp::backward`] with zero rows,
    /// the same result. No parameter gradients. Needs the networks to share their input
    /// (`k_in == 1` in the last [`HostMlp::forward`]).
    ///
    /// # Shapes
    /// `dy`: `[n, output]`; `route`: `[n]`, each `< K`; `dx`: `[n, input]`.
    #[track_caller]
    pub(crate) fn input_grad_routed(
        &self,
        tr: &mut HostTrace,
        dy: &[f32],
        route: &[usize],
        dx: &mut [f32],
        par: Par,
    ) {
        let (kk, n) = (self.ensemble, tr.n);
        let n_layers = self.layers.len();
        let (input, output) = (self.layers[0].input, self.layers[n_layers - 1].output);
        assert_eq!(tr.k_in, 1, "host mlp: routed input gradient needs a shared input");
        assert_eq!(dy.len(), n * output, "host mlp: dy must be n x output");
        assert_eq!(route.len(), n, "host mlp: one route per row");
        assert!(route.iter().all(|&k| k < kk), "host mlp: route must name a network below {kk}");
        assert_eq!(dx.len(), n * input, "host mlp: dx must be n x input");
        let HostTrace { acts, x_hat, inv_std, grad, rows, .. } = tr;
        let [ga, gb] = grad;
        for k in 0..kk {
            rows.clear();
            rows.extend((0..n).filter(|&r| route[r] == k));
            let m = rows.len();
            if m == 0 {
                continue;
            }
            let (mut cur, mut other) = (&mut *ga, &mut *gb);
            for (j, &r) in rows.iter().enumerate() {
                cur[j * output..(j + 1) * output].copy_from_slice(&dy[r * output..(r + 1) * output]);
            }
            for l in (0..n_layers).rev() {
                let layer = self.layers[l];
                let (i, o, p) = (layer.input, layer.output, self.offsets[l]);
                let dz = &mut cur[..m * o];
                if layer.hidden {
                    let gain = layer.layer_norm.then(|| &self.params[p + 2]);
                    for (row, &r) in dz.chunks_exact_mut(o).zip(rows.iter()) {
                        let at = (k * n + r) * o..(k * n + r + 1) * o;
                        self.activation.backward_host(&acts[l + 1][at.clone()], row);
                        if let Some(g) = gain {
                            layer_norm_backward_row(
                                row,
                                &x_hat[l][at],
                                &g[k * o..(k + 1) * o],
                                inv_std[l][k * n + r],
                            );
                        }
                    }
                }
                let wk = &self.params[p][k * i * o..(k + 1) * i * o];
                let next = &mut other[..m * i];
                matmul(next, dz, Op::N, wk, Op::T, [m, i, o], false, par);
                std::mem::swap(&mut cur, &mut other);
            }
            for (j, &r) in rows.iter().enumerate() {
                dx[r * input..(r + 1) * input].copy_from_slice(&cur[j * input..(j + 1) * input]);
            }
        }
    }

    /// The parameters as plain vectors (checkpoints).
    pub(crate) fn state(&self) -> MlpState {
        MlpState { values: self.params.clone() }
    }

    /// Restores [`HostMlp::state`] of an identically shaped network.
    pub(crate) fn load(&mut self, state: &MlpState) -> Result<(), ModelError> {
        if state.values.len() != self.params.len() {
            return Err(ModelError::Checkpoint(format!(
                "mlp: {} parameter tensors in checkpoint, {} in model",
                state.values.len(),
                self.params.len()
            )));
        }
        for (p, v) in self.params.iter().zip(&state.values) {
            if v.len() != p.len() {
                return Err(ModelError::Checkpoint(format!(
                    "mlp: parameter of {} values got {} values",
                    p.len(),
                    v.len()
                )));
            }
        }
        for (p, v) in self.params.iter_mut().zip(&state.values) {
            p.copy_from_slice(v);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `L = sum(y * c)` for fixed `c`, in f64.
    fn loss(mlp: &HostMlp, x: &[f32], k_in: usize, n: usize, c: &[f32]) -> f64 {
        let mut tr = HostTrace::default();
        let y = mlp.forward(x, k_in, n, &mut tr, Par::Seq);
        y.iter().zip(c).map(|(a, b)| f64::from(*a) * f64::from(*b)).sum()
    }

    fn check(cfg: MlpConfig, ensemble: usize, k_in: usize) {
        let mut rng = rsa_core::stream(7, "fd");
        let (n, din, dout) = (5, 3, 2);
        let mut mlp = cfg.init_host(din, dout, ensemble, &mut rng);
        let x: Vec<f32> = (0..k_in * n * din).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
        let c: Vec<f32> = (0..ensemble * n * dout).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
        let mut tr = HostTrace::default();
        mlp.forward(&x, k_in, n, &mut tr, Par::Seq);
        let mut grads = mlp.zeros_like();
        let mut dx = vec![0.0; x.len()];
        mlp.backward(&mut tr, &c, Some(&mut grads), Some(&mut dx), Par::Seq, None);
        let h = 1e-2f32;
        let base = mlp.state();
        let mut checked = 0;
        let close = |fd: f64, an: f64| (fd - an).abs() <= 2e-3 + 2e-2 * fd.abs().max(an.abs());
        for (p, g) in grads.iter().enumerate() {
            for idx in (0..g.len()).step_by((g.len() / 7).max(1)) {
                let mut plus = base.clone();
                plus.values[p][idx] += h;
                mlp.load(&plus).expect("load");
                let lp = loss(&mlp, &x, k_in, n, &c);
                let mut minus = base.clone();
                minus.values[p][idx] -= h;
                mlp.load(&minus).expect("load");
                let lm = loss(&mlp, &x, k_in, n, &c);
                let fd = (lp - lm) / (2.0 * f64::from(h));
                assert!(close(fd, f64::from(g[idx])), "param {p}[{idx}]: fd {fd} vs analytic {}", g[idx]);
                checked += 1;
            }
        }
        mlp.load(&base).expect("load");
        for i in 0..x.len() {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[i] += h;
            xm[i] -= h;
            let fd = (loss(&mlp, &xp, k_in, n, &c) - loss(&mlp, &xm, k_in, n, &c)) / (2.0 * f64::from(h));
            assert!(close(fd, f64::from(dx[i])), "input {i}: fd {fd} vs analytic {}", dx[i]);
        }
        assert!(checked > 10);
    }

    #[test]
    fn finite_differences_match_backward_tanh() {
        check(MlpConfig::new(vec![8, 6]).with_activation(Activation::Tanh), 1, 1);
    }

    #[test]
    fn finite_differences_match_backward_layer_norm_shared_input_ensemble() {
        check(MlpConfig::new(vec![8, 6]).with_activation(Activation::Tanh).with_layer_norm(true), 2, 1);
    }

    #[test]
    fn finite_differences_match_backward_relu_ensemble_inputs() {
        check(MlpConfig::new(vec![16]), 2, 2);
    }

    #[test]
    fn routed_input_gradient_equals_the_masked_full_backward() {
        for cfg in [
            MlpConfig::new(vec![16, 12]),
            MlpConfig::new(vec![8]).with_activation(Activation::Tanh).with_layer_norm(true),
        ] {
            let (n, din, dout, kk) = (9, 5, 2, 3);
            let mut rng = rsa_core::stream(11, "routed");
            let mut mlp = cfg.init_host(din, dout, kk, &mut rng);
            let x: Vec<f32> = (0..n * din).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
            let dy: Vec<f32> = (0..n * dout).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
            // Every network gets some rows, one gets none in the second pattern.
            for route in [(0..n).map(|r| r % kk).collect::<Vec<_>>(), (0..n).map(|r| 2 * (r % 2)).collect()] {
                let mut masked = vec![0.0; kk * n * dout];
                for (r, &k) in route.iter().enumerate() {
                    masked[(k * n + r) * dout..(k * n + r + 1) * dout]
                        .copy_from_slice(&dy[r * dout..(r + 1) * dout]);
                }
                let mut tr = HostTrace::default();
                mlp.forward(&x, 1, n, &mut tr, Par::Seq);
                let mut want = vec![0.0; n * din];
                mlp.backward(&mut tr, &masked, None, Some(&mut want), Par::Seq, None);
                let mut got = vec![f32::NAN; n * din];
                mlp.input_grad_routed(&mut tr, &dy, &route, &mut got, Par::Seq);
                for (g, w) in got.iter().zip(&want) {
                    assert!((g - w).abs() <= 1e-6 * (1.0 + w.abs()), "routed {g} vs masked {w}");
                }
            }
        }
    }
}
