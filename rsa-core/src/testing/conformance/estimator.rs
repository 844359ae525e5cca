//! `check_estimator`: shapes, range, batch/single and cross/pair consistency, determinism, checkpoints.

use super::{CheckError, ensure, fail, first_non_finite, max_diff, uniform_vec};
use crate::{DataRequest, PairBatch, ReachabilityEstimator, stream};

/// Checks a reachability estimator built by `make(seed)` on inputs drawn from `[-1, 1]`:
/// outputs finite and in `[0, 1]`; batched predictions equal one-by-one predictions;
/// `predict_cross` equals `predict` on the pairs; two instances of one seed fitted on the same data
/// predict identically; a saved state restores identical predictions after further fitting.
pub fn check_estimator(make: &dyn Fn(u64) -> Box<dyn ReachabilityEstimator>) -> Result<(), CheckError> {
    let mut est = make(3);
    let (sd, gd) = (est.state_dim(), est.goal_dim());
    ensure(sd > 0 && gd > 0, "dims", || format!("state_dim {sd}, goal_dim {gd}"))?;
    let mut rng = stream(11, "check_estimator");
    let n = 64;
    let states = uniform_vec(&mut rng, n * sd, -1.0, 1.0);
    let goals = uniform_vec(&mut rng, n * gd, -1.0, 1.0);
    // Label: reachable when the first state coordinate is near the first goal coordinate.
    let labels: Vec<f32> =
        (0..n).map(|i| f32::from(u8::from((states[i * sd] - goals[i * gd]).abs() < 0.5))).collect();
    let fit_n = match est.data_request() {
        DataRequest::Window { len } | DataRequest::Minibatch { size: len } => len.clamp(1, n),
    };
    let batch = PairBatch {
        n: fit_n,
        states: &states[..fit_n * sd],
        goals: &goals[..fit_n * gd],
        labels: &labels[..fit_n],
    };

    let predict = |e: &mut Box<dyn ReachabilityEstimator>| {
        let mut out = vec![0.0; n];
        e.predict(&states, &goals, &mut out);
        out
    };
    let check_range = |out: &[f32], when: &str| -> Result<(), CheckError> {
        if let Some(i) = first_non_finite(out) {
            return fail("finite", format!("{when}: prediction {i} is {}", out[i]));
        }
        ensure(out.iter().all(|p| (0.0..=1.0).contains(p)), "range", || {
            format!("{when}: a prediction is outside [0, 1]")
        })
    };
    check_range(&predict(&mut est), "before fit")?;
    for _ in 0..3 {
        est.fit(batch).or_else(|e| fail("fit", e.to_string()))?;
    }
    let after = predict(&mut est);
    check_range(&after, "after fit")?;

    // Batch vs single.
    for i in 0..8 {
        let mut one = [0.0];
        est.predict(&states[i * sd..(i + 1) * sd], &goals[i * gd..(i + 1) * gd], &mut one);
        ensure((one[0] - after[i]).abs() <= 1e-5, "batch_vs_single", || {
            format!("row {i}: batch {} vs single {}", after[i], one[0])
        })?;
    }
    // Cross vs pairs.
    let (ns, ng) = (5, 4);
    let mut cross = vec![0.0; ns * ng];
    est.predict_cross(&states[..ns * sd], &goals[..ng * gd], &mut cross);
    for j in 0..ng {
        for i in 0..ns {
            let mut one = [0.0];
            est.predict(&states[i * sd..(i + 1) * sd], &goals[j * gd..(j + 1) * gd], &mut one);
            ensure((one[0] - cross[j * ns + i]).abs() <= 1e-5, "predict_cross", || {
                format!("cross[{j}, {i}] = {} but predict gives {}", cross[j * ns + i], one[0])
            })?;
        }
    }
    // Determinism by seed.
    let mut twin = make(3);
    for _ in 0..3 {
        twin.fit(batch).or_else(|e| fail("fit", e.to_string()))?;
    }
    let twin_out = predict(&mut twin);
    ensure(max_diff(&twin_out, &after) == 0.0, "determinism", || {
        "same seed and data gave different predictions".into()
    })?;
    // Checkpoint round trip.
    let saved = est.save_state().or_else(|e| fail("checkpoint", e.to_string()))?;
    est.fit(batch).or_else(|e| fail("fit", e.to_string()))?;
    est.load_state(&saved).or_else(|e| fail("checkpoint", e.to_string()))?;
    let restored = predict(&mut est);
    ensure(max_diff(&restored, &after) == 0.0, "checkpoint", || {
        "load_state did not restore the predictions".into()
    })?;
    Ok(())
}
