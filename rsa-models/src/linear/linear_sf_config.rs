//! Configuration of [`LinearSf`](super::LinearSf): LSTD(0) successor features of the reset policy.

use rsa_core::ModelError;
use serde::{Deserialize, Serialize};

use super::selected::MAX_SELECTED;
use super::util::invalid;
use super::{
    BlockConfig, BlocksConfig, FactorConfig, FeatureMapConfig, IdentityConfig, LinearSf, RbfGridConfig,
};

/// How the LSTD statistics follow the changing reset policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LstdMemory {
    /// Solve from scratch on the most recent `len` transitions at each update (asks for a window).
    Window {
        /// Window length in transitions.
        len: usize,
    },
    /// Keep exponentially forgotten statistics, `A <- factor A + (1 - factor) A_batch`, fed with
    /// minibatches of `batch_size` transitions.
    Forgetting {
        /// Forgetting factor in `[0, 1)`.
        factor: f64,
        /// Minibatch size asked for.
        batch_size: usize,
    },
}

/// Parameters of [`LinearSf`]. The default is `psi(s, a)` as in Eq. 4 over the whole `[s, a]`,
/// with features of the position and the velocity: normalised RBFs of the position `(x, y)`
/// (coordinates 0 and 1, `m(s)` of the maze and arena tasks) on a 20 x 12 grid over the task's
/// bounds (0.25 m spacing on the 5 x 3 m point maze, fine enough to resolve its 0.6 m pits), plus
/// a 10 x 6 grid of the position times the other state coordinates (the velocity), so that per
/// region `psi` is a linear function of where the agent is heading: 240 + 60 x 2 = 360 features on
/// the point maze. The action has no features of its own by default: measured, a per-region
/// action term lowered psi's trap AUC (docs/results.md), since in a trap the action does nothing
/// while on the floor it matters; add a block for it in config to try.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinearSfConfig {
    /// Discount factor (default: 0.99).
    pub gamma: f64,
    /// Coordinates of `[s, a]` fed to the feature map; `None` = all (default: all).
    pub input_indices: Option<Vec<usize>>,
    /// Feature map of the selected coordinates (default: `blocks`, see above; boxes from the task).
    pub features: FeatureMapConfig,
    /// Ridge added to the (averaged) LSTD matrix (default: 1e-8). Keep it small: the matrix's
    /// eigenvalues scale like `(1 - gamma) x` a feature's share of the data (1e-5 for a rarely
    /// visited trap cell at gamma 0.99), and a larger ridge pulls such cells back to `psi_bar`.
    pub ridge: f64,
    /// Window or forgetting (default: window of 20000 transitions).
    pub memory: LstdMemory,
    /// Solve on every `solve_every`-th update call, skipping the others (default: 1).
    pub solve_every: usize,
    /// Predict `psi_bar + w . f` where `psi_bar = mean(phi) / (1 - gamma)`, so regions the data
    /// never covered fall back to the average instead of 0 (which would read as "irreversible")
    /// (default: true).
    pub shrink_to_mean: bool,
}

impl Default for LinearSfConfig {
    fn default() -> Self {
        Self {
            gamma: 0.99,
            input_indices: None,
            features: FeatureMapConfig::Blocks(BlocksConfig {
                blocks: vec![
                    BlockConfig {
                        indices: vec![0, 1],
                        map: Box::new(FeatureMapConfig::RbfGrid(RbfGridConfig {
                            centres: vec![20, 12],
                            ..RbfGridConfig::default()
                        })),
                        times: None,
                    },
                    BlockConfig {
                        indices: vec![0, 1],
                        map: Box::new(FeatureMapConfig::RbfGrid(RbfGridConfig {
                            centres: vec![10, 6],
                            ..RbfGridConfig::default()
                        })),
                        times: Some(FactorConfig {
                            indices: None,
                            map: Box::new(FeatureMapConfig::Identity(IdentityConfig { bias: false })),
                        }),
                    },
                ],
            }),
            ridge: 1e-8,
            memory: LstdMemory::Window { len: 20_000 },
            solve_every: 1,
            shrink_to_mean: true,
        }
    }
}

impl LinearSfConfig {
    /// Number of inputs the feature map sees.
    pub(crate) fn map_input_dim(&self, state_dim: usize, action_dim: usize) -> usize {
        self.input_indices.as_ref().map_or(state_dim + action_dim, Vec::len)
    }

    /// Checks every field for the given dimensions.
    pub fn validate(&self, state_dim: usize, action_dim: usize) -> Result<(), ModelError> {
        if state_dim == 0 {
            return Err(invalid("state_dim", 0, "at least 1"));
        }
        if !(self.gamma.is_finite() && (0.0..1.0).contains(&self.gamma)) {
            return Err(invalid("gamma", self.gamma, "0 <= gamma < 1"));
        }
        validate_indices(self.input_indices.as_deref(), state_dim + action_dim, "input_indices", "[s, a]")?;
        if matches!(self.features, FeatureMapConfig::Pair(_)) {
            return Err(invalid("features.kind", "pair", "rbf_grid, random_fourier, polynomial or identity"));
        }
        self.features.validate(self.map_input_dim(state_dim, action_dim), "features")?;
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return Err(invalid("ridge", self.ridge, "a finite number >= 0"));
        }
        match self.memory {
            LstdMemory::Window { len: 0 } => return Err(invalid("memory.len", 0, "at least 1 transition")),
            LstdMemory::Forgetting { factor, batch_size } => {
                if !(factor.is_finite() && (0.0..1.0).contains(&factor)) {
                    return Err(invalid("memory.factor", factor, "0 <= factor < 1"));
                }
                if batch_size == 0 {
                    return Err(invalid("memory.batch_size", 0, "at least 1"));
                }
            }
            LstdMemory::Window { .. } => {}
        }
        if self.solve_every == 0 {
            return Err(invalid("solve_every", 0, "at least 1 (1 = solve on every update)"));
        }
        Ok(())
    }

    /// Validates and builds the model; `seed` drives any random features.
    pub fn init(&self, state_dim: usize, action_dim: usize, seed: u64) -> Result<LinearSf, ModelError> {
        let cfg = self.with_state_factors(state_dim);
        cfg.validate(state_dim, action_dim)?;
        LinearSf::new(cfg, state_dim, action_dim, seed)
    }

    /// With `input_indices = None` (the whole `[s, a]`), a block factor whose `indices` are left
    /// out sees the state coordinates its block does not (the velocity beside a position grid);
    /// a block left with none (a state that is only a position) is dropped, so the same default
    /// serves tasks with and without velocity.
    fn with_state_factors(&self, state_dim: usize) -> Self {
        let mut cfg = self.clone();
        if cfg.input_indices.is_none()
            && let FeatureMapConfig::Blocks(b) = &mut cfg.features
        {
            b.blocks.retain_mut(|block| match &mut block.times {
                Some(t) if t.indices.is_none() => {
                    let rest: Vec<usize> = (0..state_dim).filter(|j| !block.indices.contains(j)).collect();
                    let keep = !rest.is_empty();
                    t.indices = Some(rest);
                    keep
                }
                _ => true,
            });
        }
        cfg
    }
}

/// Checks optional input indices against the input length.
pub(crate) fn validate_indices(
    indices: Option<&[usize]>,
    len: usize,
    field: &str,
    what: &str,
) -> Result<(), ModelError> {
    if let Some(idx) = indices {
        if idx.is_empty() || idx.len() > MAX_SELECTED {
            return Err(invalid(
                field,
                idx,
                &format!("1..={MAX_SELECTED} indices into {what} (length {len}), or omit it for all"),
            ));
        }
        if let Some(&bad) = idx.iter().find(|&&i| i >= len) {
            return Err(invalid(field, bad, &format!("indices < {len} (the length of {what})")));
        }
    }
    Ok(())
}
