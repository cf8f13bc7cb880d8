//! The error type of the cross-check: every variant says what went wrong and wraps the
//! typed error underneath (the display includes the source's text, as everywhere in hola).

use std::path::PathBuf;

/// An error of the cross-check library: a run that cannot start or write its output, a seed
/// that gave no case, a case that cannot be run, or a certificate that the trusted checker
/// rejects ([`crate::run::check_certificate`]).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file or folder could not be created or written ([`hola_core::error::Error::Io`]),
    /// or a shrunk scenario could not be saved; the error names the file.
    #[error(transparent)]
    Write(hola_core::error::Error),
    /// No family was selected.
    #[error("no family selected")]
    NoFamily,
    /// A shard `i/n` with `n = 0` or `i ≥ n` (shards are numbered from 0 here).
    #[error("bad shard {index}/{count}")]
    BadShard {
        /// `i`.
        index: u64,
        /// `n`.
        count: u64,
    },
    /// No exhaustive bound has this name.
    #[error(
        "unknown bound `{0}` (known: tiny, small, two-line, three-line, four-line, three, medium)"
    )]
    UnknownBound(String),
    /// A proof record that cannot be read, merged or replayed: the file and the rule broken.
    #[error("{}: {why}", path.display())]
    Record {
        /// The record file.
        path: PathBuf,
        /// What is wrong with it.
        why: String,
    },
    /// A seed gave no case.
    #[error(transparent)]
    Skip(#[from] families::Skip),
    /// A case is not a valid scenario.
    #[error(transparent)]
    Case(#[from] families::FamilyError),
    /// A shrunk case is not a valid scenario (the shrinker keeps only valid ones).
    #[error("shrunk case invalid: {0}")]
    ShrunkInvalid(#[source] families::FamilyError),
    /// The announcement synthesis of an [`families::Family::Announce`] case failed.
    #[error("announce: {0}")]
    Announce(#[source] instances::EngineError),
    /// A plot could not be drawn.
    #[error("plot {}: {source}", path.display())]
    Plot {
        /// The output file.
        path: PathBuf,
        /// The drawing backend's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The trusted checker rejected a decision's certificate, or could not check it.
    #[error("{0}")]
    Rejected(#[source] checker::CheckError),
}

impl Error {
    /// [`Error::Write`] of an I/O error on `path`.
    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
        move |source| {
            Error::Write(hola_core::error::Error::Io {
                path: path.to_path_buf(),
                source,
            })
        }
    }
}

/// The result type of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
