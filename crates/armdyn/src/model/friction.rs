//! Joint friction: which terms an algorithm adds ([`Friction`]) and the friction law of one
//! joint, viscous `b q̇` plus Coulomb `τ_c⁺` / `−τ_c⁻` by the sign of q̇ (Corke's `Tc = [Tc⁺,
//! Tc⁻]`). A model concept: the algorithms, the Euler–Lagrange route, the closed forms, the
//! simulator and the identification all read it from here.

use super::{Joint, Model};
use crate::error::Error;
use crate::scalar::Real;

/// Which friction terms an algorithm adds to the rigid-body dynamics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Friction {
    /// Rigid-body dynamics only (Pinocchio's `rnea`/`aba`).
    None,
    /// Viscous friction `B q̇` only.
    Viscous,
    /// Viscous and Coulomb friction `B q̇ + τ_c sign(q̇)` (the default).
    #[default]
    Full,
}

/// The friction coefficients of an arm in arrays, `b`, `τ_c⁺` and `τ_c⁻` per joint, for callers
/// that evaluate the friction torque of [`crate::friction_torque`] again and again inside their own
/// loop over the joints (the simulator's right-hand side): no joint records to read, no
/// branches. Bit for bit [`Friction::torque`] joint by joint (tested).
#[derive(Clone, Debug)]
pub(crate) struct FrictionCoefficients {
    damping: Vec<f64>,
    positive: Vec<f64>,
    negative: Vec<f64>,
}

impl FrictionCoefficients {
    pub(crate) fn new(model: &Model) -> Self {
        let of = |f: fn(&Joint) -> f64| {
            model.dof_joint.iter().map(|&j| f(&model.joints()[j])).collect::<Vec<f64>>()
        };
        Self {
            damping: of(|j| j.damping),
            positive: of(|j| j.friction),
            negative: of(|j| -j.friction_negative),
        }
    }

    /// The coefficient arrays `(b, τ_c⁺, −τ_c⁻)`, one entry per degree of freedom.
    pub(crate) fn arrays(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.damping, &self.positive, &self.negative)
    }
}

/// Viscous and Coulomb friction at velocity `v` from a joint's coefficients `b`, `τ_c⁺` and
/// `−τ_c⁻`: `b v + (τ_c⁺ if v > 0, −τ_c⁻ if v < 0, else 0)`, [`Friction::Full`]'s law of
/// [`Friction::torque`] bit for bit, the Coulomb term by two selects (no branches).
#[inline(always)]
pub(crate) fn full_friction(b: f64, positive: f64, negative: f64, v: f64) -> f64 {
    let coulomb = if v < 0.0 { negative } else { 0.0 };
    let coulomb = if v > 0.0 { positive } else { coulomb };
    b * v + coulomb
}

impl Friction {
    /// The friction torque of one joint at velocity `qd`: `0`, `b q̇`, or `b q̇ + τ_c(q̇)` with
    /// the direction-dependent Coulomb term of [`crate::friction_torque`] (`τ_c⁺`, `−τ_c⁻` or 0).
    ///
    /// Generic over the number type: the Coulomb term's direction is read from `qd`'s value
    /// (lane by lane, [`Real::select_by_sign`]), and its derivative with respect to q̇ is zero
    /// (away from q̇ = 0, where it is undefined).
    #[inline]
    pub fn torque<S: Real>(self, joint: &Joint, qd: S) -> S {
        match self {
            Friction::None => S::zero(),
            Friction::Viscous => S::from_f64(joint.damping) * qd,
            Friction::Full => {
                let coulomb = qd.select_by_sign(
                    S::from_f64(joint.friction),
                    S::from_f64(-joint.friction_negative),
                    S::zero(),
                );
                S::from_f64(joint.damping) * qd + coulomb
            }
        }
    }
}

impl Friction {
    /// Every setting, in the order of the docs: `none`, `viscous`, `full`.
    pub const ALL: [Friction; 3] = [Friction::None, Friction::Viscous, Friction::Full];

    /// Returns the setting's name on the command line, in Python and in reports: `none`,
    /// `viscous`, `full`.
    pub fn name(self) -> &'static str {
        match self {
            Friction::None => "none",
            Friction::Viscous => "viscous",
            Friction::Full => "full",
        }
    }
}

impl std::fmt::Display for Friction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Parses a setting's [`Friction::name`].
///
/// ```
/// use armdyn::Friction;
/// assert_eq!("viscous".parse::<Friction>().unwrap(), Friction::Viscous);
/// let e = "coulomb".parse::<Friction>().unwrap_err();
/// assert_eq!(e.to_string(), "unknown friction 'coulomb' (known: none, viscous, full)");
/// ```
impl std::str::FromStr for Friction {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Friction::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| Error::UnknownFriction { name: s.into() })
    }
}
