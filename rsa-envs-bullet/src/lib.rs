//! rsa-envs-bullet: the tasks of the paper on Debian's Bullet, through a small C++ shim.
//!
//! The point maze ([`PointMaze`], tasks `point-imaze` and `point-imaze-trap`) is built from a
//! GR-style text map ([`MazeMap`] -> [`MazeLayout`]) into a Bullet [`World`]. The ant ([`AntEnv`],
//! tasks `ant-open` and `ant-open-trap`) is a Featherstone multibody in an open arena built by the
//! same maze builder. The dexterous hand ([`HandReach`], [`HandManipulate`], tasks `hand-reach` and
//! `hand-manipulate`) is a Featherstone multibody too. All `unsafe` code lives in the private `ffi`
//! module; everything else is safe Rust.

mod blow_up;
mod error;
#[allow(unsafe_code)]
mod ffi;

pub use error::Error;
pub use ffi::{
    Actuation, Axis, BodyDesc, BodyId, BodyPose, BodyState, BoxDesc, IDENTITY_ROT, Joint, Link, LinkDesc,
    Mass, MediumDrag, MultiBodyDesc, MultiBodyId, MultiBodyState, PointParams, Real, Shape, ShapeDesc,
    SphereDesc, Status, World, real_to_f32,
};
mod hand;
mod maze;
mod point_maze;

pub use hand::{
    Actuator, ClosestConfiguration, Fingertip, Frame, GR_MEETING_OFFSET, GR_WORLD_MEETING_OFFSET, GoalMode,
    HAND_ACTUATORS, HAND_FINGERTIPS, HAND_JOINTS, HAND_MANIPULATE, HAND_MANIPULATE_STATE_DIM, HAND_REACH,
    HAND_REACH_STATE_DIM, HandConfig, HandDrive, HandJoint, HandManipulate, HandManipulateConfig,
    HandManipulateFactory, HandModel, HandReach, HandReachConfig, HandReachFactory, InverseKinematics,
    LinkShape, MANIPULATE_INITIAL_POSE, Quat, REACH_INITIAL_POSE, ReachGoals, Vec3, cube_goal, fingertips,
    hand_scene, link_frames, palm_face_lowest_z, palm_frame, perturbed_pose, random_configuration,
    random_rotation, random_yaw,
};

pub use maze::{Cell, MazeLayout, MazeMap, MazeScene, Rect, Surfaces, add_static_maze, build_scene};
pub use point_maze::{
    POINT_IMAZE, POINT_IMAZE_TRAP, PointMaze, PointMazeConfig, PointMazeFactory, point_maze_defaults,
    point_maze_tasks,
};
mod ant;
mod bench;

pub use ant::{
    ANT_JOINTS, ANT_OPEN, ANT_OPEN_TRAP, ANT_STATE_DIM, AntConfig, AntEnv, AntFactory, MIN_PIT_DEPTH,
    PIT_DRAG, PIT_JOINT_DRAG, ant_defaults, ant_tasks, leg_directions,
};

pub use bench::{GR_ANT_MAZE, GR_HAND_MANIPULATE, GR_HAND_REACH, GR_POINT_MAZE, GR_POINT_MAZE_STEPS_PER_SEC};
