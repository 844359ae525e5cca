//! R3L's perturbation phase: the perturbation controller acts for `T_perturb` steps, rewarded by
//! the explorer's novelty bonus of the state it reaches, then the next forward episode begins.

use super::R3l;
use crate::{Error, Phase, Stats, StepRecord, Transition};

impl R3l {
    /// One perturbation transition: reward `bonus_scale * bonus(s')`, never terminal.
    pub(super) fn perturb_step(&mut self, step: &StepRecord<'_>) -> Result<Stats, Error> {
        let mut bonus = [0.0];
        self.explorer.bonus(&step.next_obs.state, &mut bonus);
        let r = self.cfg.bonus_scale * bonus[0];
        self.pi_p.record(&Transition {
            state: &step.obs.state,
            action: step.action,
            reward: r,
            extra_reward: 0.0,
            next_state: &step.next_obs.state,
            goal: &self.no_goal,
            next_achieved: &step.next_obs.achieved_goal,
            done: false,
            keep_done: false,
        });
        self.cur.t += 1;
        let mut stats = self.pi_p.train_step()?;
        stats.set("charts/perturb_reward", f64::from(r));
        if self.cur.t >= self.cfg.t_perturb {
            self.pi_p.end_rollout();
            self.switch(Phase::Forward, "t_perturb");
            self.begin_forward();
        }
        Ok(stats)
    }
}
