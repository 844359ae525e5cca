//! LNT's forward episode: the forward policy pursues `g_k` until success or `T_forward`; an
//! action whose reset value `Q_reset(s, g_0, a)` falls below `q_min` aborts the episode early
//! and hands control to the reset policy (LNT Sec. 4, "early aborts").

use super::Lnt;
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

    /// The abort rule. Returns true when the forward episode was aborted (the reset policy acts
    /// instead, in this very step).
    pub(super) fn abort_if_unsafe(&mut self, obs: &Observation, action: &[f32]) -> Result<bool, Error> {
        let Some(q) = self.reset_value(obs, action)? else { return Ok(false) };
        if q.is_nan() || q >= self.cfg.q_min {
            return Ok(false);
        }
        self.cur.aborts += 1;
        // `Abort` reuses RSA's event: here `psi` carries Q_reset and `lambda3` carries q_min.
        self.cur.out.aborted(q, self.cfg.q_min, &obs.state);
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
