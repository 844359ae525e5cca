//! What `rsa viz` and `rsa plot` can fail with.

use crate::render::RenderError;

/// A visualisation failed; `Display` says which file or value and what to do.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// Reading the run (config, checkpoints, metrics) failed.
    #[error(transparent)]
    Core(#[from] rsa_core::Error),
    /// The run's config could not be rebuilt.
    #[error(transparent)]
    Plugin(#[from] rsa_plugins::PluginError),
    /// Drawing failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// No font for the labels.
    #[error("{0}")]
    Font(String),
    /// The run cannot be shown this way (wrong task, agent without models, no checkpoints...).
    #[error("{0}")]
    Unsupported(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
}

impl VizError {
    /// An io error about `path`.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        VizError::Io { path: path.as_ref().display().to_string(), source }
    }
}
