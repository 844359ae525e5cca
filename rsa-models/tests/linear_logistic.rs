//! LogisticSie: weight recovery, an independent scikit-learn reference, calibration, the default
//! maze features, cross prediction, typed numeric failures and checkpoints.

use approx::assert_abs_diff_eq;
use rand::RngExt;
use rsa_core::{Checkpoint, ModelError, PairBatch, ReachabilityEstimator, Rng};
use rsa_models::linear::{FeatureMapConfig, IdentityConfig, LogisticSie, LogisticSieConfig};

/// `n` pairs with `s in R^3`, `g in R^1` standard normal and labels from `sigmoid(beta . [s, g, 1])`.
fn logistic_data(n: usize, beta: &[f64; 5], rng: &mut Rng) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let (mut s, mut g, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..n {
        let x: Vec<f32> = (0..4).map(|_| rsa_core::normal(rng)).collect();
        let z: f64 = x.iter().zip(beta).map(|(&a, &b)| f64::from(a) * b).sum::<f64>() + beta[4];
        let p = 1.0 / (1.0 + (-z).exp());
        s.extend_from_slice(&x[..3]);
        g.push(x[3]);
        y.push(if rng.random::<f64>() < p { 1.0 } else { 0.0 });
    }
    (s, g, y)
}

fn identity_sie(l2: f64, tol: f64) -> LogisticSie {
    let cfg = LogisticSieConfig {
        features: FeatureMapConfig::Identity(IdentityConfig { bias: true }),
        l2,
        tol,
        max_iter: 50,
        ..LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0])
    };
    cfg.init(3, 1, 0).unwrap()
}

const BETA: [f64; 5] = [1.5, -2.0, 0.5, 1.0, -0.5];

#[test]
fn recovers_generating_weights() {
    let mut rng = rsa_core::stream(1, "data");
    let (s, g, y) = logistic_data(20_000, &BETA, &mut rng);
    let mut sie = identity_sie(1e-3, 1e-10);
    let stats = sie.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    assert_eq!(stats.get("charts/sie_converged"), Some(1.0));
    println!("recovered {:?}", sie.weights());
    for (b, t) in sie.weights().iter().zip(&BETA) {
        assert_abs_diff_eq!(b, t, epsilon = 0.12);
    }
    // Warm start: refitting the same data converges at once.
    let again = sie.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    assert!(again.get("charts/sie_iterations").unwrap() <= 2.0, "{again:?}");
}

#[test]
fn matches_scikit_learn() {
    let ok = std::process::Command::new("python3").args(["-c", "import sklearn, numpy"]).output();
    if !ok.map(|o| o.status.success()).unwrap_or(false) {
        println!("SKIPPED matches_scikit_learn: python3 with numpy and scikit-learn not available");
        return;
    }
    let mut rng = rsa_core::stream(2, "data");
    let (s, g, y) = logistic_data(3_000, &BETA, &mut rng);
    let l2 = 0.5;
    let mut sie = identity_sie(l2, 1e-12);
    sie.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    let dir = std::env::temp_dir().join(format!("rsa_linear_sklearn_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("data.csv");
    let mut text = String::new();
    for i in 0..y.len() {
        text += &format!("{},{},{},{},1,{}\n", s[3 * i], s[3 * i + 1], s[3 * i + 2], g[i], y[i]);
    }
    std::fs::write(&csv, text).unwrap();
    // Same objective: C = 1 / l2, the bias as an explicit (penalised) column.
    let script = format!(
        "import numpy as np\nfrom sklearn.linear_model import LogisticRegression\n\
         d = np.loadtxt(r'{}', delimiter=',')\n\
         m = LogisticRegression(C={}, fit_intercept=False, solver='newton-cg', tol=1e-12, max_iter=10000)\n\
         m.fit(d[:, :5], d[:, 5])\nprint(' '.join(repr(float(v)) for v in m.coef_[0]))\n",
        csv.display(),
        1.0 / l2
    );
    let out = std::process::Command::new("python3").args(["-c", &script]).output().unwrap();
    assert!(out.status.success(), "python failed: {}", String::from_utf8_lossy(&out.stderr));
    let reference: Vec<f64> =
        String::from_utf8_lossy(&out.stdout).split_whitespace().map(|v| v.parse().unwrap()).collect();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(reference.len(), 5);
    let gap = sie.weights().iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!("max |beta - beta_sklearn| = {gap:.2e}");
    for (a, b) in sie.weights().iter().zip(&reference) {
        assert_abs_diff_eq!(a, b, epsilon = 1e-5);
    }
}

#[test]
fn calibrated_on_held_out_data() {
    let mut rng = rsa_core::stream(3, "data");
    let (s, g, y) = logistic_data(10_000, &BETA, &mut rng);
    let (hs, hg, hy) = logistic_data(20_000, &BETA, &mut rng);
    let mut sie = identity_sie(1.0, 1e-8);
    sie.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    let mut p = vec![0.0; hy.len()];
    sie.predict(&hs, &hg, &mut p);
    let (mut cnt, mut sp, mut sy) = ([0f64; 10], [0f64; 10], [0f64; 10]);
    for (&pi, &yi) in p.iter().zip(&hy) {
        let b = ((pi * 10.0) as usize).min(9);
        cnt[b] += 1.0;
        sp[b] += f64::from(pi);
        sy[b] += f64::from(yi);
    }
    let mut ece = 0.0;
    for b in 0..10 {
        if cnt[b] > 0.0 {
            let gap = (sp[b] - sy[b]).abs() / cnt[b];
            ece += cnt[b] / hy.len() as f64 * gap;
            if cnt[b] >= 500.0 {
                assert!(gap < 0.05, "bin {b}: mean p {} vs rate {}", sp[b] / cnt[b], sy[b] / cnt[b]);
            }
        }
    }
    println!("held-out expected calibration error {ece:.4}");
    assert!(ece < 0.02, "expected calibration error {ece}");
}

/// The point I-maze's cells (5 x 3, the middle row open only at x in [2, 3)) and BFS distances.
fn cell_distance(a: (usize, usize), b: (usize, usize)) -> usize {
    let free = |x: usize, y: usize| y != 1 || x == 2;
    let mut dist = [[usize::MAX; 3]; 5];
    let mut queue = std::collections::VecDeque::from([a]);
    dist[a.0][a.1] = 0;
    while let Some((x, y)) = queue.pop_front() {
        let moves = [(x.wrapping_sub(1), y), (x + 1, y), (x, y.wrapping_sub(1)), (x, y + 1)];
        for (nx, ny) in moves {
            if nx < 5 && ny < 3 && free(nx, ny) && dist[nx][ny] == usize::MAX {
                dist[nx][ny] = dist[x][y] + 1;
                queue.push_back((nx, ny));
            }
        }
    }
    dist[b.0][b.1]
}

fn maze_pairs(n: usize, rng: &mut Rng) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let free_point = |rng: &mut Rng| loop {
        let (x, y) = (rng.random::<f32>() * 5.0, rng.random::<f32>() * 3.0);
        if !(1.0..2.0).contains(&y) || (2.0..3.0).contains(&x) {
            return (x, y);
        }
    };
    let (mut s, mut g, mut l) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..n {
        let (a, b) = (free_point(rng), free_point(rng));
        s.extend_from_slice(&[a.0, a.1, 0.0, 0.0]);
        g.extend_from_slice(&[b.0, b.1]);
        let d = cell_distance((a.0 as usize, a.1 as usize), (b.0 as usize, b.1 as usize));
        l.push(if d <= 2 { 1.0 } else { 0.0 });
    }
    (s, g, l)
}

#[test]
fn default_features_separate_reachable_pairs_in_the_i_maze() {
    let mut rng = rsa_core::stream(4, "maze");
    let (s, g, y) = maze_pairs(20_000, &mut rng);
    let mut sie = LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0]).init(4, 2, 0).unwrap();
    assert_eq!(sie.feature_dim(), 256);
    sie.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    let (hs, hg, hy) = maze_pairs(5_000, &mut rng);
    let mut p = vec![0.0; hy.len()];
    sie.predict(&hs, &hg, &mut p);
    let acc = p.iter().zip(&hy).filter(|(p, y)| (**p > 0.5) == (**y > 0.5)).count() as f64 / hy.len() as f64;
    println!("I-maze held-out accuracy {acc:.4}");
    assert!(acc > 0.93, "held-out accuracy {acc}");
    // Across the wall: bottom-left to top-left is 4 cells apart (via the stem), although only 2 m.
    let mut q = [0.0f32];
    sie.predict(&[0.5, 0.5, 0.0, 0.0], &[0.5, 2.5], &mut q);
    let mut near = [0.0f32];
    sie.predict(&[0.5, 0.5, 0.0, 0.0], &[1.5, 0.5], &mut near);
    println!("I(bottom-left, top-left) = {}, I(bottom-left, next cell) = {}", q[0], near[0]);
    assert!(q[0] < 0.2 && near[0] > 0.8, "across wall {} vs along row {}", q[0], near[0]);
}

#[test]
fn predict_cross_matches_pairwise_predict() {
    let mut rng = rsa_core::stream(5, "maze");
    let (s, g, y) = maze_pairs(3_000, &mut rng);
    let mut sie = LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0]).init(4, 2, 0).unwrap();
    sie.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    assert_cross_is_pairwise(&mut sie, &s[..7 * 4], &g[..5 * 2]);
}

/// `predict_cross` of point-maze states (4 values) and goals (2) equals `predict` pair by pair.
fn assert_cross_is_pairwise(sie: &mut LogisticSie, states: &[f32], goals: &[f32]) {
    let (n_s, n_g) = (states.len() / 4, goals.len() / 2);
    let mut cross = vec![0.0; n_s * n_g];
    sie.predict_cross(states, goals, &mut cross);
    for j in 0..n_g {
        for i in 0..n_s {
            let mut p = [0.0f32];
            sie.predict(&states[i * 4..i * 4 + 4], &goals[j * 2..j * 2 + 2], &mut p);
            assert_abs_diff_eq!(p[0], cross[j * n_s + i], epsilon = 1e-5);
        }
    }
}

#[test]
fn class_balancing_raises_the_minority_class() {
    let mut rng = rsa_core::stream(6, "data");
    let beta = [1.0, 0.0, 0.0, 0.0, -4.0];
    let (s, g, y) = logistic_data(5_000, &beta, &mut rng);
    let rate = y.iter().sum::<f32>() / y.len() as f32;
    let batch = PairBatch { n: y.len(), states: &s, goals: &g, labels: &y };
    let mut plain = identity_sie(1e-3, 1e-8);
    plain.fit(batch).unwrap();
    let cfg = LogisticSieConfig {
        features: FeatureMapConfig::Identity(IdentityConfig { bias: true }),
        class_balance: true,
        l2: 1e-3,
        ..LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0])
    };
    let mut balanced = cfg.init(3, 1, 0).unwrap();
    balanced.fit(batch).unwrap();
    let mean = |m: &mut LogisticSie| {
        let mut p = vec![0.0; y.len()];
        m.predict(&s, &g, &mut p);
        p.iter().sum::<f32>() / p.len() as f32
    };
    let (mp, mb) = (mean(&mut plain), mean(&mut balanced));
    assert_abs_diff_eq!(mp, rate, epsilon = 0.01);
    assert!(mb > 0.3 && mb > 5.0 * mp, "balanced mean {mb}, unbalanced {mp}");
}

#[test]
fn numeric_failures_are_typed_and_recoverable() {
    let mut rng = rsa_core::stream(7, "data");
    let (mut s, g, y) = logistic_data(500, &BETA, &mut rng);
    // A feature that is always zero makes the unregularised Hessian singular.
    for i in 0..y.len() {
        s[3 * i + 2] = 0.0;
    }
    let mut sie = identity_sie(0.0, 1e-8);
    let batch = PairBatch { n: y.len(), states: &s, goals: &g, labels: &y };
    let before = sie.weights().to_vec();
    match sie.fit(batch) {
        Err(ModelError::Singular { ridge, dim, .. }) => assert_eq!((ridge, dim), (0.0, 5)),
        other => panic!("expected Singular, got {other:?}"),
    }
    assert_eq!(sie.weights(), &before[..], "a failed fit leaves the weights alone");
    sie.set_l2(1e-3);
    sie.fit(batch).unwrap();
    let mut bad = s.clone();
    bad[4] = f32::NAN;
    let err = sie.fit(PairBatch { n: y.len(), states: &bad, goals: &g, labels: &y }).unwrap_err();
    assert!(matches!(err, ModelError::NonFinite { index: 4, .. }), "{err:?}");
    let mut labels = y.clone();
    labels[3] = 2.0;
    assert!(sie.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &labels }).is_err());
    assert!(matches!(
        sie.fit(PairBatch { n: 0, states: &[], goals: &[], labels: &[] }),
        Err(ModelError::NotEnoughData { .. })
    ));
}

#[test]
fn checkpoint_round_trip_is_bit_exact() {
    let mut rng = rsa_core::stream(8, "maze");
    let (s, g, y) = maze_pairs(2_000, &mut rng);
    let cfg = LogisticSieConfig {
        max_iter: 3,
        ..LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0])
    };
    let mut a = cfg.init(4, 2, 0).unwrap();
    a.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    let bytes = a.save_state().unwrap();
    let mut b = cfg.init(4, 2, 0).unwrap();
    b.load_state(&bytes).unwrap();
    assert_eq!(a.weights(), b.weights());
    a.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    b.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    let (mut pa, mut pb) = (vec![0.0; 100], vec![0.0; 100]);
    a.predict(&s[..400], &g[..200], &mut pa);
    b.predict(&s[..400], &g[..200], &mut pb);
    assert_eq!(pa, pb);
    let other =
        LogisticSieConfig { features: FeatureMapConfig::Identity(IdentityConfig { bias: true }), ..cfg };
    assert!(matches!(other.init(4, 2, 0).unwrap().load_state(&bytes), Err(ModelError::Checkpoint(_))));
}

#[test]
fn refit_every_skips_calls() {
    let cfg = LogisticSieConfig {
        refit_every: 3,
        ..LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0])
    };
    let mut sie = cfg.init(4, 2, 0).unwrap();
    let mut rng = rsa_core::stream(9, "maze");
    let (s, g, y) = maze_pairs(200, &mut rng);
    let refits: Vec<f64> = (0..6)
        .map(|_| {
            sie.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y })
                .unwrap()
                .get("charts/sie_refit")
                .unwrap()
        })
        .collect();
    assert_eq!(refits, vec![1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
}

/// Pairs of the I-maze's bottom and top rows: a pair within one row and at most one cell apart
/// is reachable (label 1), a pair across the rows is not (label 0); pairs farther apart along a
/// row never occur, so the model has no data on them.
fn row_pairs(n: usize, rng: &mut Rng) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let (mut s, mut g, mut l) = (Vec::new(), Vec::new(), Vec::new());
    while l.len() < n {
        let row = |rng: &mut Rng| if rng.random::<bool>() { 0.0 } else { 2.0 };
        let (ya, yb) = (row(rng) + rng.random::<f32>(), row(rng) + rng.random::<f32>());
        let (xa, xb) = (rng.random::<f32>() * 5.0, rng.random::<f32>() * 5.0);
        let same_row = (ya < 1.0) == (yb < 1.0);
        if same_row && (xa.floor() - xb.floor()).abs() > 1.0 {
            continue;
        }
        s.extend_from_slice(&[xa, ya, 0.0, 0.0]);
        g.extend_from_slice(&[xb, yb]);
        l.push(if same_row { 1.0 } else { 0.0 });
    }
    (s, g, l)
}

#[test]
fn waypoints_carry_reachability_across_pairs_never_seen() {
    let mut rng = rsa_core::stream(10, "rows");
    let (s, g, y) = row_pairs(6_000, &mut rng);
    let base = LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0]);
    let closed_cfg = LogisticSieConfig { waypoints: 64, ..base.clone() };
    let (mut direct, mut closed) = (base.init(4, 2, 0).unwrap(), closed_cfg.init(4, 2, 0).unwrap());
    for sie in [&mut direct, &mut closed] {
        sie.fit(PairBatch { n: y.len(), states: &s, goals: &g, labels: &y }).unwrap();
    }
    assert!(direct.waypoints().is_empty());
    assert_eq!(closed.waypoints().len(), 64 * 4, "64 waypoints of the fitted states");
    // Never seen: two cells apart along the bottom row (reachable along it, one cell per leg).
    let far = ([0.5f32, 0.5, 0.0, 0.0], [2.5f32, 0.5]);
    // Seen as unreachable: bottom-left to top-left.
    let across = ([0.5f32, 0.5, 0.0, 0.0], [0.5f32, 2.5]);
    let predict = |sie: &mut LogisticSie, (st, gl): ([f32; 4], [f32; 2])| {
        let mut p = [0.0f32];
        sie.predict(&st, &gl, &mut p);
        p[0]
    };
    let (d_far, c_far) = (predict(&mut direct, far), predict(&mut closed, far));
    let (d_across, c_across) = (predict(&mut direct, across), predict(&mut closed, across));
    println!(
        "far along the row: direct {d_far:.3}, closed {c_far:.3}; across: direct {d_across:.3}, closed {c_across:.3}"
    );
    assert!(c_far > 0.8 && c_far > d_far + 0.15, "the closure chains the row: {d_far} -> {c_far}");
    assert!(c_across < 0.2, "no chain crosses the wall: {c_across}");
    assert!(c_across >= d_across, "the closure never lowers an estimate");
    // The cross table agrees with pairwise prediction under the closure too.
    assert_cross_is_pairwise(&mut closed, &s[..6 * 4], &g[..4 * 2]);
    // Checkpoints keep the waypoints; a checkpoint without them (the layout before the closure)
    // loads as an estimator without a closure.
    let bytes = closed.save_state().unwrap();
    let mut restored = closed_cfg.init(4, 2, 0).unwrap();
    restored.load_state(&bytes).unwrap();
    assert_eq!(restored.waypoints(), closed.waypoints());
    assert_eq!(predict(&mut restored, far), c_far);
    let mut too_small = LogisticSieConfig { waypoints: 8, ..base.clone() }.init(4, 2, 0).unwrap();
    assert!(matches!(too_small.load_state(&bytes), Err(ModelError::Checkpoint(_))));
    // The layout before the closure is the state alone: this build's bytes of an estimator without
    // waypoints, less the empty waypoint list's one length byte.
    let saved = direct.save_state().unwrap();
    let old_layout = &saved[..saved.len() - 1];
    let mut from_old = closed_cfg.init(4, 2, 0).unwrap();
    from_old.load_state(old_layout).unwrap();
    assert!(from_old.waypoints().is_empty());
    assert_eq!(predict(&mut from_old, far), d_far);
}

#[test]
fn waypoints_need_pair_features_and_a_power_of_at_least_one() {
    let joint = LogisticSieConfig {
        features: FeatureMapConfig::Identity(IdentityConfig { bias: true }),
        waypoints: 16,
        ..LogisticSieConfig::default()
    };
    let err = joint.init(3, 1, 0).unwrap_err().to_string();
    assert!(err.contains("waypoints") && err.contains("pair"), "{err}");
    let power = LogisticSieConfig {
        waypoints: 16,
        waypoint_power: 0.5,
        ..LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0])
    };
    let err = power.init(4, 2, 0).unwrap_err().to_string();
    assert!(err.contains("waypoint_power"), "{err}");
}
