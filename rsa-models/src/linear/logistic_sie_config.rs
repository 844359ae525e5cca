//! Configuration of [`LogisticSie`](super::LogisticSie), the logistic-regression estimator of `I(s, g)`.

use rsa_core::ModelError;
use serde::{Deserialize, Serialize};

use super::util::invalid;
use super::{FeatureMapConfig, LogisticSie, PairConfig};

/// Most waypoints a closure may use (each scored pair costs two estimates per waypoint).
pub const MAX_WAYPOINTS: usize = 4096;

/// Parameters of [`LogisticSie`]. The defaults suit the point maze: `[x, y, vx, vy]` states, 2-D
/// goals, RBF features of `m(s) = (x, y)` and of `g` on the 5 x 3 cell grid plus their products
/// (256 features), so reachability can differ per (cell, cell) pair as the walls demand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LogisticSieConfig {
    /// Features of the pair (default: `pair` with RBF base, see [`PairConfig`]). A non-`pair` map
    /// is applied to the concatenation `[s, g]`.
    pub features: FeatureMapConfig,
    /// L2 penalty `l2 / 2 |beta|^2` added to the summed (weighted) cross-entropy; sklearn's
    /// `C = 1 / l2` (default: 1.0).
    pub l2: f64,
    /// Newton iterations per fit at most (default: 25).
    pub max_iter: usize,
    /// Stop when the largest Newton step component is below `tol * (1 + max |beta|)` (default: 1e-6).
    pub tol: f64,
    /// Weight classes so that positives and negatives count equally (default: false).
    pub class_balance: bool,
    /// Pairs the fit asks for: the most recent `window` of the forward buffer (default: 50000).
    pub window: usize,
    /// Refit on every `refit_every`-th call of `fit`, skipping the others cheaply (default: 1).
    pub refit_every: usize,
    /// Waypoints of the one-hop closure `I(s, g) = max(I(s, g), max_k (I(s, w_k) I(w_k, g))^p)`:
    /// this many states of the fitted window, spread evenly over it and chosen anew at every refit
    /// (default: 0, no closure; needs `pair` features, whose `m(s)` gives a waypoint's goal side).
    pub waypoints: usize,
    /// The hop's exponent `p` (default: 1.0, the product of the two legs; larger charges a hop more).
    pub waypoint_power: f64,
}

impl Default for LogisticSieConfig {
    fn default() -> Self {
        Self {
            features: FeatureMapConfig::Pair(PairConfig::default()),
            l2: 1.0,
            max_iter: 25,
            tol: 1e-6,
            class_balance: false,
            window: 50_000,
            refit_every: 1,
            waypoints: 0,
            waypoint_power: 1.0,
        }
    }
}

impl LogisticSieConfig {
    /// Checks every field for the given dimensions, naming the bad field and the allowed values.
    pub fn validate(&self, state_dim: usize, goal_dim: usize) -> Result<(), ModelError> {
        if state_dim == 0 {
            return Err(invalid("state_dim", 0, "at least 1"));
        }
        if goal_dim == 0 {
            return Err(invalid("goal_dim", 0, "at least 1"));
        }
        match &self.features {
            FeatureMapConfig::Pair(p) => p.validate(state_dim, goal_dim, "features")?,
            other => other.validate(state_dim + goal_dim, "features")?,
        }
        if !(self.l2.is_finite() && self.l2 >= 0.0) {
            return Err(invalid("l2", self.l2, "a finite number >= 0 (0 = no penalty, may be singular)"));
        }
        if self.max_iter == 0 {
            return Err(invalid("max_iter", 0, "at least 1"));
        }
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(invalid("tol", self.tol, "a positive finite number"));
        }
        if self.window == 0 {
            return Err(invalid("window", 0, "at least 1 pair"));
        }
        if self.refit_every == 0 {
            return Err(invalid("refit_every", 0, "at least 1 (1 = refit on every call)"));
        }
        if self.waypoints > 0 && !matches!(self.features, FeatureMapConfig::Pair(_)) {
            return Err(invalid(
                "waypoints",
                self.waypoints,
                "0 unless features.kind = \"pair\" (a waypoint's goal side is its m(s), which only pair features define)",
            ));
        }
        if self.waypoints > MAX_WAYPOINTS {
            return Err(invalid("waypoints", self.waypoints, &format!("at most {MAX_WAYPOINTS}")));
        }
        if !(self.waypoint_power.is_finite() && self.waypoint_power >= 1.0) {
            return Err(invalid(
                "waypoint_power",
                self.waypoint_power,
                "a finite number >= 1 (1 = the plain product)",
            ));
        }
        Ok(())
    }

    /// Validates and builds the estimator; `seed` drives any random features.
    pub fn init(&self, state_dim: usize, goal_dim: usize, seed: u64) -> Result<LogisticSie, ModelError> {
        self.validate(state_dim, goal_dim)?;
        LogisticSie::new(self.clone(), state_dim, goal_dim, seed)
    }
}
