//! RSA and its ablations (`rsa-no-sie`, `rsa-no-sf`): one algorithm, different defaults.

use rsa_core::Agent;
use rsa_core::algorithms::rsa::{Rsa, RsaConfig, RsaParts};
use serde::{Deserialize, Serialize};

use crate::{BuildContext, PluginConfig, PluginError, Registry};

impl PluginConfig for RsaConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        RsaConfig::validate(self, section).map_err(core_to_plugin)
    }
}

/// Maps a core config error onto the plugin error naming the field.
pub(super) fn core_to_plugin(e: rsa_core::Error) -> PluginError {
    match e {
        rsa_core::Error::Config { field, value, allowed } => PluginError::Invalid { field, value, allowed },
        other => PluginError::build("algorithm", other),
    }
}

/// RSA without the state information estimator (goals and initial states uniform).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RsaNoSie(pub RsaConfig);
impl Default for RsaNoSie {
    fn default() -> Self {
        Self(RsaConfig { use_sie: false, ..RsaConfig::default() })
    }
}
impl PluginConfig for RsaNoSie {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        self.0.validate(section).map_err(core_to_plugin)
    }
}

/// RSA without successor features (no abort, no penalty).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RsaNoSf(pub RsaConfig);
impl Default for RsaNoSf {
    fn default() -> Self {
        Self(RsaConfig { use_sf: false, ..RsaConfig::default() })
    }
}
impl PluginConfig for RsaNoSf {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        self.0.validate(section).map_err(core_to_plugin)
    }
}

fn build(cfg: RsaConfig, ctx: &BuildContext<'_>, name: &str) -> Result<Box<dyn Agent>, PluginError> {
    let by = format!("algorithm {name}");
    let parts = RsaParts {
        forward: ctx.learner("forward_policy", &by)?,
        reset: ctx.learner("reset_policy", &by)?,
        estimator: ctx.estimator("estimator", &by)?,
        successor_features: ctx.successor_features("successor_features", &by)?,
        explorer: ctx.explorer("explorer", &by)?,
    };
    let agent = Rsa::new(cfg, ctx.task.clone(), parts, ctx.seed).map_err(core_to_plugin)?;
    Ok(Box::new(agent))
}

pub(super) fn register(r: &mut Registry) -> Result<(), PluginError> {
    r.add_algorithm::<RsaConfig>(
        "rsa",
        "RSA: informative-goal curriculum (I) + irreversibility detection (psi)",
        |c, ctx| build(RsaConfig { use_sie: true, use_sf: true, ..c }, ctx, "rsa"),
    )?;
    r.add_algorithm::<RsaNoSie>(
        "rsa-no-sie",
        "RSA ablation: goals and initial states uniform (no I band)",
        |c, ctx| build(RsaConfig { use_sie: false, ..c.0 }, ctx, "rsa-no-sie"),
    )?;
    r.add_algorithm::<RsaNoSf>(
        "rsa-no-sf",
        "RSA ablation: no successor features (no abort, no penalty)",
        |c, ctx| build(RsaConfig { use_sf: false, ..c.0 }, ctx, "rsa-no-sf"),
    )?;
    Ok(())
}
