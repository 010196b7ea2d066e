//! The crate's error type: every failure names its culprit (argument, joint, link, line).

use thiserror::Error;

/// Errors from model building, loading and the algorithms.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// An input vector has the wrong length.
    #[error("{arg} has length {got}, but the model has nv = {expected}")]
    Dimension {
        /// The argument's name (`q`, `qd`, `qdd`, `tau`, ...).
        arg: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An input entry is NaN or infinite.
    #[error("{arg}[{index}] is {value} (joint '{joint}'): inputs must be finite")]
    NonFinite {
        /// The argument's name.
        arg: &'static str,
        /// The entry's index.
        index: usize,
        /// The joint it belongs to.
        joint: String,
        /// The offending value.
        value: f64,
    },
    /// Forward dynamics met a singular or non-positive-definite mass matrix.
    #[error(
        "the mass matrix is singular at joint '{joint}' (pivot {pivot:e}): the bodies it moves \
         have no mass or inertia along its axis, so forward dynamics is undefined"
    )]
    SingularMassMatrix {
        /// The joint whose pivot vanished.
        joint: String,
        /// The pivot value.
        pivot: f64,
    },
    /// The robot description is invalid (structure, inertia, axis, ...).
    #[error("invalid model: {0}")]
    Model(String),
    /// A model file could not be parsed.
    #[error("{file}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// The file (or source) name.
        file: String,
        /// The 1-based line number, where known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read.
    #[error("cannot read '{path}': {message}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        message: String,
    },
    /// An unknown built-in model or bad model parameter.
    #[error("{0}")]
    UnknownModel(String),
    /// A named frame or joint does not exist.
    #[error("no frame or joint named '{0}' in the model")]
    UnknownFrame(String),
    /// A simulation diverged or could not proceed.
    #[error("{0}")]
    Simulation(String),
}

/// `Result` with the crate's [`Error`](enum@Error).
pub type Result<T, E = Error> = std::result::Result<T, E>;
