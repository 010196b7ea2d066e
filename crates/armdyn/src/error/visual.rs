//! Why a link's visual shape cannot be drawn: [`VisualProblem`], carried by
//! [`ModelError::Visual`](super::ModelError::Visual).

use thiserror::Error;

/// What is wrong with a visual shape.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum VisualProblem {
    /// A length that is negative, zero where it must not be, or not finite.
    #[error("{what} {value} must be finite and {}", if *zero_allowed { "≥ 0" } else { "> 0" })]
    Length {
        /// Which length.
        what: &'static str,
        /// The value given (m).
        value: f64,
        /// Whether 0 is allowed.
        zero_allowed: bool,
    },
    /// A length or coordinate past the bound.
    #[error("{what} {value:e} exceeds the limit {limit:e} m")]
    TooLarge {
        /// Which length.
        what: &'static str,
        /// The value given (m).
        value: f64,
        /// The bound (m).
        limit: f64,
    },
    /// A shape on a link the description does not have.
    #[error("no such link")]
    UnknownLink,
    /// An origin with a NaN or infinite entry.
    #[error("origin is not finite")]
    OriginNotFinite,
    /// A mesh without a file name.
    #[error("no file name")]
    NoFilename,
    /// A mesh scale that is zero, not finite or past the bound.
    #[error("scale {value} must be finite and non-zero")]
    Scale {
        /// The component given.
        value: f64,
    },
    /// A colour component outside [0, 1].
    #[error("colour component {value} must be in [0, 1]")]
    Color {
        /// The component given.
        value: f64,
    },
}
