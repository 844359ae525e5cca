//! The forward phase (Alg. 1 lines 16-25): the forward policy pursues `g_k`; an action whose
//! `psi` falls to `lambda3` aborts the phase with a penalty; the rollout's states are labelled
//! for `I` at its end (Eq. 3).

use rand::RngExt;

use super::{AbortThreshold, Outcome, Rsa};
use crate::{Error, Observation, Phase, Stats, StepRecord, Transition};

impl Rsa {
    /// The `lambda3` in force, or `None` while `psi` is not trusted yet (warm-up, ablation).
    pub(super) fn lambda3(&self) -> Option<f32> {
        if !self.cfg.use_sf || self.cur.env_steps < self.cfg.sf_warmup {
            return None;
        }
        match self.cfg.lambda3 {
            AbortThreshold::Absolute { value } => Some(value),
            AbortThreshold::Relative { fraction, .. } => self.cur.psi_ref.map(|q| fraction * q),
        }
    }

    /// `psi(s, a) <= lambda3`?
    pub(super) fn judged_irreversible(&mut self, state: &[f32], action: &[f32]) -> Result<bool, Error> {
        let Some(lambda3) = self.lambda3() else { return Ok(false) };
        let mut psi = [0.0];
        self.psi.predict(state, action, &mut psi);
        Ok(psi[0] <= lambda3)
    }

    /// Lines 18-19. Returns true when the forward phase was aborted: the penalised action is
    /// recorded for `pi_f` as a terminal transition that was never executed (the surrogate
    /// forward reward), the rollout is labelled as a failure, and control goes to the reset policy.
    pub(super) fn abort_if_irreversible(&mut self, obs: &Observation, action: &[f32]) -> Result<bool, Error> {
        let Some(lambda3) = self.lambda3() else { return Ok(false) };
        let mut psi = [0.0];
        self.psi.predict(&obs.state, action, &mut psi);
        if psi[0] > lambda3 {
            return Ok(false);
        }
        let step_reward = self.pi_f.reward().step_reward;
        self.pi_f.record(&Transition {
            state: &obs.state,
            action,
            reward: step_reward - self.cfg.penalty,
            extra_reward: -self.cfg.penalty,
            next_state: &obs.state,
            goal: &self.cur.g_k,
            next_achieved: &obs.achieved_goal,
            done: true,
            keep_done: true,
        });
        self.cur.out.aborted(psi[0], lambda3, &obs.state);
        self.end_forward(Outcome::Aborted, Some(&obs.achieved_goal));
        self.switch(Phase::Reset, "abort");
        Ok(true)
    }

    /// Lines 21-24: the forward transition into `B_f`, the update of `pi_f`; ends the phase on
    /// success or at `T_forward`.
    pub(super) fn forward_step(&mut self, step: &StepRecord<'_>) -> Result<Stats, Error> {
        let (stats, reached) = self.pi_f.learn_goal_step(step, &self.cur.g_k)?;
        self.cur.rollout.extend_from_slice(&step.obs.state);
        self.cur.rollout_ag.extend_from_slice(&step.next_obs.achieved_goal);
        self.cur.t += 1;
        let ended = if reached {
            Some((Outcome::Reached, "success"))
        } else if self.cur.t >= self.cfg.t_forward {
            Some((Outcome::Failed { final_achieved: step.next_obs.achieved_goal.clone() }, "t_forward"))
        } else {
            None
        };
        if let Some((outcome, reason)) = ended {
            self.end_forward(outcome, Some(&step.next_obs.achieved_goal));
            self.switch(Phase::Reset, reason);
            self.begin_iteration(&step.next_obs.state);
        }
        Ok(stats)
    }

    /// End of a forward rollout: Eq. 3 labels `e = 1` for every `(s_t, g_k)` of a rollout that
    /// reached `g_k`, else 0 (a timed-out one: its first `sie_failure_prefix` share); the final achieved goal, if given (not for a rollout ended by a
    /// manual reset), joins the candidate set `G`.
    ///
    /// Hindsight pairs (our addition, `sie_hindsight` per state): the rollout did reach every
    /// `m(s_{t'})` it passed, so `(s_t, m(s_{t'}), 1)` for `t' >= t` drawn uniformly is a positive
    /// example of reachability within the horizon. Without them `I` only ever sees the goals it
    /// was given, mostly failures early on, and calls a goal beside the agent unreachable.
    pub(super) fn end_forward(&mut self, outcome: Outcome, final_achieved: Option<&[f32]>) {
        let (sd, gd) = (self.task.spec.state_dim, self.task.spec.goal_dim);
        let e = if outcome == Outcome::Reached { 1.0 } else { 0.0 };
        let len = self.cur.rollout.len() / sd;
        let labelled = match outcome {
            Outcome::Failed { .. } => ((len as f64) * f64::from(self.cfg.sie_failure_prefix)).ceil() as usize,
            _ => len,
        };
        for s in self.cur.rollout.chunks_exact(sd).take(labelled) {
            self.b_f.push(s, &self.cur.g_k, e);
        }
        if final_achieved.is_some() && self.cur.rollout_ag.len() == len * gd {
            for t in 0..len {
                for _ in 0..self.cfg.sie_hindsight {
                    let t2 = self.rng.random_range(t..len);
                    let (s, g) = (
                        &self.cur.rollout[t * sd..(t + 1) * sd],
                        &self.cur.rollout_ag[t2 * gd..(t2 + 1) * gd],
                    );
                    self.b_f.push(s, g, 1.0);
                }
            }
        }
        self.cur.rollout.clear();
        self.cur.rollout_ag.clear();
        if let Some(g) = final_achieved {
            self.candidates.offer(g, &mut self.rng);
        }
        self.pi_f.end_rollout();
        self.cur.last = Some(outcome);
    }
}
