//! Reset-free algorithms built from the core traits, and the parts they share.

mod episodic;
mod goal_chaser;
mod goal_policy;
pub mod lnt;
mod outbox;
pub mod r3l;
mod random_goals;
pub mod rsa;

pub use episodic::{Episodic, EpisodicConfig};
pub use goal_policy::{GoalPolicy, GoalPolicyConfig};
pub use random_goals::{RandomGoals, RandomGoalsConfig};
