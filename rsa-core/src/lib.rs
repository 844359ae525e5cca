//! rsa-core: the traits, data structures and training loop of reset-free reinforcement learning.
//!
//! It names no model, physics or terminal library: models live in `rsa-models`, physics in
//! `rsa-envs-bullet`, the registry and config in `rsa-plugins`, the CLI in the `rsa` facade.

mod achieved_goal_map;
mod agent;
mod agent_probe;
pub mod algorithms;
mod bare_loop;
pub mod builtin;
pub(crate) mod checkpoint;
mod data_request;
mod env;
mod env_bench;
mod error;
mod estimator;
mod explorer;
mod feature_map;
mod policy;
pub mod replay;
mod rng;
pub mod scene;
mod spec;
mod stats;
mod successor_features;
mod task_info;
#[cfg(feature = "testing")]
pub mod testing;
pub mod trainer;

pub use achieved_goal_map::{AchievedGoalMap, GoalFn};
pub use agent::{Agent, AgentEvent, Feedback, Phase, ResetCause, StepRecord, assert_send};
pub use agent_probe::{AgentProbe, BufferRows, EstimatorPairs, ProbeBuffer, assert_probe_shapes};
pub use bare_loop::{BareLoop, Peer};
pub use checkpoint::{Checkpoint, as_json, bytes_b64, from_bytes, to_bytes};
pub use data_request::DataRequest;
pub use env::{Env, EnvEvent, EnvFactory, Episode, Observation};
pub use env_bench::{EnvBenchOptions, EnvBenchReport, bench_env};
pub use error::{EnvError, Error, ModelError};
pub use estimator::{PairBatch, ReachabilityEstimator};
pub use explorer::Explorer;
pub use feature_map::FeatureMap;
pub use policy::{ActMode, Learner, Policy};
pub use replay::{GoalReward, Relabel, ReplayBuffer, Transition, TransitionBatch, TransitionDims};
pub use rng::{Rng, normal, stream, uniform};
pub use spec::{EnvSpec, SuccessCriterion, l2, quat_angle};
pub use stats::Stats;
pub use successor_features::{SfBatch, SuccessorFeatures};
pub use task_info::TaskInfo;

/// The names most users need.
pub mod prelude {
    pub use crate::{
        ActMode, Agent, Env, EnvFactory, EnvSpec, Error, Explorer, FeatureMap, Learner, Observation, Policy,
        ReachabilityEstimator, ReplayBuffer, Rng, SuccessorFeatures,
    };
}
