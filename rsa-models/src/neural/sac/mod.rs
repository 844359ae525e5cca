//! Soft actor-critic for goal-conditioned control: config, the squashed Gaussian head, the learner.

mod config;
mod learner;
mod squash;

pub use config::{SacConfig, Temperature};
pub use learner::Sac;
