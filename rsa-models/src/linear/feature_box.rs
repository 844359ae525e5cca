//! Boxes of feature maps from the task: a grid whose `low`/`high` are left out covers the task's
//! bounds of the coordinates it sees; an explicit box that leaves part of them uncovered is warned
//! about (the features there extrapolate, and a held-out map can fall outside the grid).

use rsa_core::EnvSpec;

use super::{FeatureMapConfig, LinearSfConfig, LogisticSieConfig, PairConfig};

/// Tolerance (in input units) below which a box edge counts as covering the task's.
const COVER_TOL: f32 = 1e-4;

/// The parts of `[low, high]` an explicit box `[l, h]` leaves out, as `(dimension, task range)`.
fn uncovered(l: &[f32], h: &[f32], low: &[f32], high: &[f32]) -> Vec<(usize, f32, f32)> {
    (0..l.len().min(low.len()))
        .filter(|&d| l[d] > low[d] + COVER_TOL || h[d] < high[d] - COVER_TOL)
        .map(|d| (d, low[d], high[d]))
        .collect()
}

fn pick(v: &[f32], indices: &[usize]) -> Vec<f32> {
    indices.iter().map(|&i| v.get(i).copied().unwrap_or(f32::NAN)).collect()
}

impl FeatureMapConfig {
    /// Fills every RBF grid box left empty with the given bounds of this map's input (`low`,
    /// `high`: `input_dim` values each), recursing into pair and block maps; warns, naming
    /// `field`, about explicit boxes that leave part of the bounds uncovered. Returns the
    /// warnings issued (also logged with `tracing::warn!`).
    pub fn resolve_box(&mut self, low: &[f32], high: &[f32], field: &str) -> Vec<String> {
        let mut warnings = vec![];
        match self {
            FeatureMapConfig::RbfGrid(c) => {
                if low.iter().chain(high).any(|v| !v.is_finite()) {
                    return warnings; // unbounded coordinates: the box must be given explicitly
                }
                if c.low.is_empty() && c.high.is_empty() {
                    c.low = low.to_vec();
                    c.high = high.to_vec();
                } else if c.low.len() == low.len() && c.high.len() == high.len() {
                    for (d, lo, hi) in uncovered(&c.low, &c.high, low, high) {
                        warnings.push(format!(
                            "{field}: the grid box [{}, {}] of input {d} leaves part of the task's range \
                             [{lo}, {hi}] uncovered (leave low/high out to use the task's bounds)",
                            c.low[d], c.high[d]
                        ));
                    }
                }
            }
            FeatureMapConfig::Pair(c) => {
                let gd = c.state_indices.len();
                if low.len() >= gd {
                    let (gl, gh) = (&low[low.len() - gd..], &high[high.len() - gd..]);
                    warnings.extend(c.resolve_goal_box(gl, gh, field));
                }
            }
            FeatureMapConfig::Blocks(c) => {
                for (i, b) in c.blocks.iter_mut().enumerate() {
                    let path = format!("{field}.blocks[{i}].map");
                    warnings.extend(b.map.resolve_box(
                        &pick(low, &b.indices),
                        &pick(high, &b.indices),
                        &path,
                    ));
                    if let Some(t) = &mut b.times {
                        let path = format!("{field}.blocks[{i}].times.map");
                        let idx = t.indices_for(&b.indices, low.len());
                        warnings.extend(t.map.resolve_box(&pick(low, &idx), &pick(high, &idx), &path));
                    }
                }
            }
            FeatureMapConfig::RandomFourier(_)
            | FeatureMapConfig::Polynomial(_)
            | FeatureMapConfig::Identity(_) => {}
        }
        for w in &warnings {
            tracing::warn!("{w}");
        }
        warnings
    }
}

impl PairConfig {
    /// [`FeatureMapConfig::resolve_box`] for the goal-space maps: `base` sees goals (`low`,
    /// `high`: the goal box), `difference` sees `m(s) - g` (the box `[low - high, high - low]`).
    pub fn resolve_goal_box(&mut self, low: &[f32], high: &[f32], field: &str) -> Vec<String> {
        let mut w = self.base.resolve_box(low, high, &format!("{field}.base"));
        if let Some(d) = &mut self.difference {
            let span: Vec<f32> = low.iter().zip(high).map(|(l, h)| h - l).collect();
            let neg: Vec<f32> = span.iter().map(|s| -s).collect();
            w.extend(d.resolve_box(&neg, &span, &format!("{field}.difference")));
        }
        w
    }
}

impl LogisticSieConfig {
    /// Fills the feature boxes left empty from the task's state and goal bounds (see
    /// [`FeatureMapConfig::resolve_box`]); returns the coverage warnings.
    pub fn resolve_box(&mut self, spec: &EnvSpec) -> Vec<String> {
        match &mut self.features {
            FeatureMapConfig::Pair(p) => {
                p.resolve_goal_box(&spec.goal_low, &spec.goal_high, "estimator.features")
            }
            other => {
                let low: Vec<f32> = spec.state_low.iter().chain(&spec.goal_low).copied().collect();
                let high: Vec<f32> = spec.state_high.iter().chain(&spec.goal_high).copied().collect();
                other.resolve_box(&low, &high, "estimator.features")
            }
        }
    }
}

impl LogisticSieConfig {
    /// The config with boxes left empty filled from an explicit goal box (for models built
    /// without a task; the registry uses [`LogisticSieConfig::resolve_box`]).
    #[must_use]
    pub fn with_goal_box(mut self, low: &[f32], high: &[f32]) -> Self {
        if let FeatureMapConfig::Pair(p) = &mut self.features {
            p.resolve_goal_box(low, high, "estimator.features");
        }
        self
    }
}

impl LinearSfConfig {
    /// The config with boxes left empty filled from an explicit box of the map's input (`[s, a]`
    /// after `input_indices`), for models built without a task.
    #[must_use]
    pub fn with_input_box(mut self, low: &[f32], high: &[f32]) -> Self {
        self.features.resolve_box(low, high, "successor_features.features");
        self
    }

    /// Fills the feature boxes left empty from the task's bounds of `[s, a]` (actions in policy
    /// units, `[-1, 1]`), after `input_indices`; returns the coverage warnings.
    pub fn resolve_box(&mut self, spec: &EnvSpec) -> Vec<String> {
        let unit = vec![1.0f32; spec.action_dim];
        let mut low: Vec<f32> = spec.state_low.clone();
        low.extend(unit.iter().map(|u| -u));
        let mut high: Vec<f32> = spec.state_high.clone();
        high.extend(&unit);
        if let Some(idx) = &self.input_indices {
            low = pick(&low, idx);
            high = pick(&high, idx);
        }
        self.features.resolve_box(&low, &high, "successor_features.features")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::{BlockConfig, BlocksConfig, FactorConfig, IdentityConfig, RbfGridConfig};

    #[test]
    fn empty_boxes_take_the_task_bounds_and_short_boxes_are_warned_about() {
        let mut c = FeatureMapConfig::Blocks(BlocksConfig {
            blocks: vec![
                BlockConfig {
                    indices: vec![0, 1],
                    map: Box::new(FeatureMapConfig::RbfGrid(RbfGridConfig::default())),
                    times: None,
                },
                BlockConfig {
                    indices: vec![1, 0],
                    map: Box::new(FeatureMapConfig::RbfGrid(RbfGridConfig::over(
                        &[0.0, 0.0],
                        &[3.0, 2.0],
                        &[3, 2],
                    ))),
                    times: Some(FactorConfig {
                        indices: None,
                        map: Box::new(FeatureMapConfig::Identity(IdentityConfig::default())),
                    }),
                },
            ],
        });
        let w = c.resolve_box(&[0.0, 0.0, -1.0], &[5.0, 4.0, 1.0], "f");
        let FeatureMapConfig::Blocks(b) = &c else { unreachable!() };
        let FeatureMapConfig::RbfGrid(g) = &*b.blocks[0].map else { unreachable!() };
        assert_eq!((g.low.as_slice(), g.high.as_slice()), (&[0.0, 0.0][..], &[5.0, 4.0][..]));
        // The second grid sees (y, x): [0, 3] x [0, 2] misses y in (3, 4] and x in (2, 5].
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].contains("f.blocks[1].map") && w[0].contains("[0, 4]"), "{w:?}");
        c.validate(3, "f").expect("resolved config is valid");
        assert_eq!(c.build(3, &mut rsa_core::stream(0, "t")).expect("build").output_dim(), 15 + 6 * 2);
    }
}
