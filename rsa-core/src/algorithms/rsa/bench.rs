//! The cost of one goal selection (Eq. 1) as the number of iterations k grows: the candidate
//! reservoir is bounded, so the cost must not grow with k.

use std::time::Instant;

use serde::Serialize;

use super::{Rsa, RsaConfig, RsaParts};
use crate::{Error, TaskInfo, Transition};

/// One row of [`goal_selection_cost`].
#[derive(Debug, Clone, Serialize)]
pub struct SelectionCost {
    /// Iterations simulated (forward-rollout endpoints offered to `G`).
    pub k: u64,
    /// Candidates held in the reservoir.
    pub candidates_held: usize,
    /// Median wall time of one selection, microseconds.
    pub median_us: f64,
}

/// Builds RSA from `parts`, fills `B_r` with `reset_states` states drawn from the task's goal pool
/// (zero velocity) and, for each `k` in `ks`, offers `k` rollout endpoints to the candidate set and
/// times `repeats` selections (median).
pub fn goal_selection_cost(
    cfg: RsaConfig,
    task: TaskInfo,
    parts: RsaParts,
    ks: &[u64],
    repeats: usize,
) -> Result<Vec<SelectionCost>, Error> {
    let mut rsa = Rsa::new(cfg, task, parts, 0)?;
    let (sd, gd, ad) = (rsa.task.spec.state_dim, rsa.task.spec.goal_dim, rsa.task.spec.action_dim);
    let mut state = vec![0.0; sd];
    let action = vec![0.0; ad];
    for _ in 0..4096 {
        let g = rsa.task.sample_goal(&mut rsa.rng).to_vec();
        state[..gd.min(sd)].copy_from_slice(&g[..gd.min(sd)]);
        rsa.pi_r.record(&Transition {
            state: &state,
            action: &action,
            reward: 0.0,
            extra_reward: 0.0,
            next_state: &state,
            goal: &g,
            next_achieved: &g,
            done: false,
            keep_done: false,
        });
    }
    let mut offered = 0u64;
    let mut rows = vec![];
    for &k in ks {
        while offered < k {
            let g = rsa.task.sample_goal(&mut rsa.rng).to_vec();
            rsa.candidates.offer(&g, &mut rsa.rng);
            offered += 1;
        }
        let mut times = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            rsa.cur.last = None;
            let t = Instant::now();
            let (g, _, _) = rsa.get_informative_goal(&state);
            times.push(t.elapsed().as_secs_f64() * 1e6);
            std::hint::black_box(g);
        }
        times.sort_by(f64::total_cmp);
        rows.push(SelectionCost {
            k,
            candidates_held: rsa.candidates.len(),
            median_us: times[times.len() / 2],
        });
    }
    Ok(rows)
}
