//! Built-ins of rsa-envs-bullet: the point maze and dexterous hand tasks on Bullet physics.

use rsa_core::EnvFactory;
use rsa_envs_bullet::{
    HAND_MANIPULATE, HAND_REACH, HandManipulateConfig, HandManipulateFactory, HandReachConfig,
    HandReachFactory, POINT_IMAZE, POINT_IMAZE_TRAP, PointMazeConfig, PointMazeFactory, PointMazeTrapConfig,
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

impl PluginConfig for HandReachConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        HandReachConfig::validate(self).map_err(|e| PluginError::build(section, e))
    }
}
impl PluginConfig for HandManipulateConfig {
    fn validate(&self, section: &str) -> Result<(), PluginError> {
        HandManipulateConfig::validate(self).map_err(|e| PluginError::build(section, e))
    }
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
    r.add_task::<HandReachConfig>(
        HAND_REACH,
        "Bullet 24-joint hand on a fixed wrist: fingertips to 15 goal coordinates (reversible)",
        |c| {
            let f = HandReachFactory::new(HAND_REACH, c)
                .map_err(|e| PluginError::build(format!("task {HAND_REACH}"), e))?;
            Ok(Box::new(f))
        },
    )?;
    r.add_task::<HandManipulateConfig>(
        HAND_MANIPULATE,
        "Bullet hand, palm up, turning a 5 cm cube (irreversible when the cube drops)",
        |c| {
            let f = HandManipulateFactory::new(HAND_MANIPULATE, c)
                .map_err(|e| PluginError::build(format!("task {HAND_MANIPULATE}"), e))?;
            Ok(Box::new(f))
        },
    )?;
    Ok(())
}
