//! Conformance checks: call them from a plugin's own tests to verify it honours its trait.
//!
//! Each check returns `Err(CheckError)` naming the property that failed, so a test can
//! `check_x(...).unwrap()` and read a useful message, and the kit itself can be tested on
//! deliberately broken plugins.

mod env;
mod estimator;
mod explorer;
mod feature_map;
mod policy;
mod successor_features;

pub use env::{EnvCheck, check_env};
pub use estimator::check_estimator;
pub use explorer::check_explorer;
pub use feature_map::check_feature_map;
pub use policy::{check_learner, check_policy};
pub use successor_features::check_successor_features;

/// A conformance property that does not hold.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("conformance check `{check}` failed: {detail}")]
pub struct CheckError {
    /// Name of the property (`dims`, `determinism`, `bounds`, ...).
    pub check: &'static str,
    /// What was observed.
    pub detail: String,
}

pub(crate) fn fail<T>(check: &'static str, detail: impl Into<String>) -> Result<T, CheckError> {
    Err(CheckError { check, detail: detail.into() })
}

pub(crate) fn ensure(
    cond: bool,
    check: &'static str,
    detail: impl FnOnce() -> String,
) -> Result<(), CheckError> {
    if cond { Ok(()) } else { fail(check, detail()) }
}

/// Index of the first non-finite value.
pub(crate) fn first_non_finite(v: &[f32]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// Uniform values in `[lo, hi)`, `n` of them.
pub(crate) fn uniform_vec(rng: &mut crate::Rng, n: usize, lo: f32, hi: f32) -> Vec<f32> {
    (0..n).map(|_| crate::uniform(rng, lo, hi)).collect()
}

/// Max absolute difference of two slices.
pub(crate) fn max_diff(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}
