//! Registering your own explorer by name and selecting it from TOML.
//!
//! Run with `cargo run -p rsa-plugins --example custom_explorer`.

use rsa_core::{Checkpoint, Explorer, ModelError, Stats};
use rsa_plugins::{ExperimentConfig, PluginConfig, PluginError, Registry};
use serde::{Deserialize, Serialize};

/// Parameters of the explorer: serde with defaults, unknown fields rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DistanceBonusConfig {
    /// Bonus scale (default: 1.0).
    pub scale: f32,
}

impl Default for DistanceBonusConfig {
    fn default() -> Self {
        Self { scale: 1.0 }
    }
}

impl PluginConfig for DistanceBonusConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        if self.scale > 0.0 {
            Ok(())
        } else {
            Err(PluginError::invalid(format!("{section}.scale"), self.scale, "a positive number"))
        }
    }
}

/// A bonus growing with the distance from the mean of the visited states.
#[derive(Debug, Clone)]
pub struct DistanceBonus {
    scale: f32,
    dim: usize,
    mean: Vec<f32>,
    n: f32,
}

impl Checkpoint for DistanceBonus {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        rsa_core::to_bytes(&(&self.mean, self.n))
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        (self.mean, self.n) = rsa_core::from_bytes(bytes)?;
        Ok(())
    }
}

impl Explorer for DistanceBonus {
    fn input_dim(&self) -> usize {
        self.dim
    }
    fn bonus(&mut self, states: &[f32], out: &mut [f32]) {
        for (s, o) in states.chunks_exact(self.dim).zip(out) {
            *o = self.scale * rsa_core::l2(s, &self.mean);
        }
    }
    fn update(&mut self, states: &[f32]) -> Result<Stats, ModelError> {
        for s in states.chunks_exact(self.dim) {
            self.n += 1.0;
            for (m, x) in self.mean.iter_mut().zip(s) {
                *m += (x - *m) / self.n;
            }
        }
        Ok(Stats::new())
    }
}

/// Registers `distance-bonus` in `registry`.
pub fn register(registry: &mut Registry) -> Result<(), PluginError> {
    registry.add_explorer::<DistanceBonusConfig>(
        "distance-bonus",
        "distance from the mean visited state",
        |cfg, ctx| {
            let dim = ctx.task.spec.state_dim;
            Ok(Box::new(DistanceBonus { scale: cfg.scale, dim, mean: vec![0.0; dim], n: 0.0 }))
        },
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut registry = Registry::with_builtins();
    register(&mut registry)?;
    let toml = r#"
        [task]
        kind = "toy-room"
        [algorithm]
        kind = "rsa-no-sie"
        t_forward = 20
        t_reset = 20
        [forward_policy]
        kind = "uniform"
        [reset_policy]
        kind = "uniform"
        [estimator]
        kind = "logistic-sie"
        [successor_features]
        kind = "linear-sf"
        [explorer]
        kind = "distance-bonus"
        scale = 2.0
    "#;
    match ExperimentConfig::load(toml, &["train.steps=200".into(), "train.eval_every=100".into()], &registry)
    {
        Ok(cfg) => {
            let mut exp = rsa_plugins::Experiment::build(&cfg, &registry, None, false)?;
            let summary = exp.trainer.run(&mut ())?;
            println!("trained {} steps with the distance-bonus explorer", summary.env_steps);
        }
        Err(e) => println!("config rejected: {e}"),
    }
    Ok(())
}
