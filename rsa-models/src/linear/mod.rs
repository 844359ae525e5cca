//! Linear models on fixed features, solved exactly with faer: feature maps, the logistic
//! estimator `I(s, g)`, LSTD successor features and a linear RND explorer.

pub mod bench;
mod blocks;
mod dense;
mod feature_box;
mod feature_map_config;
mod identity;
mod irls;
mod linear_rnd;
mod linear_rnd_config;
mod linear_sf;
mod linear_sf_config;
mod logistic_sie;
mod logistic_sie_config;
mod pair_features;
mod polynomial;
mod random_fourier;
mod rbf_grid;
mod selected;
mod util;
mod waypoint_closure;

pub use blocks::{Block, Blocks};
pub use feature_map_config::{
    BlockConfig, BlocksConfig, FactorConfig, FeatureMapConfig, IdentityConfig, MAX_FEATURES, PairConfig,
    PolynomialConfig, RandomFourierConfig, RbfGridConfig,
};
pub use identity::Identity;
pub use irls::IrlsReport;
pub use linear_rnd::LinearRnd;
pub use linear_rnd_config::LinearRndConfig;
pub use linear_sf::LinearSf;
pub use linear_sf_config::{LinearSfConfig, LstdMemory};
pub use logistic_sie::LogisticSie;
pub use logistic_sie_config::LogisticSieConfig;
pub use pair_features::{PAIR_MAX_GOAL_DIM, PairBlocks, PairFeatures};
pub use polynomial::Polynomial;
pub use random_fourier::RandomFourier;
pub use rbf_grid::{RBF_MAX_CENTRES, RBF_MAX_DIM, RbfGrid};
pub use selected::{MAX_SELECTED, Selected};
