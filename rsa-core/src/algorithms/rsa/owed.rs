//! Learning that a decision of [`Agent::act`](crate::Agent::act) calls for but that `act` does not
//! do itself: `act` only settles the phase and chooses the action; the next
//! [`Agent::observe`](crate::Agent::observe) pays what is owed before it learns from the step.

use rand::RngExt;

use super::{LabelledPairs, Rsa};
use crate::{Rng, Transition};

/// The action an abort replaced (Alg. 1 line 19): recorded for `pi_f` as a penalised terminal
/// transition that was never executed.
#[derive(Debug)]
pub(super) struct AbortedAction {
    /// `s_t`.
    pub(super) state: Vec<f32>,
    /// `a_t`, never executed.
    pub(super) action: Vec<f32>,
    /// `m(s_t)`.
    pub(super) achieved: Vec<f32>,
}

/// A forward rollout that ended, to be labelled for `I` (Eq. 3).
#[derive(Debug)]
pub(super) struct EndedRollout {
    /// `s_0 .. s_{T-1}`, row-major.
    pub(super) states: Vec<f32>,
    /// `m(s_1) .. m(s_T)`, row-major.
    pub(super) achieved: Vec<f32>,
    /// The goal `g_k` the rollout pursued.
    pub(super) goal: Vec<f32>,
    /// `e` of Eq. 3: did it reach `g_k`?
    pub(super) reached: bool,
    /// How many of its first states carry the label (all but for a timed-out rollout).
    pub(super) labelled: usize,
    /// Whether hindsight pairs are drawn (not for a rollout the supervisor had to end).
    pub(super) hindsight: bool,
    /// The action that aborted it, if `psi` did.
    pub(super) aborted_by: Option<AbortedAction>,
}

impl EndedRollout {
    /// Pushes the rollout's pairs into `b_f`: `(s_t, g_k, e)` for its labelled prefix, and
    /// `hindsight` pairs per state `(s_t, m(s_{t'}), 1)` with `t' >= t` drawn uniformly (and
    /// `t' <= t + window` unless `window` is 0).
    pub(super) fn label(
        &self,
        b_f: &mut LabelledPairs,
        hindsight: usize,
        window: usize,
        sd: usize,
        gd: usize,
        rng: &mut Rng,
    ) {
        let e = if self.reached { 1.0 } else { 0.0 };
        let len = self.states.len() / sd;
        for s in self.states.chunks_exact(sd).take(self.labelled) {
            b_f.push(s, &self.goal, e);
        }
        if !self.hindsight || self.achieved.len() != len * gd {
            return;
        }
        for t in 0..len {
            let end = if window == 0 { len } else { len.min(t + window + 1) };
            for _ in 0..hindsight {
                let t2 = rng.random_range(t..end);
                b_f.push(&self.states[t * sd..(t + 1) * sd], &self.achieved[t2 * gd..(t2 + 1) * gd], 1.0);
            }
        }
    }
}

/// What the next `observe` owes. Empty between steps, where checkpoints are taken, so it is
/// never part of the saved state.
#[derive(Debug, Default)]
pub(super) struct OwedLearning {
    /// Forward rollouts `act` ended (at most two in one step: one ended by success or
    /// `T_forward`, and an empty one aborted at its first action).
    pub(super) rollouts: Vec<EndedRollout>,
    /// The reset phase ended: close the reset policy's rollout (HER's future goals stop there).
    pub(super) reset_rollout_ended: bool,
}

impl Rsa {
    /// Pays what `act` left owing, in the order it was decided: the closed reset rollout, then
    /// per ended forward rollout its aborting action for `pi_f` and its `I` labels.
    pub(super) fn pay_owed_learning(&mut self) {
        let owed = std::mem::take(&mut self.owed);
        if owed.reset_rollout_ended {
            self.pi_r.end_rollout();
            self.label_reset_rollout();
        }
        for r in &owed.rollouts {
            self.learn_from_rollout(r);
        }
    }

    /// The reset rollout that just ended: its hindsight pairs into `B_f` (`sie_reset_hindsight`;
    /// no Eq. 3 label, it pursued no goal of the forward policy).
    fn label_reset_rollout(&mut self) {
        let states = std::mem::take(&mut self.reset_rollout.states);
        let achieved = std::mem::take(&mut self.reset_rollout.achieved);
        if self.cfg.sie_reset_hindsight == 0 || states.is_empty() {
            return;
        }
        let r = EndedRollout {
            states,
            achieved,
            goal: self.cur.g_k.clone(),
            reached: false,
            labelled: 0,
            hindsight: true,
            aborted_by: None,
        };
        let (sd, gd) = (self.task.spec.state_dim, self.task.spec.goal_dim);
        let (k, window) = (self.cfg.sie_reset_hindsight, self.cfg.sie_hindsight_window);
        r.label(&mut self.b_f, k, window, sd, gd, &mut self.rng);
    }

    /// `sie_random_negatives` pairs `(s_t, g, 0)` per state, `g` uniform in `G`.
    fn label_random_negatives(&mut self, states: &[f32]) {
        let n = self.cfg.sie_random_negatives;
        if n == 0 || self.candidates.is_empty() {
            return;
        }
        let (sd, gd) = (self.task.spec.state_dim, self.task.spec.goal_dim);
        let mut goals = Vec::with_capacity(n * gd);
        for s in states.chunks_exact(sd) {
            goals.clear();
            self.candidates.sample_into(n, &mut self.rng, &mut goals);
            for g in goals.chunks_exact(gd) {
                self.b_f.push(s, g, 0.0);
            }
        }
    }

    /// One ended rollout: the aborting action as a penalised terminal transition for `pi_f`
    /// (the surrogate forward reward), its Eq. 3 labels into `B_f`, its end in `pi_f`'s buffer.
    pub(super) fn learn_from_rollout(&mut self, r: &EndedRollout) {
        if let Some(a) = &r.aborted_by {
            let step_reward = self.pi_f.reward().step_reward;
            self.pi_f.record(&Transition {
                state: &a.state,
                action: &a.action,
                reward: step_reward - self.cfg.penalty,
                extra_reward: -self.cfg.penalty,
                next_state: &a.state,
                goal: &r.goal,
                next_achieved: &a.achieved,
                done: true,
                keep_done: true,
            });
        }
        let (sd, gd) = (self.task.spec.state_dim, self.task.spec.goal_dim);
        let (k, window) = (self.cfg.sie_hindsight, self.cfg.sie_hindsight_window);
        r.label(&mut self.b_f, k, window, sd, gd, &mut self.rng);
        self.label_random_negatives(&r.states);
        self.pi_f.end_rollout();
    }
}
