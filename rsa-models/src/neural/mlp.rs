//! Multi-layer perceptrons with a hand-written backward pass: an ensemble of `K` independent
//! networks evaluated by one batched matmul per layer (twin critics are `K = 2`).
//!
//! Why manual gradients: the learners need exactly three kinds of pass (inference, a full backward,
//! and an input-only backward through a critic), so a graph-free implementation does no bookkeeping,
//! never builds a graph for targets, and skips weight gradients where they are not needed.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::activation::Activation;
use super::backend::{self, T3};
use rsa_core::{ModelError, Rng};

/// Shape of an MLP's hidden part (the input and output sizes come from the model using it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MlpConfig {
    /// Widths of the hidden layers (default: `[256, 256]`).
    pub hidden: Vec<usize>,
    /// Activation after each hidden layer (default: `relu`).
    pub activation: Activation,
    /// Layer normalisation (learnt gain and bias) before each hidden activation (default: false).
    pub layer_norm: bool,
}

impl Default for MlpConfig {
    fn default() -> Self {
        Self { hidden: vec![256, 256], activation: Activation::Relu, layer_norm: false }
    }
}

impl MlpConfig {
    /// A config with the given hidden widths and the default activation.
    pub fn new(hidden: Vec<usize>) -> Self {
        Self { hidden, ..Self::default() }
    }

    /// Sets the activation.
    #[must_use]
    pub fn with_activation(mut self, activation: Activation) -> Self {
        self.activation = activation;
        self
    }

    /// Turns layer normalisation on or off.
    #[must_use]
    pub fn with_layer_norm(mut self, on: bool) -> Self {
        self.layer_norm = on;
        self
    }

    /// Checks the widths; `field` is the dotted name used in the error.
    pub fn validate(&self, field: &str) -> Result<(), ModelError> {
        if self.hidden.contains(&0) {
            return Err(ModelError::Backend(format!(
                "config `{field}.hidden` = {:?}: every hidden width must be at least 1",
                self.hidden
            )));
        }
        Ok(())
    }

    /// Builds `ensemble` independent networks `input -> hidden.. -> output`, weights drawn from
    /// `rng` (PyTorch's default: uniform in `+-1/sqrt(fan_in)`).
    pub(crate) fn init(&self, input: usize, output: usize, ensemble: usize, rng: &mut Rng) -> Mlp {
        self.init_scaled(input, output, ensemble, 1.0, rng)
    }

    /// As [`MlpConfig::init`] with the output layer's initial weights scaled by `out_scale`.
    pub(crate) fn init_scaled(
        &self,
        input: usize,
        output: usize,
        ensemble: usize,
        out_scale: f32,
        rng: &mut Rng,
    ) -> Mlp {
        assert!(input > 0 && output > 0 && ensemble > 0, "mlp: sizes must be positive");
        let mut widths = vec![input];
        widths.extend_from_slice(&self.hidden);
        widths.push(output);
        let n_layers = widths.len() - 1;
        let mut layers = Vec::with_capacity(n_layers);
        let mut params = Vec::new();
        for l in 0..n_layers {
            let (i, o) = (widths[l], widths[l + 1]);
            let last = l + 1 == n_layers;
            let bound = (1.0 / i as f32).sqrt() * if last { out_scale } else { 1.0 };
            let mut w = vec![0.0; ensemble * i * o];
            let mut b = vec![0.0; ensemble * o];
            for v in w.iter_mut().chain(b.iter_mut()) {
                *v = bound * (2.0 * rng.random::<f32>() - 1.0);
            }
            params.push(backend::tensor_from_vec(w, [ensemble, i, o]));
            params.push(backend::tensor_from_vec(b, [ensemble, 1, o]));
            let ln = self.layer_norm && !last;
            if ln {
                params.push(backend::tensor_from_vec(vec![1.0; ensemble * o], [ensemble, 1, o]));
                params.push(backend::zeros([ensemble, 1, o]));
            }
            layers.push(LayerShape { input: i, output: o, layer_norm: ln, hidden: !last });
        }
        Mlp { params, layers, activation: self.activation }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct LayerShape {
    input: usize,
    output: usize,
    layer_norm: bool,
    hidden: bool,
}

/// What a forward pass keeps for the backward pass.
pub(crate) struct MlpCache {
    /// Input of each linear layer (the first is the network input, possibly with ensemble dim 1).
    inputs: Vec<T3>,
    /// Per layer with layer norm: `(x_hat, 1 / sigma)`.
    norms: Vec<Option<(T3, T3)>>,
}

/// `K` MLPs with identical shapes. Parameters are `[K, in, out]` weights and `[K, 1, out]` biases
/// (plus layer-norm gains and biases), in layer order.
#[derive(Clone)]
pub(crate) struct Mlp {
    params: Vec<T3>,
    layers: Vec<LayerShape>,
    activation: Activation,
}

const LN_EPS: f32 = 1e-5;

impl Mlp {
    /// The parameter tensors, in a fixed order.
    pub(crate) fn params(&self) -> &[T3] {
        &self.params
    }

    /// Mutable parameter tensors (optimiser steps, Polyak averaging).
    pub(crate) fn params_mut(&mut self) -> &mut [T3] {
        &mut self.params
    }

    /// Multiply-adds of one forward pass per row and network (for FLOP accounting).
    pub(crate) fn macs_per_row(&self) -> usize {
        self.layers.iter().map(|l| l.input * l.output).sum()
    }

    /// Forward pass; with `keep`, also what [`Mlp::backward`] needs.
    ///
    /// # Shapes
    /// `x`: `[K or 1, n, input]` (ensemble dim 1 feeds every network the same rows);
    /// returns `[K, n, output]`.
    pub(crate) fn forward(&self, x: T3, keep: bool) -> (T3, Option<MlpCache>) {
        let mut inputs = Vec::new();
        let mut norms = Vec::new();
        let mut h = x;
        let mut p = 0;
        for layer in &self.layers {
            let (w, b) = (&self.params[p], &self.params[p + 1]);
            p += 2;
            if keep {
                inputs.push(h.clone());
            }
            let mut z = h.matmul(w.clone()) + b.clone();
            if layer.layer_norm {
                let (g, beta) = (&self.params[p], &self.params[p + 1]);
                p += 2;
                let (var, mean) = z.clone().var_mean_bias(2);
                let inv_std = var.add_scalar(LN_EPS).sqrt().recip();
                let x_hat = (z - mean) * inv_std.clone();
                z = x_hat.clone() * g.clone() + beta.clone();
                if keep {
                    norms.push(Some((x_hat, inv_std)));
                }
            } else if keep {
                norms.push(None);
            }
            h = if layer.hidden { self.activation.forward(z) } else { z };
        }
        (h, keep.then_some(MlpCache { inputs, norms }))
    }

    /// Backward pass from the output gradient `dy`.
    ///
    /// Returns the parameter gradients (same order as [`Mlp::params`]) when `param_grads`, and the
    /// input gradient `[K, n, input]` when `input_grad`.
    ///
    /// # Shapes
    /// `dy`: `[K, n, output]`.
    pub(crate) fn backward(
        &self,
        cache: MlpCache,
        dy: T3,
        param_grads: bool,
        input_grad: bool,
    ) -> (Vec<T3>, Option<T3>) {
        let n_layers = self.layers.len();
        let mut grads: Vec<Option<T3>> = vec![None; self.params.len()];
        let offsets = self.param_offsets();
        let MlpCache { inputs, mut norms } = cache;
        let mut dz = dy;
        let mut dx = None;
        for l in (0..n_layers).rev() {
            let layer = self.layers[l];
            let p = offsets[l];
            if layer.hidden {
                // dz currently holds the gradient w.r.t. this layer's activation output.
                let y = &inputs[l + 1];
                dz = self.activation.backward(y, dz);
                if let Some((x_hat, inv_std)) = norms[l].take() {
                    let g = &self.params[p + 2];
                    if param_grads {
                        grads[p + 2] = Some((dz.clone() * x_hat.clone()).sum_dim(1));
                        grads[p + 3] = Some(dz.clone().sum_dim(1));
                    }
                    let dxh = dz * g.clone();
                    let m1 = dxh.clone().mean_dim(2);
                    let m2 = (dxh.clone() * x_hat.clone()).mean_dim(2);
                    dz = (dxh - m1 - x_hat * m2) * inv_std;
                }
            }
            let x = &inputs[l];
            if param_grads {
                grads[p] = Some(x.clone().swap_dims(1, 2).matmul(dz.clone()));
                grads[p + 1] = Some(dz.clone().sum_dim(1));
            }
            if l > 0 || input_grad {
                let w_t = self.params[p].clone().swap_dims(1, 2);
                let d = dz.matmul(w_t);
                if l == 0 {
                    dx = Some(d);
                    break;
                }
                dz = d;
            } else {
                break;
            }
        }
        let grads = if param_grads { grads.into_iter().flatten().collect() } else { Vec::new() };
        (grads, dx)
    }

    fn param_offsets(&self) -> Vec<usize> {
        let mut off = Vec::with_capacity(self.layers.len());
        let mut p = 0;
        for l in &self.layers {
            off.push(p);
            p += if l.layer_norm { 4 } else { 2 };
        }
        off
    }

    /// Polyak averaging towards `source`: `self <- (1 - tau) self + tau source`.
    pub(crate) fn soft_update(&mut self, source: &Mlp, tau: f32) {
        for (t, s) in self.params.iter_mut().zip(&source.params) {
            *t = t.clone().mul_scalar(1.0 - tau) + s.clone().mul_scalar(tau);
        }
    }

    /// The parameters as plain vectors (checkpoints, host mirrors).
    pub(crate) fn state(&self) -> MlpState {
        MlpState { values: self.params.iter().map(backend::to_vec).collect() }
    }

    /// Restores [`Mlp::state`] of an identically shaped network.
    pub(crate) fn load(&mut self, state: &MlpState) -> Result<(), ModelError> {
        if state.values.len() != self.params.len() {
            return Err(ModelError::Checkpoint(format!(
                "mlp: {} parameter tensors in checkpoint, {} in model",
                state.values.len(),
                self.params.len()
            )));
        }
        for (p, v) in self.params.iter_mut().zip(&state.values) {
            let shape = p.dims();
            if v.len() != shape.iter().product::<usize>() {
                return Err(ModelError::Checkpoint(format!(
                    "mlp: parameter of shape {shape:?} got {} values",
                    v.len()
                )));
            }
            *p = backend::tensor(v, shape);
        }
        Ok(())
    }

    /// A host copy for allocation-free small-batch inference (ensemble member `k`).
    pub(crate) fn host(&self, k: usize) -> HostMlp {
        let mut h = HostMlp { layers: Vec::new(), activation: self.activation, scratch: Vec::new() };
        h.refresh(self, k);
        h
    }
}

/// The parameters of an [`Mlp`] as plain vectors, in parameter order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct MlpState {
    pub(crate) values: Vec<Vec<f32>>,
}

#[derive(Debug, Clone)]
struct HostLayer {
    input: usize,
    output: usize,
    w: Vec<f32>,
    b: Vec<f32>,
    /// `(gain, bias)` of a layer norm.
    ln: Option<(Vec<f32>, Vec<f32>)>,
    hidden: bool,
}

/// A host-memory copy of one network for the act path: row-by-row inference into reused scratch
/// buffers, no tensor and no allocation per call.
#[derive(Debug, Clone)]
pub(crate) struct HostMlp {
    layers: Vec<HostLayer>,
    activation: Activation,
    scratch: Vec<f32>,
}

impl HostMlp {
    /// Copies member `k` of `mlp` into this mirror (reusing its buffers).
    pub(crate) fn refresh(&mut self, mlp: &Mlp, k: usize) {
        let offsets = mlp.param_offsets();
        self.layers.resize_with(mlp.layers.len(), || HostLayer {
            input: 0,
            output: 0,
            w: Vec::new(),
            b: Vec::new(),
            ln: None,
            hidden: false,
        });
        let slice_k = |t: &T3, dst: &mut Vec<f32>| {
            let [_, r, c] = t.dims();
            let part = t.clone().narrow(0, k, 1);
            dst.resize(r * c, 0.0);
            backend::copy_to(part, dst);
        };
        let mut widest = 0;
        for (l, shape) in mlp.layers.iter().enumerate() {
            let p = offsets[l];
            let hl = &mut self.layers[l];
            hl.input = shape.input;
            hl.output = shape.output;
            hl.hidden = shape.hidden;
            slice_k(&mlp.params[p], &mut hl.w);
            slice_k(&mlp.params[p + 1], &mut hl.b);
            if shape.layer_norm {
                let (mut g, mut be) = hl.ln.take().unwrap_or_default();
                slice_k(&mlp.params[p + 2], &mut g);
                slice_k(&mlp.params[p + 3], &mut be);
                hl.ln = Some((g, be));
            } else {
                hl.ln = None;
            }
            widest = widest.max(shape.output).max(shape.input);
        }
        self.scratch.resize(2 * widest, 0.0);
    }

    /// Evaluates one row: `x` (input width) -> `out` (output width).
    pub(crate) fn forward_row(&mut self, x: &[f32], out: &mut [f32]) {
        let widest = self.scratch.len() / 2;
        let (a, b) = self.scratch.split_at_mut(widest);
        a[..x.len()].copy_from_slice(x);
        let (mut cur, mut next) = (a, b);
        let n = self.layers.len();
        for (l, layer) in self.layers.iter().enumerate() {
            let y = &mut next[..layer.output];
            y.copy_from_slice(&layer.b);
            for (i, &xi) in cur[..layer.input].iter().enumerate() {
                let row = &layer.w[i * layer.output..(i + 1) * layer.output];
                for (yj, wj) in y.iter_mut().zip(row) {
                    *yj += xi * wj;
                }
            }
            if let Some((g, be)) = &layer.ln {
                let m = y.iter().sum::<f32>() / y.len() as f32;
                let var = y.iter().map(|v| (v - m) * (v - m)).sum::<f32>() / y.len() as f32;
                let inv = 1.0 / (var + LN_EPS).sqrt();
                for ((v, gj), bj) in y.iter_mut().zip(g).zip(be) {
                    *v = (*v - m) * inv * gj + bj;
                }
            }
            if layer.hidden {
                match self.activation {
                    Activation::Relu => y.iter_mut().for_each(|v| *v = v.max(0.0)),
                    Activation::Tanh => y.iter_mut().for_each(|v| *v = v.tanh()),
                    Activation::Identity => {}
                }
            }
            if l + 1 == n {
                out.copy_from_slice(y);
            }
            std::mem::swap(&mut cur, &mut next);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `L = sum(y * c)` for fixed `c`, in f64.
    fn loss(mlp: &Mlp, x: &[f32], xs: [usize; 3], c: &[f32]) -> f64 {
        let (y, _) = mlp.forward(backend::tensor(x, xs), false);
        backend::to_vec(&y).iter().zip(c).map(|(a, b)| f64::from(*a) * f64::from(*b)).sum()
    }

    fn check(cfg: MlpConfig, ensemble: usize, input_k: usize) {
        let mut rng = rsa_core::stream(7, "fd");
        let (n, din, dout) = (5, 3, 2);
        let mut mlp = cfg.init(din, dout, ensemble, &mut rng);
        let xs = [input_k, n, din];
        let x: Vec<f32> = (0..input_k * n * din).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
        let c: Vec<f32> = (0..ensemble * n * dout).map(|_| rsa_core::uniform(&mut rng, -1.0, 1.0)).collect();
        let (_, cache) = mlp.forward(backend::tensor(&x, xs), true);
        let dy = backend::tensor(&c, [ensemble, n, dout]);
        let (grads, dx) = mlp.backward(cache.expect("cache"), dy, true, true);
        let grads: Vec<Vec<f32>> = grads.iter().map(backend::to_vec).collect();
        let h = 1e-2f32;
        let base = mlp.state();
        let mut checked = 0;
        for (p, g) in grads.iter().enumerate() {
            for idx in (0..g.len()).step_by((g.len() / 7).max(1)) {
                let mut plus = base.clone();
                plus.values[p][idx] += h;
                mlp.load(&plus).expect("load");
                let lp = loss(&mlp, &x, xs, &c);
                let mut minus = base.clone();
                minus.values[p][idx] -= h;
                mlp.load(&minus).expect("load");
                let lm = loss(&mlp, &x, xs, &c);
                let fd = (lp - lm) / (2.0 * f64::from(h));
                let an = f64::from(g[idx]);
                assert!(
                    (fd - an).abs() <= 2e-3 + 2e-2 * fd.abs().max(an.abs()),
                    "param {p}[{idx}]: fd {fd} vs analytic {an}"
                );
                checked += 1;
            }
        }
        mlp.load(&base).expect("load");
        let dx = backend::to_vec(&dx.expect("dx"));
        // Input gradient: the ensemble's contributions add up when the input is shared.
        let dx_sum: Vec<f32> = if input_k == 1 && ensemble > 1 {
            (0..n * din).map(|i| (0..ensemble).map(|k| dx[k * n * din + i]).sum()).collect()
        } else {
            dx
        };
        for i in 0..x.len() {
            let mut xp = x.clone();
            xp[i] += h;
            let mut xm = x.clone();
            xm[i] -= h;
            let fd = (loss(&mlp, &xp, xs, &c) - loss(&mlp, &xm, xs, &c)) / (2.0 * f64::from(h));
            let an = f64::from(dx_sum[i]);
            assert!(
                (fd - an).abs() <= 2e-3 + 2e-2 * fd.abs().max(an.abs()),
                "input {i}: fd {fd} vs analytic {an}"
            );
        }
        assert!(checked > 10);
    }

    #[test]
    fn finite_differences_match_backward_tanh() {
        check(MlpConfig::new(vec![8, 6]).with_activation(Activation::Tanh), 1, 1);
    }

    #[test]
    fn finite_differences_match_backward_layer_norm_ensemble() {
        check(MlpConfig::new(vec![8, 6]).with_activation(Activation::Tanh).with_layer_norm(true), 2, 1);
    }

    #[test]
    fn finite_differences_match_backward_relu_ensemble_inputs() {
        check(MlpConfig::new(vec![16]), 2, 2);
    }

    #[test]
    fn host_mirror_matches_tensor_forward() {
        let mut rng = rsa_core::stream(3, "host");
        let cfg = MlpConfig::new(vec![16, 8]).with_layer_norm(true);
        let mlp = cfg.init(4, 3, 1, &mut rng);
        let x: Vec<f32> = (0..4).map(|i| i as f32 * 0.3 - 0.5).collect();
        let (y, _) = mlp.forward(backend::tensor(&x, [1, 1, 4]), false);
        let y = backend::to_vec(&y);
        let mut host = mlp.host(0);
        let mut out = vec![0.0; 3];
        host.forward_row(&x, &mut out);
        for (a, b) in y.iter().zip(&out) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }
}
