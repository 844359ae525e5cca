//! Built-in simple plugins that are real methods: a uniform random policy, a count-based explorer
//! on a hashed grid, and the kinematic point room (the `toy-room` task).

mod count_explorer;
mod point_room;
mod uniform_policy;

pub use count_explorer::{CountExplorer, CountExplorerConfig};
pub use point_room::{PointRoom, PointRoomConfig, PointRoomFactory, Rect};
pub use uniform_policy::{UniformPolicy, UniformPolicyConfig};
