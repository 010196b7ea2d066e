//! The Unimation Puma 560, as a built-in DH table.

use crate::error::Result;
use crate::loaders::dh::{self, Convention, DhLink, DhTable};
use crate::model::Model;
use crate::spatial::{Mat3, Se3, Vec3};

/// The Unimation Puma 560 (standard DH), with the classic kinematic and dynamic parameters of
/// Corke's Robotics Toolbox `mdl_puma560` ("params of 8/95").
///
/// Sources: kinematics and link inertias from B. Armstrong, O. Khatib and J. Burdick, "The
/// explicit dynamic model and inertial parameters of the PUMA 560 arm", IEEE ICRA 1986,
/// pp. 510–518, converted to standard DH; motor inertias, gear ratios and friction from
/// P. Corke and B. Armstrong-Hélouvry, "A search for consensus among model parameters reported
/// for the PUMA 560 robot", IEEE ICRA 1994, pp. 1608–1613; joint limits from Wang & Chen,
/// IEEE Trans. RA 7(4), 1991. As in the toolbox, m₁ = 0 (it does not enter the dynamics: link 1
/// only turns about the fixed axis z₀, through its centre of mass) and its I_yy = 0.35 kg·m²
/// acts about that axis. That pair is no rigid body (armdyn rejects a zero mass with an inertia),
/// so, as [`dh::build`] does for any massless first link, the 0.35 kg·m² is added to joint 1's
/// armature, which is exact for every dynamic quantity; the model carries a warning saying so.
/// Link 3's tensor violates the triangle inequality (see the [`dh`] module docs): kept, with a warning.
///
/// ```text
///  j   a (m)    α (rad)   d (m)     m (kg)  r (m)                      G         J_m (kg·m²)
///  1   0        π/2       0         0       (0, 0, 0)                  −62.6111  200e−6
///  2   0.4318   0         0         17.4    (−0.3638, 0.006, 0.2275)   107.815   200e−6
///  3   0.0203   −π/2      0.15005   4.8     (−0.0203, −0.0141, 0.070)  −53.7063  200e−6
///  4   0        π/2       0.4318    0.82    (0, 0.019, 0)              76.0364   33e−6
///  5   0        −π/2      0         0.34    (0, 0, 0)                  71.923    33e−6
///  6   0        0         0         0.09    (0, 0, 0.032)              76.686    33e−6
/// ```
/// Armature G² J_m, viscous friction G² B and the direction-dependent Coulomb friction |G| Tc⁺
/// (q̇ > 0) and |G| Tc⁻ (q̇ < 0) on the joint side, as the toolbox's `Link.friction`. Gravity
/// (0, 0, −9.81).
///
/// # Errors
/// None in practice (the parameters are valid); the `Result` is that of [`dh::build`].
///
/// ```
/// let puma = armdyn::builtin::puma560().unwrap();
/// assert_eq!(puma.nv(), 6);
/// assert!((puma.joints()[1].armature - 107.815f64.powi(2) * 200e-6).abs() < 1e-12);
/// ```
pub fn puma560() -> Result<Model> {
    dh::build(&puma560_table())
}

/// [`puma560`] with a root joint between the world and its base.
pub(crate) fn puma560_with_root(root: crate::model::JointKind) -> Result<Model> {
    dh::build_with_root(&puma560_table(), root)
}

/// The DH table of [`puma560`].
pub fn puma560_table() -> DhTable {
    use std::f64::consts::FRAC_PI_2 as HALF_PI;
    let deg = std::f64::consts::PI / 180.0;
    // (a, α, d, m, r, [Ixx, Iyy, Izz], Jm, G, B, [Tc+, Tc−], qlim in degrees)
    #[allow(clippy::type_complexity)]
    let rows: [(f64, f64, f64, f64, [f64; 3], [f64; 3], f64, f64, f64, [f64; 2], [f64; 2]); 6] = [
        (
            0.0,
            HALF_PI,
            0.0,
            0.0,
            [0.0, 0.0, 0.0],
            [0.0, 0.35, 0.0],
            200e-6,
            -62.6111,
            1.48e-3,
            [0.395, -0.435],
            [-160.0, 160.0],
        ),
        (
            0.4318,
            0.0,
            0.0,
            17.4,
            [-0.3638, 0.006, 0.2275],
            [0.13, 0.524, 0.539],
            200e-6,
            107.815,
            0.817e-3,
            [0.126, -0.071],
            [-45.0, 225.0],
        ),
        (
            0.0203,
            -HALF_PI,
            0.15005,
            4.8,
            [-0.0203, -0.0141, 0.070],
            [0.066, 0.086, 0.0125],
            200e-6,
            -53.7063,
            1.38e-3,
            [0.132, -0.105],
            [-225.0, 45.0],
        ),
        (
            0.0,
            HALF_PI,
            0.4318,
            0.82,
            [0.0, 0.019, 0.0],
            [1.8e-3, 1.3e-3, 1.8e-3],
            33e-6,
            76.0364,
            71.2e-6,
            [11.2e-3, -16.9e-3],
            [-110.0, 170.0],
        ),
        (
            0.0,
            -HALF_PI,
            0.0,
            0.34,
            [0.0, 0.0, 0.0],
            [0.3e-3, 0.4e-3, 0.3e-3],
            33e-6,
            71.923,
            82.6e-6,
            [9.26e-3, -14.5e-3],
            [-100.0, 100.0],
        ),
        (
            0.0,
            0.0,
            0.0,
            0.09,
            [0.0, 0.0, 0.032],
            [0.15e-3, 0.15e-3, 0.04e-3],
            33e-6,
            76.686,
            36.7e-6,
            [3.96e-3, -10.5e-3],
            [-266.0, 266.0],
        ),
    ];
    let links = rows
        .iter()
        .enumerate()
        .map(|(k, &(a, alpha, d, mass, r, i, jm, gear, b, tc, qlim))| DhLink {
            mass,
            com: Vec3::from(r),
            inertia: Mat3::from_diagonal(&Vec3::from(i)),
            jm,
            gear,
            b,
            tc,
            qlim: Some([qlim[0] * deg, qlim[1] * deg]),
            ..DhLink::revolute(&format!("joint{}", k + 1), a, alpha, d)
        })
        .collect();
    DhTable {
        name: "puma560".into(),
        convention: Convention::Standard,
        links,
        base: Se3::identity(),
        tool: Se3::identity(),
        gravity: Vec3::new(0.0, 0.0, -crate::model::STANDARD_GRAVITY),
    }
}
