//! `check_explorer`: shapes, finiteness, batch/single consistency, determinism, checkpoints.

use super::{CheckError, ensure, fail, first_non_finite, max_diff, uniform_vec};
use crate::{Explorer, stream};

/// Checks an explorer built by `make(seed)` on random states in `[-1, 1]`: finite bonuses;
/// batched equal one-by-one; updates succeed; same seed and data give identical bonuses; a saved
/// state restores identical bonuses.
pub fn check_explorer(make: &dyn Fn(u64) -> Box<dyn Explorer>) -> Result<(), CheckError> {
    let mut ex = make(9);
    let d = ex.input_dim();
    ensure(d > 0, "dims", || "input_dim is 0".into())?;
    let mut rng = stream(17, "check_explorer");
    let n = 64;
    let states = uniform_vec(&mut rng, n * d, -1.0, 1.0);
    let bonus = |e: &mut Box<dyn Explorer>| {
        let mut out = vec![0.0; n];
        e.bonus(&states, &mut out);
        out
    };
    let b0 = bonus(&mut ex);
    if let Some(i) = first_non_finite(&b0) {
        return fail("finite", format!("bonus {i} before update is {}", b0[i]));
    }
    for _ in 0..3 {
        ex.update(&states).or_else(|e| fail("update", e.to_string()))?;
    }
    let after = bonus(&mut ex);
    if let Some(i) = first_non_finite(&after) {
        return fail("finite", format!("bonus {i} after update is {}", after[i]));
    }
    for i in 0..8 {
        let mut one = [0.0];
        ex.bonus(&states[i * d..(i + 1) * d], &mut one);
        ensure((one[0] - after[i]).abs() <= 1e-5 * (1.0 + after[i].abs()), "batch_vs_single", || {
            format!("row {i}: batch {} vs single {}", after[i], one[0])
        })?;
    }
    let mut twin = make(9);
    for _ in 0..3 {
        twin.update(&states).or_else(|e| fail("update", e.to_string()))?;
    }
    ensure(max_diff(&bonus(&mut twin), &after) == 0.0, "determinism", || {
        "same seed and data gave different bonuses".into()
    })?;
    let saved = ex.save_state().or_else(|e| fail("checkpoint", e.to_string()))?;
    ex.update(&states).or_else(|e| fail("update", e.to_string()))?;
    ex.load_state(&saved).or_else(|e| fail("checkpoint", e.to_string()))?;
    ensure(max_diff(&bonus(&mut ex), &after) == 0.0, "checkpoint", || {
        "load_state did not restore the bonuses".into()
    })?;
    Ok(())
}
