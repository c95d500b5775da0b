//! One error type for the library. Input problems carry where they came from (file, line:column,
//! field, value) so the CLI can print them on one line; numerical failures say what failed.

use std::fmt;
use std::path::PathBuf;

/// A problem with what the user gave us: a case file, a flag, a signal file.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file the problem is in, when there is one.
    pub file: Option<PathBuf>,
    /// 1-based (line, column) in `file`, when the parser or the span lookup gives one.
    pub location: Option<(usize, usize)>,
    /// The dotted field path (`segment[1].length`) or flag (`--input`).
    pub field: String,
    /// What is wrong, including the offending value.
    pub message: String,
    /// What to do about it.
    pub hint: Option<String>,
}

impl InputError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            file: None,
            location: None,
            field: field.into(),
            message: message.into(),
            hint: None,
        }
    }
    pub fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }
    pub fn in_file(mut self, file: impl Into<PathBuf>) -> Self {
        self.file = Some(file.into());
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}", file.display())?;
            if let Some((line, col)) = self.location {
                write!(f, ":{line}:{col}")?;
            }
            write!(f, ": ")?;
        }
        if !self.field.is_empty() {
            write!(f, "{}: ", self.field)?;
        }
        write!(f, "{}", self.message)?;
        if let Some(hint) = &self.hint {
            write!(f, " (hint: {hint})")?;
        }
        Ok(())
    }
}

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Bad input: exit code 2.
    #[error("{0}")]
    Input(Box<InputError>),
    #[error(
        "{matrix} matrix is not positive definite after constraints ({free_dofs} free DoFs) (hint: check the stiffnesses, masses and inertias of the case)"
    )]
    NotPositiveDefinite {
        matrix: &'static str,
        free_dofs: usize,
    },
    #[error("{what} failed to converge")]
    NoConvergence { what: String },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Write { path: PathBuf, message: String },
    /// A stage produced NaN or infinity, or a result that breaks its own invariant (frequencies
    /// not ascending): the analysis failed, exit 1; nothing is written.
    #[error("{stage}: {detail}")]
    NonFinite { stage: String, detail: String },
    /// A linear system of an analysis is singular to working precision or gave a non-finite
    /// result (an undamped resonance hit exactly, for example): the stage is named, never a
    /// silent inf/NaN.
    #[error("{stage}: {detail}")]
    Singular { stage: String, detail: String },
    /// Stopped on request ([`crate::cancel`], Ctrl-C) before it finished: no result.
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    /// 2 for bad input (including matrices the input makes indefinite), 1 for a failed
    /// analysis or I/O failure, 130 (128 + SIGINT, as a shell reports Ctrl-C) when interrupted.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input(_) | Error::NotPositiveDefinite { .. } => 2,
            Error::Interrupted => 130,
            _ => 1,
        }
    }
    /// The error for a non-finite result of `stage`.
    pub fn non_finite(stage: impl Into<String>, detail: impl Into<String>) -> Self {
        Error::NonFinite {
            stage: stage.into(),
            detail: detail.into(),
        }
    }
    pub fn input(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Input(Box::new(InputError::new(field, message)))
    }
}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::Input(Box::new(e))
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
