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
        let drawn = self.draw(input, output, ensemble, out_scale, rng);
        let params =
            drawn.values.into_iter().zip(drawn.shapes).map(|(v, s)| backend::tensor_from_vec(v, s)).collect();
        Mlp { params, layers: drawn.layers, activation: self.activation }
    }

    /// Draws the initial parameters of `ensemble` networks `input -> hidden.. -> output` (the
    /// burn [`Mlp`] and the host [`super::host_mlp::HostMlp`] start from the same draws).
    pub(crate) fn draw(
        &self,
        input: usize,
        output: usize,
        ensemble: usize,
        out_scale: f32,
        rng: &mut Rng,
    ) -> DrawnParams {
        assert!(input > 0 && output > 0 && ensemble > 0, "mlp: sizes must be positive");
        let mut widths = vec![input];
        widths.extend_from_slice(&self.hidden);
        widths.push(output);
        let n_layers = widths.len() - 1;
        let mut drawn =
            DrawnParams { values: Vec::new(), shapes: Vec::new(), layers: Vec::with_capacity(n_layers) };
        for l in 0..n_layers {
            let (i, o) = (widths[l], widths[l + 1]);
            let last = l + 1 == n_layers;
            let bound = (1.0 / i as f32).sqrt() * if last { out_scale } else { 1.0 };
            let mut w = vec![0.0; ensemble * i * o];
            let mut b = vec![0.0; ensemble * o];
            for v in w.iter_mut().chain(b.iter_mut()) {
                *v = bound * (2.0 * rng.random::<f32>() - 1.0);
            }
            drawn.values.push(w);
            drawn.shapes.push([ensemble, i, o]);
            drawn.values.push(b);
            drawn.shapes.push([ensemble, 1, o]);
            let ln = self.layer_norm && !last;
            if ln {
                drawn.values.push(vec![1.0; ensemble * o]);
                drawn.shapes.push([ensemble, 1, o]);
                drawn.values.push(vec![0.0; ensemble * o]);
                drawn.shapes.push([ensemble, 1, o]);
            }
            drawn.layers.push(LayerShape { input: i, output: o, layer_norm: ln, hidden: !last });
        }
        drawn
    }
}

/// Freshly drawn parameters: values and shapes in parameter order, and the layer shapes.
pub(crate) struct DrawnParams {
    pub(crate) values: Vec<Vec<f32>>,
    pub(crate) shapes: Vec<[usize; 3]>,
    pub(crate) layers: Vec<LayerShape>,
}

/// One linear layer of an MLP and what follows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LayerShape {
    /// Input width.
    pub(crate) input: usize,
    /// Output width.
    pub(crate) output: usize,
    /// Layer norm (gain and bias parameters) before the activation.
    pub(crate) layer_norm: bool,
    /// A hidden layer (activation applied); false for the output layer.
    pub(crate) hidden: bool,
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

/// Variance offset of the layer norms.
pub(crate) const LN_EPS: f32 = 1e-5;

impl Mlp {
    /// The parameter tensors, in a fixed order.
    pub(crate) fn params(&self) -> &[T3] {
        &self.params
    }

    /// Mutable parameter tensors (optimiser steps, Polyak averaging).
    pub(crate) fn params_mut(&mut self) -> &mut [T3] {
        &mut self.params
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
}

/// The parameters of an [`Mlp`] as plain vectors, in parameter order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct MlpState {
    pub(crate) values: Vec<Vec<f32>>,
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
}
