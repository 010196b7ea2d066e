//! The sign of the Coulomb friction term, written out in the tests (shared with the CLI's tests
//! through `#[path]`).
#![allow(dead_code)]

/// sign(x), 0 at 0.
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}
