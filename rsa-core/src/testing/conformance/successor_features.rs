//! `check_successor_features`: shapes, finiteness, batch/single consistency, determinism, checkpoints.

use super::{CheckError, ensure, fail, first_non_finite, max_diff, uniform_vec};
use crate::{DataRequest, SfBatch, SuccessorFeatures, stream};

/// Checks successor features built by `make(seed)` on random transitions in `[-1, 1]`:
/// finite predictions; batched equal one-by-one; updates succeed and keep predictions finite;
/// same seed and data give identical predictions; a saved state restores identical predictions.
pub fn check_successor_features(make: &dyn Fn(u64) -> Box<dyn SuccessorFeatures>) -> Result<(), CheckError> {
    let mut sf = make(5);
    let (sd, ad) = (sf.state_dim(), sf.action_dim());
    ensure(sd > 0 && ad > 0, "dims", || format!("state_dim {sd}, action_dim {ad}"))?;
    let mut rng = stream(13, "check_successor_features");
    let n = match sf.data_request() {
        DataRequest::Window { len } | DataRequest::Minibatch { size: len } => len.clamp(8, 256),
    };
    let states = uniform_vec(&mut rng, n * sd, -1.0, 1.0);
    let actions = uniform_vec(&mut rng, n * ad, -1.0, 1.0);
    let next_states = uniform_vec(&mut rng, n * sd, -1.0, 1.0);
    let next_actions = uniform_vec(&mut rng, n * ad, -1.0, 1.0);
    let phi = uniform_vec(&mut rng, n, 0.0, 0.2);
    let dones = vec![0.0; n];
    let batch = SfBatch {
        n,
        states: &states,
        actions: &actions,
        phi: &phi,
        next_states: &next_states,
        next_actions: &next_actions,
        dones: &dones,
    };
    let predict = |m: &mut Box<dyn SuccessorFeatures>| {
        let mut out = vec![0.0; n];
        m.predict(&states, &actions, &mut out);
        out
    };
    let p0 = predict(&mut sf);
    if let Some(i) = first_non_finite(&p0) {
        return fail("finite", format!("prediction {i} before update is {}", p0[i]));
    }
    for _ in 0..3 {
        sf.update(batch).or_else(|e| fail("update", e.to_string()))?;
    }
    let after = predict(&mut sf);
    if let Some(i) = first_non_finite(&after) {
        return fail("finite", format!("prediction {i} after update is {}", after[i]));
    }
    for i in 0..8 {
        let mut one = [0.0];
        sf.predict(&states[i * sd..(i + 1) * sd], &actions[i * ad..(i + 1) * ad], &mut one);
        ensure((one[0] - after[i]).abs() <= 1e-5 * (1.0 + after[i].abs()), "batch_vs_single", || {
            format!("row {i}: batch {} vs single {}", after[i], one[0])
        })?;
    }
    let mut twin = make(5);
    for _ in 0..3 {
        twin.update(batch).or_else(|e| fail("update", e.to_string()))?;
    }
    ensure(max_diff(&predict(&mut twin), &after) == 0.0, "determinism", || {
        "same seed and data gave different psi".into()
    })?;
    let saved = sf.save_state().or_else(|e| fail("checkpoint", e.to_string()))?;
    sf.update(batch).or_else(|e| fail("update", e.to_string()))?;
    sf.load_state(&saved).or_else(|e| fail("checkpoint", e.to_string()))?;
    ensure(max_diff(&predict(&mut sf), &after) == 0.0, "checkpoint", || {
        "load_state did not restore psi".into()
    })?;
    Ok(())
}
