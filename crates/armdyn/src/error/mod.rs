//! The crate's error type: every failure names its culprit (argument, joint, link, line).
//!
//! [`Error`](enum@Error) is the one type the functions return; its variants for models, files, model specs
//! and simulations carry typed causes ([`ModelError`], [`ParseCause`], [`ModelSpecError`],
//! [`SimulationError`]) whose fields are the culprits, so that a caller can act on them (a
//! loader finds the line of the joint a [`ModelError`] names) without reading the words. The
//! causes are boxed, so that `Result<T>` stays small on the hot paths that never fail.

mod algorithm;
mod mjcf;
mod model;
mod parse;
mod payload;
mod simulation;
mod spec;
mod symbolic;
mod visual;

pub use algorithm::AlgorithmError;
pub use mjcf::{MjcfElement, MjcfProblem};
pub use model::{InertiaProblem, LinkRole, ModelError, NameKind, OriginProblem, Triple, VectorProblem};
pub use parse::{Element, ElementProblem, Format, ParseCause, TableProblem};
pub use payload::PayloadError;
pub use simulation::{Divergence, OutputQuantity, Requirement, SimulationError};
pub use spec::ModelSpecError;
pub use symbolic::SymbolicError;
pub use visual::VisualProblem;

use std::borrow::Cow;
use std::fmt::Write;

use thiserror::Error;

/// The longest message an error prints, in characters; past it the message is cut (with a note
/// of how much was left out), so that echoed input never floods a terminal or a log.
pub const MAX_MESSAGE_CHARS: usize = 1000;

/// Makes text safe for a one-line message: control characters (newline, CR, tab, ESC, DEL, the
/// C1 controls) are written as escapes (`\n`, `\r`, `\t`, `\u{1b}`), so that text from a file
/// can neither break the line nor drive the terminal; text past [`MAX_MESSAGE_CHARS`] is cut.
///
/// ```
/// use armdyn::error::one_line;
/// assert_eq!(one_line("a\nb\u{1b}[2J"), "a\\nb\\u{1b}[2J");
/// assert_eq!(one_line("plain"), "plain");
/// assert!(one_line(&"x".repeat(5000)).len() < 1100);
/// ```
pub fn one_line(text: &str) -> Cow<'_, str> {
    let count = text.chars().count();
    if count <= MAX_MESSAGE_CHARS && !text.chars().any(char::is_control) {
        return Cow::Borrowed(text);
    }
    let mut out = String::new();
    for c in text.chars().take(MAX_MESSAGE_CHARS) {
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{{{:x}}}", c as u32);
            }
            c => out.push(c),
        }
    }
    if count > MAX_MESSAGE_CHARS {
        let _ = write!(out, "… ({} more characters)", count - MAX_MESSAGE_CHARS);
    }
    Cow::Owned(out)
}

/// Text from the input quoted in a message, cut to 60 characters (see [`one_line`] for the
/// escaping, which the error's display applies).
pub(crate) fn echo(text: &str) -> Cow<'_, str> {
    const MAX: usize = 60;
    match text.char_indices().nth(MAX) {
        None => Cow::Borrowed(text),
        Some((k, _)) => Cow::Owned(format!("{}… ({} bytes)", &text[..k], text.len())),
    }
}

/// Errors from model building, loading, simulation and the algorithms (whose own type,
/// [`AlgorithmError`], converts into [`Error::Algorithm`]).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// An algorithm's error ([`AlgorithmError`]: an input of the wrong length or not finite, a
    /// singular mass matrix, a handle of another model, an unknown frame, a result the machine
    /// cannot hold, a refused task-space inertia or a task-space setting), its message unchanged.
    #[error(transparent)]
    Algorithm(#[from] AlgorithmError),
    /// The robot description is invalid (structure, inertia, axis, ...).
    #[error("invalid model: {}", one_line(&.0.to_string()))]
    Model(Box<ModelError>),
    /// A file could not be parsed, or its description is not a valid model.
    #[error("{}{}: {}", one_line(file), line.map(|l| format!(":{l}")).unwrap_or_default(), one_line(&cause.to_string()))]
    Parse {
        /// The file (or source) name.
        file: String,
        /// The 1-based line number, where known.
        line: Option<usize>,
        /// What is wrong.
        cause: Box<ParseCause>,
    },
    /// A file could not be read.
    #[error("cannot read '{}': {}", one_line(path), one_line(message))]
    Io {
        /// The path.
        path: String,
        /// The OS error's kind.
        kind: std::io::ErrorKind,
        /// The OS error's words.
        message: String,
    },
    /// An unknown built-in model or bad model parameter.
    #[error("{}", one_line(&.0.to_string()))]
    UnknownModel(Box<ModelSpecError>),
    /// A friction setting that names none of [`crate::Friction`]'s.
    #[error("unknown friction '{}' (known: none, viscous, full)", one_line(echo(name).as_ref()))]
    UnknownFriction {
        /// The name given.
        name: String,
    },
    /// A result that is not finite although the inputs were: the inputs are too large for
    /// double precision (an overflow), which a result never hides as inf or NaN where this is
    /// returned.
    #[error("{quantity} is not finite: the inputs are too large for double precision")]
    Overflow {
        /// The quantity (`M`, `C`, `g`, `tau`, `qdd`, ...).
        quantity: &'static str,
    },
    /// A simulation could not start, diverged, or could not proceed.
    #[error("{}", one_line(&.0.to_string()))]
    Simulation(Box<SimulationError>),
    /// A closed form could not be derived or read ([`crate::symbolic`]).
    #[error("{}", one_line(&.0.to_string()))]
    Symbolic(Box<SymbolicError>),
    /// A payload could not be attached or estimated.
    #[error("{}", one_line(&.0.to_string()))]
    Payload(Box<PayloadError>),
}

impl From<PayloadError> for Error {
    fn from(e: PayloadError) -> Self {
        Error::Payload(Box::new(e))
    }
}

impl From<SymbolicError> for Error {
    fn from(e: SymbolicError) -> Self {
        Error::Symbolic(Box::new(e))
    }
}

impl From<ModelError> for Error {
    fn from(e: ModelError) -> Self {
        Error::Model(Box::new(e))
    }
}

impl From<ModelSpecError> for Error {
    fn from(e: ModelSpecError) -> Self {
        Error::UnknownModel(Box::new(e))
    }
}

impl From<SimulationError> for Error {
    fn from(e: SimulationError) -> Self {
        Error::Simulation(Box::new(e))
    }
}

impl Error {
    /// An [`Error::Parse`] of `file` at `line`.
    pub(crate) fn parse(file: &str, line: Option<usize>, cause: impl Into<ParseCause>) -> Self {
        Error::Parse { file: file.into(), line, cause: Box::new(cause.into()) }
    }

    /// An [`Error::Io`] for `path`.
    pub(crate) fn io(path: &str, e: &std::io::Error) -> Self {
        Error::Io { path: path.into(), kind: e.kind(), message: e.to_string() }
    }
}

/// Checks a result: [`Error::Overflow`] naming `quantity` when an entry is infinite or NaN.
///
/// Branch-free over the entries (an exponent test per entry, or-ed together), so that it costs
/// a few nanoseconds on a result still in cache.
///
/// ```
/// use armdyn::error::{check_finite, Error};
/// assert!(check_finite("tau", &[1.0, -2.0]).is_ok());
/// let e = check_finite("tau", &[1.0, f64::INFINITY]).unwrap_err();
/// assert_eq!(e, Error::Overflow { quantity: "tau" });
/// assert_eq!(e.to_string(), "tau is not finite: the inputs are too large for double precision");
/// ```
#[inline]
pub fn check_finite(quantity: &'static str, values: &[f64]) -> Result<()> {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let bad = values.iter().fold(0u8, |bad, x| bad | u8::from(x.to_bits() & EXPONENT == EXPONENT));
    if bad == 0 {
        Ok(())
    } else {
        Err(Error::Overflow { quantity })
    }
}

/// `Result` with the crate's [`Error`](enum@Error).
pub type Result<T, E = Error> = std::result::Result<T, E>;
