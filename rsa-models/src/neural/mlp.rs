//! The shape of a multi-layer perceptron ([`MlpConfig`]), its initial draws and its parameters as
//! plain vectors ([`MlpState`], the checkpoint form); the network itself is
//! [`super::host_mlp::HostMlp`].

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::activation::Activation;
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

    /// Draws the initial parameters of `ensemble` networks `input -> hidden.. -> output` from
    /// `rng` (PyTorch's default Linear init: uniform in `+-1/sqrt(fan_in)`).
    pub(crate) fn draw(&self, input: usize, output: usize, ensemble: usize, rng: &mut Rng) -> DrawnParams {
        assert!(input > 0 && output > 0 && ensemble > 0, "mlp: sizes must be positive");
        let mut widths = vec![input];
        widths.extend_from_slice(&self.hidden);
        widths.push(output);
        let n_layers = widths.len() - 1;
        let mut drawn = DrawnParams { values: Vec::new(), layers: Vec::with_capacity(n_layers) };
        for l in 0..n_layers {
            let (i, o) = (widths[l], widths[l + 1]);
            let last = l + 1 == n_layers;
            let bound = (1.0 / i as f32).sqrt();
            let mut w = vec![0.0; ensemble * i * o];
            let mut b = vec![0.0; ensemble * o];
            for v in w.iter_mut().chain(b.iter_mut()) {
                *v = bound * (2.0 * rng.random::<f32>() - 1.0);
            }
            drawn.values.push(w);
            drawn.values.push(b);
            let ln = self.layer_norm && !last;
            if ln {
                drawn.values.push(vec![1.0; ensemble * o]);
                drawn.values.push(vec![0.0; ensemble * o]);
            }
            drawn.layers.push(LayerShape { input: i, output: o, layer_norm: ln, hidden: !last });
        }
        drawn
    }
}

/// Freshly drawn parameters: values in parameter order, and the layer shapes.
pub(crate) struct DrawnParams {
    pub(crate) values: Vec<Vec<f32>>,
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

/// Variance offset of the layer norms.
pub(crate) const LN_EPS: f32 = 1e-5;

/// The parameters of an MLP as plain vectors, in parameter order (`[K, in, out]` weights and
/// `[K, 1, out]` biases, plus layer-norm gains and biases, layer by layer).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct MlpState {
    pub(crate) values: Vec<Vec<f32>>,
}
