//! Test kit (feature `testing`): pure-Rust toy tasks and the conformance checks a plugin author
//! calls from their own tests.

mod broken;
mod conformance;
mod point_room;

pub use broken::{Breakage, BrokenEnvFactory, BrokenEstimator};
pub use conformance::{
    CheckError, EnvCheck, check_env, check_estimator, check_explorer, check_feature_map, check_learner,
    check_policy, check_successor_features,
};
pub use point_room::{PointRoom, PointRoomConfig, PointRoomFactory, Rect};
