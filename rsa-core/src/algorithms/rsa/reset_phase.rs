//! The reset phase (Alg. 1 lines 6-15): the reset policy explores, rewarded by the explorer's
//! bonus and penalised where `psi` judges an action irreversible, until Eq. 2 holds.

use rand::RngExt;

use super::Rsa;
use crate::{Error, Stats, StepRecord, Transition};

impl Rsa {
    /// Eq. 2 (Alg. 1 line 8): is `s_t` an informative initial state for `g_k`, or is the
    /// reset phase over anyway (`T_reset`; without SIE, the drawn length)?
    pub(super) fn reset_phase_done(&mut self, state: &[f32]) -> bool {
        if self.cur.t >= self.cur.reset_len.min(self.cfg.t_reset) {
            return true;
        }
        if !self.cfg.use_sie {
            return false;
        }
        let mut i = [0.0];
        self.sie.predict(state, &self.cur.g_k, &mut i);
        (self.cfg.lambda1..=self.cfg.lambda2).contains(&i[0])
    }

    /// Without SIE the initial state is uniform along the reset trajectory: a length drawn in
    /// `0..=T_reset`. With SIE the phase runs until Eq. 2 or `T_reset`.
    pub(super) fn draw_reset_len(&mut self) -> u64 {
        if self.cfg.use_sie { self.cfg.t_reset } else { self.rng.random_range(0..=self.cfg.t_reset) }
    }

    /// Lines 11-14: the surrogate reset reward, the transition into `B_r`, the update of `pi_r`.
    pub(super) fn reset_step(&mut self, step: &StepRecord<'_>) -> Result<Stats, Error> {
        let mut bonus = [0.0];
        self.explorer.bonus(&step.next_obs.state, &mut bonus);
        let irreversible = self.judged_irreversible(&step.obs.state, step.action)?;
        let penalty = if irreversible { -self.cfg.reset_penalty.unwrap_or(self.cfg.penalty) } else { 0.0 };
        let r_hat = self.cfg.bonus_scale * bonus[0] + penalty;
        self.pi_r.record(&Transition {
            state: &step.obs.state,
            action: step.action,
            reward: r_hat,
            extra_reward: penalty,
            next_state: &step.next_obs.state,
            goal: &self.cur.g_k,
            next_achieved: &step.next_obs.achieved_goal,
            done: false,
            keep_done: false,
        });
        if self.cfg.sie_reset_hindsight > 0 {
            self.reset_rollout.states.extend_from_slice(&step.obs.state);
            self.reset_rollout.achieved.extend_from_slice(&step.next_obs.achieved_goal);
        }
        self.cur.t += 1;
        let mut stats = self.pi_r.train_step()?;
        stats.set("charts/reset_reward", f64::from(r_hat));
        Ok(stats)
    }
}
