//! Built-ins of rsa-envs-bullet: the point maze and ant tasks on Bullet physics.

use rsa_core::EnvFactory;
use rsa_envs_bullet::{
    ANT_OPEN, ANT_OPEN_TRAP, AntConfig, AntFactory, AntTrapConfig, POINT_IMAZE, POINT_IMAZE_TRAP,
    PointMazeConfig, PointMazeFactory, PointMazeTrapConfig,
};

use crate::{PluginConfig, PluginError, Registry};

impl PluginConfig for PointMazeConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        PointMazeConfig::validate(self).map_err(|e| PluginError::build(section, e))
    }
}
impl PluginConfig for PointMazeTrapConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        self.0.validate().map_err(|e| PluginError::build(section, e))
    }
}

impl PluginConfig for AntConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        AntConfig::validate(self).map_err(|e| PluginError::build(section, e))
    }
}
impl PluginConfig for AntTrapConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        self.0.validate().map_err(|e| PluginError::build(section, e))
    }
}

fn ant_factory(name: &str, cfg: AntConfig) -> Result<Box<dyn EnvFactory>, PluginError> {
    Ok(Box::new(AntFactory::new(name, cfg).map_err(|e| PluginError::build(format!("task {name}"), e))?))
}

fn factory(name: &str, cfg: PointMazeConfig) -> Result<Box<dyn EnvFactory>, PluginError> {
    Ok(Box::new(PointMazeFactory::new(name, cfg).map_err(|e| PluginError::build(format!("task {name}"), e))?))
}

pub(super) fn register(r: &mut Registry) -> Result<(), PluginError> {
    r.add_task::<PointMazeConfig>(
        POINT_IMAZE,
        "Bullet sliding sphere in the 5x3 I-maze (reversible)",
        |c| factory(POINT_IMAZE, c),
    )?;
    r.add_task::<PointMazeTrapConfig>(
        POINT_IMAZE_TRAP,
        "Bullet I-maze with two pits the sphere cannot leave (irreversible)",
        |c| factory(POINT_IMAZE_TRAP, c.into_inner()),
    )?;
    r.add_task::<AntConfig>(
        ANT_OPEN,
        "Bullet multibody ant (GR) in the open 5x3-cell arena (reversible)",
        |c| ant_factory(ANT_OPEN, c),
    )?;
    r.add_task::<AntTrapConfig>(
        ANT_OPEN_TRAP,
        "Bullet ant in the open arena with two one-cell pits it cannot climb out of (irreversible)",
        |c| ant_factory(ANT_OPEN_TRAP, c.into_inner()),
    )?;
    Ok(())
}
