//! Built-ins of rsa-models' neural family (host MLP kernel: SAC, MLP SIE, MLP SF, RND).

use rsa_models::neural::{MlpSfConfig, MlpSieConfig, RndConfig, SacConfig};

use super::linear::model_err;
use crate::{PluginConfig, PluginError, Registry};

impl PluginConfig for SacConfig {}
impl PluginConfig for MlpSieConfig {}
impl PluginConfig for MlpSfConfig {}
impl PluginConfig for RndConfig {}

pub(super) fn register(r: &mut Registry) -> Result<(), PluginError> {
    r.add_learner::<SacConfig>(
        "sac",
        "goal-conditioned SAC: tanh-Gaussian actor, twin critics, auto temperature",
        |c, ctx| {
            let s = &ctx.task.spec;
            Ok(Box::new(
                c.init(s.state_dim, s.goal_dim, s.action_dim, ctx.seed).map_err(|e| model_err("sac", e))?,
            ))
        },
    )?;
    r.add_estimator::<MlpSieConfig>(
        "mlp-sie",
        "MLP I(s, g) with sigmoid output, binary cross-entropy (Eq. 3)",
        |c, ctx| {
            let s = &ctx.task.spec;
            Ok(Box::new(c.init(s.state_dim, s.goal_dim, ctx.seed).map_err(|e| model_err("estimator", e))?))
        },
    )?;
    r.add_successor_features::<MlpSfConfig>(
        "mlp-sf",
        "MLP psi(s, a) by TD with a target network (Eq. 4)",
        |c, ctx| {
            let s = &ctx.task.spec;
            Ok(Box::new(
                c.init(s.state_dim, s.action_dim, ctx.seed)
                    .map_err(|e| model_err("successor_features", e))?,
            ))
        },
    )?;
    r.add_explorer::<RndConfig>(
        "rnd",
        "random network distillation, bonus normalised by a running std",
        |c, ctx| {
            Ok(Box::new(c.init(ctx.task.spec.state_dim, ctx.seed).map_err(|e| model_err("explorer", e))?))
        },
    )?;
    Ok(())
}
