//! The error type of the `instances` crate.
//!
//! Every error names its place: the file (or `<input>` for in-memory text), and where
//! known the line and column, the robot, the time step or the cell, plus the rule broken.

use std::path::PathBuf;

/// Where in an input something went wrong.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Place {
    /// The file (or a label such as `<input>`).
    pub file: String,
    /// 1-based line, if known.
    pub line: Option<usize>,
    /// 1-based column, if known.
    pub column: Option<usize>,
}

impl Place {
    /// A place in `file` with no line.
    pub fn file(file: impl Into<String>) -> Place {
        Place {
            file: file.into(),
            line: None,
            column: None,
        }
    }

    /// A place at `line` (1-based) of `file`.
    pub fn line(file: impl Into<String>, line: usize) -> Place {
        Place {
            file: file.into(),
            line: Some(line),
            column: None,
        }
    }
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        Ok(())
    }
}

/// Errors of reading, validating and building instances, plans, schedules and scenarios.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Malformed input: syntax, wrong types, missing fields, out-of-range values.
    #[error("{place}: {message}")]
    Parse {
        /// Where.
        place: Place,
        /// What rule was broken.
        message: String,
    },
    /// Well-formed input that breaks a semantic rule; one message per violation, each naming
    /// the robot, time step and cell where they apply. The display lists the first
    /// [`MAX_LISTED`] messages and counts the rest.
    #[error("{}", list_problems(file, messages))]
    Invalid {
        /// The file (or label) the input came from.
        file: String,
        /// The violations.
        messages: Vec<String>,
    },
    /// The planner found no plan.
    #[error("planning failed: {0}")]
    Planning(String),
}

impl Error {
    /// A parse error at `place`.
    pub fn parse(place: Place, message: impl Into<String>) -> Error {
        Error::Parse {
            place,
            message: message.into(),
        }
    }

    /// An [`Error::Invalid`] with the given messages.
    pub fn invalid(file: impl Into<String>, messages: Vec<String>) -> Error {
        Error::Invalid {
            file: file.into(),
            messages,
        }
    }
}

/// How many messages of an [`Error::Invalid`] its display lists; the rest are counted.
pub const MAX_LISTED: usize = 20;

/// `FILE: N problem(s):` and the first [`MAX_LISTED`] messages, one a line, then
/// `... and K more` when there are more.
pub fn list_problems(file: &str, messages: &[String]) -> String {
    let mut s = format!("{file}: {} problem(s):", messages.len());
    for m in messages.iter().take(MAX_LISTED) {
        s.push_str("\n  ");
        s.push_str(m);
    }
    if messages.len() > MAX_LISTED {
        s.push_str(&format!(
            "\n  ... and {} more (the first {MAX_LISTED} are listed)",
            messages.len() - MAX_LISTED
        ));
    }
    s
}

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A value given as text (a command-line flag, or a scalar in a file) that does not parse:
/// what kind of value it was meant to be, and the message that names the text and the rule
/// it breaks. Its `Display` is the message alone, so that a caller can add the place.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct ValueError {
    /// What the text was meant to be: `"sensor model"`, `"cell"`, `"forbidden zone"`,
    /// `"schedule"`, ...
    pub kind: &'static str,
    /// The text and the rule it breaks.
    pub message: String,
}

impl ValueError {
    /// The error of a `kind` value with this message.
    pub fn new(kind: &'static str, message: impl Into<String>) -> ValueError {
        ValueError {
            kind,
            message: message.into(),
        }
    }
}
