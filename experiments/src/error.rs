//! The errors of the experiments: each names the file, instance or setting it is about.

use std::path::PathBuf;

/// An error of the experiments library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read, or it is not what it should be.
    #[error("{}: {message}", path.display())]
    Input {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// An instance or plan file breaks a rule (`instances`' error names file, line, robot).
    #[error(transparent)]
    Instances(#[from] instances::Error),
    /// A verification, synthesis or simulation failed on one instance.
    #[error("{instance} / {task}: {message}")]
    Job {
        /// The instance.
        instance: String,
        /// The job's task (a schedule or `announce`).
        task: String,
        /// What failed.
        message: String,
    },
    /// A setting that cannot be used (a bad `--shard`, an unknown RQ, an empty grid of `k`).
    #[error("{0}")]
    Usage(String),
    /// A plot could not be drawn.
    #[error("plot {}: {message}", path.display())]
    Plot {
        /// The output file.
        path: PathBuf,
        /// The drawing backend's message.
        message: String,
    },
}

/// The result type of this crate.
pub type Result<T> = std::result::Result<T, Error>;
