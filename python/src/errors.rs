//! armdyn's errors as Python exceptions: the library's message, the class chosen by what failed.
//!
//! | library error | Python |
//! |---|---|
//! | `Io` of a path that does not exist | `FileNotFoundError` (errno 2, `filename` set) |
//! | any other error of `armdyn.load` (`Parse`, `Model`, `Io`, `UnknownModel`) | `armdyn.ModelError` (a `ValueError`; `file`, `line` set for `Parse`) |
//! | `Dimension`, `NonFinite`, `SingularMassMatrix`, `UnknownFrame`, `Simulation`, ... | `ValueError` |
//! | a simulation that fails while running (divergence, singular M) | `armdyn.SimulationError` (a `ValueError`; `trajectory` holds the samples before it) |

use armdyn::Error;
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    armdyn,
    ModelError,
    PyValueError,
    "A model spec that names no valid model: an unreadable or invalid URDF/TOML file (the message \
     names file, line and culprit; attributes `file` and `line`, `None` where unknown), or an \
     unknown built-in name or parameter."
);

pyo3::create_exception!(
    armdyn,
    SimulationError,
    PyValueError,
    "A simulation that stopped while running: divergence (non-finite or unbounded state) or a \
     singular mass matrix. The message names the step, the time and the joint; the attribute \
     `trajectory` holds the samples computed before the failure."
);

/// `FileNotFoundError` for an `Io` error whose path does not exist, else `None`.
fn missing_file(e: &Error) -> Option<PyErr> {
    match e {
        Error::Io { path, .. } if !std::path::Path::new(path).exists() => {
            Some(PyFileNotFoundError::new_err((2, "No such file or directory", path.clone())))
        }
        _ => None,
    }
}

/// The exception of a failed `armdyn.load(spec)`.
pub fn load_error(py: Python<'_>, e: Error) -> PyErr {
    if let Some(err) = missing_file(&e) {
        return err;
    }
    let err = ModelError::new_err(e.to_string());
    let (file, line) = match &e {
        Error::Parse { file, line, .. } => (Some(file.clone()), *line),
        Error::Io { path, .. } => (Some(path.clone()), None),
        _ => (None, None),
    };
    let value = err.value(py);
    // Setting an attribute on a fresh exception instance cannot fail.
    let _ = value.setattr("file", file);
    let _ = value.setattr("line", line);
    err
}

/// The exception of a failed call: `FileNotFoundError` for a missing input file, else
/// `ValueError` with the library's message.
pub fn value_error(e: Error) -> PyErr {
    missing_file(&e).unwrap_or_else(|| PyValueError::new_err(e.to_string()))
}

/// The exception of state `k` of a batch: `ValueError("state k of the batch: <message>")`.
pub fn batch_error(k: usize, e: Error) -> PyErr {
    PyValueError::new_err(format!("state {k} of the batch: {e}"))
}

/// A `ValueError` with this message.
pub fn invalid(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}
