//! Configuration of [`LinearRnd`](super::LinearRnd): random network distillation with a fixed
//! random-feature target and a ridge-regression predictor.

use rsa_core::ModelError;
use serde::{Deserialize, Serialize};

use super::linear_sf_config::validate_indices;
use super::util::invalid;
use super::{FeatureMapConfig, LinearRnd, RandomFourierConfig};

/// Parameters of [`LinearRnd`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinearRndConfig {
    /// Coordinates of the input used; `None` = all (default: none, i.e. the whole state).
    pub input_indices: Option<Vec<usize>>,
    /// Predictor features (default: 256 random Fourier features, lengthscale 0.5).
    pub features: FeatureMapConfig,
    /// Outputs of the random target `t(x) = cos(W x + b)` (default: 16).
    pub target_dim: usize,
    /// Lengthscale of the target's frequencies `W ~ N(0, I / l^2)` (default: 0.5).
    pub target_lengthscale: f32,
    /// Ridge on the summed Gram matrix (default: 1.0): an unvisited direction keeps its prior
    /// prediction 0 until about `ridge` worth of samples cover it.
    pub ridge: f64,
    /// Solve the predictor on every `solve_every`-th update (default: 10; the first always solves).
    pub solve_every: usize,
    /// Multiply the accumulated statistics by this before each update, `1.0` = never forget
    /// (default: 1.0).
    pub forgetting: f64,
}

impl Default for LinearRndConfig {
    fn default() -> Self {
        Self {
            input_indices: None,
            features: FeatureMapConfig::RandomFourier(RandomFourierConfig {
                n_features: 256,
                lengthscale: 0.5,
            }),
            target_dim: 16,
            target_lengthscale: 0.5,
            ridge: 1.0,
            solve_every: 10,
            forgetting: 1.0,
        }
    }
}

impl LinearRndConfig {
    /// Number of inputs the feature maps see.
    pub(crate) fn map_input_dim(&self, input_dim: usize) -> usize {
        self.input_indices.as_ref().map_or(input_dim, Vec::len)
    }

    /// Checks every field for the given input length.
    pub fn validate(&self, input_dim: usize) -> Result<(), ModelError> {
        if input_dim == 0 {
            return Err(invalid("input_dim", 0, "at least 1"));
        }
        validate_indices(self.input_indices.as_deref(), input_dim, "input_indices", "the input")?;
        if matches!(self.features, FeatureMapConfig::Pair(_)) {
            return Err(invalid("features.kind", "pair", "rbf_grid, random_fourier, polynomial or identity"));
        }
        self.features.validate(self.map_input_dim(input_dim), "features")?;
        if self.target_dim == 0 || self.target_dim > 1024 {
            return Err(invalid("target_dim", self.target_dim, "1..=1024"));
        }
        if !(self.target_lengthscale.is_finite() && self.target_lengthscale > 0.0) {
            return Err(invalid("target_lengthscale", self.target_lengthscale, "a positive finite number"));
        }
        if !(self.ridge.is_finite() && self.ridge > 0.0) {
            return Err(invalid("ridge", self.ridge, "a positive finite number"));
        }
        if self.solve_every == 0 {
            return Err(invalid("solve_every", 0, "at least 1"));
        }
        if !(self.forgetting.is_finite() && self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return Err(invalid("forgetting", self.forgetting, "0 < forgetting <= 1"));
        }
        Ok(())
    }

    /// Validates and builds the explorer; `seed` drives the target and any random features.
    pub fn init(&self, input_dim: usize, seed: u64) -> Result<LinearRnd, ModelError> {
        self.validate(input_dim)?;
        LinearRnd::new(self.clone(), input_dim, seed)
    }
}
