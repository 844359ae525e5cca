//! Model training inside the loop: `psi` by TD on transitions with next actions from `pi_r`
//! (Eq. 4), `I` on the labelled pairs (Eq. 3), the explorer on visited states, and the running
//! quantile of `psi` behind the relative `lambda3`.

use super::Rsa;
use crate::{
    ActMode, DataRequest, Error, ModelError, Phase, SfBatch, Stats, StepRecord, Transition, TransitionBatch,
    TransitionDims, l2,
};

/// Visited states buffered between explorer updates.
const EXPLORER_BATCH: usize = 32;
/// Samples behind each psi quantile estimate.
const QUANTILE_SAMPLES: usize = 256;

/// A singular or non-finite numeric failure of one refit keeps the previous model (the models
/// guarantee that) and training goes on; it is logged and counted. Other errors end the run.
fn skip_numeric_failure(r: Result<Stats, Error>, what: &str, failures: &mut u64) -> Result<Stats, Error> {
    match r {
        Err(Error::Model(e @ (ModelError::Singular { .. } | ModelError::NonFinite { .. }))) => {
            *failures += 1;
            tracing::warn!("{what} skipped, previous model kept: {e}");
            Ok(Stats::new().with("errors/numeric_failures", *failures as f64))
        }
        other => other,
    }
}

/// Reusable memory of the training steps (never part of the state).
#[derive(Clone)]
pub(super) struct Scratch {
    pub(super) sf_batch: TransitionBatch,
    pub(super) next_actions: Vec<f32>,
    pub(super) phi: Vec<f32>,
    pub(super) psi_out: Vec<f32>,
    pub(super) visited: Vec<f32>,
    pub(super) candidates: Vec<f32>,
    pub(super) score_states: Vec<f32>,
    pub(super) cross: Vec<f32>,
}

impl Scratch {
    pub(super) fn new(dims: TransitionDims) -> Self {
        Self {
            sf_batch: TransitionBatch::new(0, dims),
            next_actions: vec![],
            phi: vec![],
            psi_out: vec![],
            visited: vec![],
            candidates: vec![],
            score_states: vec![],
            cross: vec![],
        }
    }
}

fn resize_batch(b: &mut TransitionBatch, n: usize) {
    if b.n != n {
        *b = TransitionBatch::new(n, b.dims);
    }
}

impl Rsa {
    /// Every transition (forward and reset) is data for `psi^{pi_r}`: TD with next actions from
    /// `pi_r` is off-policy in the first action, so the fixed point is the same; using forward
    /// transitions lets `psi` see the traps the forward policy falls into.
    /// The explorer's visited states are buffered here too. Without SF (ablation) nothing is kept
    /// for `psi`, which is never trained.
    pub(super) fn record_for_psi(&mut self, step: &StepRecord<'_>) {
        self.scratch.visited.extend_from_slice(&step.next_obs.state);
        if !self.cfg.use_sf {
            return;
        }
        let moved = l2(&step.next_obs.achieved_goal, &step.obs.achieved_goal);
        let phi = self.cfg.phi_clip.map_or(moved, |c| moved.min(c));
        self.sf_data.push(&Transition {
            state: &step.obs.state,
            action: step.action,
            reward: phi,
            extra_reward: 0.0,
            next_state: &step.next_obs.state,
            goal: &self.cur.g_k,
            next_achieved: &step.next_obs.achieved_goal,
            done: false,
            keep_done: false,
        });
    }

    /// The periodic trainings of this env step.
    pub(super) fn train_models(&mut self) -> Result<Stats, Error> {
        let mut stats = Stats::new();
        let t = self.cur.env_steps;
        if self.scratch.visited.len() >= EXPLORER_BATCH * self.task.spec.state_dim {
            let r = self.explorer.update(&self.scratch.visited).map_err(Error::from);
            stats.extend(&skip_numeric_failure(r, "explorer update", &mut self.cur.numeric_failures)?);
            self.scratch.visited.clear();
        }
        if self.cfg.use_sf {
            let due = match self.psi.data_request() {
                DataRequest::Minibatch { .. } => t.is_multiple_of(self.cfg.sf_train_every),
                DataRequest::Window { .. } => t.is_multiple_of(self.cfg.sf_refit_every),
            };
            if due && self.sf_data.len() >= 64 {
                let r = self.train_psi();
                stats.extend(&skip_numeric_failure(r, "psi update", &mut self.cur.numeric_failures)?);
            }
            if t >= self.cfg.sf_warmup && t.is_multiple_of(self.cfg.psi_quantile_every) {
                self.update_psi_quantile();
            }
        }
        if self.cfg.use_sie && self.b_f.len() >= self.cfg.sie_warmup {
            match self.sie.data_request() {
                DataRequest::Minibatch { size } if t.is_multiple_of(self.cfg.sie_train_every) => {
                    let batch = self.b_f.minibatch(size, &mut self.rng);
                    let r = self.sie.fit(batch).map_err(Error::from);
                    stats.extend(&skip_numeric_failure(r, "SIE fit", &mut self.cur.numeric_failures)?);
                }
                DataRequest::Window { len } if t.is_multiple_of(self.cfg.sie_refit_every) => {
                    let batch = self.b_f.window(len);
                    let r = self.sie.fit(batch).map_err(Error::from);
                    stats.extend(&skip_numeric_failure(r, "SIE fit", &mut self.cur.numeric_failures)?);
                }
                _ => {}
            }
        }
        stats.set("charts/phase_forward", f64::from(u8::from(self.cur.phase == Phase::Forward)));
        Ok(stats)
    }

    /// Eq. 4: one TD call of `psi` on a minibatch or the recent window, `a' ~ pi_r(s', g)`.
    fn train_psi(&mut self) -> Result<Stats, Error> {
        let s = &mut self.scratch;
        match self.psi.data_request() {
            DataRequest::Minibatch { size } => {
                resize_batch(&mut s.sf_batch, size);
                let none = self.pi_r.reward().clone();
                self.sf_data.sample(&mut self.rng, crate::Relabel::None, &none, &mut s.sf_batch);
            }
            DataRequest::Window { len } => {
                resize_batch(&mut s.sf_batch, len.min(self.sf_data.len()));
                self.sf_data.recent(&mut s.sf_batch);
            }
        }
        let b = &s.sf_batch;
        s.next_actions.resize(b.n * b.dims.action, 0.0);
        self.pi_r.learner_mut().act_batch(&b.next_states, &b.goals, ActMode::Explore, &mut s.next_actions);
        s.phi.clear();
        s.phi.extend_from_slice(&b.rewards);
        let batch = SfBatch {
            n: b.n,
            states: &b.states,
            actions: &b.actions,
            phi: &s.phi,
            next_states: &b.next_states,
            next_actions: &s.next_actions,
            dones: &b.dones,
        };
        Ok(self.psi.update(batch)?)
    }

    /// The relative `lambda3`'s reference: a quantile of `psi(s, a)` over reset-buffer pairs.
    fn update_psi_quantile(&mut self) {
        let crate::algorithms::rsa::AbortThreshold::Relative { quantile, .. } = self.cfg.lambda3 else {
            return;
        };
        let b_r = self.pi_r.buffer();
        // Under the control `episodic_resets` the reset policy acts only right after aborts, so
        // `B_r` holds abort states alone; every transition is then the reference.
        let src =
            if b_r.len() >= QUANTILE_SAMPLES && !self.cfg.episodic_resets { b_r } else { &self.sf_data };
        if src.len() < QUANTILE_SAMPLES.min(64) {
            return;
        }
        let s = &mut self.scratch;
        resize_batch(&mut s.sf_batch, QUANTILE_SAMPLES);
        let none = self.pi_r.reward().clone();
        src.sample(&mut self.rng, crate::Relabel::None, &none, &mut s.sf_batch);
        s.psi_out.resize(QUANTILE_SAMPLES, 0.0);
        self.psi.predict(&s.sf_batch.states, &s.sf_batch.actions, &mut s.psi_out);
        let mut v: Vec<f32> = s.psi_out.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return;
        }
        v.sort_by(f32::total_cmp);
        let idx = ((v.len() - 1) as f32 * quantile).round() as usize;
        self.cur.psi_ref = Some(v[idx]);
        tracing::debug!(
            step = self.cur.env_steps,
            psi_min = v[0],
            psi_ref = v[idx],
            psi_max = v[v.len() - 1],
            "psi quantile"
        );
    }
}
