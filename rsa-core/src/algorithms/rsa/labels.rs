//! `B_f` for the estimator: labelled `(s, g, e)` pairs from forward rollouts (Eq. 3), in a ring.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::{EstimatorPairs, PairBatch, Rng};

/// A ring of labelled pairs with scratch space for minibatches and windows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelledPairs {
    state_dim: usize,
    goal_dim: usize,
    capacity: usize,
    states: Vec<f32>,
    goals: Vec<f32>,
    labels: Vec<f32>,
    total: u64,
    #[serde(skip)]
    scratch: (Vec<f32>, Vec<f32>, Vec<f32>),
}

impl LabelledPairs {
    /// An empty ring.
    pub fn new(state_dim: usize, goal_dim: usize, capacity: usize) -> Self {
        Self {
            state_dim,
            goal_dim,
            capacity,
            states: vec![0.0; capacity * state_dim],
            goals: vec![0.0; capacity * goal_dim],
            labels: vec![0.0; capacity],
            total: 0,
            scratch: Default::default(),
        }
    }

    /// Pairs held.
    pub fn len(&self) -> usize {
        self.total.min(self.capacity as u64) as usize
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// Adds one labelled pair.
    pub fn push(&mut self, state: &[f32], goal: &[f32], label: f32) {
        let i = (self.total % self.capacity as u64) as usize;
        self.states[i * self.state_dim..(i + 1) * self.state_dim].copy_from_slice(state);
        self.goals[i * self.goal_dim..(i + 1) * self.goal_dim].copy_from_slice(goal);
        self.labels[i] = label;
        self.total += 1;
    }

    fn copy_rows(&mut self, rows: impl Iterator<Item = usize>) -> PairBatch<'_> {
        let (s, g, l) = &mut self.scratch;
        s.clear();
        g.clear();
        l.clear();
        for i in rows {
            s.extend_from_slice(&self.states[i * self.state_dim..(i + 1) * self.state_dim]);
            g.extend_from_slice(&self.goals[i * self.goal_dim..(i + 1) * self.goal_dim]);
            l.push(self.labels[i]);
        }
        PairBatch { n: l.len(), states: s, goals: g, labels: l }
    }

    /// The `len` most recent pairs (oldest first).
    pub fn window(&mut self, len: usize) -> PairBatch<'_> {
        let n = len.min(self.len()) as u64;
        let (cap, total) = (self.capacity as u64, self.total);
        self.copy_rows((total - n..total).map(move |a| (a % cap) as usize))
    }

    /// Every pair held, oldest first.
    pub fn all(&self) -> EstimatorPairs {
        let (n, cap, total) = (self.len() as u64, self.capacity as u64, self.total);
        let mut out = EstimatorPairs { n: n as usize, ..Default::default() };
        for i in (total - n..total).map(|a| (a % cap) as usize) {
            out.states.extend_from_slice(&self.states[i * self.state_dim..(i + 1) * self.state_dim]);
            out.goals.extend_from_slice(&self.goals[i * self.goal_dim..(i + 1) * self.goal_dim]);
            out.labels.push(self.labels[i]);
        }
        out
    }

    /// `size` pairs drawn uniformly.
    pub fn minibatch(&mut self, size: usize, rng: &mut Rng) -> PairBatch<'_> {
        let len = self.len();
        let rows: Vec<usize> = (0..size).map(|_| rng.random_range(0..len)).collect();
        self.copy_rows(rows.into_iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_reads_the_ring_oldest_first_after_it_wrapped() {
        let mut b = LabelledPairs::new(2, 1, 3);
        for k in 0..5 {
            let v = k as f32;
            b.push(&[v, -v], &[10.0 + v], f32::from(k % 2 == 0));
        }
        let all = b.all();
        assert_eq!(all.n, 3);
        assert_eq!(all.states, [2.0, -2.0, 3.0, -3.0, 4.0, -4.0]);
        assert_eq!(all.goals, [12.0, 13.0, 14.0]);
        assert_eq!(all.labels, [1.0, 0.0, 1.0]);
        assert_eq!(all.states, b.window(3).states, "the same rows as the full window");
    }
}
