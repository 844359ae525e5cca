//! The error type of rsa-envs-bullet: bad maps, bad config fields and shim failures.

use crate::ffi::Status;
use rsa_core::EnvError;
use thiserror::Error;

/// What can go wrong building or running a Bullet task.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A maze map cell (or row) is malformed. Rows count from 0 at the top, as written in the config.
    #[error("map row {row}, column {column}: {detail}")]
    Map {
        /// Row index, 0 = the first (top) row of the map as written.
        row: usize,
        /// Column index, 0 = the leftmost character.
        column: usize,
        /// What is wrong and what is allowed.
        detail: String,
    },
    /// The map as a whole is unusable (empty, no free cell, ...).
    #[error("map: {0}")]
    MapShape(String),
    /// A config field is out of range. Names the field, its value and the allowed values.
    #[error("config `{field}` = {value}: {allowed}")]
    Field {
        /// Field name (e.g. `pit_size`).
        field: &'static str,
        /// The bad value.
        value: String,
        /// What is allowed, naming any other field it conflicts with.
        allowed: String,
    },
    /// A multibody description is malformed. Names the item (`base.mass`, `links[3].parent`, ...).
    #[error("multibody `{item}` = {detail}")]
    MultiBody {
        /// The bad item of the description.
        item: String,
        /// Its value and what is allowed.
        detail: String,
    },
    /// A call into the Bullet shim failed.
    #[error("bullet shim `{call}` failed: {status}")]
    Bullet {
        /// The shim function.
        call: &'static str,
        /// Its status.
        status: Status,
    },
}

impl Error {
    /// Converts into the core env error, naming the task for configuration problems.
    pub fn into_env_error(self, task: &str) -> EnvError {
        match self {
            Error::Bullet { status: Status::NonFinite, call } => {
                EnvError::PhysicsBlowUp { detail: format!("non-finite state after `{call}`") }
            }
            Error::Bullet { .. } => EnvError::Backend(self.to_string()),
            other => EnvError::InvalidTask { task: task.to_string(), detail: other.to_string() },
        }
    }
}
