//! R3L's forward episode: the forward policy pursues `g_k` from wherever the perturbation
//! controller left it, until success or `T_forward`; then the perturbation phase begins.

use super::{EPISODES_RULE, R3l};
use crate::{Error, Phase, Stats, StepRecord};

impl R3l {
    /// One forward transition (sparse goal reward, HER replay, an update) and the episode's end.
    pub(super) fn forward_step(&mut self, step: &StepRecord<'_>) -> Result<Stats, Error> {
        let (stats, reached) = self.pi_f.learn_goal_step(step, &self.cur.g_k)?;
        self.cur.t += 1;
        let reason = if reached {
            "success"
        } else if self.cur.t >= self.cfg.t_forward {
            "t_forward"
        } else {
            return Ok(stats);
        };
        self.pi_f.end_rollout();
        self.cur.since_perturb += 1;
        self.cur.since_manual += 1;
        if self.cfg.manual_reset_every > 0 && self.cur.since_manual >= self.cfg.manual_reset_every {
            self.cur.out.request_reset(EPISODES_RULE);
            return Ok(stats);
        }
        if self.cur.since_perturb >= self.cfg.forward_episodes_per_perturb {
            self.cur.since_perturb = 0;
            self.switch(Phase::Perturb, reason);
        } else {
            self.switch(Phase::Forward, reason);
            self.begin_forward();
        }
        Ok(stats)
    }
}
