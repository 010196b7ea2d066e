//! `Model.simulate(...)` and its result, `armdyn.Trajectory`: the options of `armdyn simulate`
//! (crates/armdyn-cli/src/simulate.rs) as keywords, mapped onto `armdyn::simulate`.
//!
//! ```text
//! q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − τ_f(q̇) − g(q)),   τ = input(t, q, q̇)
//! ```
//! The run is collected in memory (at most [`MAX_ROWS`] samples) with the GIL released.
//!
//! With `controller_model`, the controller is a sampled-data one that computes with another
//! model than the simulated plant (a controller that does not know the payload, say): see
//! [`run_sampled`].

use crate::args::{joint_vector, parse_friction, path_arg as path};
use crate::arrays::{any_vector, entries, extract, owned_array};
use crate::errors::{invalid, value_error, SimulationError};
use armdyn::simulate::{
    effort_limits, output_intervals, Controller, Gains, Input, Integrator, JointLimits, Reference, Settings,
    Simulator, SplineReference, Stats, TorqueSeries, Trajectory,
};
use armdyn::{Data, Friction, Model};
use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;
use std::sync::Arc;

/// The most samples one run may return (the CLI streams up to 1e8 rows to a file; in memory a
/// 7-joint arm's 1e7 samples take 2 GB).
pub const MAX_ROWS: u64 = 10_000_000;

// `Trajectory.to_html`'s default `max_frames` (a literal, for its Python signature) is the viewer's.
const _: () = assert!(armdyn_view::MAX_FRAMES == 1000);

/// The keyword arguments of `Model.simulate`.
pub struct Options<'a, 'py> {
    pub duration: f64,
    pub dt: f64,
    pub integrator: &'a str,
    pub q0: Option<&'a Bound<'py, PyAny>>,
    pub qd0: Option<&'a Bound<'py, PyAny>>,
    pub tau: Option<&'a Bound<'py, PyAny>>,
    pub tau_file: Option<&'a Bound<'py, PyAny>>,
    pub controller: Option<&'a str>,
    pub setpoint: Option<&'a Bound<'py, PyAny>>,
    pub kp: Option<&'a Bound<'py, PyAny>>,
    pub kd: Option<&'a Bound<'py, PyAny>>,
    pub amplitude: Option<&'a Bound<'py, PyAny>>,
    pub frequency: Option<&'a Bound<'py, PyAny>>,
    pub phase: Option<&'a Bound<'py, PyAny>>,
    pub reference_file: Option<&'a Bound<'py, PyAny>>,
    pub torque_limits: bool,
    pub max_tau: Option<&'a Bound<'py, PyAny>>,
    pub friction: &'a str,
    pub joint_limits: &'a str,
    pub atol: f64,
    pub rtol: f64,
    pub max_state: f64,
    /// The model the controller computes with, when it is not the simulated one.
    pub controller_model: Option<std::sync::Arc<Model>>,
}

/// One value for every joint, or one per joint.
fn per_joint(name: &str, obj: Option<&Bound<'_, PyAny>>, default: f64, model: &Model) -> PyResult<Vec<f64>> {
    let Some(obj) = obj else { return Ok(vec![default; model.nv()]) };
    let a = extract(name, obj)?;
    match a.shape() {
        [] | [1] => {
            let x = entries(&a)[0];
            if !x.is_finite() {
                return Err(invalid(format!("{name} = {x}: it must be finite")));
            }
            Ok(vec![x; model.nv()])
        }
        _ => joint_vector(name, obj, model),
    }
}

/// `kp`/`kd`: as [`per_joint`], except that on a model with multi-dof joints one number is every
/// one-axis joint's gain and the multi-dof joints' velocity coordinates get 0 (as the CLI's).
fn gains(name: &str, obj: Option<&Bound<'_, PyAny>>, default: f64, model: &Model) -> PyResult<Vec<f64>> {
    let scalar = match obj {
        None => true,
        Some(o) => matches!(extract(name, o)?.shape(), [] | [1]),
    };
    let mut out = per_joint(name, obj, default, model)?;
    if scalar && !model.is_one_axis() {
        for j in model.joints().iter().filter(|j| !j.kind.is_one_axis()) {
            out[j.idx_v..j.idx_v + j.kind.nv()].fill(0.0);
        }
    }
    Ok(out)
}

/// The input torque: zero, constant, a CSV series, or a controller (as the CLI's `build_input`).
fn input(o: &Options<'_, '_>, model: &Model, q0: &[f64]) -> PyResult<Input> {
    let Some(kind) = o.controller else {
        let controller_only = [
            ("setpoint", o.setpoint.is_some()),
            ("kp", o.kp.is_some()),
            ("kd", o.kd.is_some()),
            ("amplitude", o.amplitude.is_some()),
            ("frequency", o.frequency.is_some()),
            ("phase", o.phase.is_some()),
            ("reference_file", o.reference_file.is_some()),
        ];
        if let Some((name, _)) = controller_only.iter().find(|(_, given)| *given) {
            return Err(invalid(format!("{name} needs controller='pd', 'pd-gravity' or 'computed-torque'")));
        }
        return match (o.tau, o.tau_file) {
            (Some(_), Some(_)) => Err(invalid("give tau or tau_file, not both")),
            (Some(tau), None) => Ok(Input::Constant(joint_vector("tau", tau, model)?)),
            (None, Some(f)) => Ok(Input::Series(
                TorqueSeries::from_csv_file(&path("tau_file", f)?, model).map_err(value_error)?,
            )),
            (None, None) => Ok(Input::Zero),
        };
    };
    if o.tau.is_some() || o.tau_file.is_some() {
        return Err(invalid("give a controller or tau/tau_file, not both"));
    }
    let setpoint = match o.setpoint {
        Some(s) if model.is_one_axis() => joint_vector("setpoint", s, model)?,
        // a configuration of nq entries, checked (length, finite, unit quaternions) by the simulator
        Some(s) => any_vector("setpoint", s)?,
        None => q0.to_vec(),
    };
    let gains = Gains { kp: gains("kp", o.kp, 100.0, model)?, kd: gains("kd", o.kd, 20.0, model)? };
    let sinusoid = o.amplitude.is_some() || o.frequency.is_some() || o.phase.is_some();
    let kind = kind.replace('_', "-");
    if kind != "computed-torque" && (sinusoid || o.reference_file.is_some()) {
        return Err(invalid("amplitude/frequency/phase/reference_file are for controller='computed-torque'"));
    }
    Ok(Input::Controller(match kind.as_str() {
        "pd" => Controller::Pd { gains, setpoint },
        "pd-gravity" => Controller::PdGravity { gains, setpoint },
        "computed-torque" => {
            let reference = match (o.reference_file, sinusoid) {
                (Some(_), true) => {
                    return Err(invalid("give reference_file or amplitude/frequency, not both"))
                }
                (Some(f), false) => Reference::Spline(
                    SplineReference::from_csv_file(&path("reference_file", f)?, model)
                        .map_err(value_error)?,
                ),
                (None, true) => {
                    let (Some(a), Some(f)) = (o.amplitude, o.frequency) else {
                        return Err(invalid("a sinusoidal reference needs both amplitude and frequency"));
                    };
                    Reference::Sinusoid {
                        offset: setpoint,
                        amplitude: per_joint("amplitude", Some(a), 0.0, model)?,
                        frequency: per_joint("frequency", Some(f), 0.0, model)?,
                        phase: per_joint("phase", o.phase, 0.0, model)?,
                    }
                }
                (None, false) => Reference::Setpoint(setpoint),
            };
            Controller::ComputedTorque { gains, reference }
        }
        other => {
            return Err(invalid(format!(
                "unknown controller '{other}' (known: pd, pd-gravity, computed-torque)"
            )))
        }
    }))
}

/// Runs `Model.simulate`.
pub fn simulate(py: Python<'_>, model: &Arc<Model>, o: Options<'_, '_>) -> PyResult<PyTrajectory> {
    let n = model.nv();
    for (what, v) in [("duration", o.duration), ("dt", o.dt)] {
        if !v.is_finite() || v <= 0.0 {
            return Err(invalid(format!("{what} = {v} must be a finite number > 0")));
        }
    }
    let rows = output_intervals(o.duration, o.dt) + 1;
    if rows > MAX_ROWS {
        return Err(invalid(format!(
            "duration / dt gives {rows} samples, more than {MAX_ROWS}: use a larger dt (for dopri5 dt is only the output interval)"
        )));
    }
    let q0 = match o.q0 {
        Some(q) if model.is_one_axis() => joint_vector("q0", q, model)?,
        // nq entries, checked (length, finite, unit quaternions) by Simulator::new, naming q0
        Some(q) => any_vector("q0", q)?,
        // as the CLI: 0.5 rad (or m) for every joint, or its nearest limit
        None => armdyn::simulate::default_start(model),
    };
    let qd0 = match o.qd0 {
        Some(q) => joint_vector("qd0", q, model)?,
        None => vec![0.0; n],
    };
    let integrator: Integrator = o.integrator.replace('_', "-").parse().map_err(value_error)?;
    let joint_limits = match o.joint_limits {
        "stop" => JointLimits::InelasticStop,
        "ignore" => JointLimits::Ignore,
        other => return Err(invalid(format!("unknown joint_limits '{other}' (known: stop, ignore)"))),
    };
    let torque_limits = match (o.torque_limits, o.max_tau) {
        (true, Some(_)) => return Err(invalid("give torque_limits=True or max_tau, not both")),
        (true, None) => Some(effort_limits(model)),
        (false, Some(m)) => Some(per_joint("max_tau", Some(m), 0.0, model)?),
        (false, None) => None,
    };
    let settings = Settings {
        integrator,
        dt: o.dt,
        friction: parse_friction(o.friction)?,
        atol: o.atol,
        rtol: o.rtol,
        joint_limits,
        torque_limits,
        max_state: o.max_state,
        wrench: None,
    };
    let input = input(&o, model, &q0)?;
    let reference = reference_of(&input);
    let duration = o.duration;
    let (trajectory, stats, result) = match &o.controller_model {
        None => {
            let mut sim = Simulator::new(model, settings, input, &q0, &qd0).map_err(value_error)?;
            let (trajectory, result) = py.detach(|| sim.run_collect(duration));
            (trajectory, sim.stats(), result.map(|_| ()))
        }
        Some(controller_model) => {
            let Input::Controller(controller) = &input else {
                return Err(invalid(
                    "controller_model needs controller='pd', 'pd-gravity' or 'computed-torque'",
                ));
            };
            if !model.is_one_axis() {
                return Err(invalid(
                    "controller_model takes models of one-axis joints only (its error q_ref − q has one \
                     coordinate per joint); the simulated model has multi-dof joints",
                ));
            }
            if controller_model.joint_names() != model.joint_names() {
                return Err(invalid(format!(
                    "controller_model has joints [{}], but the simulated model has [{}]",
                    controller_model.joint_names().join(", "),
                    model.joint_names().join(", ")
                )));
            }
            // The setup errors of Simulator::new (q0 outside the limits, bad settings, the
            // input's, what a model with multi-dof joints does not offer) as a ValueError
            // before the run, as without controller_model.
            Simulator::new(model, settings.clone(), input.clone(), &q0, &qd0).map_err(value_error)?;
            if duration > 0.0 && o.dt > duration * (1.0 + 1e-9) {
                return Err(invalid(format!(
                    "dt = {} s is longer than the duration {duration} s: give dt ≤ duration",
                    o.dt
                )));
            }
            py.detach(|| run_sampled(model, controller_model, controller, &settings, &q0, &qd0, duration))
        }
    };
    let q_ref = reference.map(|r| reference_positions(&r, &trajectory.t, model.nq(), model.nv()));
    let rows = trajectory.len();
    let mut out = PyTrajectory::new(py, model, trajectory, stats)?;
    if let Some(v) = q_ref {
        out.q_ref = Some(owned_array(py, vec![rows, model.nq()], v)?.unbind());
    }
    match result {
        Ok(_) => Ok(out),
        Err(e) => {
            let err = SimulationError::new_err(e.to_string());
            err.value(py).setattr("trajectory", Py::new(py, out)?)?;
            Err(err)
        }
    }
}

/// The reference a controller tracks: the setpoint of PD and PD + gravity, the reference of
/// computed torque; `None` for an input that is not a controller.
fn reference_of(input: &Input) -> Option<Reference> {
    match input {
        Input::Controller(Controller::Pd { setpoint, .. } | Controller::PdGravity { setpoint, .. }) => {
            Some(Reference::Setpoint(setpoint.clone()))
        }
        Input::Controller(Controller::ComputedTorque { reference, .. }) => Some(reference.clone()),
        _ => None,
    }
}

/// `q_ref(t)` at every time of `t`, row-major `(len(t), nq)` (nq = nv on a one-axis model; a
/// multi-dof model's reference is a setpoint configuration).
fn reference_positions(reference: &Reference, t: &[f64], nq: usize, nv: usize) -> Vec<f64> {
    let (mut q, mut qd, mut qdd) = (vec![0.0; nq], vec![0.0; nv], vec![0.0; nv]);
    let mut out = Vec::with_capacity(t.len() * nq);
    for &tk in t {
        reference.eval(tk, &mut q, &mut qd, &mut qdd);
        out.extend_from_slice(&q);
    }
    out
}

/// A controller evaluated on its own model (not the plant's), as a digital controller runs.
struct SampledController<'a> {
    model: &'a Model,
    data: Data,
    controller: &'a Controller,
    friction: Friction,
    torque_limits: Option<&'a [f64]>,
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    qdd_cmd: Vec<f64>,
    /// The task-space controller's workspace, made on first use.
    task: Option<armdyn::simulate::task_space::TaskSpaceWork>,
}

impl SampledController<'_> {
    /// Writes the torque at time t and state (q, q̇), computed with the controller's model:
    ///
    /// ```text
    /// pd               τ = Kp (q* − q) − Kd q̇
    /// pd-gravity       τ = Kp (q* − q) − Kd q̇ + ĝ(q)
    /// computed-torque  τ = M̂ (q̈_ref + Kd ė + Kp e) + Ĉ q̇ + ĝ + τ̂_f,   e = q_ref − q
    /// ```
    /// (hats: the controller's model), then clamps it to the torque limits.
    fn torque(&mut self, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64]) -> armdyn::Result<()> {
        match self.controller {
            Controller::Pd { gains, setpoint } | Controller::PdGravity { gains, setpoint } => {
                for j in 0..tau.len() {
                    tau[j] = gains.kp[j] * (setpoint[j] - q[j]) - gains.kd[j] * qd[j];
                }
                if matches!(self.controller, Controller::PdGravity { .. }) {
                    let g = armdyn::gravity(self.model, &mut self.data, q)?;
                    for j in 0..tau.len() {
                        tau[j] += g[j];
                    }
                }
            }
            Controller::ComputedTorque { gains, reference } => {
                reference.eval(t, &mut self.q_ref, &mut self.qd_ref, &mut self.qdd_cmd);
                for j in 0..tau.len() {
                    self.qdd_cmd[j] +=
                        gains.kd[j] * (self.qd_ref[j] - qd[j]) + gains.kp[j] * (self.q_ref[j] - q[j]);
                }
                let id = armdyn::rnea(self.model, &mut self.data, q, qd, &self.qdd_cmd, self.friction)?;
                tau.copy_from_slice(id.as_slice());
            }
            Controller::TaskSpace(c) => {
                let model = self.model;
                let work =
                    self.task.get_or_insert_with(|| armdyn::simulate::task_space::TaskSpaceWork::new(model));
                c.torque(model, &mut self.data, work, self.friction, t, q, qd, tau)?;
            }
            other => {
                let controller = format!("{other:?}");
                let by = "the sampled-data simulation";
                return Err(armdyn::error::SimulationError::ControllerUnsupported { controller, by }.into());
            }
        }
        if let Some(limits) = self.torque_limits {
            for (x, l) in tau.iter_mut().zip(limits) {
                *x = x.clamp(-l, *l);
            }
        }
        Ok(())
    }
}

/// Simulates `plant` under a sampled-data controller that computes with `controller_model`:
/// at each output time t_k = k dt the torque τ_k is computed from the state, then held
/// constant (zero-order hold) while the plant is integrated to t_{k+1} with the settings'
/// method. Row k of the trajectory holds τ_k; the works add up over the intervals.
///
/// Returns the samples up to a failure, the counters and the failure, if any.
fn run_sampled(
    plant: &Model,
    controller_model: &Model,
    controller: &Controller,
    settings: &Settings,
    q0: &[f64],
    qd0: &[f64],
    duration: f64,
) -> (Trajectory, Stats, armdyn::Result<()>) {
    let n = plant.nv();
    let mut ctl = SampledController {
        model: controller_model,
        data: Data::new(controller_model),
        controller,
        friction: settings.friction,
        torque_limits: settings.torque_limits.as_deref(),
        q_ref: vec![0.0; n],
        qd_ref: vec![0.0; n],
        qdd_cmd: vec![0.0; n],
        task: None,
    };
    let interval = Settings { torque_limits: None, ..settings.clone() };
    let mut trajectory = Trajectory::new(n);
    let mut stats = Stats::default();
    let (mut q, mut qd, mut tau) = (q0.to_vec(), qd0.to_vec(), vec![0.0; n]);
    let mut work = [0.0; 3]; // actuator, friction, impact (J)
    let push =
        |tr: &mut Trajectory, t: f64, q: &[f64], qd: &[f64], tau: &[f64], e: (f64, f64), w: [f64; 3]| {
            tr.t.push(t);
            tr.q.extend_from_slice(q);
            tr.qd.extend_from_slice(qd);
            tr.tau.extend_from_slice(tau);
            tr.kinetic_energy.push(e.0);
            tr.potential_energy.push(e.1);
            tr.actuator_work.push(w[0]);
            tr.friction_work.push(w[1]);
            tr.impact_work.push(w[2]);
        };
    let result = || -> armdyn::Result<()> {
        let mut data = Data::new(plant);
        ctl.torque(0.0, &q, &qd, &mut tau)?;
        let energies = (
            armdyn::kinetic_energy(plant, &mut data, &q, &qd)?,
            armdyn::potential_energy(plant, &mut data, &q)?,
        );
        push(&mut trajectory, 0.0, &q, &qd, &tau, energies, work);
        let intervals = output_intervals(duration, settings.dt);
        let mut t = 0.0;
        for k in 1..=intervals {
            let t_end = if k == intervals { duration } else { k as f64 * settings.dt };
            let mut sim = Simulator::new(plant, interval.clone(), Input::Constant(tau.clone()), &q, &qd)?;
            let advanced = sim.advance_to(t_end - t);
            stats = stats_sum(stats, sim.stats());
            advanced.map_err(|e| {
                armdyn::Error::from(armdyn::error::SimulationError::ControlInterval {
                    interval: k,
                    from: t,
                    to: t_end,
                    cause: Box::new(e),
                })
            })?;
            let s = sim.sample()?;
            q.copy_from_slice(s.q);
            qd.copy_from_slice(s.qd);
            let energies = (s.kinetic_energy, s.potential_energy);
            for (w, dw) in work.iter_mut().zip([s.actuator_work, s.friction_work, s.impact_work]) {
                *w += dw;
            }
            t = t_end;
            ctl.torque(t, &q, &qd, &mut tau)?;
            push(&mut trajectory, t, &q, &qd, &tau, energies, work);
        }
        Ok(())
    }();
    let result = match result {
        Err(e) if !matches!(e, armdyn::Error::Simulation(_)) => {
            Err(armdyn::Error::from(armdyn::error::SimulationError::ControllerStopped { cause: Box::new(e) }))
        }
        r => r,
    };
    (trajectory, stats, result)
}

/// The counters of two runs added.
fn stats_sum(a: Stats, b: Stats) -> Stats {
    Stats {
        steps: a.steps + b.steps,
        rejected: a.rejected + b.rejected,
        evaluations: a.evaluations + b.evaluations,
        held_evaluations: a.held_evaluations + b.held_evaluations,
        limit_stops: a.limit_stops + b.limit_stops,
    }
}

/// The samples of a simulation, from t = 0 every `dt` (the last interval may be shorter so the
/// run ends exactly at `duration`): numpy arrays with one row per sample.
#[pyclass(name = "Trajectory", module = "armdyn", frozen)]
pub struct PyTrajectory {
    /// Sample times (s), shape (T,).
    #[pyo3(get)]
    t: Py<PyAny>,
    /// Configurations, shape (T, nq) (nq = nv on a model of one-axis joints; see `q_names`).
    #[pyo3(get)]
    q: Py<PyAny>,
    /// Joint velocities, shape (T, nv).
    #[pyo3(get)]
    qd: Py<PyAny>,
    /// The torque applied at each sample's state, shape (T, nv).
    #[pyo3(get)]
    tau: Py<PyAny>,
    /// Kinetic energy T (J), shape (T,).
    #[pyo3(get)]
    kinetic_energy: Py<PyAny>,
    /// Potential energy P (J), shape (T,).
    #[pyo3(get)]
    potential_energy: Py<PyAny>,
    /// Mechanical energy E = T + P (J), shape (T,).
    #[pyo3(get)]
    energy: Py<PyAny>,
    /// Work done by the applied torques since t = 0, ∫ q̇ᵀ τ dt (J), shape (T,).
    #[pyo3(get)]
    actuator_work: Py<PyAny>,
    /// Energy dissipated by friction since t = 0, ∫ q̇ᵀ τ_f dt (J), shape (T,).
    #[pyo3(get)]
    friction_work: Py<PyAny>,
    /// Energy removed by the joint-limit stops since t = 0 (J), shape (T,): with it the balance
    /// closes, E(t) − E(0) = actuator_work − friction_work − impact_work.
    #[pyo3(get)]
    impact_work: Py<PyAny>,
    /// The position a controller tracks at each sample (its setpoint, or the computed-torque
    /// reference q_ref(t)), shape (T, nv); `None` without a controller.
    #[pyo3(get)]
    q_ref: Option<Py<PyAny>>,
    /// The joint names (the columns of q, qd, tau on a model of one-axis joints).
    #[pyo3(get)]
    joint_names: Vec<String>,
    /// The names of q's nq columns: a one-axis joint's name, `joint.c` for each coordinate of a
    /// multi-dof joint (a free-flyer's `x y z qx qy qz qw`, a spherical joint's `qx qy qz qw`, a
    /// planar joint's `x y cos sin`), as the CLI's CSV headers.
    #[pyo3(get)]
    q_names: Vec<String>,
    /// The names of qd's nv columns (a free-flyer's `vx vy vz wx wy wz`, base frame).
    #[pyo3(get)]
    qd_names: Vec<String>,
    /// The names of tau's nv columns (a free-flyer's `fx fy fz nx ny nz`).
    #[pyo3(get)]
    tau_names: Vec<String>,
    /// Accepted steps.
    #[pyo3(get)]
    steps: u64,
    /// Rejected steps (dopri5).
    #[pyo3(get)]
    rejected: u64,
    /// Evaluations of forward dynamics.
    #[pyo3(get)]
    evaluations: u64,
    /// Inelastic joint-limit stops.
    #[pyo3(get)]
    limit_stops: u64,
    len: usize,
    /// The simulated model, for the 3-D page.
    model: Arc<Model>,
}

impl PyTrajectory {
    fn new(
        py: Python<'_>,
        model: &Arc<Model>,
        tr: Trajectory,
        stats: armdyn::simulate::Stats,
    ) -> PyResult<Self> {
        let (len, nq, nv) = (tr.len(), tr.nq, tr.nv);
        let energy: Vec<f64> = (0..len).map(|r| tr.energy(r)).collect();
        let rows = |v: Vec<f64>, width: usize| owned_array(py, vec![len, width], v).map(Bound::unbind);
        let column = |v: Vec<f64>| owned_array(py, vec![len], v).map(Bound::unbind);
        let [q_names, qd_names, tau_names] = armdyn::simulate::coordinate_names(model);
        Ok(Self {
            t: column(tr.t)?,
            q: rows(tr.q, nq)?,
            qd: rows(tr.qd, nv)?,
            tau: rows(tr.tau, nv)?,
            kinetic_energy: column(tr.kinetic_energy)?,
            potential_energy: column(tr.potential_energy)?,
            energy: column(energy)?,
            actuator_work: column(tr.actuator_work)?,
            friction_work: column(tr.friction_work)?,
            impact_work: column(tr.impact_work)?,
            q_ref: None,
            joint_names: model.joint_names().into_iter().map(String::from).collect(),
            q_names,
            qd_names,
            tau_names,
            steps: stats.steps,
            rejected: stats.rejected,
            evaluations: stats.evaluations,
            limit_stops: stats.limit_stops,
            len,
            model: Arc::clone(model),
        })
    }
}

impl PyTrajectory {
    fn arrays<'a, 'py>(&'a self, py: Python<'py>) -> crate::view::TrajectoryArrays<'a, 'py>
    where
        'py: 'a,
    {
        crate::view::TrajectoryArrays {
            t: self.t.bind(py),
            q: self.q.bind(py),
            qd: self.qd.bind(py),
            tau: self.tau.bind(py),
            kinetic_energy: self.kinetic_energy.bind(py),
            potential_energy: self.potential_energy.bind(py),
        }
    }
}

#[pymethods]
impl PyTrajectory {
    /// The number of samples T.
    fn __len__(&self) -> usize {
        self.len
    }

    /// Writes the 3-D page of the run to `path`: one HTML file that opens in a browser (see
    /// `armdyn view`); at most `max_frames` evenly spaced samples are shown.
    #[pyo3(signature = (path, *, title = None, max_frames = 1000))]
    fn to_html(
        &self,
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        title: Option<String>,
        max_frames: usize,
    ) -> PyResult<()> {
        let page = crate::view::trajectory_page(py, &self.model, &self.arrays(py), title, max_frames, true)?;
        crate::view::write(py, &page, path)
    }

    /// The 3-D page of the run for a Jupyter notebook (in an `<iframe srcdoc>`).
    fn _repr_html_(&self, py: Python<'_>) -> PyResult<String> {
        let page = crate::view::trajectory_page(
            py,
            &self.model,
            &self.arrays(py),
            None,
            armdyn_view::MAX_FRAMES,
            false,
        )?;
        Ok(crate::view::notebook_html(&page))
    }

    fn __repr__(&self) -> String {
        format!(
            "armdyn.Trajectory({} samples, {} joints, {} steps, {} evaluations)",
            self.len,
            self.joint_names.len(),
            self.steps,
            self.evaluations
        )
    }
}
