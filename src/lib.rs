//! rsa: autonomous (reset-free) reinforcement learning in irreversible environments.
pub use rsa_core as core;
pub mod render;
