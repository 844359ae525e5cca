//! The error types of rsa-core: environment, model and loop failures.

use thiserror::Error;

/// Failures of an [`Env`](crate::Env). Physics blow-ups are reported here so the trainer can
/// log them and let the supervisor recover with a counted manual reset; they never panic.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EnvError {
    /// An action component was NaN or infinite. Clamp or fix the policy output upstream.
    #[error("action[{index}] = {value} is not finite; actions must be finite numbers")]
    NonFiniteAction {
        /// Index of the offending component.
        index: usize,
        /// The value received.
        value: f32,
    },
    /// The simulation produced non-finite or absurd values; the env must be reset.
    #[error("physics blow-up: {detail}; the supervisor will reset the task")]
    PhysicsBlowUp {
        /// What was detected (e.g. "speed 1e9 > bound 50").
        detail: String,
    },
    /// A state given to `set_state` is not valid for this task.
    #[error("invalid state: {detail}")]
    InvalidState {
        /// Why the state was rejected.
        detail: String,
    },
    /// A task could not be built from its parameters (bad map, bad geometry, ...).
    #[error("invalid task `{task}`: {detail}")]
    InvalidTask {
        /// Task name.
        task: String,
        /// What is wrong and, where possible, the allowed values.
        detail: String,
    },
    /// The physics backend failed in some other way.
    #[error("physics backend error: {0}")]
    Backend(String),
}

/// Failures of a model (estimator, successor features, explorer, learner). Numeric failures carry
/// their data so a caller can recover, e.g. by raising the ridge.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// A linear system was singular or not positive definite at the given regularisation.
    #[error("{what}: singular system of size {dim} at ridge {ridge}; increase the ridge")]
    Singular {
        /// Which solve failed.
        what: &'static str,
        /// Size of the system.
        dim: usize,
        /// Ridge (L2) in force.
        ridge: f64,
    },
    /// Non-finite input or intermediate value.
    #[error("{what}: non-finite value {value} at index {index}")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Flat index of the first bad value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The model needs more data than it was given.
    #[error("{what}: needs at least {need} samples, got {have}")]
    NotEnoughData {
        /// Which fit.
        what: &'static str,
        /// Samples given.
        have: usize,
        /// Samples needed.
        need: usize,
    },
    /// A checkpoint could not be written or read.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// The operation is not offered by this model (e.g. Q-values of a random policy).
    #[error("{0} is not supported by this model")]
    Unsupported(&'static str),
    /// A failure in the model library.
    #[error("model backend: {0}")]
    Backend(String),
    /// A model configuration value is out of range. Names the field and the allowed values.
    #[error("config `{field}` = {value}: {allowed}")]
    InvalidConfig {
        /// Dotted path of the field.
        field: String,
        /// The bad value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
}

/// The crate-level error: everything the training loop can fail with.
#[derive(Debug, Error)]
pub enum Error {
    /// An environment failure.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A model failure.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Writing metrics, events or checkpoints failed.
    #[error("{path}: {source}")]
    Io {
        /// File or directory concerned.
        path: String,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A configuration value is out of range. Names the field and the allowed values.
    #[error("config `{field}` = {value}: {allowed}")]
    Config {
        /// Dotted path of the field.
        field: String,
        /// The bad value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A checkpoint does not match this run.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// Another process holds the run directory's lock (it is training there).
    #[error(
        "run directory {path} is in use by another process ({holder}): its lock file {path}/.lock is held; \
         wait for that run to end, or stop it (Ctrl-C writes a checkpoint), then resume"
    )]
    RunDirInUse {
        /// The run directory.
        path: String,
        /// What the lock file says about its holder (`pid N`), or `unknown`.
        holder: String,
    },
}

impl Error {
    /// Wraps an io error with the path it concerns.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        Error::Io { path: path.as_ref().display().to_string(), source }
    }
}
