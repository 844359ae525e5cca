//! The ant tasks (AntOpen, AntOpen-Trap): GR's ant as a Bullet multibody in an open arena.

mod config;
mod env;
mod factory;
mod model;
mod tasks;

pub use config::{AntConfig, MIN_PIT_DEPTH, PIT_DRAG, PIT_JOINT_DRAG};
pub use env::{ANT_STATE_DIM, AntEnv, leg_directions};
pub use factory::AntFactory;
pub use model::ANT_JOINTS;
pub use tasks::{ANT_OPEN, ANT_OPEN_TRAP, ant_defaults, ant_tasks};
