//! `LogisticSie`: the state information estimator `I(s, g) = sigmoid(beta . f(s, g))` fitted by
//! IRLS on a window of labelled forward-rollout pairs (paper Eq. 3).

use std::sync::Arc;

use rsa_core::{Checkpoint, DataRequest, FeatureMap, ModelError, PairBatch, ReachabilityEstimator, Stats};
use serde::{Deserialize, Serialize};

use super::irls::irls;
use super::util::{Scratch, check_finite, f64_bits, gather, sigmoid};
use super::waypoint_closure::{close_cross, close_paired, pick_waypoints, waypoint_goals};
use super::{FeatureMapConfig, LogisticSieConfig, PairFeatures};

/// Rows mapped per chunk in `predict` (bounds the feature scratch).
const CHUNK: usize = 256;

/// The features of the estimator: a pair map (fast cross scoring) or any map of `[s, g]`.
#[derive(Clone)]
enum SieFeatures {
    Pair(PairFeatures),
    /// Shared by clones (a fixed map has no state).
    Joint(Arc<dyn FeatureMap>),
}

impl SieFeatures {
    fn output_dim(&self) -> usize {
        match self {
            SieFeatures::Pair(p) => p.output_dim(),
            SieFeatures::Joint(m) => m.output_dim(),
        }
    }
}

/// Learnt state of a [`LogisticSie`] (what a checkpoint holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SieState {
    #[serde(with = "f64_bits")]
    beta: Vec<f64>,
    fit_calls: u64,
    refits: u64,
}

/// What a checkpoint holds: the learnt state and the closure's waypoints. A checkpoint written
/// before the closure existed is exactly a [`SieState`] (postcard has no defaults), and loads as
/// one without waypoints.
#[derive(Serialize, Deserialize)]
struct SavedSie {
    state: SieState,
    waypoints: Vec<f32>,
}

/// L2-regularised logistic regression on fixed pair features, refitted by Newton/IRLS (Cholesky
/// of the Hessian, warm-started from the last fit) on the most recent window of pairs.
#[derive(Clone)]
pub struct LogisticSie {
    config: LogisticSieConfig,
    state_dim: usize,
    goal_dim: usize,
    features: SieFeatures,
    state: SieState,
    /// The closure's waypoints (`config.waypoints` states of the last refit's window, row-major)
    /// and their goal side `m(w)`; empty without a closure.
    waypoints: Vec<f32>,
    waypoint_goals: Vec<f32>,
    to_waypoints: Scratch<f32>,
    from_waypoints: Scratch<f32>,
    input: Scratch<f32>,
    feats: Scratch<f32>,
    cross: Scratch<f32>,
    scores: Scratch<f64>,
    design: Scratch<f32>,
}

impl std::fmt::Debug for LogisticSie {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogisticSie")
            .field("state_dim", &self.state_dim)
            .field("goal_dim", &self.goal_dim)
            .field("features", &self.features.output_dim())
            .field("refits", &self.state.refits)
            .finish()
    }
}

impl LogisticSie {
    pub(crate) fn new(
        config: LogisticSieConfig,
        state_dim: usize,
        goal_dim: usize,
        seed: u64,
    ) -> Result<Self, ModelError> {
        let mut rng = rsa_core::stream(seed, "linear/sie/features");
        let features = match &config.features {
            FeatureMapConfig::Pair(p) => SieFeatures::Pair(p.build(state_dim, goal_dim, &mut rng)?),
            other => SieFeatures::Joint(other.build(state_dim + goal_dim, &mut rng)?.into()),
        };
        let d = features.output_dim();
        Ok(Self {
            config,
            state_dim,
            goal_dim,
            features,
            state: SieState { beta: vec![0.0; d], fit_calls: 0, refits: 0 },
            waypoints: vec![],
            waypoint_goals: vec![],
            to_waypoints: Scratch::default(),
            from_waypoints: Scratch::default(),
            input: Scratch::default(),
            feats: Scratch::default(),
            cross: Scratch::default(),
            scores: Scratch::default(),
            design: Scratch::default(),
        })
    }

    /// The configuration it was built from.
    pub fn config(&self) -> &LogisticSieConfig {
        &self.config
    }

    /// Number of features `d`.
    pub fn feature_dim(&self) -> usize {
        self.features.output_dim()
    }

    /// Changes the L2 penalty (e.g. after a [`ModelError::Singular`]); used from the next fit on.
    pub fn set_l2(&mut self, l2: f64) {
        self.config.l2 = l2;
    }

    /// The current weights `beta` (length `d`).
    pub fn weights(&self) -> &[f64] {
        &self.state.beta
    }

    /// Replaces the weights (e.g. to warm-start from another model).
    #[track_caller]
    pub fn set_weights(&mut self, beta: &[f64]) {
        assert_eq!(beta.len(), self.state.beta.len(), "set_weights: length must be feature_dim");
        self.state.beta.copy_from_slice(beta);
    }

    /// The closure's waypoints, `n_w x state_dim` row-major (empty without `config.waypoints`
    /// or before the first refit).
    pub fn waypoints(&self) -> &[f32] {
        &self.waypoints
    }

    /// Chooses the waypoints from the states of a fitted window (pair features only, as the
    /// config's validation ensures).
    fn set_waypoints(&mut self, states: &[f32]) {
        let SieFeatures::Pair(p) = &self.features else { return };
        pick_waypoints(states, self.state_dim, self.config.waypoints, &mut self.waypoints);
        waypoint_goals(&self.waypoints, self.state_dim, p.state_indices(), &mut self.waypoint_goals);
    }

    /// `I(s_i, g_j)` of the model alone, `out[j * n_s + i]`.
    fn direct_cross(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]) {
        let (sd, gd) = (self.state_dim, self.goal_dim);
        let (n_s, n_g) = (states.len() / sd, goals.len() / gd);
        assert_eq!(out.len(), n_s * n_g, "predict_cross: out must be n_g x n_s");
        let mut z = std::mem::take(&mut self.scores);
        let zs = z.get(n_s * n_g);
        match &self.features {
            SieFeatures::Pair(p) => p.cross_scores(states, goals, &self.state.beta, &mut self.cross.0, zs),
            SieFeatures::Joint(_) => {
                // One goal at a time: repeat it against every state.
                let mut g_rep = std::mem::take(&mut self.cross);
                let g = g_rep.get(n_s * gd);
                for j in 0..n_g {
                    for i in 0..n_s {
                        g[i * gd..(i + 1) * gd].copy_from_slice(&goals[j * gd..(j + 1) * gd]);
                    }
                    self.logits(states, g, &mut zs[j * n_s..(j + 1) * n_s]);
                }
                self.cross = g_rep;
            }
        }
        for (o, &v) in out.iter_mut().zip(zs.iter()) {
            *o = sigmoid(v) as f32;
        }
        self.scores = z;
    }

    /// The model's estimates to and from every waypoint: `I(s_i, w_k)` at `[k * n_s + i]` and
    /// `I(w_k, g_j)` at `[j * n_w + k]`, in the two scratch tables; returns `n_w`.
    fn legs(&mut self, states: &[f32], goals: &[f32]) -> usize {
        let n_w = self.waypoints.len() / self.state_dim;
        let (n_s, n_g) = (states.len() / self.state_dim, goals.len() / self.goal_dim);
        let (ws, wg) = (std::mem::take(&mut self.waypoints), std::mem::take(&mut self.waypoint_goals));
        let (mut to, mut from) =
            (std::mem::take(&mut self.to_waypoints), std::mem::take(&mut self.from_waypoints));
        self.direct_cross(states, &wg, to.get(n_w * n_s));
        self.direct_cross(&ws, goals, from.get(n_g * n_w));
        (self.waypoints, self.waypoint_goals, self.to_waypoints, self.from_waypoints) = (ws, wg, to, from);
        n_w
    }

    /// Maps `n` pairs to features.
    ///
    /// # Shapes
    /// `states`: `n x state_dim`, `goals`: `n x goal_dim`, `out`: `n x feature_dim`.
    pub fn features_of(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]) {
        let n = states.len() / self.state_dim;
        match &self.features {
            SieFeatures::Pair(p) => p.map_pairs(states, goals, out),
            SieFeatures::Joint(m) => {
                let (sd, gd) = (self.state_dim, self.goal_dim);
                let buf = self.input.get(n * (sd + gd));
                for i in 0..n {
                    let parts = [&states[i * sd..(i + 1) * sd], &goals[i * gd..(i + 1) * gd]];
                    gather(&parts, None, &mut buf[i * (sd + gd)..(i + 1) * (sd + gd)]);
                }
                m.map(buf, out);
            }
        }
    }

    /// The logits `beta . f(s_i, g_i)`.
    ///
    /// # Shapes
    /// `states`: `n x state_dim`, `goals`: `n x goal_dim`, `out`: `n`.
    #[track_caller]
    pub fn logits(&mut self, states: &[f32], goals: &[f32], out: &mut [f64]) {
        let (sd, gd, d) = (self.state_dim, self.goal_dim, self.feature_dim());
        let n = out.len();
        assert_eq!(states.len(), n * sd, "logits: states must be n x {sd}");
        assert_eq!(goals.len(), n * gd, "logits: goals must be n x {gd}");
        let mut feats = std::mem::take(&mut self.feats);
        for start in (0..n).step_by(CHUNK) {
            let m = CHUNK.min(n - start);
            let f = feats.get(m * d);
            self.features_of(&states[start * sd..(start + m) * sd], &goals[start * gd..(start + m) * gd], f);
            for (r, o) in out[start..start + m].iter_mut().enumerate() {
                *o =
                    f[r * d..(r + 1) * d].iter().zip(&self.state.beta).map(|(&x, &b)| f64::from(x) * b).sum();
            }
        }
        self.feats = feats;
    }
}

impl Checkpoint for LogisticSie {
    fn save_state(&self) -> Result<Vec<u8>, ModelError> {
        rsa_core::to_bytes(&SavedSie { state: self.state.clone(), waypoints: self.waypoints.clone() })
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), ModelError> {
        // Checkpoints from before the closure hold the state alone.
        let SavedSie { state: s, waypoints } = match rsa_core::from_bytes(bytes) {
            Ok(saved) => saved,
            Err(e) => rsa_core::from_bytes::<SieState>(bytes)
                .map(|state| SavedSie { state, waypoints: vec![] })
                .map_err(|_| e)?,
        };
        if waypoints.len() % self.state_dim != 0 || waypoints.len() / self.state_dim > self.config.waypoints {
            return Err(ModelError::Checkpoint(format!(
                "LogisticSie: checkpoint has {} waypoint values, this model takes at most {} waypoints of {} values",
                waypoints.len(),
                self.config.waypoints,
                self.state_dim
            )));
        }
        if s.beta.len() != self.state.beta.len() {
            return Err(ModelError::Checkpoint(format!(
                "LogisticSie: checkpoint has {} weights, this model has {} features",
                s.beta.len(),
                self.state.beta.len()
            )));
        }
        self.state = s;
        if let SieFeatures::Pair(p) = &self.features {
            waypoint_goals(&waypoints, self.state_dim, p.state_indices(), &mut self.waypoint_goals);
        }
        self.waypoints = waypoints;
        Ok(())
    }
}

impl ReachabilityEstimator for LogisticSie {
    fn state_dim(&self) -> usize {
        self.state_dim
    }
    fn goal_dim(&self) -> usize {
        self.goal_dim
    }

    #[track_caller]
    fn predict(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]) {
        let n = out.len();
        let mut z = std::mem::take(&mut self.scores);
        let zs = z.get(n);
        self.logits(states, goals, zs);
        for (o, &v) in out.iter_mut().zip(zs.iter()) {
            *o = sigmoid(v) as f32;
        }
        self.scores = z;
        if !self.waypoints.is_empty() {
            let (n, n_w) = (out.len(), self.legs(states, goals));
            let (to, from) = (&self.to_waypoints.0[..n_w * n], &self.from_waypoints.0[..n * n_w]);
            close_paired(out, to, from, n_w, self.config.waypoint_power as f32);
        }
    }

    fn fit(&mut self, data: PairBatch<'_>) -> Result<Stats, ModelError> {
        let (sd, gd, d) = (self.state_dim, self.goal_dim, self.feature_dim());
        let n = data.n;
        assert_eq!(data.states.len(), n * sd, "fit: states must be n x {sd}");
        assert_eq!(data.goals.len(), n * gd, "fit: goals must be n x {gd}");
        assert_eq!(data.labels.len(), n, "fit: labels must be n");
        self.state.fit_calls += 1;
        if !(self.state.fit_calls - 1).is_multiple_of(self.config.refit_every as u64) {
            return Ok(Stats::new().with("charts/sie_refit", 0.0));
        }
        if n == 0 {
            return Err(ModelError::NotEnoughData { what: "LogisticSie::fit", have: 0, need: 1 });
        }
        check_finite("LogisticSie::fit states", data.states)?;
        check_finite("LogisticSie::fit goals", data.goals)?;
        if let Some(i) = data.labels.iter().position(|l| !(0.0..=1.0).contains(l)) {
            return Err(ModelError::NonFinite {
                what: "LogisticSie::fit labels (must be in [0, 1])",
                index: i,
                value: f64::from(data.labels[i]),
            });
        }
        // Features, mapped in chunks into a design matrix kept between fits (never cloned).
        let mut design = std::mem::take(&mut self.design);
        let x = design.get(n * d);
        for start in (0..n).step_by(CHUNK) {
            let m = CHUNK.min(n - start);
            let (s_chunk, g_chunk) =
                (&data.states[start * sd..(start + m) * sd], &data.goals[start * gd..(start + m) * gd]);
            self.features_of(s_chunk, g_chunk, &mut x[start * d..(start + m) * d]);
        }
        let y: Vec<f64> = data.labels.iter().map(|&l| f64::from(l)).collect();
        let positives: f64 = y.iter().sum();
        let w: Vec<f64> = if self.config.class_balance && positives > 0.0 && positives < n as f64 {
            let (wp, wn) = (n as f64 / (2.0 * positives), n as f64 / (2.0 * (n as f64 - positives)));
            y.iter().map(|&l| l * wp + (1.0 - l) * wn).collect()
        } else {
            vec![1.0; n]
        };
        let c = &self.config;
        let report = irls(x, &y, &w, d, c.l2, c.max_iter, c.tol, &mut self.state.beta);
        self.design = design;
        let report = report?;
        self.state.refits += 1;
        if self.config.waypoints > 0 {
            self.set_waypoints(data.states);
        }
        Ok(Stats::new()
            .with("charts/sie_refit", 1.0)
            .with("losses/sie_bce", report.mean_bce)
            .with("charts/sie_iterations", report.iterations as f64)
            .with("charts/sie_converged", if report.converged { 1.0 } else { 0.0 })
            .with("charts/sie_grad_max", report.grad_max)
            .with("charts/sie_positive_rate", positives / n as f64))
    }

    fn data_request(&self) -> DataRequest {
        DataRequest::Window { len: self.config.window }
    }

    #[track_caller]
    fn predict_cross(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]) {
        self.direct_cross(states, goals, out);
        if !self.waypoints.is_empty() {
            let n_w = self.legs(states, goals);
            let (n_s, n_g) = (states.len() / self.state_dim, goals.len() / self.goal_dim);
            let (to, from) = (&self.to_waypoints.0[..n_w * n_s], &self.from_waypoints.0[..n_g * n_w]);
            close_cross(out, to, from, n_s, n_w, self.config.waypoint_power as f32);
        }
    }
}
