//! An optional window into an agent's learnt models (`I`, `psi`, thresholds) for pictures and
//! diagnostics such as `rsa viz` and `rsa diagnose`; agents without such models keep the default
//! `None`.

use crate::{GoalReward, Relabel, ReplayBuffer, Rng, SuccessCriterion, TransitionBatch};

/// Which of an agent's replay buffers [`AgentProbe::sample_buffer`] reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProbeBuffer {
    /// The reset policy's buffer `B_r`: its actions are `a ~ pi_r`, the pairs of Eq. 4.
    Reset,
    /// The forward policy's buffer: its actions are `a ~ pi_f`, the pairs Alg. 1 line 18 tests
    /// (RSA's also holds the aborted, never executed actions).
    Forward,
}

/// Transitions read from a replay buffer by [`AgentProbe::sample_buffer`], as recorded.
///
/// # Shapes
/// `states`, `next_states`: `n x S`; `actions`: `n x A` (policy units), row-major.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BufferRows {
    /// Rows.
    pub n: usize,
    /// States `s`.
    pub states: Vec<f32>,
    /// The recorded actions `a`.
    pub actions: Vec<f32>,
    /// Next states `s'`.
    pub next_states: Vec<f32>,
}

impl BufferRows {
    /// Up to `n` rows of `buffer`: every row, oldest first, when it holds at most `n`; else `n`
    /// rows drawn uniformly with replacement. `None` when the buffer is empty or `n = 0`.
    pub fn from_buffer(buffer: &ReplayBuffer, n: usize, rng: &mut Rng) -> Option<Self> {
        if buffer.is_empty() || n == 0 {
            return None;
        }
        let mut batch = TransitionBatch::new(n.min(buffer.len()), buffer.dims());
        if n >= buffer.len() {
            buffer.recent(&mut batch);
        } else {
            let as_stored = GoalReward::sparse(SuccessCriterion::L2 { eps: 0.0 });
            buffer.sample(rng, Relabel::None, &as_stored, &mut batch);
        }
        Some(Self {
            n: batch.n,
            states: batch.states,
            actions: batch.actions,
            next_states: batch.next_states,
        })
    }
}

/// The labelled `(s, g, e)` pairs an agent's `I(s, g)` is fitted to (Eq. 3 and any hindsight
/// pairs), oldest first, read by [`AgentProbe::estimator_pairs`].
///
/// # Shapes
/// `states`: `n x S`, `goals`: `n x G`, `labels`: `n` (`e in [0, 1]`), row-major.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EstimatorPairs {
    /// Pairs.
    pub n: usize,
    /// States `s`.
    pub states: Vec<f32>,
    /// Goals `g`.
    pub goals: Vec<f32>,
    /// Labels `e`.
    pub labels: Vec<f32>,
}

/// Batched read access to the models behind an agent's decisions.
///
/// Querying may touch model scratch memory (hence `&mut self`) but must not change what the agent
/// learns or does next.
pub trait AgentProbe {
    /// State length `S`.
    fn state_dim(&self) -> usize;
    /// Goal length `G`.
    fn goal_dim(&self) -> usize;
    /// Action length `A`.
    fn action_dim(&self) -> usize;

    /// The state information estimator `I(s_i, g_i) in [0, 1]` (paper Eq. 3).
    ///
    /// # Shapes
    /// `states`: `n x S`, `goals`: `n x G`, `out`: `n`, row-major.
    fn reachability(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]);

    /// The reset policy's successor features `psi(s_i, a_i)` (paper Eq. 4); actions in policy
    /// units `[-1, 1]`.
    ///
    /// # Shapes
    /// `states`: `n x S`, `actions`: `n x A`, `out`: `n`, row-major.
    fn successor_features(&mut self, states: &[f32], actions: &[f32], out: &mut [f32]);

    /// The forward policy's own value of reaching each goal, `V(s_i, g_i) = Q(s_i, g_i,
    /// pi(s_i, g_i))` with its greedy action, written to `out`; `false` (the default, `out`
    /// untouched) when the agent has no goal-conditioned critic. For comparing `I` with what the
    /// critic knows (`rsa diagnose`'s `v` columns).
    ///
    /// # Shapes
    /// `states`: `n x S`, `goals`: `n x G`, `out`: `n`, row-major.
    fn forward_value(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]) -> bool {
        let _ = (states, goals, out);
        false
    }

    /// The informative band `[lambda1, lambda2]` of `I` (Eq. 2), if the agent has one.
    fn informative_band(&self) -> Option<(f32, f32)> {
        None
    }

    /// The abort threshold `lambda3` on `psi` in force now, or `None` while it is not used
    /// (warm-up, ablation, or no such rule).
    fn abort_threshold(&self) -> Option<f32> {
        None
    }

    /// The curriculum's candidate goals, the set `G_{1:k-1}` of Eq. 1 that goals are drawn from
    /// (`n x G`, row-major), for pictures of the informative sets the agent actually chooses
    /// among (Fig. 5/6); `None` (the default) when the agent keeps no such set or it is empty.
    fn goal_candidates(&self) -> Option<&[f32]> {
        None
    }

    /// The pairs the agent's `I` is fitted to, oldest first, so its data can be studied apart
    /// from its model (`rsa diagnose` writes them as `estimator_pairs.csv`); `None` (the
    /// default) when the agent keeps none or holds none yet.
    fn estimator_pairs(&self) -> Option<EstimatorPairs> {
        None
    }

    /// Up to `n` recorded transitions of one of the agent's replay buffers (see
    /// [`BufferRows::from_buffer`]), for checking `psi` on the states and actions the agent met;
    /// `None` (the default) when the agent has no such buffer or it is empty.
    fn sample_buffer(&self, buffer: ProbeBuffer, n: usize, rng: &mut Rng) -> Option<BufferRows> {
        let _ = (buffer, n, rng);
        None
    }
}

/// Checks the shapes of an [`AgentProbe::reachability`] or [`AgentProbe::successor_features`]
/// call: `a` is `n x a_dim`, `b` is `n x b_dim`, `out` is `n`.
#[track_caller]
pub fn assert_probe_shapes(a: &[f32], a_dim: usize, b: &[f32], b_dim: usize, out: &[f32]) {
    let n = out.len();
    assert_eq!(a.len(), n * a_dim, "probe: first batch must be n x {a_dim} for n = out.len() = {n}");
    assert_eq!(b.len(), n * b_dim, "probe: second batch must be n x {b_dim} for n = out.len() = {n}");
}
