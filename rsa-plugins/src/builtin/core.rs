//! Built-ins of rsa-core: the toy room task, the uniform policy, the count explorer and the
//! reset-free algorithms.

use rsa_core::algorithms::{Episodic, EpisodicConfig, RandomGoals, RandomGoalsConfig};
use rsa_core::builtin::{CountExplorerConfig, PointRoomConfig, PointRoomFactory, UniformPolicyConfig};
use rsa_core::{EnvFactory, stream};

use crate::{PluginConfig, PluginError, Registry};

impl PluginConfig for PointRoomConfig {
    fn validate(&self, _section: &str) -> Result<(), PluginError> {
        PointRoomConfig::validate(self).map_err(|e| PluginError::build("task toy-room", e))
    }
}
impl PluginConfig for UniformPolicyConfig {}
impl PluginConfig for CountExplorerConfig {}
impl PluginConfig for EpisodicConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        if self.horizon == 0 {
            return Err(PluginError::invalid(format!("{section}.horizon"), 0, "a positive integer"));
        }
        self.policy.validate(&format!("{section}.policy")).map_err(|e| PluginError::build(section, e))
    }
}

impl PluginConfig for RandomGoalsConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        if self.horizon == 0 {
            return Err(PluginError::invalid(format!("{section}.horizon"), 0, "a positive integer"));
        }
        self.policy.validate(&format!("{section}.policy")).map_err(|e| PluginError::build(section, e))
    }
}

pub(super) fn register(r: &mut Registry) -> Result<(), PluginError> {
    r.add_task::<PointRoomConfig>(
        "toy-room",
        "kinematic 2-D point room with optional trap rectangles (pure Rust, for tests)",
        |c| {
            Ok(Box::new(PointRoomFactory::new(c).map_err(|e| PluginError::build("task toy-room", e))?)
                as Box<dyn EnvFactory>)
        },
    )?;
    r.add_learner::<UniformPolicyConfig>(
        "uniform",
        "uniform random actions; learns nothing (random-walk baseline)",
        |c, ctx| {
            let s = &ctx.task.spec;
            Ok(Box::new(c.init(s.state_dim, s.goal_dim, s.action_dim, ctx.seed)))
        },
    )?;
    r.add_explorer::<CountExplorerConfig>(
        "count",
        "visit counts on a hashed grid, bonus 1/sqrt(1+n)",
        |c, ctx| {
            Ok(Box::new(
                c.init(ctx.task.spec.state_dim).map_err(|e| PluginError::build("explorer count", e))?,
            ))
        },
    )?;
    r.add_algorithm::<EpisodicConfig>(
        "episodic",
        "EARL's oracle: one goal-conditioned policy, a reset to rho_0 every `horizon` steps (counted apart)",
        |c, ctx| {
            let learner = ctx.learner("forward_policy", "algorithm episodic")?;
            let agent = Episodic::new(c, ctx.task.clone(), learner, ctx.seed)
                .map_err(|e| PluginError::build("algorithm episodic", e))?;
            Ok(Box::new(agent))
        },
    )?;
    r.add_algorithm::<RandomGoalsConfig>(
        "random-goals",
        "naive reset-free baseline: one policy chasing random goals from rho_g, no reset policy",
        |c, ctx| {
            let learner = ctx.learner("forward_policy", "algorithm random-goals")?;
            let agent = RandomGoals::new(c, ctx.task.clone(), learner, stream(ctx.seed, "algorithm"))
                .map_err(|e| PluginError::build("algorithm random-goals", e))?;
            Ok(Box::new(agent))
        },
    )?;
    Ok(())
}
