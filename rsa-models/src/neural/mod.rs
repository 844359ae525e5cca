//! Neural models on burn (flex CPU backend): MLPs with hand-written gradients, SAC, an MLP state
//! information estimator, MLP successor features and RND. Nothing outside this module names burn.

mod activation;
mod adam;
mod backend;
pub mod bench;
mod config_error;
mod host_mlp;
mod matmul;
mod mlp;

pub use activation::Activation;
pub use backend::Threads;
pub use mlp::MlpConfig;
mod rnd;
mod sac;
mod sf;
mod sie;
mod simd;

pub use rnd::{Rnd, RndConfig};
pub use sac::{Sac, SacConfig, Temperature};
pub use sf::{MlpSf, MlpSfConfig};
pub use sie::{MlpSie, MlpSieConfig};
