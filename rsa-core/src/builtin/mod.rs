//! Built-in simple plugins that are real methods: a uniform random policy and a count-based
//! explorer on a hashed grid.

mod count_explorer;
mod uniform_policy;

pub use count_explorer::{CountExplorer, CountExplorerConfig};
pub use uniform_policy::{UniformPolicy, UniformPolicyConfig};
