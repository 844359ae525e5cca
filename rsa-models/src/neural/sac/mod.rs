//! Soft actor-critic for goal-conditioned control: config, the squashed Gaussian head, the learner
//! (host kernel) and the burn-tensor reference update it is checked and benchmarked against.

mod config;
mod learner;
pub(crate) mod reference;
mod scalar_adam;
mod squash;

pub use config::{SacConfig, Temperature};
pub use learner::Sac;
