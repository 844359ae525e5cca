//! The dexterous hand (HandReach, HandManipulate): a 24-joint Bullet multibody after GR's Shadow hand.

mod goal_mode;
mod goals;
mod hand_body;
mod hand_config;
mod hand_drive;
mod hand_model;
mod hand_scene;
mod hand_sim;
mod inverse_kinematics;
mod kinematics;
mod manipulate_config;
mod manipulate_env;
mod manipulate_factory;
mod palm;
mod reach_config;
mod reach_env;
mod reach_factory;
mod rotation;
mod tasks;

pub use goal_mode::GoalMode;
pub use goals::{cube_goal, perturbed_pose, random_configuration, random_rotation, random_yaw};
pub use hand_config::HandConfig;
pub use hand_drive::HandDrive;
pub use hand_model::{
    Actuator, Fingertip, HAND_ACTUATORS, HAND_FINGERTIPS, HAND_JOINTS, HandJoint, HandModel, LinkShape,
};
pub use hand_scene::hand_scene;
pub use inverse_kinematics::{ClosestConfiguration, InverseKinematics};
pub use kinematics::{Frame, fingertips, link_frames};
pub use manipulate_config::{HandManipulateConfig, MANIPULATE_INITIAL_POSE};
pub use manipulate_env::HandManipulate;
pub use manipulate_factory::{HAND_MANIPULATE_STATE_DIM, HandManipulateFactory};
pub use palm::{palm_face_lowest_z, palm_frame};
pub use reach_config::{
    GR_MEETING_OFFSET, GR_WORLD_MEETING_OFFSET, HandReachConfig, REACH_INITIAL_POSE, ReachGoals,
};
pub use reach_env::HandReach;
pub use reach_factory::{HAND_REACH_STATE_DIM, HandReachFactory};
pub use rotation::{Quat, Vec3};
pub use tasks::{HAND_MANIPULATE, HAND_REACH};
