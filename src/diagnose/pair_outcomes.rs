//! Every truth pair of every checkpoint as one CSV row (`reachability_pairs.csv`): the start
//! state, the goal, `I(s, g)` and whether the greedy forward policy reached the goal, so an
//! estimator's ranking can be studied beyond its AUC (which pairs fail, against which reference).

use std::fmt::Write as _;

use super::csv_text::{end_row_with, header, push_values};
use super::reachability_truth::TruthPairs;

/// The rows of one checkpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckpointPairs {
    /// Env step of the checkpoint.
    pub env_step: u64,
    /// `I(s, g)` per pair.
    pub predicted: Vec<f32>,
    /// The greedy rollout's outcome per pair.
    pub reached: Vec<bool>,
    /// The forward policy's value `V(s, g)` per pair, when the agent has a critic.
    pub value: Option<Vec<f32>>,
}

/// The CSV text: a header `env_step,set,s0..s{n-1},g0..g{m-1},i,reached,v`, then one row per
/// checkpoint and pair (`reached` is 0 or 1; `v` the forward critic's value, empty without one).
///
/// # Panics
/// If a checkpoint's `predicted` or `reached` does not have one value per pair.
#[track_caller]
pub fn pair_outcomes_csv(pairs: &TruthPairs, checkpoints: &[CheckpointPairs]) -> String {
    let mut out = header("env_step,set", &[("s", pairs.state_dim), ("g", pairs.goal_dim)], "i,reached,v");
    for c in checkpoints {
        assert!(
            c.predicted.len() == pairs.len()
                && c.reached.len() == pairs.len()
                && c.value.as_ref().is_none_or(|v| v.len() == pairs.len()),
            "pair_outcomes_csv: one value per pair"
        );
        for k in 0..pairs.len() {
            let _ = write!(out, "{},{}", c.env_step, pairs.sets[k].name());
            push_values(&mut out, pairs.state(k).iter().chain(pairs.goal(k)));
            let _ = write!(out, ",{},{}", c.predicted[k], u8::from(c.reached[k]));
            end_row_with(&mut out, c.value.as_ref().map(|v| v[k]));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::PairSet;

    #[test]
    fn one_row_per_checkpoint_and_pair_with_the_state_goal_prediction_and_outcome() {
        let pairs = TruthPairs {
            state_dim: 2,
            goal_dim: 1,
            states: vec![0.5, -1.0, 2.0, 3.0],
            goals: vec![0.25, 4.0],
            sets: vec![PairSet::Task, PairSet::Fig6Start],
        };
        let cps = [
            CheckpointPairs {
                env_step: 10,
                predicted: vec![0.75, 0.125],
                reached: vec![true, false],
                value: None,
            },
            CheckpointPairs {
                env_step: 20,
                predicted: vec![0.5, 1.0],
                reached: vec![false, true],
                value: Some(vec![-2.5, -0.5]),
            },
        ];
        let text = pair_outcomes_csv(&pairs, &cps);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines,
            [
                "env_step,set,s0,s1,g0,i,reached,v",
                "10,task,0.5,-1,0.25,0.75,1,",
                "10,fig6_start,2,3,4,0.125,0,",
                "20,task,0.5,-1,0.25,0.5,0,-2.5",
                "20,fig6_start,2,3,4,1,1,-0.5",
            ]
        );
    }
}
