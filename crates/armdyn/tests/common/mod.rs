//! Shared test helpers: a seeded RNG, random models, tolerances.
#![allow(dead_code)]

/// The library's seeded RNG (SplitMix64), shared by the tests.
#[allow(unused_imports)]
pub use armdyn::random::SplitMix64 as Rng;

/// Tolerances, in one place. Relative to `1 + max |entry|` of the compared quantities.
pub mod tol {
    /// Two exact formulas for the same quantity (round-off only).
    pub const ALGEBRAIC: f64 = 1e-11;
    /// Results of a linear solve (conditioning of M enters).
    pub const SOLVE: f64 = 1e-9;
    /// Central differences with h = 1e-5: truncation O(h²) ≈ 1e-10 times third derivatives,
    /// round-off ≈ 1e-16 / h ≈ 1e-11.
    pub const FINITE_DIFFERENCE: f64 = 1e-7;
    /// Textbook closed forms (the two-link arm), absolute, as the textbook states them.
    pub const CLOSED_FORM: f64 = 1e-12;
    /// Two independent routes to one quantity (recursive vs Euler–Lagrange), relative.
    pub const TWO_ROUTES: f64 = 1e-10;
    /// Pinocchio reference data (`shared/peer/reference`), relative; the JSON holds 17 digits,
    /// Pinocchio's own consistency checks reach 1e-14 and |q̈| reaches 1e5 on the small robots.
    pub const PEER: f64 = 1e-9;
    /// Agreement with Pinocchio's reference data (`shared/peer/reference`): absolute for
    /// entries with |x| ≤ 1, relative for larger ones, as the issue and the data's README ask.
    pub const REFERENCE: f64 = 1e-9;
    /// Two descriptions of the same arm (DH table vs URDF, native file vs built-in): the
    /// models differ only in how their frames were composed, so round-off only.
    pub const SAME_ARM: f64 = 1e-10;
}
