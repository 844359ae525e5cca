//! `get_informative_goal` (Alg. 1 line 5, Eq. 1): score candidates by the mean of `I(s, g)` over
//! states of the reset buffer `B_r`, keep those in `[lambda1, lambda2]`, sample one.

use rand::RngExt;

use super::{Outcome, Rsa};

impl Rsa {
    /// Returns `(g_k, score, how)`. Rules, in order:
    /// 1. the last rollout failed by running out of time: its final achieved goal `m(s_T)`
    ///    (`failure_endpoint`, Fig. 1 right; both ablations keep this rule, as the paper says);
    /// 2. ablation without SIE: uniform among candidates and task goals (`uniform`); with SIE,
    ///    the same with probability `goal_exploration` (`explore`, our addition, default off);
    /// 3. the last rollout reached its goal and that goal is still informative: reuse it (`reuse`);
    /// 4. uniform among informative candidates (`informative`);
    /// 5. none informative: the candidate whose score is nearest the band (`nearest_band`).
    pub(super) fn get_informative_goal(&mut self, state: &[f32]) -> (Vec<f32>, Option<f32>, &'static str) {
        let gd = self.task.spec.goal_dim;
        if let Some(Outcome::Failed { final_achieved }) = &self.cur.last {
            return (final_achieved.clone(), None, "failure_endpoint");
        }
        // The candidate list: a bounded draw from the reservoir G plus goals from rho_g.
        let cands = &mut self.scratch.candidates;
        cands.clear();
        if self.cur.last == Some(Outcome::Reached) && self.cfg.use_sie {
            cands.extend_from_slice(&self.cur.g_k); // index 0: the goal just reached
        }
        self.candidates.sample_into(self.cfg.candidates_scored, &mut self.rng, cands);
        for _ in 0..self.cfg.task_goals_scored.max(1) {
            let g = self.task.sample_goal(&mut self.rng);
            cands.extend_from_slice(g);
        }
        let n_g = cands.len() / gd;
        if !self.cfg.use_sie {
            let j = self.rng.random_range(0..n_g);
            return (cands[j * gd..(j + 1) * gd].to_vec(), None, "uniform");
        }
        // Drawn only when switched on, so that the default keeps the paper's random stream.
        if self.cfg.goal_exploration > 0.0 && self.rng.random::<f32>() < self.cfg.goal_exploration {
            let j = self.rng.random_range(0..n_g);
            return (cands[j * gd..(j + 1) * gd].to_vec(), None, "explore");
        }
        let scores = self.score_goals(state);
        let (l1, l2) = (self.cfg.lambda1, self.cfg.lambda2);
        let informative = |s: f32| (l1..=l2).contains(&s);
        let cands = &self.scratch.candidates;
        if self.cur.last == Some(Outcome::Reached) && informative(scores[0]) {
            return (cands[..gd].to_vec(), Some(scores[0]), "reuse");
        }
        let band: Vec<usize> = (0..n_g).filter(|&j| informative(scores[j])).collect();
        if !band.is_empty() {
            let j = band[self.rng.random_range(0..band.len())];
            return (cands[j * gd..(j + 1) * gd].to_vec(), Some(scores[j]), "informative");
        }
        let dist = |s: f32| if s < l1 { l1 - s } else { s - l2 };
        let j = (0..n_g).min_by(|&a, &b| dist(scores[a]).total_cmp(&dist(scores[b]))).unwrap_or(0);
        (cands[j * gd..(j + 1) * gd].to_vec(), Some(scores[j]), "nearest_band")
    }

    /// Eq. 1 score of every goal in `scratch.candidates`: the mean over up to `score_states`
    /// states of `B_r` (the current state while `B_r` is empty, and always under
    /// `episodic_resets`) of `I(s, g)`.
    pub(super) fn score_goals(&mut self, state: &[f32]) -> Vec<f32> {
        let sd = self.task.spec.state_dim;
        let gd = self.task.spec.goal_dim;
        let b_r = self.pi_r.buffer();
        let states = &mut self.scratch.score_states;
        // Under the control `episodic_resets` every rollout starts where the agent stands (rho_0).
        if b_r.is_empty() || self.cfg.episodic_resets {
            states.clear();
            states.extend_from_slice(state);
        } else {
            let n_s = self.cfg.score_states;
            states.resize(n_s * sd, 0.0);
            b_r.sample_states(&mut self.rng, n_s, states);
        }
        let n_s = states.len() / sd;
        let n_g = self.scratch.candidates.len() / gd;
        let out = &mut self.scratch.cross;
        out.resize(n_s * n_g, 0.0);
        self.sie.predict_cross(states, &self.scratch.candidates, out);
        out.chunks_exact(n_s).map(|row| row.iter().sum::<f32>() / n_s as f32).collect()
    }
}
