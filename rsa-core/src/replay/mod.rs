//! Struct-of-arrays replay with HER "future" goal relabelling.

mod batch;
mod buffer;
mod relabel;

pub use batch::{TransitionBatch, TransitionDims};
pub use buffer::{ReplayBuffer, Transition};
pub use relabel::{GoalReward, Relabel};
