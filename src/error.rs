//! The crate's error type: every failure names what went wrong and what is allowed.
//!
//! Errors are values, never panics. The CLI prints [`Error`]'s one-line
//! `Display` and exits with code 2 for every variant except [`Error::Output`]
//! (a failure to write results, exit code 1).

use std::fmt;

/// A failure of mcvar, with a one-line description.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A parameter is out of range or malformed. `name` is the parameter as the
    /// user wrote it (`--n`, `r`, `sampler`); `allowed` says what would be accepted.
    InvalidParameter {
        /// The parameter, as the user wrote it.
        name: String,
        /// The value given.
        value: String,
        /// What is allowed instead.
        allowed: String,
    },
    /// An input file could not be read.
    Input {
        /// The file.
        path: String,
        /// What went wrong, with the line number where there is one.
        message: String,
    },
    /// Results could not be written.
    Output {
        /// The file or folder.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn param(
        name: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Error::InvalidParameter {
            name: name.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// For an [`Error::Input`], adds which parameter named the file
    /// (`integrand key image:path`); other errors are returned unchanged.
    pub fn in_key(self, key: &str) -> Self {
        match self {
            Error::Input { path, message } => Error::Input {
                path,
                message: format!("{message} (given as {key})"),
            },
            other => other,
        }
    }

    /// The process exit code the CLI uses for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Output { .. } => 1,
            _ => 2,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter {
                name,
                value,
                allowed,
            } => {
                write!(f, "invalid {name} = {value}: {allowed}")
            }
            Error::Input { path, message } => write!(f, "cannot read {path}: {message}"),
            Error::Output { path, message } => write!(f, "cannot write {path}: {message}"),
        }
    }
}

impl std::error::Error for Error {}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;
