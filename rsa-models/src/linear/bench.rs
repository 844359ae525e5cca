//! Timings of the linear models the curriculum relies on: an IRLS refit of `I(s, g)`, an LSTD
//! solve of `psi`, and scoring candidate goals against reset-buffer states.

use std::time::Instant;

use rand::RngExt;
use rsa_core::{PairBatch, ReachabilityEstimator, SfBatch, SuccessorFeatures};
use serde::Serialize;

use super::{FeatureMapConfig, LinearSfConfig, LogisticSieConfig, LstdMemory, RbfGridConfig};

/// One timed operation: median and spread over repetitions.
#[derive(Debug, Clone, Serialize)]
pub struct Timing {
    /// What was timed.
    pub name: String,
    /// Problem size in words (e.g. `n = 50000, d = 256`).
    pub size: String,
    /// Repetitions.
    pub reps: usize,
    /// Median wall time in milliseconds.
    pub median_ms: f64,
    /// Fastest repetition in milliseconds.
    pub min_ms: f64,
    /// Slowest repetition in milliseconds.
    pub max_ms: f64,
}

/// The report `rsa bench linear --json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct LinearBenchReport {
    /// Whether the quick (smaller) sizes were used.
    pub quick: bool,
    /// Threads faer could use.
    pub threads: usize,
    /// IRLS refit of `LogisticSie` (default 256 pair features) from a warm start.
    pub irls_fit: Timing,
    /// IRLS refit from zero weights (cold start).
    pub irls_fit_cold: Timing,
    /// Warm IRLS refit with a difference block, at the ant's shape: the 5 x 3 pair features over a
    /// 10 m x 6 m arena plus a 20 x 12 RBF grid of `m(s) - g` (496 features). Far from its centres
    /// this block's Gaussians underflow; the timing shows that they are kept out of f32's
    /// subnormal range (with subnormal features this fit took ~9x as long).
    pub irls_fit_difference: Timing,
    /// `LinearSf::update` on a window (feature map, LSTD matrix build and LU solve).
    pub lstd_update: Timing,
    /// `LinearSf::update` at the hand's shape (configs/compare/hand-reach.toml): 15 fingertip
    /// coordinates of a 63-dim state through 128 random Fourier features, on a 20k window (the
    /// feature map of 40k rows dominates it).
    pub lstd_update_rff: Timing,
    /// The LSTD solve alone (`(A + ridge I) w = b` by LU at `d = 256`, plus its residual check).
    pub lstd_solve: Timing,
    /// `LogisticSie::predict_cross`: candidate goals x reset-buffer states.
    pub score_candidates: Timing,
    /// `LinearRnd::update` on 256 states (Gram accumulation; the predictor solve runs on every
    /// 10th call by default and is included here on every call, the worst case).
    pub rnd_update: Timing,
    /// `LinearRnd::bonus` of 256 states.
    pub rnd_bonus: Timing,
    /// Amortised cost per env step in microseconds if the SIE is refitted every
    /// `refit_interval_steps` steps and `psi` solved every `sf_interval_steps` (scoring happens once
    /// per iteration of `iteration_steps`).
    pub amortised_us_per_step: f64,
    /// Assumed SIE refit interval (env steps).
    pub refit_interval_steps: usize,
    /// Assumed LSTD solve interval (env steps).
    pub sf_interval_steps: usize,
    /// Assumed env steps per RSA iteration (reset + forward phases).
    pub iteration_steps: usize,
}

fn time<F: FnMut()>(name: &str, size: String, reps: usize, mut f: F) -> Timing {
    let mut ms: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    Timing { name: name.into(), size, reps, median_ms: ms[reps / 2], min_ms: ms[0], max_ms: ms[reps - 1] }
}

/// Maze-like synthetic pairs: positions in `[0, 5] x [0, 3]`, label 1 when within 1.5 m and
/// on the same side of the wall row (a stand-in for reachability).
fn synthetic_pairs(n: usize, rng: &mut rsa_core::Rng) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let mut s = Vec::with_capacity(n * 4);
    let mut g = Vec::with_capacity(n * 2);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let (x, yy) = (rng.random::<f32>() * 5.0, rng.random::<f32>() * 3.0);
        let (gx, gy) = (rng.random::<f32>() * 5.0, rng.random::<f32>() * 3.0);
        s.extend_from_slice(&[x, yy, 0.0, 0.0]);
        g.extend_from_slice(&[gx, gy]);
        let near = ((x - gx).powi(2) + (yy - gy).powi(2)).sqrt() < 1.5;
        let noise = rng.random::<f32>() < 0.1;
        y.push(if near ^ noise { 1.0 } else { 0.0 });
    }
    (s, g, y)
}

/// The ant's estimator shape: 5 x 3 pair features over `[0, 10] x [0, 6]` and a 20 x 12
/// difference grid over the derived box.
fn difference_config() -> LogisticSieConfig {
    let grid = |centres: [usize; 2]| RbfGridConfig { centres: centres.to_vec(), ..RbfGridConfig::default() };
    let base = RbfGridConfig { width: 1.2, ..RbfGridConfig::over(&[0.0, 0.0], &[10.0, 6.0], &[5, 3]) };
    let pair = super::PairConfig {
        base: Box::new(FeatureMapConfig::RbfGrid(base)),
        difference: Some(Box::new(FeatureMapConfig::RbfGrid(grid([20, 12])))),
        ..super::PairConfig::default()
    };
    LogisticSieConfig { features: FeatureMapConfig::Pair(pair), ..LogisticSieConfig::default() }
        .with_goal_box(&[0.0, 0.0], &[10.0, 6.0])
}

/// Runs the three timings (median of several repetitions). `quick` uses smaller sizes (for CI).
pub fn run(quick: bool) -> LinearBenchReport {
    let mut rng = rsa_core::stream(0, "linear/bench");
    let (n_fit, reps) = if quick { (5_000, 3) } else { (50_000, 5) };
    let (s, g, y) = synthetic_pairs(n_fit, &mut rng);
    let cfg = LogisticSieConfig::default().with_goal_box(&[0.0, 0.0], &[5.0, 3.0]);
    let sie = cfg.init(4, 2, 0).expect("default SIE config is valid");
    let d = sie.feature_dim();
    let batch = PairBatch { n: n_fit, states: &s, goals: &g, labels: &y };
    let mut cold_sie = sie.clone();
    let irls_fit_cold = time("irls_fit_cold", format!("n = {n_fit}, d = {d}"), reps, || {
        cold_sie = sie.clone();
        let _ = cold_sie.fit(batch);
    });
    let mut warm = cold_sie.clone();
    let irls_fit = time("irls_fit_warm", format!("n = {n_fit}, d = {d}"), reps, || {
        let _ = warm.fit(batch);
    });

    let n_diff = if quick { 5_000 } else { 32_000 };
    let (s2, g2): (Vec<f32>, Vec<f32>) =
        (s.iter().map(|v| 2.0 * v).collect(), g.iter().map(|v| 2.0 * v).collect());
    let mut diff_sie = difference_config().init(4, 2, 0).expect("bench difference SIE config is valid");
    let dd = diff_sie.feature_dim();
    let diff_batch =
        PairBatch { n: n_diff, states: &s2[..n_diff * 4], goals: &g2[..n_diff * 2], labels: &y[..n_diff] };
    let _ = diff_sie.fit(diff_batch);
    let irls_fit_difference =
        time("irls_fit_difference_warm", format!("n = {n_diff}, d = {dd}"), reps, || {
            let _ = diff_sie.fit(diff_batch);
        });

    // LSTD at d = 256: a 16 x 16 RBF grid of positions.
    let n_sf = if quick { 2_000 } else { 20_000 };
    let sf_cfg = LinearSfConfig {
        input_indices: Some(vec![0, 1]),
        features: FeatureMapConfig::RbfGrid(RbfGridConfig::over(&[0.0, 0.0], &[5.0, 3.0], &[16, 16])),
        memory: LstdMemory::Window { len: n_sf },
        ..LinearSfConfig::default()
    };
    let mut sf = sf_cfg.init(4, 2, 0).expect("bench SF config is valid");
    let sd = sf.feature_dim();
    let mut st = Vec::with_capacity(n_sf * 4);
    let mut nx = Vec::with_capacity(n_sf * 4);
    for _ in 0..n_sf {
        let (x, yy) = (rng.random::<f32>() * 5.0, rng.random::<f32>() * 3.0);
        st.extend_from_slice(&[x, yy, 0.0, 0.0]);
        nx.extend_from_slice(&[(x + 0.1).min(5.0), yy, 0.0, 0.0]);
    }
    let acts = vec![0f32; n_sf * 2];
    let phi = vec![0.1f32; n_sf];
    let dones = vec![0f32; n_sf];
    let sb = SfBatch {
        n: n_sf,
        states: &st,
        actions: &acts,
        phi: &phi,
        next_states: &nx,
        next_actions: &acts,
        dones: &dones,
    };
    let lstd_update = time("lstd_update", format!("n = {n_sf}, d = {sd}"), reps, || {
        let _ = sf.update(sb);
    });

    let hand_dim = 63;
    let rff_cfg = LinearSfConfig {
        input_indices: Some((48..63).collect()),
        features: FeatureMapConfig::RandomFourier(super::RandomFourierConfig {
            n_features: 128,
            lengthscale: 0.05,
        }),
        memory: LstdMemory::Window { len: n_sf },
        ..LinearSfConfig::default()
    };
    let mut rff_sf = rff_cfg.init(hand_dim, 20, 0).expect("bench RFF SF config is valid");
    let hand_states: Vec<f32> = (0..n_sf * hand_dim).map(|_| rng.random::<f32>() * 0.2).collect();
    let hand_next: Vec<f32> = hand_states.iter().map(|v| v + 0.001).collect();
    let hand_acts = vec![0f32; n_sf * 20];
    let hand_batch = SfBatch {
        n: n_sf,
        states: &hand_states,
        actions: &hand_acts,
        phi: &phi,
        next_states: &hand_next,
        next_actions: &hand_acts,
        dones: &dones,
    };
    let lstd_update_rff =
        time("lstd_update_rff", format!("n = {n_sf}, d = {}", rff_sf.feature_dim()), reps, || {
            let _ = rff_sf.update(hand_batch);
        });

    let lstd_solve = time("lstd_solve", format!("d = {sd}"), reps.max(5), || {
        let _ = sf.solve_now();
    });

    let (n_s, n_g) = (256, 256);
    let states = &s[..n_s * 4];
    let goals = &g[..n_g * 2];
    let mut out = vec![0f32; n_s * n_g];
    let score_candidates =
        time("score_candidates", format!("{n_g} goals x {n_s} states, d = {d}"), reps.max(5), || {
            warm.predict_cross(states, goals, &mut out);
        });

    let rnd_cfg = super::LinearRndConfig { solve_every: 1, ..super::LinearRndConfig::default() };
    let mut rnd = rnd_cfg.init(4, 0).expect("default RND config is valid");
    let rnd_states = &s[..256 * 4];
    let rnd_update = time("rnd_update", "256 states, d = 256, solve every call".into(), reps.max(5), || {
        let _ = rsa_core::Explorer::update(&mut rnd, rnd_states);
    });
    let mut bonus = vec![0f32; 256];
    let rnd_bonus = time("rnd_bonus", "256 states, d = 256".into(), reps.max(5), || {
        rsa_core::Explorer::bonus(&mut rnd, rnd_states, &mut bonus);
    });

    let (refit_interval_steps, sf_interval_steps, iteration_steps) = (1000, 1000, 200);
    let amortised_us_per_step = 1e3
        * (irls_fit.median_ms / refit_interval_steps as f64
            + lstd_update.median_ms / sf_interval_steps as f64
            + score_candidates.median_ms / iteration_steps as f64);
    LinearBenchReport {
        quick,
        threads: faer::get_global_parallelism().degree(),
        irls_fit,
        irls_fit_cold,
        irls_fit_difference,
        lstd_update,
        lstd_update_rff,
        lstd_solve,
        score_candidates,
        rnd_update,
        rnd_bonus,
        amortised_us_per_step,
        refit_interval_steps,
        sf_interval_steps,
        iteration_steps,
    }
}
