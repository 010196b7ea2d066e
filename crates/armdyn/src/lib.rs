//! # armdyn: rigid-body dynamics of robot arms
//!
//! armdyn computes every term of the equation of motion of a fixed-base robot arm (a kinematic
//! tree) with n joints,
//!
//! ```text
//! τ = M(q) q̈ + C(q, q̇) q̇ + B q̇ + τ_c sign(q̇) + g(q)
//! ```
//!
//! by the fast recursive algorithms ([`rnea`], [`crba`], [`coriolis`], [`aba`], [`gravity`],
//! [`bias`]) and by the textbook Euler–Lagrange route ([`lagrange`]), checked against each other
//! and against Pinocchio.
//!
//! | symbol | meaning | function | stored in |
//! |---|---|---|---|
//! | q, q̇, q̈ | joint positions (rad, m), velocities, accelerations | — | arguments `q`, `qd`, `qdd` |
//! | τ | joint torques (N·m, N) | [`rnea`], [`inverse_dynamics`] | `data.tau` |
//! | M(q) | mass matrix, symmetric positive definite | [`crba`] | `data.mass_matrix` |
//! | C(q, q̇) | Coriolis matrix (Christoffel symbols of M) | [`coriolis`] | `data.coriolis` |
//! | g(q) | gravity torque ∂P/∂q | [`gravity`] | `data.gravity_torque` |
//! | C q̇ + g | bias / nonlinear effects | [`bias`] | `data.bias` |
//! | B q̇ + τ_c sign(q̇) | friction | [`friction_torque`] | `data.friction_torque` |
//! | q̈ = M⁻¹(τ − …) | forward dynamics | [`aba`], [`forward_dynamics`], [`forward_dynamics_cholesky`] | `data.qdd` |
//! | q̈ and τ, each given for some joints | hybrid dynamics | [`hybrid_dynamics`], [`hybrid_dynamics_with_forces`] | `data.qdd`, `data.tau` |
//! | T, P | kinetic, potential energy | [`kinetic_energy`], [`potential_energy`] | returned |
//! | c, A_g, h_g = A_g q̇ | centre of mass, centroidal momentum matrix and momentum | [`center_of_mass`], [`centroidal_map`], [`centroidal_momentum`] | returned, [`Centroidal`] |
//! | ∂τ/∂q, ∂τ/∂q̇ | derivatives of inverse dynamics | [`rnea_derivatives`], [`rnea_derivatives_with_forces`] | [`Derivatives`]: `dtau_dq`, `dtau_dqd` |
//! | ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹ | derivatives of forward dynamics | [`aba_derivatives`], [`aba_derivatives_with_forces`] | [`Derivatives`]: `dqdd_dq`, `dqdd_dqd`, `minv` |
//! | ∂g/∂q, ∂(C q̇)/∂x | derivatives of g and of C q̇ | [`gravity_derivatives`], [`coriolis_derivatives`] | [`Derivatives`]: `dg_dq`, `dtau_dq`, `dtau_dqd` |
//! | v, a, ẍ = J q̈ + J̇ q̇ of a frame | twist, spatial and classical acceleration | [`frame_velocity`], [`frame_acceleration`], [`frame_classical_acceleration`], [`frame_bias_acceleration`] | returned |
//! | J, J̇, ∂J/∂q | a frame's Jacobian, its time derivative, the kinematic Hessian | [`frame_jacobian_time_variation`], [`kinematic_hessian`] | [`FrameJacobians`], [`KinematicHessian`] |
//! | Λ⁻¹, Λ, μ, p, J̄, N | operational-space dynamics of a frame | [`osim_inertia_inverse`], [`osim_inertia`], [`operational_space`] | [`OperationalSpace`] |
//!
//! Simulation in time (Euler, semi-implicit Euler, RK4, Dormand–Prince; torques and controllers;
//! joint limits; divergence guard) lives in [`simulate`]; the state-space matrices A, B of
//! ẋ = f(x, τ) and of one integrator step in [`linearize`].
//!
//! ## Conventions
//!
//! - **Model and Data.** A [`Model`] is constant and `Send + Sync`; a [`Data`] is its workspace.
//!   `Data::new` is the only allocation: every algorithm writes into `Data` and returns a borrow of
//!   its result. Every public algorithm checks its inputs once at entry (length nv, finite
//!   entries) and returns [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming the argument.
//! - **Joint order.** Depth-first from the root link, children in document order, so every
//!   parent comes before its children (`parent[i] < i`). On serial chains: base to tip.
//!   Continuous joints have one angle (not Pinocchio's (cos, sin) pair).
//! - **Frames.** Each joint frame is its child link's frame (URDF). World = the root link's frame.
//!   Poses are `a_M_b` with `p_a = R p_b + t`.
//! - **6-vectors** are ordered angular first: motions `[ω; v]`, forces `[n; f]` (Featherstone),
//!   also in Jacobians. Pinocchio orders linear first; convert when comparing.
//! - **Units.** SI: m, kg, s, rad, N, N·m.
//! - **Gravity.** A world-frame vector, default `(0, 0, −9.81)` m/s² (Pinocchio, MuJoCo, Drake).
//!   The potential energy is `P = −Σ m_i gᵀ c_i` with the world origin as zero.
//! - **Friction.** Viscous `b_i q̇_i` and Coulomb `τ_c,i sign(q̇_i)` with `sign(0) = 0`; chosen per
//!   call by [`Friction`]. Armature (reflected rotor inertia `G² J_m`) is part of M's diagonal.
//!
//! ```
//! use armdyn::{aba, builtin, rnea, Data, Friction};
//! let model = builtin::planar2(&Default::default()).unwrap();
//! let mut data = Data::new(&model);
//! let (q, qd, qdd) = ([0.3, -0.2], [0.5, 1.0], [0.1, 0.2]);
//! let tau = rnea(&model, &mut data, &q, &qd, &qdd, Friction::None).unwrap().clone();
//! let back = aba(&model, &mut data, &q, &qd, tau.as_slice(), Friction::None).unwrap();
//! assert!((back[0] - 0.1).abs() < 1e-12 && (back[1] - 0.2).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

pub mod algorithms;
pub mod batch;
pub mod builtin;
pub mod data;
pub mod error;
pub mod identify;
mod joint;
pub mod lagrange;
pub mod linearize;
pub mod loaders;
pub mod model;
mod rng;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
/// The testing aids' former name.
#[cfg(feature = "testing")]
#[deprecated(since = "0.2.0", note = "renamed `armdyn::testing` (feature `testing`)")]
pub mod random {
    pub use crate::testing::*;
}
pub mod scalar;
pub mod simulate;
pub mod spatial;
pub mod spec;
pub mod symbolic;

pub use algorithms::aba::{aba, aba_with_forces, hybrid_dynamics, hybrid_dynamics_with_forces};
pub use algorithms::all_terms::all_terms;
pub use algorithms::centroidal::{centroidal_map, centroidal_momentum, Centroidal};
pub use algorithms::coriolis::coriolis;
pub use algorithms::crba::crba;
pub use algorithms::derivatives::aba::{aba_derivatives, aba_derivatives_with_forces};
pub use algorithms::derivatives::gravity::gravity_derivatives;
pub use algorithms::derivatives::rnea::{
    coriolis_derivatives, rnea_derivatives, rnea_derivatives_with_forces,
};
pub use algorithms::derivatives::{Derivatives, ForwardDynamicsDerivatives, InverseDynamicsDerivatives};
pub use algorithms::energy::{kinetic_energy, mechanical_energy};
pub use algorithms::frame_motion::{
    frame_acceleration, frame_bias_acceleration, frame_classical_acceleration, frame_jacobian_time_variation,
    frame_velocity, FrameJacobians, TaskFrame,
};
pub use algorithms::gravity::{gravity, potential_energy};
pub use algorithms::hessian::{kinematic_hessian, KinematicHessian};
pub use algorithms::kinematics::{
    body_com_jacobian, center_of_mass, forward_kinematics, frame_jacobian, frame_placement, joint_jacobian,
    joint_placement, placement_by_name, ReferenceFrame,
};
pub use algorithms::osim::{operational_space, osim_inertia, osim_inertia_inverse, OperationalSpace, Task};
pub use algorithms::rnea::{bias, friction_torque, rnea, rnea_with_forces};
pub use data::Data;
pub use error::{AlgorithmError, Error, Result};
pub use model::{Friction, Model, ModelBuilder};
pub use rng::random_configuration;
pub use spec::{load_model, ModelSpec};

#[allow(deprecated)]
pub use algorithms::{aba::forward_dynamics, rnea::inverse_dynamics};

/// The forward dynamics by the Cholesky factorisation of M: [`algorithms::cholesky::forward_dynamics_cholesky`].
///
/// # Errors
/// As that function.
#[deprecated(
    since = "0.2.0",
    note = "use `aba` (or `algorithms::cholesky::forward_dynamics_cholesky`, the route for checking)"
)]
pub fn forward_dynamics_cholesky<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    friction: Friction,
) -> std::result::Result<&'d nalgebra::DVector<f64>, AlgorithmError> {
    algorithms::cholesky::forward_dynamics_cholesky(model, data, q, qd, tau, friction)
}

// The Rust snippets of the README and the user guide, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctests;
#[cfg(doctest)]
#[doc = include_str!("../../../docs/library.md")]
struct LibraryGuideDoctests;
#[cfg(doctest)]
#[doc = include_str!("../../../docs/simulation.md")]
struct SimulationGuideDoctests;
#[cfg(doctest)]
#[doc = include_str!("../../../docs/simd.md")]
struct SimdGuideDoctests;
#[cfg(doctest)]
#[doc = include_str!("../../../docs/derivatives.md")]
struct DerivativesGuideDoctests;
