//! What both TOML formats (the native model file and the DH table) share: deserialising with
//! errors at a line, and the value types they have in common (an origin, an inertia tensor,
//! Coulomb friction).

use std::ops::Range;

use serde::Deserialize;

use crate::error::{Error, Format, ParseCause, Result};
use crate::spatial::{Mat3, Se3, Vec3};

/// Deserialises TOML, turning its errors into [`Error::Parse`] with a line.
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    toml::from_str(text).map_err(|e: toml::de::Error| {
        // toml's messages may span lines ("invalid table header\nexpected ..."): one line.
        let detail =
            e.message().lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ");
        Error::parse(
            source,
            e.span().map(|s| line_of(text, s)),
            ParseCause::Syntax { format: Format::Toml, detail },
        )
    })
}

/// The 1-based line at which `span` starts (one scan: for a single error; per element, use a
/// [`LineIndex`](super::text::LineIndex)).
pub(crate) fn line_of(text: &str, span: Range<usize>) -> usize {
    let end = span.start.min(text.len());
    text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
}

/// Coulomb friction in a TOML file: one number `t` (symmetric, the pair `[t, −t]`) or the pair
/// `[τ_c⁺, τ_c⁻]` of torques while q̇ > 0 and while q̇ < 0 (Corke's `Tc`).
#[derive(Deserialize, Clone, Copy, Debug)]
#[serde(untagged)]
pub(crate) enum Coulomb {
    Symmetric(f64),
    Pair([f64; 2]),
}

impl Default for Coulomb {
    fn default() -> Self {
        Coulomb::Symmetric(0.0)
    }
}

impl Coulomb {
    /// `[τ_c⁺, τ_c⁻]`, the torque while q̇ > 0 and while q̇ < 0.
    pub(crate) fn pair(self) -> [f64; 2] {
        match self {
            Coulomb::Symmetric(t) => [t, -t],
            Coulomb::Pair(p) => p,
        }
    }
}

/// A pose `{ xyz = [..], rpy = [..] }` (URDF's `<origin>`), both default zero.
#[derive(Deserialize, Clone, Copy, Default, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct Origin {
    #[serde(default)]
    pub xyz: [f64; 3],
    #[serde(default)]
    pub rpy: [f64; 3],
}

impl Origin {
    pub fn se3(&self) -> Se3 {
        Se3::from_xyz_rpy(self.xyz, self.rpy)
    }
}

/// An inertia tensor: diagonal, Corke's 6-vector `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]`, a full 3×3
/// matrix or a table of the six URDF entries.
#[derive(Deserialize, Clone, Debug)]
#[serde(untagged)]
pub(crate) enum InertiaEntry {
    Diagonal([f64; 3]),
    Corke([f64; 6]),
    Full([[f64; 3]; 3]),
    Table {
        #[serde(default)]
        ixx: f64,
        #[serde(default)]
        ixy: f64,
        #[serde(default)]
        ixz: f64,
        #[serde(default)]
        iyy: f64,
        #[serde(default)]
        iyz: f64,
        #[serde(default)]
        izz: f64,
    },
}

impl InertiaEntry {
    pub fn matrix(&self) -> Mat3 {
        match *self {
            InertiaEntry::Diagonal([xx, yy, zz]) => Mat3::from_diagonal(&Vec3::new(xx, yy, zz)),
            InertiaEntry::Corke([xx, yy, zz, xy, yz, xz]) => Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
            InertiaEntry::Full(m) => Mat3::from_fn(|r, c| m[r][c]),
            InertiaEntry::Table { ixx, ixy, ixz, iyy, iyz, izz } => {
                Mat3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
            }
        }
    }
}
