//! The candidate goal set `G`: a reservoir of achieved goals at the ends of forward rollouts, so
//! its size (and the cost of scoring it) stays bounded however long training runs.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::Rng;

/// A reservoir sample (Algorithm R) of goals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidates {
    dim: usize,
    capacity: usize,
    goals: Vec<f32>,
    seen: u64,
}

impl Candidates {
    /// An empty reservoir of `capacity` goals of length `dim`.
    pub fn new(dim: usize, capacity: usize) -> Self {
        Self { dim, capacity, goals: Vec::with_capacity(dim * capacity), seen: 0 }
    }

    /// Goals held.
    pub fn len(&self) -> usize {
        self.goals.len() / self.dim
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.goals.is_empty()
    }

    /// Offers a goal; every goal offered so far is held with equal probability.
    pub fn offer(&mut self, goal: &[f32], rng: &mut Rng) {
        self.seen += 1;
        if self.len() < self.capacity {
            self.goals.extend_from_slice(goal);
        } else {
            let j = rng.random_range(0..self.seen);
            if (j as usize) < self.capacity {
                let j = j as usize;
                self.goals[j * self.dim..(j + 1) * self.dim].copy_from_slice(goal);
            }
        }
    }

    /// Appends `n` goals drawn uniformly (with replacement) to `out`.
    pub fn sample_into(&self, n: usize, rng: &mut Rng, out: &mut Vec<f32>) {
        let len = self.len();
        if len == 0 {
            return;
        }
        for _ in 0..n {
            let i = rng.random_range(0..len);
            out.extend_from_slice(&self.goals[i * self.dim..(i + 1) * self.dim]);
        }
    }
}
