//! Errors of the symbolic engine ([`crate::symbolic`]).

use thiserror::Error;

use super::one_line;

/// Why a closed form could not be derived, printed or read.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SymbolicError {
    /// The expansion would exceed the engine's size limit.
    #[error(
        "the closed form is too large: {quantity} would hold {terms} terms (limit {limit}); \
         the expanded equations of motion grow exponentially with the number of joints, so \
         use the recursive algorithms (eval) or fewer joints"
    )]
    TooManyTerms {
        /// What was being formed ("a product", "a sum", ...).
        quantity: &'static str,
        /// The number of terms (or term products) it would hold.
        terms: usize,
        /// The limit.
        limit: usize,
    },
    /// The derivation would take longer than the engine allows.
    #[error(
        "the closed form is too costly to derive: it would take more than {limit} units of work \
         or {seconds} s; \
         the expanded equations of motion grow exponentially with the number of joints (and \
         faster for axes that are not along x, y or z), so use the recursive algorithms (eval) \
         or fewer joints"
    )]
    TooMuchWork {
        /// The work limit (term operations times monomial length).
        limit: u64,
        /// The time limit in seconds.
        seconds: u64,
    },
    /// An expression could not be read.
    #[error("cannot read the expression at character {position}: {problem} (in '{}')", one_line(text))]
    Parse {
        /// 0-based character position.
        position: usize,
        /// What is wrong there.
        problem: &'static str,
        /// The expression (cut to 60 characters).
        text: String,
    },
    /// An expression names a variable or parameter the model does not have.
    #[error(
        "unknown name '{}' in an expression (expected q1.., qd1.., qdd1.. or a parameter)",
        one_line(name)
    )]
    UnknownName {
        /// The name.
        name: String,
        /// 0-based character position.
        position: usize,
    },
}
