//! The dexterous hand (HandReach, HandManipulate): a 24-joint Bullet multibody after GR's Shadow hand.

mod hand_config;
mod hand_model;
mod kinematics;
mod rotation;

pub use hand_config::HandConfig;
pub use hand_model::{
    Actuator, Fingertip, HAND_ACTUATORS, HAND_FINGERTIPS, HAND_JOINTS, HandJoint, HandModel, LinkShape,
};
pub use kinematics::{Frame, fingertips, link_frames};
pub use rotation::{Quat, Vec3};
