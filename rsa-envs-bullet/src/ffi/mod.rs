//! The only home of `unsafe`: bindgen's declarations of the C shim and the safe RAII [`World`] over them.

mod bindings;
mod body_id;
mod world;

pub use body_id::BodyId;
pub use world::{BodyState, PointParams, Real, SphereDesc, Status, World, real_to_f32};
