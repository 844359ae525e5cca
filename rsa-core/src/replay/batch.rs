//! A minibatch of transitions in row-major arrays, reused across samples.

/// Dimensions of one transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct TransitionDims {
    /// State length.
    pub state: usize,
    /// Goal (and achieved goal) length.
    pub goal: usize,
    /// Action length.
    pub action: usize,
}

/// A minibatch. Allocated once with [`TransitionBatch::new`] and refilled by the sampler.
///
/// # Shapes
/// `states`, `next_states`: `n x state`; `actions`: `n x action`; `goals`, `next_achieved`:
/// `n x goal`; `rewards`, `dones`: `n`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransitionBatch {
    /// Rows.
    pub n: usize,
    /// Dimensions.
    pub dims: TransitionDims,
    /// States `s`.
    pub states: Vec<f32>,
    /// Actions in policy units.
    pub actions: Vec<f32>,
    /// Rewards (recomputed after relabelling).
    pub rewards: Vec<f32>,
    /// Next states `s'`.
    pub next_states: Vec<f32>,
    /// Goals (possibly relabelled).
    pub goals: Vec<f32>,
    /// Achieved goals `m(s')`.
    pub next_achieved: Vec<f32>,
    /// 1.0 for terminal transitions (no bootstrap).
    pub dones: Vec<f32>,
}

impl TransitionBatch {
    /// A zeroed batch of `n` rows.
    pub fn new(n: usize, dims: TransitionDims) -> Self {
        Self {
            n,
            dims,
            states: vec![0.0; n * dims.state],
            actions: vec![0.0; n * dims.action],
            rewards: vec![0.0; n],
            next_states: vec![0.0; n * dims.state],
            goals: vec![0.0; n * dims.goal],
            next_achieved: vec![0.0; n * dims.goal],
            dones: vec![0.0; n],
        }
    }
}
