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
    /// How to take back the most recent offer (see [`Candidates::retract_last`]).
    undo: Option<Undo>,
    /// The goal the most recent offer replaced ([`Undo::Replaced`]); a reused buffer, so that an
    /// offer never allocates.
    replaced: Vec<f32>,
}

/// What the most recent [`Candidates::offer`] changed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Undo {
    /// The goal was appended.
    Appended,
    /// The goal replaced slot `slot`, whose old goal is in `Candidates::replaced`.
    Replaced { slot: usize },
    /// The reservoir kept its goals (the offer only counted).
    Counted,
}

impl Candidates {
    /// An empty reservoir of `capacity` goals of length `dim`.
    pub fn new(dim: usize, capacity: usize) -> Self {
        Self {
            dim,
            capacity,
            goals: Vec::with_capacity(dim * capacity),
            seen: 0,
            undo: None,
            replaced: vec![],
        }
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
            self.undo = Some(Undo::Appended);
        } else {
            let j = rng.random_range(0..self.seen);
            if (j as usize) < self.capacity {
                let j = j as usize;
                let row = &mut self.goals[j * self.dim..(j + 1) * self.dim];
                self.replaced.clear();
                self.replaced.extend_from_slice(row);
                row.copy_from_slice(goal);
                self.undo = Some(Undo::Replaced { slot: j });
            } else {
                self.undo = Some(Undo::Counted);
            }
        }
    }

    /// Takes back the most recent offer, restoring the reservoir exactly as it was before it (a
    /// goal whose rollout ended in a manual reset must never be drawn). Returns false when there
    /// is nothing to take back (no offer since the last retraction).
    pub fn retract_last(&mut self) -> bool {
        let Some(undo) = self.undo.take() else { return false };
        self.seen -= 1;
        match undo {
            Undo::Appended => self.goals.truncate(self.goals.len() - self.dim),
            Undo::Replaced { slot } => {
                self.goals[slot * self.dim..(slot + 1) * self.dim].copy_from_slice(&self.replaced)
            }
            Undo::Counted => {}
        }
        true
    }

    /// Forgets how to take back the most recent offer: it is kept for good.
    pub fn confirm_last(&mut self) {
        self.undo = None;
    }

    /// The goals held, `len() x dim` row-major.
    pub fn goals(&self) -> &[f32] {
        &self.goals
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_retracted_offer_leaves_the_reservoir_as_it_was() {
        let mut rng = crate::stream(0, "candidates");
        let mut c = Candidates::new(2, 4);
        for i in 0..4 {
            c.offer(&[i as f32, 0.0], &mut rng);
        }
        for i in 0..200 {
            let before = c.clone();
            c.offer(&[100.0 + i as f32, 1.0], &mut rng);
            assert!(c.retract_last());
            assert_eq!((c.goals(), c.seen), (before.goals(), before.seen));
            assert!(!c.retract_last(), "only the latest offer can be taken back");
            c.offer(&[i as f32, 2.0], &mut rng);
            c.confirm_last();
            assert!(!c.retract_last());
        }
        let mut small = Candidates::new(1, 8);
        small.offer(&[7.0], &mut rng);
        assert!(small.retract_last());
        assert!(small.is_empty());
    }
}
