//! LNT's reset episodes: the reset policy learns the task-specific reset reward (distance to the
//! nominal start, the privileged knowledge LNT assumes); an attempt ends at the start (success)
//! or after `T_reset` steps; `N` failed attempts in a row ask for a manual reset.

use super::{Lnt, RESET_FAILED_RULE};
use crate::{Error, Phase, Stats, StepRecord, Transition};

impl Lnt {
    /// The reset reward of reaching `achieved`: `(r, returned)`, with
    /// `r = -scale * min(1, ||achieved - g_0|| / d_max)` and `r = 0` once back at the start.
    pub fn reset_reward(&self, achieved: &[f32]) -> (f32, bool) {
        if self.task.spec.success.is_success(achieved, &self.g_0) {
            return (0.0, true);
        }
        let d = self.task.spec.success.distance(achieved, &self.g_0);
        (-self.cfg.reset_reward_scale * (d / self.d_max).min(1.0), false)
    }

    /// The privileged trap term of the reset reward: `-privileged_trap_penalty` when the next
    /// state is irreversible (ground truth the trainer hands to LNT only).
    pub fn privileged_trap_term(&self) -> f32 {
        if self.cur.next_irreversible { -self.cfg.privileged_trap_penalty } else { 0.0 }
    }

    /// One reset transition; ends the attempt at the start or at `T_reset`.
    pub(super) fn reset_step(&mut self, step: &StepRecord<'_>) -> Result<Stats, Error> {
        let (r, returned) = self.reset_reward(&step.next_obs.achieved_goal);
        let r = r + self.privileged_trap_term();
        self.pi_r.record(&Transition {
            state: &step.obs.state,
            action: step.action,
            reward: r,
            extra_reward: 0.0,
            next_state: &step.next_obs.state,
            goal: &self.g_0,
            next_achieved: &step.next_obs.achieved_goal,
            done: returned,
            keep_done: false,
        });
        self.cur.t += 1;
        let mut stats = self.pi_r.train_step()?;
        stats.set("charts/reset_reward", f64::from(r));
        if returned {
            self.pi_r.end_rollout();
            self.cur.attempts = 0;
            self.switch(Phase::Forward, "returned");
            self.begin_forward();
        } else if self.cur.t >= self.cfg.t_reset {
            self.pi_r.end_rollout();
            self.cur.attempts += 1;
            if self.cur.attempts >= self.cfg.max_reset_attempts {
                // The rule of the LNT paper: the reset policy failed N times, a human steps in.
                self.cur.out.request_reset(RESET_FAILED_RULE);
            } else {
                self.switch(Phase::Reset, "reset_retry");
            }
        }
        Ok(stats)
    }
}
