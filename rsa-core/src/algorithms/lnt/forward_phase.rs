//! LNT's forward episode: the forward policy pursues `g_k` until success or `T_forward`; an
//! action whose reset value `Q_reset(s, g_0, a)` falls below `q_min` aborts the episode early
//! and hands control to the reset policy (LNT Sec. 4, "early aborts").

use super::{Lnt, QMin};

/// Reset-buffer pairs behind each `Q_reset` quantile estimate.
const QUANTILE_SAMPLES: usize = 256;
use crate::{Error, ModelError, Observation, Phase, Stats, StepRecord};

impl Lnt {
    /// The reset critic's value of the forward action, or `None` while it is not trusted
    /// (warm-up) or the reset learner has no critic.
    pub(super) fn reset_value(&mut self, obs: &Observation, action: &[f32]) -> Result<Option<f32>, Error> {
        if !self.cur.q_supported || self.cur.env_steps < self.cfg.q_warmup {
            return Ok(None);
        }
        let mut q = [0.0];
        match self.pi_r.learner_mut().q_value(&obs.state, &self.g_0, action, &mut q) {
            Ok(()) => Ok(Some(q[0])),
            Err(ModelError::Unsupported(what)) => {
                tracing::warn!("{what}: LNT's early abort is disabled for this run");
                self.cur.q_supported = false;
                Ok(None)
            }
            Err(e) => Err(e.into()),
        }
    }

    /// The `q_min` in force, or `None` while the relative form has no (negative) quantile yet.
    pub fn q_min(&self) -> Option<f32> {
        match self.cfg.q_min {
            QMin::Absolute { value } => Some(value),
            QMin::Relative { factor, .. } => self.cur.q_ref.filter(|q| *q < 0.0).map(|q| factor * q),
        }
    }

    /// Re-estimates the running quantile of `Q_reset(s, g_0, a)` over `QUANTILE_SAMPLES` pairs
    /// of the reset buffer (relative `q_min` only), every `q_quantile_every` env steps.
    pub(super) fn update_q_quantile(&mut self) -> Result<(), Error> {
        let QMin::Relative { quantile, .. } = self.cfg.q_min else { return Ok(()) };
        let t = self.cur.env_steps;
        if !self.cur.q_supported || t < self.cfg.q_warmup || !t.is_multiple_of(self.cfg.q_quantile_every) {
            return Ok(());
        }
        let b = self.pi_r.buffer();
        if b.len() < 64 {
            return Ok(());
        }
        let dims = crate::TransitionDims {
            state: self.task.spec.state_dim,
            goal: self.task.spec.goal_dim,
            action: self.task.spec.action_dim,
        };
        let mut batch = crate::TransitionBatch::new(QUANTILE_SAMPLES, dims);
        let none = self.pi_r.reward().clone();
        b.sample(&mut self.rng, crate::Relabel::None, &none, &mut batch);
        let goals: Vec<f32> = (0..QUANTILE_SAMPLES).flat_map(|_| self.g_0.iter().copied()).collect();
        let mut q = vec![0.0; QUANTILE_SAMPLES];
        match self.pi_r.learner_mut().q_value(&batch.states, &goals, &batch.actions, &mut q) {
            Ok(()) => {}
            Err(ModelError::Unsupported(_)) => return Ok(()),
            Err(e) => return Err(e.into()),
        }
        let mut v: Vec<f32> = q.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Ok(());
        }
        v.sort_by(f32::total_cmp);
        self.cur.q_ref = Some(v[((v.len() - 1) as f32 * quantile).round() as usize]);
        Ok(())
    }

    /// The abort rule. Returns true when the forward episode was aborted (the reset policy acts
    /// instead, in this very step).
    pub(super) fn abort_if_unsafe(&mut self, obs: &Observation, action: &[f32]) -> Result<bool, Error> {
        let Some(q_min) = self.q_min() else { return Ok(false) };
        let Some(q) = self.reset_value(obs, action)? else { return Ok(false) };
        if q.is_nan() || q >= q_min {
            return Ok(false);
        }
        self.cur.aborts += 1;
        // `Abort` reuses RSA's event: here `psi` carries Q_reset and `lambda3` carries q_min.
        self.cur.out.aborted(q, q_min, &obs.state);
        self.pi_f.end_rollout();
        self.cur.attempts = 0;
        self.switch(Phase::Reset, "abort");
        Ok(true)
    }

    /// One forward transition: sparse goal reward, HER replay, an update; ends the episode on
    /// success or `T_forward`, then the reset policy takes over.
    pub(super) fn forward_step(&mut self, step: &StepRecord<'_>) -> Result<Stats, Error> {
        let (stats, reached) = self.pi_f.learn_goal_step(step, &self.cur.g_k)?;
        self.cur.t += 1;
        let reason = if reached {
            Some("success")
        } else if self.cur.t >= self.cfg.t_forward {
            Some("t_forward")
        } else {
            None
        };
        if let Some(reason) = reason {
            self.pi_f.end_rollout();
            self.cur.attempts = 0;
            self.switch(Phase::Reset, reason);
        }
        Ok(stats)
    }
}
