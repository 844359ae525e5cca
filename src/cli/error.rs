//! The CLI's error: wraps the library errors; `Display` is what the user reads.

use thiserror::Error;

/// Everything a command can fail with.
#[derive(Debug, Error)]
pub enum CliError {
    /// Config or plugin error.
    #[error(transparent)]
    Plugin(#[from] rsa::plugins::PluginError),
    /// Training failed.
    #[error(transparent)]
    Core(#[from] rsa::core::Error),
    /// Some runs of a command failed (the message lists them).
    #[error("{0}")]
    Failed(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Drawing or serialising output failed.
    #[error("{0}")]
    Render(String),
}

impl CliError {
    /// An io error about `path`.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        CliError::Io { path: path.as_ref().display().to_string(), source }
    }
}
