//! Batch evaluation: many states in, results out in the same order, on all cores.
//!
//! The per-state work is [`evaluate_state`]: every term of
//!
//! ```text
//! τ = M(q) q̈ + C(q, q̇) q̇ + B q̇ + τ_c sign(q̇) + g(q)
//! ```
//!
//! at one state. [`evaluate`] runs it over a slice of states with rayon, one [`Data`] workspace
//! per worker (`map_init`), and [`evaluate_sequential`] runs it on the calling thread with a
//! single workspace; both return results in input order and give bit-identical numbers, because
//! each state is evaluated by the same code on a workspace that holds no state between calls.
//! [`par_map`] and [`map`] are the generic forms, for callers (the `armdyn eval` command, the
//! benches) that compute something else per item; [`par_fill`] writes fixed-size results
//! straight into one caller-owned buffer (the Python package's batches: no per-state
//! allocation, one array out).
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
mod states;
pub mod task_kernel;
#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
mod transpose;

use crate::algorithms::aba::forward_dynamics;
use crate::algorithms::all_terms::all_terms;
use crate::algorithms::rnea::{inverse_dynamics, Friction};
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// Fewest items a rayon worker takes at once, so that a workspace is reused over many states.
const MIN_ITEMS_PER_TASK: usize = 16;

/// One robot state to evaluate: positions and velocities, and optionally accelerations (for
/// inverse dynamics) and torques (for forward dynamics). Vectors have length nv, model order.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Joint positions q (rad, m).
    pub q: Vec<f64>,
    /// Joint velocities q̇ (rad/s, m/s).
    pub qd: Vec<f64>,
    /// Joint accelerations q̈: when given, [`Evaluation::tau`] is computed.
    pub qdd: Option<Vec<f64>>,
    /// Joint torques τ: when given, [`Evaluation::qdd`] is computed.
    pub tau: Option<Vec<f64>>,
}

impl State {
    /// Creates the state at rest at `q` (`q̇ = 0`), with no q̈ and no τ.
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
/// A vector of the wrong length or with a non-finite entry ([`crate::Error::Dimension`],
/// [`crate::Error::NonFinite`], naming the argument and joint), or a singular mass matrix in
/// forward dynamics ([`crate::Error::SingularMassMatrix`], naming the joint).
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
    let (mass_matrix, coriolis) = (data.mass_matrix.clone(), data.coriolis.clone());
    let (gravity_torque, bias) = (data.gravity_torque.clone(), data.bias.clone());
    let (kinetic_energy, potential_energy) = (data.kinetic_energy, data.potential_energy);
    let tau = match &state.qdd {
        Some(qdd) => Some(inverse_dynamics(model, data, q, qd, qdd, friction)?.clone()),
        None => None,
    };
    let qdd = match &state.tau {
        Some(tau) => Some(forward_dynamics(model, data, q, qd, tau, friction)?.clone()),
        None => None,
    };
    Ok(Evaluation { mass_matrix, coriolis, gravity_torque, bias, tau, qdd, kinetic_energy, potential_energy })
}

/// Evaluates every term at one state by the Euler–Lagrange route ([`crate::lagrange`]):
/// M from the link Jacobians, C from the Christoffel symbols of M, g = ∂P/∂q by dual numbers,
/// `τ = M q̈ + C q̇ + g + τ_f`, `q̈ = M⁻¹(τ − C q̇ − g − τ_f)` by a Cholesky solve.
///
/// The same output as [`evaluate_state`], from an independent implementation; O(n⁴), for
/// checking, not speed. Allocates. `data` is used only for the friction torque.
///
/// # Errors
/// As [`evaluate_state`].
pub fn evaluate_state_lagrange(
    model: &Model,
    data: &mut Data,
    state: &State,
    friction: Friction,
) -> Result<Evaluation> {
    use crate::lagrange;
    let (q, qd) = (state.q.as_slice(), state.qd.as_slice());
    let mass_matrix = lagrange::mass_matrix(model, q)?;
    let coriolis = lagrange::coriolis(model, q, qd)?;
    let gravity_torque = lagrange::gravity(model, q)?;
    let bias = &coriolis * DVector::from_column_slice(qd) + &gravity_torque;
    let tau = match &state.qdd {
        Some(qdd) => {
            model.check_input("qdd", qdd)?;
            let tf = crate::friction_torque(model, data, qd, friction)?;
            Some(&mass_matrix * DVector::from_column_slice(qdd) + &bias + tf)
        }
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
/// Consecutive states of the same shape go [`LANES`](crate::scalar::LANES) at a time through
/// SIMD lanes (see [`kernel`]); the results are the bits of [`evaluate_state`] either way.
/// Runs on the current rayon pool (all cores unless called inside `ThreadPool::install`), with
/// one workspace per worker task. Gives the same bits as [`evaluate_sequential`]. Allocates.
///
/// # Errors
/// Each entry is the result of its own state; one bad state does not affect the others.
pub fn evaluate(model: &Model, states: &[State], friction: Friction) -> Vec<Result<Evaluation>> {
    let groups: Vec<Vec<Result<Evaluation>>> = states
        .par_chunks(crate::scalar::LANES)
        .with_min_len(MIN_ITEMS_PER_TASK.div_ceil(crate::scalar::LANES))
        .map_init(
            || states::Workspace::new(model),
            |ws, group| states::evaluate_group(model, ws, group, friction),
        )
        .collect();
    groups.into_iter().flatten().collect()
}

/// Evaluates [`evaluate_state`] on every state on the calling thread, in lane groups as
/// [`evaluate`] does, with one workspace.
///
/// # Errors
/// Each entry is the result of its own state.
pub fn evaluate_sequential(model: &Model, states: &[State], friction: Friction) -> Vec<Result<Evaluation>> {
    let mut ws = states::Workspace::new(model);
    states
        .chunks(crate::scalar::LANES)
        .flat_map(|group| states::evaluate_group(model, &mut ws, group, friction))
        .collect()
}

/// Applies `f(data, item)` to every item in parallel and returns the results in input order.
///
/// ```text
/// out[k] = f(data_w, items[k])     data_w: the workspace of the worker task that took item k
/// ```
/// `f` must not depend on what an earlier call left in `data` (no armdyn algorithm does), so the
/// result equals [`map`]'s. Runs on the current rayon pool; allocates one [`Data`] per task.
pub fn par_map<T, R, F>(model: &Model, items: &[T], f: F) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(&mut Data, &T) -> R + Sync + Send,
{
    items
        .par_iter()
        .with_min_len(MIN_ITEMS_PER_TASK)
        .map_init(|| Data::new(model), |data, item| f(data, item))
        .collect()
}

/// Applies `f(data, item)` to every item on the calling thread with one [`Data`], in order.
pub fn map<T, R, F>(model: &Model, items: &[T], f: F) -> Vec<R>
where
    F: Fn(&mut Data, &T) -> R,
{
    let mut data = Data::new(model);
    items.iter().map(|item| f(&mut data, item)).collect()
}

/// Fills row `k` of `out` (`n` rows of `out.len() / n` entries) with `f(data, k, row)`, in
/// parallel; returns the error of the failing row with the lowest index, and that index.
///
/// ```text
/// out[k·w .. (k+1)·w] = f(data_w, k)     w = out.len() / n; data_w: the worker task's workspace
/// ```
/// As with [`par_map`], `f` must not depend on what an earlier call left in `data`, so each row
/// holds the same bits as a call of `f` on any workspace. Every row is computed even when one
/// fails (so the error reported does not depend on scheduling). Runs on the current rayon pool;
/// allocates one [`Data`] per task and nothing per row.
///
/// # Errors
/// `(k, e)`: the lowest row k whose `f` returned `Err(e)`.
///
/// # Panics
/// If `out.len()` is not a multiple of `n` (or `n = 0` and `out` is not empty).
///
/// ```
/// use armdyn::{batch, builtin, crba};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let qs: Vec<f64> = (0..64).flat_map(|k| [0.0, 0.01 * k as f64]).collect();
/// let mut out = vec![0.0; 64 * 4];
/// batch::par_fill(&model, &mut out, 64, |data, k, row| {
///     row.copy_from_slice(crba(&model, data, &qs[2 * k..2 * k + 2])?.as_slice());
///     Ok::<(), armdyn::Error>(())
/// })
/// .unwrap();
/// assert_eq!(out[3], 1.0); // M22 = m2 L2² + I2 = 1 at every q
/// ```
pub fn par_fill<E, F>(model: &Model, out: &mut [f64], n: usize, f: F) -> std::result::Result<(), (usize, E)>
where
    E: Send,
    F: Fn(&mut Data, usize, &mut [f64]) -> std::result::Result<(), E> + Sync + Send,
{
    if n == 0 {
        assert!(out.is_empty(), "par_fill: {} entries for 0 rows", out.len());
        return Ok(());
    }
    assert!(out.len().is_multiple_of(n), "par_fill: {} entries do not make {n} equal rows", out.len());
    let width = out.len() / n;
    let first_error = if width == 0 {
        (0..n)
            .into_par_iter()
            .with_min_len(MIN_ITEMS_PER_TASK)
            .map_init(|| Data::new(model), |data, k| f(data, k, &mut []).err().map(|e| (k, e)))
            .reduce(|| None, lowest)
    } else {
        out.par_chunks_mut(width)
            .enumerate()
            .with_min_len(MIN_ITEMS_PER_TASK)
            .map_init(|| Data::new(model), |data, (k, row)| f(data, k, row).err().map(|e| (k, e)))
            .reduce(|| None, lowest)
    };
    first_error.map_or(Ok(()), Err)
}

/// The error of the lower row (a plain reduction: `flatten` would drive a nested parallel
/// iterator per row).
fn lowest<E>(a: Option<(usize, E)>, b: Option<(usize, E)>) -> Option<(usize, E)> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
        (a, b) => a.or(b),
    }
}
