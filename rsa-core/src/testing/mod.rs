//! Test kit (feature `testing`): deliberately broken plugins and the conformance checks a plugin
//! author calls from their own tests. The toy point room is a normal built-in
//! ([`crate::builtin::PointRoom`]), re-exported here for tests written against the kit.

mod broken;
mod conformance;

pub use crate::builtin::{PointRoom, PointRoomConfig, PointRoomFactory, Rect};
pub use broken::{Breakage, BrokenEnvFactory, BrokenEstimator};
pub use conformance::{
    CheckError, EnvCheck, check_env, check_estimator, check_explorer, check_feature_map, check_learner,
    check_policy, check_successor_features,
};
