//! Every linear model and feature map passes the rsa-core conformance kit.

use rsa_core::testing::{check_estimator, check_explorer, check_feature_map, check_successor_features};
use rsa_core::{Explorer, ReachabilityEstimator, SuccessorFeatures};
use rsa_models::linear::{
    FeatureMapConfig, IdentityConfig, LinearRndConfig, LinearSfConfig, LogisticSieConfig, LstdMemory,
    PolynomialConfig, RandomFourierConfig, RbfGridConfig,
};

#[test]
fn logistic_sie_passes_the_kit() {
    check_estimator(&|seed| {
        Box::new(
            LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0]).init(4, 2, seed).unwrap(),
        ) as Box<dyn ReachabilityEstimator>
    })
    .unwrap();
    let rff = LogisticSieConfig {
        features: FeatureMapConfig::RandomFourier(RandomFourierConfig { n_features: 64, lengthscale: 0.5 }),
        ..LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0])
    };
    check_estimator(&|seed| Box::new(rff.init(3, 2, seed).unwrap()) as Box<dyn ReachabilityEstimator>)
        .unwrap();
}

#[test]
fn linear_sf_passes_the_kit() {
    check_successor_features(&|seed| {
        Box::new(
            LinearSfConfig::default()
                .with_input_box(&[0.0, 0.0, -3.0, -3.0, -1.0, -1.0], &[5.0, 3.0, 3.0, 3.0, 1.0, 1.0])
                .init(4, 2, seed)
                .unwrap(),
        ) as Box<dyn SuccessorFeatures>
    })
    .unwrap();
    let forgetting = LinearSfConfig {
        input_indices: None,
        features: FeatureMapConfig::RandomFourier(RandomFourierConfig { n_features: 32, lengthscale: 1.0 }),
        memory: LstdMemory::Forgetting { factor: 0.9, batch_size: 32 },
        ..LinearSfConfig::default()
    };
    check_successor_features(&|seed| {
        Box::new(forgetting.init(3, 2, seed).unwrap()) as Box<dyn SuccessorFeatures>
    })
    .unwrap();
}

#[test]
fn linear_rnd_passes_the_kit() {
    check_explorer(&|seed| Box::new(LinearRndConfig::default().init(4, seed).unwrap()) as Box<dyn Explorer>)
        .unwrap();
}

#[test]
fn feature_maps_pass_the_kit() {
    let maps = [
        (FeatureMapConfig::RbfGrid(RbfGridConfig::over(&[0.0, 0.0], &[5.0, 3.0], &[5, 3])), 2),
        (
            FeatureMapConfig::RbfGrid(RbfGridConfig {
                normalize: false,
                ..RbfGridConfig::over(&[0.0, 0.0], &[5.0, 3.0], &[5, 3])
            }),
            2,
        ),
        (FeatureMapConfig::RandomFourier(RandomFourierConfig::default()), 5),
        (FeatureMapConfig::Polynomial(PolynomialConfig { degree: 3 }), 3),
        (FeatureMapConfig::Identity(IdentityConfig::default()), 4),
        (FeatureMapConfig::Pair(maze_pair()), 6),
    ];
    for (cfg, dim) in maps {
        let map = cfg.init(dim, 1).unwrap();
        check_feature_map(map.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", cfg.kind()));
    }
}

/// The default pair features with the point maze's goal box.
fn maze_pair() -> rsa_models::linear::PairConfig {
    let mut p = rsa_models::linear::PairConfig::default();
    p.resolve_goal_box(&[0.0, 0.0], &[5.0, 3.0], "features");
    p
}
