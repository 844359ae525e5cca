//! An optional window into an agent's learnt models (`I`, `psi`, thresholds) for pictures and
//! diagnostics such as `rsa viz`; agents without such models keep the default `None`.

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

    /// The informative band `[lambda1, lambda2]` of `I` (Eq. 2), if the agent has one.
    fn informative_band(&self) -> Option<(f32, f32)> {
        None
    }

    /// The abort threshold `lambda3` on `psi` in force now, or `None` while it is not used
    /// (warm-up, ablation, or no such rule).
    fn abort_threshold(&self) -> Option<f32> {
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
