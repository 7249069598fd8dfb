//! The build.rs API's error: every problem found, rendered exactly as the
//! CLI prints its diagnostics.

use crate::generate::GenError;
use std::fmt;
use std::panic::Location;

/// What kind of problem a [`Problem`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ProblemKind {
    /// An invalid model file (the CLI's exit code 2).
    Model,
    /// A file could not be read or written (exit code 3).
    Io,
    /// The model is valid but cannot be derived or emitted (exit code 4).
    Generation,
    /// A [`crate::Config`] setting that does not fit the model.
    Config,
}

/// One thing that went wrong in a build-script compilation.
#[derive(Debug)]
pub struct Problem {
    kind: ProblemKind,
    /// The rendered diagnostic.
    text: String,
}

impl Problem {
    /// A [`crate::Config`] setting refused with the front end's rendered
    /// diagnostics.
    pub(crate) fn config_text(text: &str) -> Problem {
        Problem {
            kind: ProblemKind::Config,
            text: text.to_string(),
        }
    }

    /// What kind of problem it is.
    pub fn kind(&self) -> ProblemKind {
        self.kind
    }
}

/// A [`crate::Config`] setting that does not fit the model.
pub(crate) struct ConfigProblem {
    pub(crate) message: String,
    /// The build.rs call that gave the setting.
    pub(crate) at: Option<&'static Location<'static>>,
    /// `help: ...` / `note: ...` lines.
    pub(crate) notes: Vec<String>,
}

impl From<ConfigProblem> for Problem {
    fn from(p: ConfigProblem) -> Problem {
        let mut text = format!("error: {}", p.message);
        if let Some(at) = p.at {
            text.push_str(&format!("\n  --> {}:{}:{}", at.file(), at.line(), at.column()));
        }
        if !p.notes.is_empty() {
            text.push_str("\n  |");
        }
        for n in &p.notes {
            text.push_str(&format!("\n  = {n}"));
        }
        Problem {
            kind: ProblemKind::Config,
            text,
        }
    }
}

impl From<GenError> for Problem {
    fn from(e: GenError) -> Problem {
        let kind = match &e {
            GenError::Model(_) => ProblemKind::Model,
            GenError::Io(_) => ProblemKind::Io,
            _ => ProblemKind::Generation,
        };
        Problem {
            kind,
            text: e.to_string().trim_end().to_string(),
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// The error of [`crate::compile_models`] / [`crate::Config::compile`]:
/// every problem found. `Display` and `Debug` both render the diagnostics
/// exactly as the CLI prints them, so `eprintln!("{e}")` and returning it
/// from `main` are both readable in cargo's output.
pub struct Error {
    pub(crate) problems: Vec<Problem>,
}

impl Error {
    pub(crate) fn one(p: Problem) -> Error {
        Error { problems: vec![p] }
    }

    /// Every problem, in the order found.
    pub fn problems(&self) -> &[Problem] {
        &self.problems
    }

    /// Whether any problem is an invalid model file (the CLI's exit code 2).
    pub fn is_model_error(&self) -> bool {
        self.problems.iter().any(|p| p.kind == ProblemKind::Model)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.problems.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
                writeln!(f)?;
            }
            write!(f, "{p}")?;
        }
        Ok(())
    }
}

impl fmt::Debug for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // `fn main() -> Result<(), Error>` prints the Debug form: keep it readable
        fmt::Display::fmt(self, f)
    }
}

impl std::error::Error for Error {}
