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
    /// `--out` names a directory that already holds a run.
    #[error(
        "{path} already holds a run (config.toml, metrics or checkpoints); continue it with \
         `rsa train --resume {path}`, or start over with `--force` (deletes it), or pick another --out"
    )]
    RunExists {
        /// The directory.
        path: String,
    },
    /// SIGINT or SIGTERM stopped training after a final checkpoint.
    #[error("interrupted at env step {step}; resume with: rsa train --resume {dir}")]
    Interrupted {
        /// Env step of the final checkpoint.
        step: u64,
        /// The run directory.
        dir: String,
    },
    /// SIGINT or SIGTERM stopped a local `rsa compare`; its running cells wrote checkpoints.
    #[error(
        "interrupted: {unfinished} of {total} cells unfinished (the running ones wrote checkpoints); \
         go on with the same command plus --resume (into {out})"
    )]
    CompareInterrupted {
        /// Cells not finished.
        unfinished: usize,
        /// Cells of this invocation.
        total: usize,
        /// The compare directory.
        out: String,
    },
    /// Standard output was closed (e.g. by `| head`): the command ends quietly.
    #[error("standard output closed")]
    BrokenPipe,
    /// The command line did not parse (or asked for `--help` / `--version`): clap's text.
    #[error("{0}")]
    Usage(String),
}

impl CliError {
    /// Prints the error to stderr the way the `rsa` binary does: nothing for
    /// [`CliError::BrokenPipe`], the message alone for [`CliError::Interrupted`] and
    /// [`CliError::Usage`], `error: ...` for the rest.
    pub fn report(&self) {
        match self {
            CliError::BrokenPipe => {}
            CliError::Interrupted { .. } | CliError::Usage(_) => eprintln!("{self}"),
            other => eprintln!("error: {other}"),
        }
    }

    /// A failed write to stdout: [`CliError::BrokenPipe`] when the reader went away.
    pub fn stdout(e: std::io::Error) -> Self {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            CliError::BrokenPipe
        } else {
            CliError::io("standard output", e)
        }
    }

    /// An io error about `path`.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        CliError::Io { path: path.as_ref().display().to_string(), source }
    }
}
