//! `armdyn.Model`: a loaded robot and every dynamics function of the library on it.
//!
//! Every state function accepts one state (arrays of shape `(nv,)`) or a batch (`(N, nv)`, all
//! arguments with the same N) and returns the per-state result or a stack of them; see
//! [`crate::arrays::Evaluator::call`]. The equations are in the docstrings (and the `.pyi`).

use crate::arrays::{owned_array, vector, write_row_major, Evaluator, Work};
use crate::errors::{invalid, load_error, value_error};
use crate::task_space;
use armdyn::algorithms::kinematics::{frame_jacobian, joint_jacobian, ReferenceFrame};
use armdyn::batch::{kernel, task_kernel};
use armdyn::spatial::Se3;
use armdyn::{Friction, Model};
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// Reads the `friction` argument: `"none"`, `"viscous"`, `"full"`, or `None` for the default
/// (`"full"`). Interned names (every string literal) are matched by identity, which saves the
/// UTF-8 copy that reading a `str` costs under abi3 before Python 3.10.
pub fn friction_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Friction> {
    let Some(obj) = obj else { return Ok(Friction::Full) };
    let py = obj.py();
    if obj.is(pyo3::intern!(py, "full")) {
        return Ok(Friction::Full);
    }
    if obj.is(pyo3::intern!(py, "none")) {
        return Ok(Friction::None);
    }
    if obj.is(pyo3::intern!(py, "viscous")) {
        return Ok(Friction::Viscous);
    }
    if obj.is_none() {
        return Ok(Friction::Full);
    }
    let name: std::borrow::Cow<'_, str> = obj
        .cast::<pyo3::types::PyString>()
        .map_err(|_| pyo3::exceptions::PyTypeError::new_err("friction must be 'none', 'viscous' or 'full'"))?
        .to_cow()?;
    parse_friction(&name)
}

/// Parses a friction name: `"none"`, `"viscous"` or `"full"`.
pub fn parse_friction(name: &str) -> PyResult<Friction> {
    match name {
        "none" => Ok(Friction::None),
        "viscous" => Ok(Friction::Viscous),
        "full" => Ok(Friction::Full),
        _ => Err(invalid(format!("unknown friction '{name}' (known: none, viscous, full)"))),
    }
}

/// Writes a pose as a 4×4 homogeneous matrix `[[R, t], [0, 0, 0, 1]]` in C order.
fn write_pose(x: &Se3, out: &mut [f64]) {
    for i in 0..3 {
        for j in 0..3 {
            out[4 * i + j] = x.rot[(i, j)];
        }
        out[4 * i + 3] = x.trans[i];
    }
    out[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
}

/// What a frame name resolves to.
#[derive(Clone, Copy)]
enum Target {
    Frame(usize),
    Joint(usize),
}

/// A robot model: constant mass properties and kinematics, plus a workspace for single calls.
///
/// Load with `armdyn.load(spec)`. Immutable: `with_gravity` and friends return copies.
#[pyclass(name = "Model", module = "armdyn", frozen)]
pub struct PyModel {
    pub model: Arc<Model>,
    data: Mutex<Work>,
}

impl PyModel {
    pub fn new(model: Model) -> Self {
        let data = Mutex::new(Work::new(&model));
        Self { model: Arc::new(model), data }
    }

    fn eval(&self) -> Evaluator<'_> {
        Evaluator { model: &self.model, data: &self.data }
    }

    fn target(&self, frame: &str) -> PyResult<Target> {
        if let Some(f) = self.model.frame_index(frame) {
            return Ok(Target::Frame(f));
        }
        if let Some(j) = self.model.joint_index(frame) {
            return Ok(Target::Joint(j));
        }
        let names: Vec<&str> = self.model.frames().iter().map(|f| f.name.as_str()).collect();
        Err(invalid(format!(
            "{} (frames: {}; joints: {})",
            armdyn::Error::UnknownFrame { name: frame.into() },
            names.join(", "),
            self.model.joint_names().join(", ")
        )))
    }
}

/// Loads a model: a `.urdf`, `.toml` or `.xml` (MJCF) path (str, bytes or os.PathLike) or a built-in name with
/// optional parameters, exactly as the CLI's `--model` (`"planar2"`, `"planar3:b=0.1"`,
/// `"puma560"`, `"ur5"`, `"panda"`, ...).
///
/// Raises `FileNotFoundError` for a missing file and `armdyn.ModelError` (a `ValueError`) for an
/// invalid file or an unknown name; the message names file, line and culprit.
#[pyfunction]
pub fn load(py: Python<'_>, spec: &Bound<'_, PyAny>) -> PyResult<PyModel> {
    let path = py.import("os")?.getattr("fsdecode")?.call1((spec,))?;
    let spec: String =
        path.extract().map_err(|_| invalid("the model spec must be a str or an os.PathLike giving a str"))?;
    let model = py.detach(|| armdyn::load_model(&spec)).map_err(|e| load_error(py, e))?;
    Ok(PyModel::new(model))
}

#[pymethods]
impl PyModel {
    /// The number of degrees of freedom (moving joints).
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv()
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }

    /// The moving joints' names, in armdyn's order (depth-first, base to tip on a chain).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().into_iter().map(String::from).collect()
    }

    /// The named frames (every link and fixed joint), for `frame_placement` and `jacobian`.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// The root link's name.
    #[getter]
    fn base_link(&self) -> String {
        self.model.base_link().to_string()
    }

    /// Gravity in the world frame (m/s²), shape (3,); default (0, 0, −9.81).
    #[getter]
    fn gravity_vector<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![3], self.model.gravity().as_slice().to_vec())
    }

    /// Total mass of the moving bodies (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Warnings found while building the model (e.g. a joint that moves no mass).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.model.warnings().to_vec()
    }

    /// Lower position limits, shape (nv,); −inf where a joint has none.
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.model.joints().iter().map(|j| j.limits.lower.unwrap_or(f64::NEG_INFINITY)).collect();
        owned_array(py, vec![self.model.nv()], v)
    }

    /// Upper position limits, shape (nv,); +inf where a joint has none.
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.model.joints().iter().map(|j| j.limits.upper.unwrap_or(f64::INFINITY)).collect();
        owned_array(py, vec![self.model.nv()], v)
    }

    /// Velocity limits, shape (nv,); +inf where a joint has none.
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.model.joints().iter().map(|j| j.limits.velocity.unwrap_or(f64::INFINITY)).collect();
        owned_array(py, vec![self.model.nv()], v)
    }

    /// Effort (torque) limits, shape (nv,); +inf where a joint has none.
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.model.nv()], armdyn::simulate::effort_limits(&self.model))
    }

    /// Viscous friction coefficients b (N·m·s/rad), shape (nv,).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.model.nv()], self.model.joints().iter().map(|j| j.damping).collect())
    }

    /// Coulomb friction τ_c⁺ ≥ 0 (the torque while q̇ > 0), shape (nv,).
    #[getter]
    fn coulomb_friction<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.model.nv()], self.model.joints().iter().map(|j| j.friction).collect())
    }

    /// Coulomb friction magnitude τ_c⁻ ≥ 0 (the torque is −τ_c⁻ while q̇ < 0), shape (nv,);
    /// equal to `coulomb_friction` unless the description is direction-dependent.
    #[getter]
    fn coulomb_friction_negative<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(
            py,
            vec![self.model.nv()],
            self.model.joints().iter().map(|j| j.friction_negative).collect(),
        )
    }

    /// Armature (reflected rotor inertia G² J_m, on M's diagonal), shape (nv,).
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.model.nv()], self.model.joints().iter().map(|j| j.armature).collect())
    }

    /// Returns a copy of the model with another world gravity vector (3 finite entries, m/s², each
    /// within ±1e6).
    fn with_gravity(&self, gravity: &Bound<'_, PyAny>) -> PyResult<PyModel> {
        let g = vector("gravity", gravity, 3)?;
        let g = armdyn::spatial::Vec3::new(g[0], g[1], g[2]);
        let model = (*self.model).clone().with_gravity(g).map_err(value_error)?;
        Ok(PyModel::new(model))
    }

    /// Returns a copy of the model with viscous `damping` b and symmetric Coulomb `friction`
    /// τ_c replaced, each of shape (nv,), finite and ≥ 0.
    fn with_friction(&self, damping: &Bound<'_, PyAny>, friction: &Bound<'_, PyAny>) -> PyResult<PyModel> {
        let b = vector("damping", damping, self.model.nv())?;
        let c = vector("friction", friction, self.model.nv())?;
        Ok(PyModel::new((*self.model).clone().with_friction(&b, &c).map_err(value_error)?))
    }

    /// Returns a copy of the model with the armature of every joint replaced, shape (nv,), ≥ 0.
    fn with_armature(&self, armature: &Bound<'_, PyAny>) -> PyResult<PyModel> {
        let a = vector("armature", armature, self.model.nv())?;
        Ok(PyModel::new((*self.model).clone().with_armature(&a).map_err(value_error)?))
    }

    /// Returns a copy of the model carrying a payload rigidly attached to a body: `mass` (kg,
    /// finite, ≥ 0) with its centre of mass at `com` (shape (3,), m) and, if given, its
    /// rotational inertia `inertia` about that centre (shape (3, 3), kg·m², default zero: a point
    /// mass), both in the axes of `frame`: a link, fixed joint or joint name (default: the
    /// frame of the last moving joint, its child link's frame in a URDF). The payload's inertia
    /// is added to the body of the joint that moves that frame (the library's
    /// `Model::with_payload`).
    #[pyo3(signature = (mass, com, inertia = None, frame = None))]
    fn with_payload(
        &self,
        mass: f64,
        com: &Bound<'_, PyAny>,
        inertia: Option<&Bound<'_, PyAny>>,
        frame: Option<&str>,
    ) -> PyResult<PyModel> {
        Ok(PyModel::new(crate::payload::with_payload(&self.model, mass, com, inertia, frame)?))
    }

    /// Estimates the payload (a tool, a part) carried on `frame` from a log, with this model as
    /// the arm without it: `(estimate, report)`. See the library's `identify::estimate_payload`.
    ///
    /// log: a CSV path (the layout `armdyn simulate` writes: t, q_*, qd_*, tau_*, optional
    /// qdd_*) or a mapping of arrays `t` (N,), `q`, `tau` (N, nv), optional `qd`, `qdd`
    /// (N, nv); missing q̇, q̈ are differentiated (Savitzky–Golay). method: "physical" (default;
    /// physically consistent, the least-squares optimum when that is physical), "ols" or "wls".
    /// friction: the arm's friction re-fitted alongside, "none" (default: the model's taken as
    /// known), "viscous" or "full".
    ///
    /// estimate: `{"mass", "com" (3,), "inertia" (3, 3) about the com, "frame"}`, so that
    /// `m.with_payload(**estimate)` is the arm carrying it. report: the JSON report of `armdyn
    /// identify --payload` as a dict (each parameter with its standard deviation, mass, com,
    /// the condition number, the parameters the log cannot see, the fit, warnings).
    #[pyo3(signature = (log, frame, *, method = "physical", friction = "none"))]
    fn estimate_payload<'py>(
        &self,
        py: Python<'py>,
        log: &Bound<'py, PyAny>,
        frame: &str,
        method: &str,
        friction: &str,
    ) -> PyResult<(Bound<'py, pyo3::types::PyDict>, Bound<'py, PyAny>)> {
        crate::payload::estimate(py, &self.model, log, frame, method, friction)
    }

    /// The mass matrix M(q) (joint-space inertia, symmetric positive definite), by CRBA.
    ///
    ///     T = ½ q̇ᵀ M(q) q̇,   M = Σ_i J_iᵀ I_i J_i   (+ armature on the diagonal)
    ///
    /// q: (nv,) or (N, nv). Returns (nv, nv) or (N, nv, nv); with `out` (a float64 array of
    /// that shape, as numpy's `out=`) the result is written there and `out` is returned.
    #[pyo3(signature = (q, *, out = None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call_kernel(py, [("q", q)], &[nv, nv], kernel::MassMatrix, out)
    }

    /// The Coriolis matrix C(q, q̇), the Christoffel-consistent one (Ṁ = C + Cᵀ).
    ///
    ///     c_ij = Σ_k ½ (∂m_ij/∂q_k + ∂m_ik/∂q_j − ∂m_jk/∂q_i) q̇_k
    ///
    /// q, qd: (nv,) or (N, nv). Returns (nv, nv) or (N, nv, nv), or writes `out` (as in
    /// `mass_matrix`).
    #[pyo3(signature = (q, qd, *, out = None))]
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call_kernel(py, [("q", q), ("qd", qd)], &[nv, nv], kernel::Coriolis, out)
    }

    /// The gravity torque g(q) = ∂P/∂q (the torque that holds the arm still).
    ///
    ///     g(q) = ∂P/∂q,   P = −Σ_i m_i gᵀ c_i(q)
    ///
    /// q: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out` (as in `mass_matrix`).
    /// The gravity vector is `gravity_vector`.
    #[pyo3(signature = (q, *, out = None))]
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call_kernel(py, [("q", q)], &[nv], kernel::GravityTorque, out)
    }

    /// The bias (nonlinear effects) C(q, q̇) q̇ + g(q), by RNEA with q̈ = 0 (no friction).
    ///
    /// q, qd: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out` (as in `mass_matrix`).
    #[pyo3(signature = (q, qd, *, out = None))]
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call_kernel(py, [("q", q), ("qd", qd)], &[nv], kernel::Bias, out)
    }

    /// The joint torques of inverse dynamics, by RNEA plus friction.
    ///
    ///     τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + τ_f(q̇)
    ///     τ_f = 0 ("none"),  B q̇ ("viscous"),  B q̇ + τ_c sign(q̇) ("full")
    ///
    /// q, qd, qdd: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out` (as in
    /// `mass_matrix`).
    #[pyo3(signature = (q, qd, qdd, friction = None, *, out = None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        friction: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let fr = friction_arg(friction)?;
        let nv = self.model.nv();
        let kernel = kernel::InverseDynamics(fr);
        self.eval().call_kernel(py, [("q", q), ("qd", qd), ("qdd", qdd)], &[nv], kernel, out)
    }

    /// The derivatives of inverse dynamics (Carpentier & Mansard 2018, Pinocchio's
    /// `computeRNEADerivatives`), with friction as `inverse_dynamics` (viscous adds B to ∂τ/∂q̇;
    /// Coulomb friction has zero derivative away from q̇ = 0, taken as zero there too):
    ///
    ///     ∂τ/∂q, ∂τ/∂q̇   of   τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + τ_f(q̇)     (∂τ/∂q̈ = M)
    ///
    /// Row i = output joint i, column j = input joint j. q, qd, qdd: (nv,) or (N, nv). Returns
    /// the pair (dtau_dq, dtau_dqd), each (nv, nv) or (N, nv, nv).
    #[pyo3(signature = (q, qd, qdd, friction = None))]
    fn rnea_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        friction: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let fr = friction_arg(friction)?;
        let nv = self.model.nv();
        let both = self.eval().call(
            py,
            [("q", q), ("qd", qd), ("qdd", qdd)],
            &[2, nv, nv],
            move |m, w, [q, qd, qdd], out| {
                let (d, dv) = w.with_derivatives(m);
                let r = armdyn::rnea_derivatives(m, d, dv, q, qd, qdd, fr)?;
                write_row_major(r.dtau_dq, &mut out[..nv * nv]);
                write_row_major(r.dtau_dqd, &mut out[nv * nv..]);
                Ok(())
            },
        )?;
        Ok((pick(py, &both, 0)?, pick(py, &both, 1)?))
    }

    /// The derivatives of forward dynamics (Pinocchio's `computeABADerivatives`), with friction
    /// as `forward_dynamics`:
    ///
    ///     ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M(q)⁻¹   of   q̈ = M⁻¹ (τ − C q̇ − g − τ_f)
    ///
    /// Row i = output joint i, column j = input joint j. q, qd, tau: (nv,) or (N, nv). Returns
    /// (dqdd_dq, dqdd_dqd, dqdd_dtau), each (nv, nv) or (N, nv, nv).
    #[pyo3(signature = (q, qd, tau, friction = None))]
    fn aba_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        friction: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let fr = friction_arg(friction)?;
        let nv = self.model.nv();
        let all = self.eval().call(
            py,
            [("q", q), ("qd", qd), ("tau", tau)],
            &[3, nv, nv],
            move |m, w, [q, qd, tau], out| {
                let (d, dv) = w.with_derivatives(m);
                let r = armdyn::aba_derivatives(m, d, dv, q, qd, tau, fr)?;
                write_row_major(r.dqdd_dq, &mut out[..nv * nv]);
                write_row_major(r.dqdd_dqd, &mut out[nv * nv..2 * nv * nv]);
                write_row_major(r.minv, &mut out[2 * nv * nv..]);
                Ok(())
            },
        )?;
        Ok((pick(py, &all, 0)?, pick(py, &all, 1)?, pick(py, &all, 2)?))
    }

    /// The derivative of the gravity torque (Pinocchio's `computeGeneralizedGravityDerivatives`),
    /// ∂g/∂q: q (nv,) or (N, nv); returns (nv, nv) or (N, nv, nv).
    fn gravity_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call(py, [("q", q)], &[nv, nv], |m, w, [q], out| {
            let (d, dv) = w.with_derivatives(m);
            write_row_major(armdyn::gravity_derivatives(m, d, dv, q)?, out);
            Ok(())
        })
    }

    /// The joint accelerations of forward dynamics, by the articulated-body algorithm.
    ///
    ///     q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q) − τ_f(q̇))
    ///
    /// q, qd, tau: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out` (as in
    /// `mass_matrix`). A singular M raises ValueError naming the joint.
    #[pyo3(signature = (q, qd, tau, friction = None, *, out = None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        friction: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let fr = friction_arg(friction)?;
        let nv = self.model.nv();
        let kernel = kernel::ForwardDynamics(fr);
        self.eval().call_kernel(py, [("q", q), ("qd", qd), ("tau", tau)], &[nv], kernel, out)
    }

    /// The rigid-body inverse dynamics by RNEA, without friction (Pinocchio's `rnea`):
    /// `inverse_dynamics(q, qd, qdd, friction="none")`.
    ///
    ///     τ = M(q) q̈ + C(q, q̇) q̇ + g(q)
    ///
    /// q, qd, qdd: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out` (as in
    /// `mass_matrix`).
    #[pyo3(signature = (q, qd, qdd, *, out = None))]
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        let kernel = kernel::InverseDynamics(Friction::None);
        self.eval().call_kernel(py, [("q", q), ("qd", qd), ("qdd", qdd)], &[nv], kernel, out)
    }

    /// The mass matrix by CRBA (Pinocchio's `crba`, but the full symmetric matrix): the same as
    /// `mass_matrix(q)`.
    ///
    /// q: (nv,) or (N, nv). Returns (nv, nv) or (N, nv, nv), or writes `out`.
    #[pyo3(signature = (q, *, out = None))]
    fn crba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.mass_matrix(py, q, out)
    }

    /// The rigid-body forward dynamics by ABA, without friction (Pinocchio's `aba`):
    /// `forward_dynamics(q, qd, tau, friction="none")`.
    ///
    ///     q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))
    ///
    /// q, qd, tau: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out` (as in
    /// `mass_matrix`).
    #[pyo3(signature = (q, qd, tau, *, out = None))]
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        let kernel = kernel::ForwardDynamics(Friction::None);
        self.eval().call_kernel(py, [("q", q), ("qd", qd), ("tau", tau)], &[nv], kernel, out)
    }

    /// Hybrid dynamics (Featherstone 2008 §9.2, spatial_v2's `HD`), without friction: the joints
    /// with `prescribed[k]` true move with the given acceleration `qdd[k]`, the others under the
    /// given torque `tau[k]`; returns the full q̈ and τ, for which
    ///
    ///     M(q) q̈ + C(q, q̇) q̇ + g(q) = τ
    ///
    /// holds. Nothing prescribed is `aba`, everything prescribed is `rnea`. qdd is read at the
    /// prescribed joints and tau at the others (both must be finite throughout). q, qd, qdd,
    /// tau: (nv,) or (N, nv); prescribed: nv booleans, the same for every state. Returns the
    /// pair (qdd, tau), each (nv,) or (N, nv).
    fn hybrid_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        prescribed: Vec<bool>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let nv = self.model.nv();
        if prescribed.len() != nv {
            let names = self.model.joint_names().join(", ");
            return Err(crate::errors::invalid(format!(
                "prescribed has {} entries, but the model has nv = {nv} (joints {names})",
                prescribed.len()
            )));
        }
        let both = self.eval().call(
            py,
            [("q", q), ("qd", qd), ("qdd", qdd), ("tau", tau)],
            &[2, nv],
            move |m, w, [q, qd, qdd, tau], out| {
                let d = &mut w.data;
                let (a, t) = armdyn::hybrid_dynamics(m, d, q, qd, qdd, tau, &prescribed)?;
                out[..nv].copy_from_slice(a.as_slice());
                out[nv..].copy_from_slice(t.as_slice());
                Ok(())
            },
        )?;
        let row =
            |k: usize| both.get_item((pyo3::types::PyEllipsis::get(py), k, pyo3::types::PySlice::full(py)));
        Ok((row(0)?, row(1)?))
    }

    /// The friction torque τ_f(q̇) alone (see `inverse_dynamics`).
    ///
    /// qd: (nv,) or (N, nv). Returns (nv,) or (N, nv).
    #[pyo3(signature = (qd, friction = None))]
    fn friction_torque<'py>(
        &self,
        py: Python<'py>,
        qd: &Bound<'py, PyAny>,
        friction: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let fr = friction_arg(friction)?;
        let nv = self.model.nv();
        self.eval().call(py, [("qd", qd)], &[nv], move |m, w, [qd], out| {
            let d = &mut w.data;
            out.copy_from_slice(armdyn::friction_torque(m, d, qd, fr)?.as_slice());
            Ok(())
        })
    }

    /// The kinetic energy T = ½ q̇ᵀ M(q) q̇ (J).
    ///
    /// q, qd: (nv,) or (N, nv). Returns a float or (N,).
    fn kinetic_energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.eval().call_kernel(py, [("q", q), ("qd", qd)], &[], kernel::KineticEnergy, None)
    }

    /// The potential energy P = −Σ_i m_i gᵀ c_i(q) (J), world origin as zero.
    ///
    /// q: (nv,) or (N, nv). Returns a float or (N,).
    fn potential_energy<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.eval().call_kernel(py, [("q", q)], &[], kernel::PotentialEnergy, None)
    }

    /// The world pose of every joint frame, as 4×4 homogeneous matrices `[[R, t], [0, 1]]`.
    ///
    ///     ⁰M_i = ⁰M_λ(i) · λ(i)M_i(q_i)       p_world = R p_i + t
    ///
    /// q: (nv,) or (N, nv). Returns (nv, 4, 4) or (N, nv, 4, 4), joints in `joint_names` order.
    fn forward_kinematics<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call(py, [("q", q)], &[nv, 4, 4], |m, w, [q], out| {
            let d = &mut w.data;
            armdyn::forward_kinematics(m, d, q)?;
            for i in 0..m.nv() {
                write_pose(&armdyn::joint_placement(m, d, i)?, &mut out[16 * i..16 * (i + 1)]);
            }
            Ok(())
        })
    }

    /// The world pose of a named frame (a link or fixed joint, see `frame_names`) or joint, as
    /// a 4×4 homogeneous matrix.
    ///
    /// q: (nv,) or (N, nv). Returns (4, 4) or (N, 4, 4). An unknown name raises ValueError.
    fn frame_placement<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let target = self.target(frame)?;
        self.eval().call(py, [("q", q)], &[4, 4], move |m, w, [q], out| {
            let d = &mut w.data;
            armdyn::forward_kinematics(m, d, q)?;
            let x = match target {
                Target::Frame(f) => armdyn::frame_placement(m, d, f)?,
                Target::Joint(j) => armdyn::joint_placement(m, d, j)?,
            };
            write_pose(&x, out);
            Ok(())
        })
    }

    /// The geometric Jacobian of a named frame or joint, rows `[ω; v]` (angular first).
    ///
    ///     [ω; v] = J(q) q̇
    ///     reference = "local_world_aligned": world axes, velocity of the frame origin (default)
    ///                 "world": world axes, velocity of the point at the world origin
    ///                 "local": the frame's own axes
    ///
    /// q: (nv,) or (N, nv). Returns (6, nv) or (N, 6, nv); columns of joints that do not move the
    /// frame are zero.
    #[pyo3(signature = (q, frame, reference = "local_world_aligned"))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let target = self.target(frame)?;
        let rf = match reference {
            "local_world_aligned" => ReferenceFrame::LocalWorldAligned,
            "world" => ReferenceFrame::World,
            "local" => ReferenceFrame::Local,
            _ => {
                return Err(invalid(format!(
                    "unknown reference '{reference}' (known: local_world_aligned, world, local)"
                )))
            }
        };
        let nv = self.model.nv();
        self.eval().call(py, [("q", q)], &[6, nv], move |m, w, [q], out| {
            let d = &mut w.data;
            let j = match target {
                Target::Frame(f) => frame_jacobian(m, d, q, f, rf)?,
                Target::Joint(i) => joint_jacobian(m, d, q, i, rf)?,
            };
            write_row_major(j, out);
            Ok(())
        })
    }

    /// The Jacobian J of a named frame or joint, rows **linear first** `[v; ω]` (Pinocchio's
    /// order and the CLI's `frame_jacobian`; `jacobian` is angular first), in `reference`:
    ///
    ///     J q̇ = the frame's twist: local_world_aligned [ṗ; ω] (default), world [ṗ − ω × p; ω]
    ///     (the body point at the world origin), local [Rᵀ ṗ; Rᵀ ω]
    ///
    /// q: (nv,) or (N, nv). Returns (6, nv) or (N, 6, nv) (a batch in SIMD lanes).
    #[pyo3(signature = (q, frame, reference = "local_world_aligned"))]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        let nv = self.model.nv();
        self.eval().call_kernel(py, [("q", q)], &[6, nv], task_kernel::FrameJacobian(f, rf), None)
    }

    /// The twist of a frame, J q̇, linear first `[v; ω]`, in `reference` (as `frame_jacobian`).
    ///
    /// q, qd: (nv,) or (N, nv). Returns (6,) or (N, 6).
    #[pyo3(signature = (q, qd, frame, reference = "local_world_aligned"))]
    fn frame_velocity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        self.eval().call_kernel(py, [("q", q), ("qd", qd)], &[6], task_kernel::FrameVelocity(f, rf), None)
    }

    /// The spatial acceleration of a frame (Pinocchio's `getFrameAcceleration`; no gravity),
    /// linear first: d/dt of the twist in local and world, R times the local one in
    /// local_world_aligned.
    ///
    /// q, qd, qdd: (nv,) or (N, nv). Returns (6,) or (N, 6).
    #[pyo3(signature = (q, qd, qdd, frame, reference = "local_world_aligned"))]
    fn frame_acceleration<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        let kernel = task_kernel::FrameAcceleration(f, rf);
        self.eval().call_kernel(py, [("q", q), ("qd", qd), ("qdd", qdd)], &[6], kernel, None)
    }

    /// The classical acceleration of a frame, linear first:
    ///
    ///     ẍ = J q̈ + J̇ q̇ = [p̈; ω̇] in local_world_aligned   (classical = spatial + [ω′ × v′; 0])
    ///
    /// q, qd, qdd: (nv,) or (N, nv). Returns (6,) or (N, 6).
    #[pyo3(signature = (q, qd, qdd, frame, reference = "local_world_aligned"))]
    fn frame_classical_acceleration<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        let kernel = task_kernel::FrameClassicalAcceleration(f, rf);
        self.eval().call_kernel(py, [("q", q), ("qd", qd), ("qdd", qdd)], &[6], kernel, None)
    }

    /// J̇ = dJ/dt along q̇ of a frame, rows linear first (no finite differences).
    ///
    /// q, qd: (nv,) or (N, nv). Returns (6, nv) or (N, 6, nv).
    #[pyo3(signature = (q, qd, frame, reference = "local_world_aligned"))]
    fn frame_jacobian_dot<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        let nv = self.model.nv();
        let kernel = task_kernel::FrameJacobianDot(f, rf);
        self.eval().call_kernel(py, [("q", q), ("qd", qd)], &[6, nv], kernel, None)
    }

    /// The bias acceleration of a frame: the classical acceleration at q̈ = 0 (J̇ q̇ in
    /// local_world_aligned), so that the classical acceleration is J q̈ + bias. Linear first.
    ///
    /// q, qd: (nv,) or (N, nv). Returns (6,) or (N, 6).
    #[pyo3(signature = (q, qd, frame, reference = "local_world_aligned"))]
    fn frame_bias_acceleration<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        let kernel = task_kernel::FrameBiasAcceleration(f, rf);
        self.eval().call_kernel(py, [("q", q), ("qd", qd)], &[6], kernel, None)
    }

    /// The kinematic Hessian of a frame, H[i, j, k] = ∂J_ij/∂q_k (rows i linear first), for J
    /// in `reference`; Σ_k H[:, :, k] q̇_k = J̇.
    ///
    /// q: (nv,) or (N, nv). Returns (6, nv, nv) or (N, 6, nv, nv).
    #[pyo3(signature = (q, frame, reference = "local_world_aligned"))]
    fn kinematic_hessian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        let nv = self.model.nv();
        self.eval().call_kernel(py, [("q", q)], &[6, nv, nv], task_kernel::FrameKinematicHessian(f, rf), None)
    }

    /// The operational-space inertia Λ = (J M⁻¹ Jᵀ)⁻¹ of a frame's task (`task="pose"`: 6 × 6,
    /// linear first; `"position"`: the 3 linear rows, 3 × 3), J in `reference`. Near a
    /// singularity (σ_min of J ≤ 1e-3) it is refused with a ValueError naming σ_min, unless
    /// `damping` δ > 0: then Λ = (Λ⁻¹ + δ² 1)⁻¹, defined everywhere.
    ///
    /// q: (nv,) or (N, nv). Returns (m, m) or (N, m, m).
    #[pyo3(signature = (q, frame, reference = "local_world_aligned", *, task = "pose", damping = 0.0))]
    fn osim_inertia<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
        task: &str,
        damping: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        let task = task_space::task_arg(task)?;
        let d = task.dim();
        self.eval().call(py, [("q", q)], &[d, d], move |m, work, [q], out| {
            task_space::with_osim(m, task, damping, |os| {
                let lambda = armdyn::osim_inertia(m, &mut work.data, os, q, &f, rf)?;
                task_space::write_task_matrix(task, lambda, out);
                Ok(())
            })
        })
    }

    /// The inverse operational-space inertia Λ⁻¹ = J M⁻¹ Jᵀ of a frame's task (as
    /// `osim_inertia`), from M's sparse factor (no M⁻¹); defined at every configuration.
    ///
    /// q: (nv,) or (N, nv). Returns (m, m) or (N, m, m).
    #[pyo3(signature = (q, frame, reference = "local_world_aligned", *, task = "pose"))]
    fn osim_inertia_inverse<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
        task: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        let task = task_space::task_arg(task)?;
        let d = task.dim();
        self.eval().call(py, [("q", q)], &[d, d], move |m, work, [q], out| {
            task_space::with_osim(m, task, 0.0, |os| {
                let li = armdyn::osim_inertia_inverse(m, &mut work.data, os, q, &f, rf)?;
                task_space::write_task_matrix(task, li, out);
                Ok(())
            })
        })
    }

    /// The operational-space dynamics of a frame's task at (q, q̇), `Λ ẍ + μ + p = F` for
    /// `M q̈ + C q̇ + g = Jᵀ F` and ẍ = J q̈ + J̇ q̇ (the classical acceleration):
    ///
    ///     osim_inertia Λ, osim_inertia_inverse Λ⁻¹, mu μ = J̄ᵀ C q̇ − Λ J̇ q̇, p = J̄ᵀ g,
    ///     jbar J̄ = M⁻¹ Jᵀ Λ (nv × m), null_space N = 1 − J̄ J (nv × nv)
    ///
    /// as a dict of arrays (task rows linear first; `task`, `damping` as `osim_inertia`).
    /// q, qd: (nv,) or (N, nv); each array gets a leading N for a batch.
    #[pyo3(signature = (q, qd, frame, reference = "local_world_aligned", *, task = "pose", damping = 0.0))]
    fn operational_space<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &str,
        reference: &str,
        task: &str,
        damping: f64,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let (f, rf) = (task_space::frame_arg(&self.model, frame)?, task_space::reference_arg(reference)?);
        let task = task_space::task_arg(task)?;
        let nv = self.model.nv();
        let parts = task_space::operational_space_parts(task, nv);
        let width = parts.last().map_or(0, |(_, at, shape)| at + shape.iter().product::<usize>());
        let all = self.eval().call(py, [("q", q), ("qd", qd)], &[width], move |m, work, [q, qd], out| {
            task_space::with_osim(m, task, damping, |os| {
                let os = armdyn::operational_space(m, &mut work.data, os, q, qd, &f, rf)?;
                task_space::write_operational_space(task, nv, os, out);
                Ok(())
            })
        })?;
        let lead: Vec<usize> = all.getattr("shape")?.extract::<Vec<usize>>()?;
        let lead = &lead[..lead.len() - 1];
        let dict = pyo3::types::PyDict::new(py);
        for (key, at, shape) in parts {
            let size: usize = shape.iter().product();
            let slice = pyo3::types::PySlice::new(py, at as isize, (at + size) as isize, 1);
            let part = all.get_item((pyo3::types::PyEllipsis::get(py), slice))?;
            let full: Vec<usize> = lead.iter().copied().chain(shape).collect();
            dict.set_item(key, part.call_method1("reshape", (pyo3::types::PyTuple::new(py, full)?,))?)?;
        }
        Ok(dict)
    }

    /// The Euler–Lagrange route to the same quantities (independent of the recursive
    /// algorithms, slower: for checking). See `armdyn.Lagrange`.
    #[getter]
    fn lagrange(&self) -> crate::lagrange::PyLagrange {
        crate::lagrange::PyLagrange::new(self.model.clone())
    }

    /// Integrates the equation of motion in time; see `armdyn.Trajectory` and the stub for
    /// every option (the options of `armdyn simulate`).
    #[pyo3(signature = (
        *, duration = 5.0, dt = 1e-3, integrator = "rk4", q0 = None, qd0 = None, tau = None,
        tau_file = None, controller = None, setpoint = None, kp = None, kd = None,
        amplitude = None, frequency = None, phase = None, reference_file = None,
        torque_limits = false, max_tau = None, friction = "full", joint_limits = "stop",
        atol = 1e-8, rtol = 1e-8, max_state = 1e6, controller_model = None
    ))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        duration: f64,
        dt: f64,
        integrator: &str,
        q0: Option<&Bound<'py, PyAny>>,
        qd0: Option<&Bound<'py, PyAny>>,
        tau: Option<&Bound<'py, PyAny>>,
        tau_file: Option<&Bound<'py, PyAny>>,
        controller: Option<&str>,
        setpoint: Option<&Bound<'py, PyAny>>,
        kp: Option<&Bound<'py, PyAny>>,
        kd: Option<&Bound<'py, PyAny>>,
        amplitude: Option<&Bound<'py, PyAny>>,
        frequency: Option<&Bound<'py, PyAny>>,
        phase: Option<&Bound<'py, PyAny>>,
        reference_file: Option<&Bound<'py, PyAny>>,
        torque_limits: bool,
        max_tau: Option<&Bound<'py, PyAny>>,
        friction: &str,
        joint_limits: &str,
        atol: f64,
        rtol: f64,
        max_state: f64,
        controller_model: Option<PyRef<'py, PyModel>>,
    ) -> PyResult<crate::simulate::PyTrajectory> {
        let options = crate::simulate::Options {
            duration,
            dt,
            integrator,
            q0,
            qd0,
            tau,
            tau_file,
            controller,
            setpoint,
            kp,
            kd,
            amplitude,
            frequency,
            phase,
            reference_file,
            torque_limits,
            max_tau,
            friction,
            joint_limits,
            atol,
            rtol,
            max_state,
            controller_model: controller_model.map(|m| m.model.clone()),
        };
        crate::simulate::simulate(py, &self.model, options)
    }

    /// A 3-D page of the model at `q` (default: 0, or each joint's nearest limit): shows itself
    /// in a Jupyter notebook; `path` (or `View.save`) writes it as one HTML file.
    #[pyo3(signature = (q = None, *, path = None, title = None))]
    fn view(
        &self,
        py: Python<'_>,
        q: Option<&Bound<'_, PyAny>>,
        path: Option<&Bound<'_, PyAny>>,
        title: Option<String>,
    ) -> PyResult<crate::view::PyView> {
        crate::view::model_view(py, &self.model, q, path, title)
    }

    fn __repr__(&self) -> String {
        format!(
            "armdyn.Model('{}', nv={}, joints=[{}])",
            self.model.name,
            self.model.nv(),
            self.model.joint_names().join(", ")
        )
    }
}

/// `a[..., k, :, :]`: the k-th of the matrices stacked on the third axis from the end.
fn pick<'py>(py: Python<'py>, a: &Bound<'py, PyAny>, k: usize) -> PyResult<Bound<'py, PyAny>> {
    let full = pyo3::types::PySlice::full(py);
    a.get_item((pyo3::types::PyEllipsis::get(py), k, full.clone(), full))
}
