//! Feature maps: shapes, values, determinism, and config validation.

use approx::assert_abs_diff_eq;
use rsa_core::{FeatureMap, ModelError};
use rsa_models::linear::{
    FeatureMapConfig, IdentityConfig, PairConfig, Polynomial, PolynomialConfig, RandomFourierConfig, RbfGrid,
    RbfGridConfig,
};

#[test]
fn rbf_grid_peaks_at_centres_and_normalises() {
    let m = RbfGrid::new(&[0.0, 0.0], &[5.0, 3.0], &[5, 3], 0.6, true);
    assert_eq!(m.output_dim(), 15);
    let mut out = vec![0.0; 15];
    // Centre of cell (x = 2, y = 1): index 2 * 3 + 1 (last dimension fastest).
    m.map(&[2.5, 1.5], &mut out);
    let argmax = out.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map(|(i, _)| i);
    assert_eq!(argmax, Some(7));
    assert_abs_diff_eq!(out.iter().sum::<f32>(), 1.0, epsilon = 1e-5);
    // Far outside the box the normalised map falls back to the nearest centre.
    m.map(&[1e6, -1e6], &mut out);
    assert_eq!(out[4 * 3], 1.0);
    assert_abs_diff_eq!(out.iter().sum::<f32>(), 1.0, epsilon = 1e-6);
    let un = RbfGrid::new(&[0.0], &[1.0], &[4], 1.0, false);
    let mut o = vec![0.0; 4];
    un.map(&[0.125], &mut o);
    assert_abs_diff_eq!(o[0], 1.0, epsilon = 1e-6);
    assert!(o[1] < 1.0);
}

#[test]
fn rbf_grid_never_emits_subnormal_features() {
    // A difference block as on the ant: 1 m spacing over [-10, 10] x [-6, 6]; far from a centre
    // the Gaussian underflows into f32's subnormal range, which makes every later multiply on the
    // feature ~40x slower (the IRLS Hessian took 3.6 s instead of 0.3 s at 32k pairs).
    for normalize in [false, true] {
        let m = RbfGrid::new(&[-10.0, -6.0], &[10.0, 6.0], &[20, 12], 1.0, normalize);
        let mut out = vec![0.0; m.output_dim()];
        let mut tiny_but_normal = 0;
        for i in 0..=200 {
            let x = -10.0 + 0.1 * i as f32;
            m.map(&[x, -x * 0.6], &mut out);
            for &v in &out {
                assert!(v == 0.0 || v.is_normal(), "subnormal feature {v:e} at x = {x}");
                tiny_but_normal += usize::from(v > 0.0 && v < 1e-10);
            }
            let near = out.iter().copied().fold(0.0f32, f32::max);
            assert!(near > 0.1, "the nearest centre must still respond ({near} at x = {x})");
        }
        // The flush removes only what underflows: small normal values stay.
        assert!(tiny_but_normal > 0);
    }
}

#[test]
fn polynomial_counts_and_values() {
    assert_eq!(Polynomial::count(2, 2), 6);
    assert_eq!(Polynomial::count(3, 3), 20);
    let p = Polynomial::new(2, 2);
    assert_eq!(p.output_dim(), 6);
    let mut out = vec![0.0; 6];
    p.map(&[2.0, 3.0], &mut out);
    let mut sorted = out.clone();
    sorted.sort_by(f32::total_cmp);
    // {1, x, y, x^2, xy, y^2} = {1, 2, 3, 4, 6, 9}.
    assert_eq!(sorted, vec![1.0, 2.0, 3.0, 4.0, 6.0, 9.0]);
    assert_eq!(out[0], 1.0);
}

#[test]
fn random_fourier_is_seeded_and_approximates_the_kernel() {
    let cfg = FeatureMapConfig::RandomFourier(RandomFourierConfig { n_features: 4096, lengthscale: 1.0 });
    let a = cfg.init(3, 7).unwrap();
    let b = cfg.init(3, 7).unwrap();
    let c = cfg.init(3, 8).unwrap();
    let x = [0.1f32, -0.4, 0.3, 0.6, 0.2, -0.1];
    let (mut fa, mut fb, mut fc) = (vec![0.0; 8192], vec![0.0; 8192], vec![0.0; 8192]);
    a.map(&x, &mut fa);
    b.map(&x, &mut fb);
    c.map(&x, &mut fc);
    assert_eq!(fa, fb, "same seed, same features");
    assert_ne!(fa, fc, "another seed, other features");
    let k: f32 = fa[..4096].iter().zip(&fa[4096..]).map(|(p, q)| p * q).sum();
    let d2: f32 = (0..3).map(|i| (x[i] - x[3 + i]).powi(2)).sum();
    assert_abs_diff_eq!(k, (-d2 / 2.0).exp(), epsilon = 0.05);
}

#[test]
fn pair_features_match_their_concatenated_form() {
    let cfg = PairConfig {
        difference: Some(Box::new(FeatureMapConfig::Identity(IdentityConfig { bias: false }))),
        ..maze_pair()
    };
    let p = cfg.build(4, 2, &mut rsa_core::stream(0, "t")).unwrap();
    assert_eq!(p.output_dim(), 1 + 15 + 15 + 225 + 2);
    let s = [0.5f32, 0.5, 1.0, -1.0, 4.5, 2.5, 0.0, 0.0];
    let g = [4.5f32, 2.5, 0.5, 0.5];
    let mut a = vec![0.0; 2 * p.output_dim()];
    p.map_pairs(&s, &g, &mut a);
    let joint = [0.5f32, 0.5, 1.0, -1.0, 4.5, 2.5, 4.5, 2.5, 0.0, 0.0, 0.5, 0.5];
    let mut b = vec![0.0; 2 * p.output_dim()];
    p.map(&joint, &mut b);
    assert_eq!(a, b);
    let o = p.output_dim();
    assert_eq!(a[0], 1.0);
    assert_eq!(&a[o - 2..o], &[-4.0, -2.0], "difference block holds m(s) - g");
}

#[test]
fn default_pair_config_has_256_features_for_the_point_maze() {
    assert_eq!(maze_pair().output_dim(2), 256);
}

#[test]
fn configs_round_trip_and_reject_unknown_fields() {
    let cfg = FeatureMapConfig::Pair(maze_pair());
    let json = serde_json::to_string(&cfg).unwrap();
    assert!(json.contains("\"kind\":\"pair\""), "{json}");
    let back: FeatureMapConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, cfg);
    let partial: FeatureMapConfig = serde_json::from_str(r#"{"kind":"polynomial"}"#).unwrap();
    assert_eq!(partial, FeatureMapConfig::Polynomial(PolynomialConfig::default()));
    assert!(serde_json::from_str::<FeatureMapConfig>(r#"{"kind":"polynomial","degre":3}"#).is_err());
    assert!(serde_json::from_str::<FeatureMapConfig>(r#"{"kind":"rbf"}"#).is_err());
}

#[test]
fn validation_names_the_field() {
    let bad = FeatureMapConfig::RbfGrid(RbfGridConfig {
        centres: vec![5],
        ..RbfGridConfig::over(&[0.0, 0.0], &[5.0, 3.0], &[5, 3])
    });
    match bad.validate(2, "features") {
        Err(ModelError::InvalidConfig { field, .. }) => assert_eq!(field, "features.centres"),
        other => panic!("expected InvalidConfig, got {other:?}"),
    }
    let bad = FeatureMapConfig::RbfGrid(RbfGridConfig {
        width: -1.0,
        ..RbfGridConfig::over(&[0.0, 0.0], &[5.0, 3.0], &[5, 3])
    });
    assert!(
        matches!(bad.validate(2, "f"), Err(ModelError::InvalidConfig { field, .. }) if field == "f.width")
    );
    let pair = PairConfig { state_indices: vec![0, 7], ..maze_pair() };
    assert!(
        matches!(pair.validate(4, 2, "features"), Err(ModelError::InvalidConfig { field, .. }) if field == "features.state_indices")
    );
    let pair = maze_pair();
    assert!(pair.validate(4, 3, "features").is_err(), "goal_dim must match state_indices");
}

/// The default pair features with the point maze's goal box.
fn maze_pair() -> rsa_models::linear::PairConfig {
    let mut p = rsa_models::linear::PairConfig::default();
    p.resolve_goal_box(&[0.0, 0.0], &[5.0, 3.0], "features");
    p
}
