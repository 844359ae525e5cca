//! The forward phase (Alg. 1 lines 16-25): the forward policy pursues `g_k`; an action whose
//! `psi` falls to `lambda3` aborts the phase with a penalty; the rollout ends at success or
//! `T_forward`, and its states are labelled for `I` (Eq. 3).

use super::owed::{AbortedAction, EndedRollout};
use super::{AbortThreshold, Outcome, Rsa};
use crate::{Error, Observation, Phase, Stats, StepRecord};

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

    /// Line 25: has the running rollout ended, its last step having reached `m(s) = achieved`?
    /// By success (`g_k` reached, a terminal transition for `pi_f`) or by running out of
    /// `T_forward`; `None` while it goes on (and before its first step).
    pub(super) fn forward_outcome(&self, achieved: &[f32]) -> Option<(Outcome, &'static str)> {
        if self.cur.t == 0 {
            return None;
        }
        let (_, done) = self.pi_f.reward().evaluate(achieved, &self.cur.g_k);
        if done > 0.0 {
            Some((Outcome::Reached, "success"))
        } else if self.cur.t >= self.cfg.t_forward {
            Some((Outcome::Failed { final_achieved: achieved.to_vec() }, "t_forward"))
        } else {
            None
        }
    }

    /// Lines 18-19: `psi(s_t, a_t) <= lambda3`? Then the forward phase ends here, aborted; the
    /// action is never executed and is owed to `pi_f` as a penalised terminal transition.
    /// Returns whether it aborted.
    pub(super) fn abort_if_irreversible(&mut self, obs: &Observation, action: &[f32]) -> Result<bool, Error> {
        let Some(lambda3) = self.lambda3() else { return Ok(false) };
        let mut psi = [0.0];
        self.psi.predict(&obs.state, action, &mut psi);
        if psi[0] > lambda3 {
            return Ok(false);
        }
        self.cur.out.aborted(psi[0], lambda3, &obs.state);
        let aborted_by = AbortedAction {
            state: obs.state.clone(),
            action: action.to_vec(),
            achieved: obs.achieved_goal.clone(),
        };
        self.end_forward(Outcome::Aborted, Some(&obs.achieved_goal), Some(aborted_by));
        self.switch(Phase::Reset, "abort", &obs.state, false);
        Ok(true)
    }

    /// Lines 21-24: the forward transition into `B_f` and the update of `pi_f`; the rollout's
    /// states are kept for its labels.
    pub(super) fn forward_step(&mut self, step: &StepRecord<'_>) -> Result<Stats, Error> {
        let (stats, _reached) = self.pi_f.learn_goal_step(step, &self.cur.g_k)?;
        self.cur.rollout.extend_from_slice(&step.obs.state);
        self.cur.rollout_ag.extend_from_slice(&step.next_obs.achieved_goal);
        self.cur.t += 1;
        Ok(stats)
    }

    /// Line 25: the rollout ended (success or `T_forward`) with the step that led to `at`; the
    /// supervisor already heard of it with that step. Ends it and switches to the reset phase.
    pub(super) fn close_ended_rollout(&mut self, outcome: Outcome, reason: &str, at: &Observation) {
        self.end_forward(outcome, Some(&at.achieved_goal), None);
        self.switch(Phase::Reset, reason, &at.state, true);
    }

    /// End of a forward rollout, as a decision: the outcome is remembered for the next goal
    /// (`failure_endpoint`), the final achieved goal, if given (not for a rollout the supervisor
    /// ended), joins the candidate set `G`, and the rollout is owed its Eq. 3 labels: `e = 1` for
    /// every `(s_t, g_k)` of a rollout that reached `g_k`, else 0 (a timed-out one: its first
    /// `sie_failure_prefix` share; one `psi` aborted: none with `sie_label_aborts = false`).
    ///
    /// Hindsight pairs (our addition, `sie_hindsight` per state): the rollout did reach every
    /// `m(s_{t'})` it passed, so `(s_t, m(s_{t'}), 1)` for `t' >= t` is a positive example of
    /// reachability within the horizon. Without them `I` only ever sees the goals it was given,
    /// mostly failures early on, and calls a goal beside the agent unreachable.
    pub(super) fn end_forward(
        &mut self,
        outcome: Outcome,
        final_achieved: Option<&[f32]>,
        aborted_by: Option<AbortedAction>,
    ) {
        let ended = self.take_rollout(&outcome, final_achieved.is_some(), aborted_by);
        self.owed.rollouts.push(ended);
        if let Some(g) = final_achieved {
            self.candidates.offer(g, &mut self.rng);
        }
        self.cur.last = Some(outcome);
    }

    /// The running rollout, taken out of the cursor as an [`EndedRollout`].
    pub(super) fn take_rollout(
        &mut self,
        outcome: &Outcome,
        hindsight: bool,
        aborted_by: Option<AbortedAction>,
    ) -> EndedRollout {
        let len = self.cur.rollout.len() / self.task.spec.state_dim;
        let labelled = match outcome {
            Outcome::Failed { .. } => ((len as f64) * f64::from(self.cfg.sie_failure_prefix)).ceil() as usize,
            Outcome::Aborted if aborted_by.is_some() && !self.cfg.sie_label_aborts => 0,
            _ => len,
        };
        EndedRollout {
            states: std::mem::take(&mut self.cur.rollout),
            achieved: std::mem::take(&mut self.cur.rollout_ag),
            goal: self.cur.g_k.clone(),
            reached: *outcome == Outcome::Reached,
            labelled,
            hindsight,
            aborted_by,
        }
    }
}
