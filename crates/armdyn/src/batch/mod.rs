//! Batch evaluation: many states in, results out in the same order, on all cores.
//!
//! There is one batch path, the [`kernel`]s: a per-state computation written once over
//! [`Real`](crate::scalar::Real), evaluated L states per SIMD instruction and spread over the
//! rayon pool ([`kernel::par_fill`]) or taken in order ([`kernel::fill`]). The records of
//! [`evaluate`] are built on it: every term of
//!
//! ```text
//! τ = M(q) q̈ + C(q, q̇) q̇ + B q̇ + τ_c sign(q̇) + g(q)
//! ```
//!
//! at each [`State`], from the [`kernel::AllTerms`] kernel (and [`kernel::InverseDynamics`],
//! [`kernel::ForwardDynamics`] where a state has q̈ or τ), with the bits of [`evaluate_state`]
//! state by state.
//!
//! The parallel functions run on the current rayon thread pool: all cores by default. To use K
//! threads, build a pool and call them inside it:
//!
//! ```
//! use armdyn::{batch, builtin, Friction};
//! let model = builtin::planar2(&Default::default()).unwrap();
//! let states: Vec<batch::State> =
//!     (0..100).map(|k| batch::State::at_rest(vec![0.01 * k as f64, 0.3])).collect();
//! let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
//! let results = pool.install(|| batch::evaluate(&model, &states, Friction::Full));
//! assert_eq!(results.len(), 100);
//! let first = results[0].as_ref().unwrap();
//! // g2 = g m2 L2 cos(q1 + q2) with q = (0, 0.3).
//! assert!((first.gravity_torque[1] - 9.81 * 0.3f64.cos()).abs() < 1e-12);
//! ```

pub mod kernel;
mod kernel_impl;
mod pack;
pub mod task_kernel;
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
mod transpose;

use crate::algorithms::aba::aba;
use crate::algorithms::all_terms::all_terms;
use crate::algorithms::rnea::rnea;
use crate::data::{try_clone_square, Data};
use crate::error::{Error, Result};
use crate::model::{Friction, Model};
use kernel::{AllTerms, ForwardDynamics, InverseDynamics, Kernel, Path};
use nalgebra::{DMatrix, DVector};

/// One robot state to evaluate: positions and velocities, and optionally accelerations (for
/// inverse dynamics) and torques (for forward dynamics), in model order: q has length nq (a
/// free-flyer's or spherical joint's quaternion x y z w), the others length nv.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Joint positions q (rad, m; nq entries).
    pub q: Vec<f64>,
    /// Joint velocities q̇ (rad/s, m/s).
    pub qd: Vec<f64>,
    /// Joint accelerations q̈: when given, [`Evaluation::tau`] is computed.
    pub qdd: Option<Vec<f64>>,
    /// Joint torques τ: when given, [`Evaluation::qdd`] is computed.
    pub tau: Option<Vec<f64>>,
}

impl State {
    /// Creates the state at rest at `q` (`q̇ = 0`, as long as q: for a model with nq = nv),
    /// with no q̈ and no τ.
    pub fn at_rest(q: Vec<f64>) -> Self {
        let n = q.len();
        Self { q, qd: vec![0.0; n], qdd: None, tau: None }
    }
}

/// Every term of the equation of motion at one [`State`], as computed by [`evaluate_state`].
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Mass matrix M(q), full and symmetric (nv × nv).
    pub mass_matrix: DMatrix<f64>,
    /// Coriolis matrix C(q, q̇), the Christoffel-consistent one (nv × nv).
    pub coriolis: DMatrix<f64>,
    /// Gravity torque g(q) (nv).
    pub gravity_torque: DVector<f64>,
    /// Bias C(q, q̇) q̇ + g(q) (nv).
    pub bias: DVector<f64>,
    /// Inverse dynamics `M q̈ + C q̇ + g + friction`, when the state has `qdd`.
    pub tau: Option<DVector<f64>>,
    /// Forward dynamics `M⁻¹(τ − C q̇ − g − friction)`, when the state has `tau`.
    pub qdd: Option<DVector<f64>>,
    /// Kinetic energy ½ q̇ᵀ M q̇ (J).
    pub kinetic_energy: f64,
    /// Potential energy `−Σ m_i gᵀ c_i`, world origin as zero (J).
    pub potential_energy: f64,
}

/// Evaluates every term of the equation of motion at one state.
///
/// ```text
/// M, C, g, bias = all_terms(q, q̇)              (one pass: bias = C q̇ + g, and T, P)
/// τ             = M q̈ + C q̇ + g + τ_f(q̇)        if q̈ is given
/// q̈             = M⁻¹ (τ − C q̇ − g − τ_f(q̇))    if τ is given (articulated-body algorithm)
/// ```
/// with `τ_f` the friction terms selected by `friction` (see [`Friction`]). Allocates the
/// returned matrices and vectors; the algorithms themselves write into `data`.
///
/// # Errors
/// A vector of the wrong length or with a non-finite entry ([`crate::AlgorithmError::Dimension`],
/// [`crate::AlgorithmError::NonFinite`], naming the argument and joint), or a singular mass matrix in
/// forward dynamics ([`crate::AlgorithmError::SingularMassMatrix`], naming the joint).
///
/// ```
/// use armdyn::{batch, builtin, Data, Friction};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let mut data = Data::new(&model);
/// let state = batch::State { q: vec![0.0, 0.5], qd: vec![0.0, 0.0], qdd: None, tau: None };
/// let e = batch::evaluate_state(&model, &mut data, &state, Friction::Full).unwrap();
/// // M22 = m2 L2² + I2 = 1
/// assert!((e.mass_matrix[(1, 1)] - 1.0).abs() < 1e-12);
/// assert!(e.tau.is_none() && e.qdd.is_none());
/// ```
pub fn evaluate_state(
    model: &Model,
    data: &mut Data,
    state: &State,
    friction: Friction,
) -> Result<Evaluation> {
    let (q, qd) = (state.q.as_slice(), state.qd.as_slice());
    all_terms(model, data, q, qd)?;
    // the copies of the nv × nv results are reserved first: a size the machine cannot hold is an
    // error, not an abort
    let mass_matrix = try_clone_square(&data.mass_matrix, "a copy of the mass matrix")?;
    let coriolis = try_clone_square(&data.coriolis, "a copy of the Coriolis matrix")?;
    let (gravity_torque, bias) = (data.gravity_torque.clone(), data.bias.clone());
    let (kinetic_energy, potential_energy) = (data.kinetic_energy, data.potential_energy);
    let tau = match &state.qdd {
        Some(qdd) => Some(rnea(model, data, q, qd, qdd, friction)?.clone()),
        None => None,
    };
    let qdd = match &state.tau {
        Some(tau) => Some(aba(model, data, q, qd, tau, friction)?.clone()),
        None => None,
    };
    Ok(Evaluation { mass_matrix, coriolis, gravity_torque, bias, tau, qdd, kinetic_energy, potential_energy })
}

/// Evaluates every term at one state by the Euler–Lagrange route ([`crate::lagrange`]):
/// M from the link Jacobians, C from the Christoffel symbols of M, g = ∂P/∂q by dual numbers,
/// `τ = M q̈ + C q̇ + g + τ_f`, `q̈ = M⁻¹(τ − C q̇ − g − τ_f)` by a Cholesky solve.
///
/// The same output as [`evaluate_state`], from an independent implementation; O(n⁴), for
/// checking, not speed. Allocates (no workspace: the route allocates its own).
///
/// # Errors
/// As [`evaluate_state`].
pub fn evaluate_state_lagrange(model: &Model, state: &State, friction: Friction) -> Result<Evaluation> {
    use crate::lagrange;
    let (q, qd) = (state.q.as_slice(), state.qd.as_slice());
    let mass_matrix = lagrange::mass_matrix(model, q)?;
    let coriolis = lagrange::coriolis(model, q, qd)?;
    let gravity_torque = lagrange::gravity(model, q)?;
    let bias = &coriolis * DVector::from_column_slice(qd) + &gravity_torque;
    let tau = match &state.qdd {
        Some(qdd) => Some(lagrange::inverse_dynamics(model, q, qd, qdd, friction)?),
        None => None,
    };
    let qdd = match &state.tau {
        Some(tau) => Some(lagrange::forward_dynamics(model, q, qd, tau, friction)?),
        None => None,
    };
    let kinetic_energy = lagrange::kinetic_energy(model, q, qd)?;
    let potential_energy = lagrange::potential_energy(model, q)?;
    Ok(Evaluation { mass_matrix, coriolis, gravity_torque, bias, tau, qdd, kinetic_energy, potential_energy })
}

impl Evaluation {
    /// The largest absolute difference per quantity between two evaluations of one state
    /// (`M`, `C`, `g`, `bias`, `tau`, `qdd`, `kinetic_energy`, `potential_energy`; `tau` and
    /// `qdd` only when both have them).
    pub fn max_abs_differences(&self, other: &Evaluation) -> Vec<(&'static str, f64)> {
        let d = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        let mut out = vec![
            ("M", d(self.mass_matrix.as_slice(), other.mass_matrix.as_slice())),
            ("C", d(self.coriolis.as_slice(), other.coriolis.as_slice())),
            ("g", d(self.gravity_torque.as_slice(), other.gravity_torque.as_slice())),
            ("bias", d(self.bias.as_slice(), other.bias.as_slice())),
        ];
        if let (Some(a), Some(b)) = (&self.tau, &other.tau) {
            out.push(("tau", d(a.as_slice(), b.as_slice())));
        }
        if let (Some(a), Some(b)) = (&self.qdd, &other.qdd) {
            out.push(("qdd", d(a.as_slice(), b.as_slice())));
        }
        out.push(("kinetic_energy", (self.kinetic_energy - other.kinetic_energy).abs()));
        out.push(("potential_energy", (self.potential_energy - other.potential_energy).abs()));
        out
    }
}

/// Evaluates [`evaluate_state`] on every state in parallel, results in input order.
///
/// Consecutive states of the same shape go through the kernels ([`kernel::AllTerms`], and
/// [`kernel::InverseDynamics`] / [`kernel::ForwardDynamics`] for their q̈ / τ), L states per SIMD
/// instruction; the results are the bits of [`evaluate_state`] either way. Runs on the current
/// rayon pool (all cores unless called inside `ThreadPool::install`). Gives the same bits as
/// [`evaluate_sequential`]. Allocates.
///
/// # Errors
/// Each entry is the result of its own state; one bad state does not affect the others.
pub fn evaluate(model: &Model, states: &[State], friction: Friction) -> Vec<Result<Evaluation>> {
    evaluate_runs(model, states, friction, true)
}

/// Evaluates [`evaluate_state`] on every state on the calling thread, through the kernels as
/// [`evaluate`] does.
///
/// # Errors
/// Each entry is the result of its own state.
pub fn evaluate_sequential(model: &Model, states: &[State], friction: Friction) -> Vec<Result<Evaluation>> {
    evaluate_runs(model, states, friction, false)
}

/// The shape of a state: whether q has length nq and its other vectors length nv, and which of
/// q̈ and τ it has.
fn shape(model: &Model, s: &State) -> Option<(bool, bool)> {
    let fits = |v: &[f64]| v.len() == model.nv();
    let fine = s.q.len() == model.nq()
        && fits(&s.qd)
        && s.qdd.as_deref().is_none_or(fits)
        && s.tau.as_deref().is_none_or(fits);
    fine.then_some((s.qdd.is_some(), s.tau.is_some()))
}

/// [`evaluate`] and [`evaluate_sequential`]: runs of consecutive states of one valid shape
/// through the kernels; a state of the wrong lengths, and every state of a run in which one
/// failed, through [`evaluate_state`] (which names the error exactly as a single call does).
fn evaluate_runs(
    model: &Model,
    states: &[State],
    friction: Friction,
    parallel: bool,
) -> Vec<Result<Evaluation>> {
    let mut out = Vec::with_capacity(states.len());
    let mut k = 0;
    while k < states.len() {
        let Some(kind) = shape(model, &states[k]) else {
            out.push(evaluate_state(model, &mut Data::new(model), &states[k], friction));
            k += 1;
            continue;
        };
        let end = (k..states.len()).find(|&j| shape(model, &states[j]) != Some(kind)).unwrap_or(states.len());
        let run = &states[k..end];
        match evaluate_run(model, run, kind, friction, parallel) {
            Ok(records) => out.extend(records.into_iter().map(Ok)),
            Err(_) => {
                let mut data = Data::new(model);
                out.extend(run.iter().map(|s| evaluate_state(model, &mut data, s, friction)));
            }
        }
        k = end;
    }
    out
}

/// The rows a kernel fills for a run of states, or the run's first failure.
type Rows = std::result::Result<Vec<f64>, (usize, Error)>;

/// `kernel` on `n` states (`inputs`: N × nq for q, N × nv for the others), on the lane path, spread over the rayon pool
/// or on the calling thread.
fn kernel_rows<K: Kernel>(model: &Model, kernel: &K, inputs: &[&[f64]], n: usize, parallel: bool) -> Rows {
    let mut y = vec![0.0; n * kernel.width(model)];
    if parallel {
        kernel::par_fill(model, kernel, inputs, &mut y, Path::Lanes)?;
    } else {
        kernel::fill(model, kernel, inputs, &mut y, Path::Lanes)?;
    }
    Ok(y)
}

/// One run of states of one shape through the kernels; the first failure, if any.
fn evaluate_run(
    model: &Model,
    run: &[State],
    (with_qdd, with_tau): (bool, bool),
    friction: Friction,
    parallel: bool,
) -> std::result::Result<Vec<Evaluation>, (usize, Error)> {
    let (n, nv) = (run.len(), model.nv());
    let stack = |f: fn(&State) -> &[f64]| run.iter().flat_map(f).copied().collect::<Vec<f64>>();
    let (q, qd) = (stack(|s| &s.q), stack(|s| &s.qd));
    let all = kernel_rows(model, &AllTerms, &[&q, &qd], n, parallel)?;
    let tau = match with_qdd {
        true => {
            let qdd = stack(|s| s.qdd.as_deref().unwrap_or_default());
            Some(kernel_rows(model, &InverseDynamics(friction), &[&q, &qd, &qdd], n, parallel)?)
        }
        false => None,
    };
    let qdd = match with_tau {
        true => {
            let tau = stack(|s| s.tau.as_deref().unwrap_or_default());
            Some(kernel_rows(model, &ForwardDynamics(friction), &[&q, &qd, &tau], n, parallel)?)
        }
        false => None,
    };
    let width = AllTerms.width(model);
    let row = |v: &Option<Vec<f64>>, k: usize| {
        v.as_ref().map(|v| DVector::from_column_slice(&v[k * nv..(k + 1) * nv]))
    };
    Ok((0..n)
        .map(|k| {
            let t = AllTerms::split(&all[k * width..(k + 1) * width], nv);
            Evaluation {
                mass_matrix: DMatrix::from_column_slice(nv, nv, t.mass_matrix),
                coriolis: DMatrix::from_row_slice(nv, nv, t.coriolis),
                gravity_torque: DVector::from_column_slice(t.gravity_torque),
                bias: DVector::from_column_slice(t.bias),
                tau: row(&tau, k),
                qdd: row(&qdd, k),
                kinetic_energy: t.kinetic_energy,
                potential_energy: t.potential_energy,
            }
        })
        .collect())
}
