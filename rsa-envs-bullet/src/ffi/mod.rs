//! The only home of `unsafe`: bindgen's declarations of the C shim and the safe RAII [`World`] over
//! them, with its rigid bodies and Featherstone multibodies.

mod bindings;
mod body_id;
mod link_desc;
mod medium_drag;
mod multibody;
mod multibody_desc;
mod multibody_id;
mod multibody_state;
mod rigid_box;
mod shape_desc;
mod world;

pub use body_id::BodyId;
pub use link_desc::{Actuation, BodyDesc, Joint, LinkDesc, Mass};
pub use medium_drag::MediumDrag;
pub use multibody_desc::MultiBodyDesc;
pub use multibody_id::{Link, MultiBodyId};
pub use multibody_state::MultiBodyState;
pub use rigid_box::{BodyPose, BoxDesc};
pub use shape_desc::{Axis, IDENTITY_ROT, Shape, ShapeDesc};
pub use world::{BodyState, PointParams, Real, SphereDesc, Status, World, real_to_f32};
