//! [`AgentProbe`] for RSA: `I` is the state information estimator, `psi` the reset policy's
//! successor features, `lambda3` the threshold the abort test uses right now; the buffers are
//! `pi_r`'s `B_r` and `pi_f`'s; the goal candidates the reservoir `G`.

use super::Rsa;
use crate::{ActMode, AgentProbe, BufferRows, EstimatorPairs, ProbeBuffer, Rng, assert_probe_shapes};

impl AgentProbe for Rsa {
    fn state_dim(&self) -> usize {
        self.task.spec.state_dim
    }

    fn goal_dim(&self) -> usize {
        self.task.spec.goal_dim
    }

    fn action_dim(&self) -> usize {
        self.task.spec.action_dim
    }

    fn reachability(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]) {
        assert_probe_shapes(states, self.sie.state_dim(), goals, self.sie.goal_dim(), out);
        self.sie.predict(states, goals, out);
    }

    fn successor_features(&mut self, states: &[f32], actions: &[f32], out: &mut [f32]) {
        assert_probe_shapes(states, self.psi.state_dim(), actions, self.psi.action_dim(), out);
        self.psi.predict(states, actions, out);
    }

    fn forward_value(&mut self, states: &[f32], goals: &[f32], out: &mut [f32]) -> bool {
        assert_probe_shapes(states, self.task.spec.state_dim, goals, self.task.spec.goal_dim, out);
        let mut actions = vec![0.0; out.len() * self.task.spec.action_dim];
        let learner = self.pi_f.learner_mut();
        learner.act_batch(states, goals, ActMode::Greedy, &mut actions);
        learner.q_value(states, goals, &actions, out).is_ok()
    }

    fn informative_band(&self) -> Option<(f32, f32)> {
        Some((self.cfg.lambda1, self.cfg.lambda2))
    }

    fn abort_threshold(&self) -> Option<f32> {
        self.lambda3()
    }

    /// The reservoir of achieved goals (the task goals scored beside it are drawn afresh at each
    /// selection and are not part of it).
    fn goal_candidates(&self) -> Option<&[f32]> {
        (!self.candidates.is_empty()).then(|| self.candidates.goals())
    }

    fn estimator_pairs(&self) -> Option<EstimatorPairs> {
        (!self.b_f.is_empty()).then(|| self.b_f.all())
    }

    fn sample_buffer(&self, buffer: ProbeBuffer, n: usize, rng: &mut Rng) -> Option<BufferRows> {
        let b = match buffer {
            ProbeBuffer::Reset => self.pi_r.buffer(),
            ProbeBuffer::Forward => self.pi_f.buffer(),
        };
        BufferRows::from_buffer(b, n, rng)
    }
}
