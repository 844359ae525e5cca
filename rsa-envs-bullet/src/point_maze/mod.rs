//! The point maze tasks (PointIMaze, PointIMaze-Trap): a sliding sphere pushed by horizontal forces.

mod config;
mod env;
mod factory;

pub use config::PointMazeConfig;
pub use env::PointMaze;
pub use factory::PointMazeFactory;
