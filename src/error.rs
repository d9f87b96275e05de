//! The one error type of the library.
//!
//! Every message names *where* (a file, a line, a value) and *what was expected*, because the
//! CLI prints it as it is. Variants are few on purpose: the caller mostly needs to know whether
//! the problem is the user's input ([`Error::Parse`], [`Error::Invalid`]), the way the command was
//! called ([`Error::Usage`], exit code 2) or the system ([`Error::Io`]).

use std::fmt;
use std::path::{Path, PathBuf};

/// Result alias used throughout mottle.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The operating system refused an operation on `path`.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file's content is not what its format requires.
    #[error("{}{}: {msg}", path.display(), Line(*line))]
    Parse {
        path: PathBuf,
        /// 1-based line number, when the format is line-based.
        line: Option<usize>,
        msg: String,
    },
    /// A value (from a file, the command line or an API call) is out of its allowed range.
    #[error("{0}")]
    Invalid(String),
    /// The command was called wrongly (CLI exit code 2).
    #[error("{0}")]
    Usage(String),
    /// A stop was requested (SIGINT or SIGTERM in the CLI, exit code 128 + `signal`); the
    /// message says what was left behind.
    #[error("{msg}")]
    Interrupted { signal: i32, msg: String },
}

struct Line(Option<usize>);
impl fmt::Display for Line {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(l) => write!(f, ":{l}"),
            None => Ok(()),
        }
    }
}

impl Error {
    /// An I/O failure on `path`.
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.as_ref().to_path_buf(),
            source,
        }
    }
    /// A format error in `path` at 1-based `line` (if known).
    pub fn parse(path: impl AsRef<Path>, line: Option<usize>, msg: impl Into<String>) -> Self {
        Error::Parse {
            path: path.as_ref().to_path_buf(),
            line,
            msg: msg.into(),
        }
    }
    /// An out-of-range value.
    pub fn invalid(msg: impl Into<String>) -> Self {
        Error::Invalid(msg.into())
    }
    /// A wrong call of a command.
    pub fn usage(msg: impl Into<String>) -> Self {
        Error::Usage(msg.into())
    }
    /// Prefix the message with context (for example the file an [`Error::Invalid`] came from).
    pub fn context(self, what: impl fmt::Display) -> Self {
        match self {
            Error::Invalid(m) => Error::Invalid(format!("{what}: {m}")),
            Error::Usage(m) => Error::Usage(format!("{what}: {m}")),
            other => other,
        }
    }
}
