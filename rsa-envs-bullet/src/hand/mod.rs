//! The dexterous hand (HandReach, HandManipulate): a 24-joint Bullet multibody after GR's Shadow hand.

mod goal_mode;
mod goals;
mod hand_config;
mod hand_model;
mod hand_scene;
mod kinematics;
mod manipulate_config;
mod reach_config;
mod rotation;

pub use goal_mode::GoalMode;
pub use goals::{cube_goal, perturbed_pose, random_configuration, random_rotation, random_yaw};
pub use hand_config::HandConfig;
pub use hand_model::{
    Actuator, Fingertip, HAND_ACTUATORS, HAND_FINGERTIPS, HAND_JOINTS, HandJoint, HandModel, LinkShape,
};
pub use hand_scene::{HandScene, SceneBox, SceneSegment};
pub use kinematics::{Frame, fingertips, link_frames};
pub use manipulate_config::{HandManipulateConfig, MANIPULATE_INITIAL_POSE};
pub use reach_config::{HandReachConfig, REACH_INITIAL_POSE};
pub use rotation::{Quat, Vec3};
