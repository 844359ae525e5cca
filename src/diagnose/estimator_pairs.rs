//! The pairs `I` was fitted to at the last checkpoint diagnosed (`estimator_pairs.csv`): the
//! estimator's data, oldest first, so a model can be studied apart from the data it learnt from
//! (refit offline, scored against `reachability_pairs.csv`'s truth).

use std::fmt::Write as _;

use rsa_core::EstimatorPairs;

use super::csv_text::{end_row_with, header, push_values};

/// The CSV text: a header `env_step,order,s0..s{n-1},g0..g{m-1},label,v`, then one row per pair,
/// `order` 0 for the oldest, `v` the forward critic's value at that checkpoint (empty without one).
///
/// # Panics
/// If `pairs` does not hold `n` states of `state_dim`, goals of `goal_dim` and labels, or
/// `values` not `n` values.
#[track_caller]
pub fn estimator_pairs_csv(
    env_step: u64,
    pairs: &EstimatorPairs,
    values: Option<&[f32]>,
    state_dim: usize,
    goal_dim: usize,
) -> String {
    assert!(
        pairs.states.len() == pairs.n * state_dim
            && pairs.goals.len() == pairs.n * goal_dim
            && pairs.labels.len() == pairs.n
            && values.is_none_or(|v| v.len() == pairs.n),
        "estimator_pairs_csv: {} pairs of state_dim {state_dim} and goal_dim {goal_dim}",
        pairs.n
    );
    let mut out = header("env_step,order", &[("s", state_dim), ("g", goal_dim)], "label,v");
    for k in 0..pairs.n {
        let _ = write!(out, "{env_step},{k}");
        push_values(&mut out, &pairs.states[k * state_dim..(k + 1) * state_dim]);
        push_values(&mut out, &pairs.goals[k * goal_dim..(k + 1) * goal_dim]);
        let _ = write!(out, ",{}", pairs.labels[k]);
        end_row_with(&mut out, values.map(|v| v[k]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_row_per_pair_oldest_first_with_its_state_goal_and_label() {
        let pairs = EstimatorPairs {
            n: 2,
            states: vec![0.5, -1.0, 2.0, 3.0],
            goals: vec![0.25, 4.0],
            labels: vec![1.0, 0.0],
        };
        let text = estimator_pairs_csv(500, &pairs, None, 2, 1);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines, ["env_step,order,s0,s1,g0,label,v", "500,0,0.5,-1,0.25,1,", "500,1,2,3,4,0,"]);
        let text = estimator_pairs_csv(500, &pairs, Some(&[-1.5, -3.0]), 2, 1);
        assert_eq!(text.lines().nth(2), Some("500,1,2,3,4,0,-3"));
    }
}
