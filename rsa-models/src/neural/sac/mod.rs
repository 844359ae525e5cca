//! Soft actor-critic for goal-conditioned control: config, the squashed Gaussian head and the
//! learner (host kernel).

mod config;
mod learner;
mod scalar_adam;
mod squash;

pub use config::{SacConfig, Temperature};
pub use learner::Sac;
