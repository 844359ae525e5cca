//! The serialisable choice of feature map (`kind = "rbf_grid" | "random_fourier" | "polynomial" |
//! "identity" | "pair" | "blocks"`) and its validation.

use rsa_core::{FeatureMap, ModelError, Rng};
use serde::{Deserialize, Serialize};

use super::blocks::{Block, Blocks};
use super::pair_features::{PAIR_MAX_GOAL_DIM, PairBlocks, PairFeatures};
use super::rbf_grid::{RBF_MAX_CENTRES, RBF_MAX_DIM};
use super::util::invalid;
use super::{Identity, Polynomial, RandomFourier, RbfGrid, Selected};

/// Largest feature dimension any map may produce (keeps `d x d` solves sane).
pub const MAX_FEATURES: usize = 8192;

/// Which fixed feature map to use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FeatureMapConfig {
    /// Gaussian RBFs on a grid over a box ([`RbfGrid`]).
    RbfGrid(RbfGridConfig),
    /// Seeded random Fourier features ([`RandomFourier`]).
    RandomFourier(RandomFourierConfig),
    /// Monomials up to a degree ([`Polynomial`]).
    Polynomial(PolynomialConfig),
    /// The input itself, optionally with a bias ([`Identity`]).
    Identity(IdentityConfig),
    /// Features of a `(state, goal)` pair ([`PairFeatures`]); input rows are `[s, g]`.
    Pair(PairConfig),
    /// Concatenated blocks, each a map of chosen coordinates, optionally times a map of others
    /// ([`Blocks`]).
    Blocks(BlocksConfig),
}

/// Parameters of [`Blocks`]: e.g. for `psi(s, a)` on the point maze's `[x, y, vx, vy, ax, ay]`,
/// a fine RBF grid of the position plus a coarse one times `(vx, vy, ax, ay)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlocksConfig {
    /// The blocks, concatenated in order.
    pub blocks: Vec<BlockConfig>,
}

/// One block of a [`BlocksConfig`]: `map(x[indices])`, optionally `(x) times.map(x[times.indices])`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockConfig {
    /// Input coordinates the block's map sees.
    pub indices: Vec<usize>,
    /// The block's map (any kind but `pair` and `blocks`).
    pub map: Box<FeatureMapConfig>,
    /// A factor: the block is the tensor product of both maps (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times: Option<FactorConfig>,
}

/// The factor of a product [`BlockConfig`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FactorConfig {
    /// Input coordinates the factor's map sees (default: every coordinate the block's own map
    /// does not see, e.g. velocity and action beside a position grid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub indices: Option<Vec<usize>>,
    /// The factor's map (any kind but `pair` and `blocks`).
    pub map: Box<FeatureMapConfig>,
}

impl Default for FeatureMapConfig {
    /// `identity` with a bias.
    fn default() -> Self {
        FeatureMapConfig::Identity(IdentityConfig::default())
    }
}

/// Parameters of [`RbfGrid`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RbfGridConfig {
    /// Lower corner of the box (default: empty, i.e. the task's bounds of the coordinates the
    /// grid sees, filled in when the model is built for a task; see
    /// [`FeatureMapConfig::resolve_box`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub low: Vec<f32>,
    /// Upper corner of the box (default: empty, the task's bounds).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub high: Vec<f32>,
    /// Centres per dimension, placed at cell centres (default: `[5, 3]`, one per maze cell).
    pub centres: Vec<usize>,
    /// Gaussian sigma in units of the centre spacing (default: 0.6).
    pub width: f32,
    /// Normalise each row to sum to one (default: true).
    pub normalize: bool,
}

impl Default for RbfGridConfig {
    fn default() -> Self {
        Self { low: vec![], high: vec![], centres: vec![5, 3], width: 0.6, normalize: true }
    }
}

impl FactorConfig {
    /// The coordinates the factor sees in an input of `input_dim`, beside a block on `block`.
    pub fn indices_for(&self, block: &[usize], input_dim: usize) -> Vec<usize> {
        match &self.indices {
            Some(i) => i.clone(),
            None => (0..input_dim).filter(|j| !block.contains(j)).collect(),
        }
    }
}

impl RbfGridConfig {
    /// A grid over the box `[low, high]` with `centres` per dimension, other fields default.
    pub fn over(low: &[f32], high: &[f32], centres: &[usize]) -> Self {
        Self { low: low.to_vec(), high: high.to_vec(), centres: centres.to_vec(), ..Self::default() }
    }
}

/// Parameters of [`RandomFourier`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomFourierConfig {
    /// Number of features (default: 256).
    pub n_features: usize,
    /// Kernel lengthscale in input units (default: 1.0).
    pub lengthscale: f32,
}

impl Default for RandomFourierConfig {
    fn default() -> Self {
        Self { n_features: 256, lengthscale: 1.0 }
    }
}

/// Parameters of [`Polynomial`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PolynomialConfig {
    /// Highest total degree (default: 2).
    pub degree: u32,
}

impl Default for PolynomialConfig {
    fn default() -> Self {
        Self { degree: 2 }
    }
}

/// Parameters of [`Identity`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentityConfig {
    /// Append a constant 1 (default: true).
    pub bias: bool,
}

impl Default for IdentityConfig {
    fn default() -> Self {
        Self { bias: true }
    }
}

/// Parameters of [`PairFeatures`] for `I(s, g)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PairConfig {
    /// Coordinates of `s` that form `m(s)`, the achieved goal (default: `[0, 1]`, the position of
    /// a `[x, y, vx, vy]` state). Its length must equal the goal dimension.
    pub state_indices: Vec<usize>,
    /// Map applied to `m(s)` and to `g` (default: `rbf_grid` with one centre per cell of the
    /// 5 x 3 point maze).
    pub base: Box<FeatureMapConfig>,
    /// Emit a constant 1 (default: true).
    pub bias: bool,
    /// Emit `f(m(s))` and `f(g)` (default: true).
    pub marginals: bool,
    /// Emit the tensor product `f(m(s)) (x) f(g)` (default: true). This is what lets a linear
    /// model separate reachable from unreachable pairs in a maze.
    pub product: bool,
    /// Optional map of `m(s) - g` (default: none).
    pub difference: Option<Box<FeatureMapConfig>>,
}

impl Default for PairConfig {
    /// `1 + 15 + 15 + 225 = 256` features for the point maze.
    fn default() -> Self {
        Self {
            state_indices: vec![0, 1],
            base: Box::new(FeatureMapConfig::RbfGrid(RbfGridConfig::default())),
            bias: true,
            marginals: true,
            product: true,
            difference: None,
        }
    }
}

impl PairConfig {
    /// Checks the config against the state and goal dimensions; `field` is this config's path.
    pub fn validate(&self, state_dim: usize, goal_dim: usize, field: &str) -> Result<(), ModelError> {
        if self.state_indices.len() != goal_dim {
            return Err(invalid(
                &format!("{field}.state_indices"),
                &self.state_indices,
                &format!("exactly goal_dim = {goal_dim} indices, each < state_dim = {state_dim}"),
            ));
        }
        if let Some(&bad) = self.state_indices.iter().find(|&&i| i >= state_dim) {
            return Err(invalid(
                &format!("{field}.state_indices"),
                bad,
                &format!("indices < state_dim = {state_dim}"),
            ));
        }
        if goal_dim == 0 || goal_dim > PAIR_MAX_GOAL_DIM {
            return Err(invalid("goal_dim", goal_dim, &format!("1..={PAIR_MAX_GOAL_DIM}")));
        }
        if matches!(*self.base, FeatureMapConfig::Pair(_)) {
            return Err(invalid(
                &format!("{field}.base.kind"),
                "pair",
                "rbf_grid, random_fourier, polynomial or identity",
            ));
        }
        self.base.validate(goal_dim, &format!("{field}.base"))?;
        if let Some(d) = &self.difference {
            if matches!(**d, FeatureMapConfig::Pair(_)) {
                return Err(invalid(&format!("{field}.difference.kind"), "pair", "a non-pair map"));
            }
            d.validate(goal_dim, &format!("{field}.difference"))?;
        }
        let out = self.output_dim(goal_dim);
        if out == 0 || out > MAX_FEATURES {
            return Err(invalid(
                field,
                out,
                &format!("between 1 and {MAX_FEATURES} output features in total"),
            ));
        }
        Ok(())
    }

    /// Number of features produced.
    pub fn output_dim(&self, goal_dim: usize) -> usize {
        let k = self.base.output_dim(goal_dim);
        usize::from(self.bias)
            + if self.marginals { 2 * k } else { 0 }
            + if self.product { k.saturating_mul(k) } else { 0 }
            + self.difference.as_ref().map_or(0, |d| d.output_dim(goal_dim))
    }

    /// Builds the map, drawing any random parameters from `rng`.
    pub fn build(
        &self,
        state_dim: usize,
        goal_dim: usize,
        rng: &mut Rng,
    ) -> Result<PairFeatures, ModelError> {
        self.validate(state_dim, goal_dim, "features")?;
        let base = self.base.build(goal_dim, rng)?;
        let difference = match &self.difference {
            Some(d) => Some(d.build(goal_dim, rng)?),
            None => None,
        };
        let blocks = PairBlocks { bias: self.bias, marginals: self.marginals, product: self.product };
        Ok(PairFeatures::new(state_dim, self.state_indices.clone(), base, difference, blocks))
    }
}

impl FeatureMapConfig {
    /// The registered kind name.
    pub fn kind(&self) -> &'static str {
        match self {
            FeatureMapConfig::RbfGrid(_) => "rbf_grid",
            FeatureMapConfig::RandomFourier(_) => "random_fourier",
            FeatureMapConfig::Polynomial(_) => "polynomial",
            FeatureMapConfig::Identity(_) => "identity",
            FeatureMapConfig::Pair(_) => "pair",
            FeatureMapConfig::Blocks(_) => "blocks",
        }
    }

    /// Number of features for `input_dim` inputs (for `pair`, inputs are `[s, g]` with
    /// `goal_dim = state_indices.len()`).
    pub fn output_dim(&self, input_dim: usize) -> usize {
        match self {
            FeatureMapConfig::RbfGrid(c) => c.centres.iter().fold(1usize, |a, &b| a.saturating_mul(b)),
            FeatureMapConfig::RandomFourier(c) => c.n_features,
            FeatureMapConfig::Polynomial(c) => Polynomial::count(input_dim, c.degree),
            FeatureMapConfig::Identity(c) => input_dim + usize::from(c.bias),
            FeatureMapConfig::Pair(c) => c.output_dim(c.state_indices.len()),
            FeatureMapConfig::Blocks(c) => c
                .blocks
                .iter()
                .map(|b| {
                    let f = b.map.output_dim(b.indices.len());
                    let h = b
                        .times
                        .as_ref()
                        .map_or(1, |t| t.map.output_dim(t.indices_for(&b.indices, input_dim).len()));
                    f.saturating_mul(h)
                })
                .fold(0usize, usize::saturating_add),
        }
    }

    /// Checks the parameters for `input_dim` inputs. `field` is the config path used in errors
    /// (e.g. `features`).
    pub fn validate(&self, input_dim: usize, field: &str) -> Result<(), ModelError> {
        if input_dim == 0 {
            return Err(invalid(&format!("{field} input_dim"), 0, "at least 1 input"));
        }
        match self {
            FeatureMapConfig::RbfGrid(c) => {
                if input_dim > RBF_MAX_DIM {
                    return Err(invalid(
                        &format!("{field}.kind"),
                        "rbf_grid",
                        &format!(
                            "rbf_grid supports at most {RBF_MAX_DIM} inputs, got {input_dim}; select fewer or use random_fourier"
                        ),
                    ));
                }
                if c.low.is_empty() && c.high.is_empty() {
                    return Err(invalid(
                        &format!("{field}.low"),
                        "[]",
                        &format!(
                            "a box of {input_dim} values: it is the task's bounds when the model is built \
                             for a task (the registry does that), else set low and high"
                        ),
                    ));
                }
                for (name, len) in
                    [("low", c.low.len()), ("high", c.high.len()), ("centres", c.centres.len())]
                {
                    if len != input_dim {
                        return Err(invalid(
                            &format!("{field}.{name}"),
                            len,
                            &format!("length = input_dim = {input_dim}"),
                        ));
                    }
                }
                if let Some(d) = (0..input_dim)
                    .find(|&d| !(c.low[d].is_finite() && c.high[d].is_finite() && c.low[d] < c.high[d]))
                {
                    return Err(invalid(
                        &format!("{field}.high"),
                        (c.low[d], c.high[d]),
                        "finite with low < high in every dimension",
                    ));
                }
                if let Some(&bad) = c.centres.iter().find(|&&k| !(1..=RBF_MAX_CENTRES).contains(&k)) {
                    return Err(invalid(
                        &format!("{field}.centres"),
                        bad,
                        &format!("1..={RBF_MAX_CENTRES} per dimension"),
                    ));
                }
                if !(c.width.is_finite() && c.width > 0.0) {
                    return Err(invalid(
                        &format!("{field}.width"),
                        c.width,
                        "a positive finite number (sigma / spacing)",
                    ));
                }
            }
            FeatureMapConfig::RandomFourier(c) => {
                if c.n_features == 0 {
                    return Err(invalid(&format!("{field}.n_features"), 0, &format!("1..={MAX_FEATURES}")));
                }
                if !(c.lengthscale.is_finite() && c.lengthscale > 0.0) {
                    return Err(invalid(
                        &format!("{field}.lengthscale"),
                        c.lengthscale,
                        "a positive finite number",
                    ));
                }
            }
            FeatureMapConfig::Polynomial(c) => {
                if c.degree > 8 {
                    return Err(invalid(&format!("{field}.degree"), c.degree, "0..=8"));
                }
            }
            FeatureMapConfig::Identity(_) => {}
            FeatureMapConfig::Blocks(c) => {
                if c.blocks.is_empty() {
                    return Err(invalid(&format!("{field}.blocks"), "[]", "at least one block"));
                }
                for (i, b) in c.blocks.iter().enumerate() {
                    let parts = std::iter::once((format!("{field}.blocks[{i}]"), b.indices.clone(), &b.map))
                        .chain(b.times.iter().map(|t| {
                            (
                                format!("{field}.blocks[{i}].times"),
                                t.indices_for(&b.indices, input_dim),
                                &t.map,
                            )
                        }));
                    for (path, indices, map) in parts {
                        if indices.is_empty() || indices.len() > super::MAX_SELECTED {
                            return Err(invalid(
                                &format!("{path}.indices"),
                                format!("{indices:?}"),
                                &format!("1..={} indices into the input", super::MAX_SELECTED),
                            ));
                        }
                        if let Some(&bad) = indices.iter().find(|&&j| j >= input_dim) {
                            return Err(invalid(
                                &format!("{path}.indices"),
                                bad,
                                &format!("indices < input_dim = {input_dim}"),
                            ));
                        }
                        if matches!(**map, FeatureMapConfig::Pair(_) | FeatureMapConfig::Blocks(_)) {
                            return Err(invalid(
                                &format!("{path}.map.kind"),
                                map.kind(),
                                "rbf_grid, random_fourier, polynomial or identity",
                            ));
                        }
                        map.validate(indices.len(), &format!("{path}.map"))?;
                    }
                }
            }
            FeatureMapConfig::Pair(c) => {
                let gd = c.state_indices.len();
                if input_dim <= gd {
                    return Err(invalid(
                        &format!("{field}.state_indices"),
                        gd,
                        "fewer indices than input_dim (inputs are [s, g])",
                    ));
                }
                return c.validate(input_dim - gd, gd, field);
            }
        }
        let out = self.output_dim(input_dim);
        if out > MAX_FEATURES {
            return Err(invalid(field, out, &format!("at most {MAX_FEATURES} output features")));
        }
        Ok(())
    }

    /// Builds the map for `input_dim` inputs, drawing random parameters from `rng`.
    pub fn build(&self, input_dim: usize, rng: &mut Rng) -> Result<Box<dyn FeatureMap>, ModelError> {
        self.validate(input_dim, "features")?;
        Ok(match self {
            FeatureMapConfig::RbfGrid(c) => {
                Box::new(RbfGrid::new(&c.low, &c.high, &c.centres, c.width, c.normalize))
            }
            FeatureMapConfig::RandomFourier(c) => {
                Box::new(RandomFourier::new(input_dim, c.n_features, c.lengthscale, rng))
            }
            FeatureMapConfig::Polynomial(c) => Box::new(Polynomial::new(input_dim, c.degree)),
            FeatureMapConfig::Identity(c) => Box::new(Identity::new(input_dim, c.bias)),
            FeatureMapConfig::Pair(c) => {
                let gd = c.state_indices.len();
                Box::new(c.build(input_dim - gd, gd, rng)?)
            }
            FeatureMapConfig::Blocks(c) => {
                let mut blocks = Vec::with_capacity(c.blocks.len());
                for b in &c.blocks {
                    let map = Selected::new(input_dim, b.indices.clone(), b.map.build(b.indices.len(), rng)?);
                    let times = match &b.times {
                        Some(t) => {
                            let idx = t.indices_for(&b.indices, input_dim);
                            let n = idx.len();
                            Some(Selected::new(input_dim, idx, t.map.build(n, rng)?))
                        }
                        None => None,
                    };
                    blocks.push(Block { map, times });
                }
                Box::new(Blocks::new(input_dim, blocks))
            }
        })
    }

    /// Builds the map from a seed (stream `linear/feature_map`).
    pub fn init(&self, input_dim: usize, seed: u64) -> Result<Box<dyn FeatureMap>, ModelError> {
        self.build(input_dim, &mut rsa_core::stream(seed, "linear/feature_map"))
    }
}
