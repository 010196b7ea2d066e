//! Shared test helpers: a seeded RNG, random models, tolerances.
#![allow(dead_code)]

/// A small deterministic RNG (SplitMix64) so tests need no external crates.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.next_f64().max(1e-300);
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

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
