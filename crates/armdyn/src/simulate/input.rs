//! What drives the arm: open-loop torques and feedback controllers.

use super::actuation::Controls;
use super::series::{SplineReference, TorqueSeries};
use super::task_space::{TaskSpaceController, TaskSpaceWork};
use crate::algorithms::gravity::gravity_unchecked;
use crate::algorithms::rnea::{friction_unchecked, rnea_unchecked};
use crate::data::Data;
use crate::error::{Result, SimulationError};
use crate::model::Friction;
use crate::model::Model;
use nalgebra::DVector;

/// Diagonal feedback gains `K_p`, `K_d` (one entry per joint).
#[derive(Clone, Debug, PartialEq)]
pub struct Gains {
    /// Position gains (N·m/rad; for computed torque 1/s²).
    pub kp: Vec<f64>,
    /// Velocity gains (N·m·s/rad; for computed torque 1/s).
    pub kd: Vec<f64>,
}

impl Gains {
    /// The same `kp`, `kd` for each of `nv` joints.
    pub fn uniform(nv: usize, kp: f64, kd: f64) -> Self {
        Self { kp: vec![kp; nv], kd: vec![kd; nv] }
    }
}

/// A reference trajectory for [`Controller::ComputedTorque`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Reference {
    /// A constant position `q*` (q̇_ref = q̈_ref = 0).
    Setpoint(Vec<f64>),
    /// One sinusoid per joint, `q_ref = offset + amplitude · sin(2π frequency t + phase)`.
    Sinusoid {
        /// Centre of the motion (rad or m).
        offset: Vec<f64>,
        /// Amplitude (rad or m).
        amplitude: Vec<f64>,
        /// Frequency (Hz).
        frequency: Vec<f64>,
        /// Phase (rad).
        phase: Vec<f64>,
    },
    /// Samples from a CSV `t,q_<joint>...`, through a natural cubic spline.
    Spline(SplineReference),
    /// A Fourier-series excitation (for identification), see [`super::excitation`].
    Fourier(super::excitation::Fourier),
}

impl Reference {
    /// Writes `q_ref(t)`, `q̇_ref(t)`, `q̈_ref(t)`. Allocates nothing.
    pub fn eval(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        match self {
            Reference::Setpoint(s) => {
                q.copy_from_slice(s);
                qd.fill(0.0);
                qdd.fill(0.0);
            }
            Reference::Sinusoid { offset, amplitude, frequency, phase } => {
                for j in 0..q.len() {
                    let w = std::f64::consts::TAU * frequency[j];
                    let (s, c) = (w * t + phase[j]).sin_cos();
                    q[j] = offset[j] + amplitude[j] * s;
                    qd[j] = amplitude[j] * w * c;
                    qdd[j] = -amplitude[j] * w * w * s;
                }
            }
            Reference::Spline(r) => r.eval(t, q, qd, qdd),
            Reference::Fourier(f) => f.eval(t, q, qd, qdd),
        }
    }
}

/// A feedback law `τ = u(t, q, q̇)`.
///
/// # On a model with multi-dof joints (nq ≠ nv)
///
/// A floating base or a spherical joint has no position "q* − q": the position error is the
/// tangent vector `e = q* ⊖ q` ([`Model::difference`], Pinocchio's `difference`: the logarithm of
/// each joint's relative motion, nv entries; `q* − q` on the one-axis joints), and a setpoint is
/// a configuration (nq entries, unit quaternions):
///
/// ```text
/// PD:                τ = K_p (q* ⊖ q) − K_d q̇                          (gains nv)
/// PD + gravity:      τ = K_p (q* ⊖ q) − K_d q̇ + g(q)
/// computed torque:   τ = M (K_p (q* ⊖ q) − K_d q̇) + C q̇ + g + τ_friction   (a setpoint)
/// actuators:         each actuator on its one-axis joint (see Actuator)
/// ```
///
/// Every entry of τ is applied, a free-flyer's six too: there they are a wrench on the base from
/// the world (a fully actuated base, as Pinocchio's joint-space controllers would command it).
/// For the floating base of a legged robot or a free-flying arm, zero gains on the base's dofs
/// leave it unactuated under PD; PD + gravity and computed torque also hold the base against
/// gravity and the legs' reactions (g's and RNEA's base entries), so they are the fixed-base
/// idealisation, not a realisable law. The model's actuators act on one-axis joints only, so
/// [`Input::Actuators`] is the underactuated robot itself. Computed torque takes a setpoint only
/// (its sinusoid, spline and Fourier references are per-joint curves of nq = nv numbers), and
/// the task-space controller takes one-axis models only: both refuse such a model by name.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Controller {
    /// PD to a setpoint: `τ = K_p (q* − q) − K_d q̇`. Under gravity it settles with an offset.
    Pd {
        /// Gains (N·m/rad, N·m·s/rad).
        gains: Gains,
        /// The target position q*.
        setpoint: Vec<f64>,
    },
    /// PD plus gravity compensation: `τ = K_p (q* − q) − K_d q̇ + g(q)` (no offset at rest).
    PdGravity {
        /// Gains (N·m/rad, N·m·s/rad).
        gains: Gains,
        /// The target position q*.
        setpoint: Vec<f64>,
    },
    /// Computed torque (inverse dynamics control) with the simulated model itself:
    ///
    /// ```text
    /// e = q_ref − q,  ė = q̇_ref − q̇
    /// τ = M(q) (q̈_ref + K_d ė + K_p e) + C(q, q̇) q̇ + g(q) + τ_friction(q̇)
    /// ```
    /// computed by RNEA, with the friction of the simulation's [`Friction`] setting. With the
    /// exact model the error obeys `ë + K_d ė + K_p e = 0`; gains are then in 1/s² and 1/s
    /// (critically damped: `K_d = 2 √K_p`).
    ComputedTorque {
        /// Gains (1/s², 1/s).
        gains: Gains,
        /// The trajectory to track.
        reference: Reference,
    },
    /// Operational-space impedance control of a frame's pose, with a posture in the null space
    /// (see [`super::task_space`]):
    ///
    /// ```text
    /// τ = Jᵀ (Λ (ẍ_d + K_d ė + K_p e) + μ + p) + Nᵀ (K_p,n (q_n − q) − K_d,n q̇)
    /// ```
    TaskSpace(Box<TaskSpaceController>),
}

/// The joint torques applied to the arm.
#[derive(Clone, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum Input {
    /// No torque: the passive arm.
    #[default]
    Zero,
    /// A constant torque per joint.
    Constant(Vec<f64>),
    /// A torque time series (linear interpolation).
    Series(TorqueSeries),
    /// A feedback controller.
    Controller(Controller),
    /// The model's own actuators ([`Model::actuators`]) with these controls.
    Actuators(Controls),
}

/// Scratch buffers of the controllers, allocated once.
#[derive(Clone, Debug)]
pub(crate) struct InputWork {
    /// The reference position (nq: a configuration).
    q_ref: DVector<f64>,
    /// On a model with multi-dof joints: the position error `q_ref ⊖ q` (nv).
    error: DVector<f64>,
    qd_ref: DVector<f64>,
    qdd_cmd: DVector<f64>,
    /// The actuators' controls (one per actuator).
    pub(crate) ctrl: DVector<f64>,
    /// The task-space controller's workspace (for that controller only).
    pub(crate) task: Option<Box<TaskSpaceWork>>,
}

impl InputWork {
    pub(crate) fn new(model: &Model, input: &Input) -> Self {
        let nv = model.nv();
        let task = matches!(input, Input::Controller(Controller::TaskSpace(_)))
            .then(|| Box::new(TaskSpaceWork::new(model)));
        let ctrl = DVector::zeros(model.actuators().len());
        let error = DVector::zeros(if model.is_one_axis() { 0 } else { nv });
        Self {
            q_ref: DVector::zeros(model.nq()),
            error,
            qd_ref: DVector::zeros(nv),
            qdd_cmd: DVector::zeros(nv),
            ctrl,
            task,
        }
    }
}

fn check_len(what: &'static str, v: &[f64], nv: usize) -> Result<()> {
    if v.len() != nv {
        return Err(SimulationError::InputLength { what, got: v.len(), expected: nv }.into());
    }
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        return Err(SimulationError::InputNotFinite { what, index: k, value: v[k] }.into());
    }
    Ok(())
}

fn check_nv(what: &'static str, got: usize, nv: usize) -> Result<()> {
    if got != nv {
        return Err(SimulationError::InputJoints { what, got, expected: nv }.into());
    }
    Ok(())
}

fn check_gains(g: &Gains, nv: usize) -> Result<()> {
    check_len("kp", &g.kp, nv)?;
    check_len("kd", &g.kd, nv)
}

impl Input {
    /// Whether the torque depends on neither the time nor the state (zero or constant).
    pub(crate) fn is_constant(&self) -> bool {
        matches!(self, Input::Zero | Input::Constant(_))
    }

    /// Checks every vector against the model (length nv, finite entries; on a model with
    /// multi-dof joints a setpoint is a configuration of nq entries with unit quaternions, and
    /// computed torque's time-varying references and the task-space controller are refused, see
    /// [`Controller`]).
    ///
    /// # Errors
    /// [`Error::Simulation`](crate::Error::Simulation) naming the vector.
    pub fn check(&self, model: &Model) -> Result<()> {
        let nv = model.nv();
        // On a model with multi-dof joints a setpoint is a configuration (nq, unit quaternions),
        // and computed torque's other references and the task-space controller are refused naming
        // the first multi-dof joint (see the module docs).
        let multi = !model.is_one_axis();
        let setpoint = |s: &[f64]| -> Result<()> {
            if multi {
                Ok(model.check_configuration("setpoint", s)?)
            } else {
                check_len("setpoint", s, nv)
            }
        };
        let unsupported = |module: &'static str| -> Result<()> {
            let j = model.first_multi_dof_joint().expect("a multi-dof model");
            Err(crate::AlgorithmError::Unsupported { module, joint: j.name.clone(), kind: j.kind.as_str() }
                .into())
        };
        match self {
            Input::Zero => Ok(()),
            Input::Constant(tau) => check_len("tau", tau, nv),
            Input::Series(s) => check_nv("the torque series", s.nv(), nv),
            Input::Actuators(c) => c.check(model),
            Input::Controller(
                Controller::Pd { gains, setpoint: s } | Controller::PdGravity { gains, setpoint: s },
            ) => {
                check_gains(gains, nv)?;
                setpoint(s)
            }
            Input::Controller(Controller::ComputedTorque { reference, .. })
                if multi && !matches!(reference, Reference::Setpoint(_)) =>
            {
                unsupported(
                    "computed torque with a time-varying reference (a sinusoid, spline or Fourier series; use a setpoint)",
                )
            }
            Input::Controller(Controller::ComputedTorque { gains, reference }) => {
                check_gains(gains, nv)?;
                match reference {
                    Reference::Setpoint(s) => setpoint(s),
                    Reference::Sinusoid { offset, amplitude, frequency, phase } => {
                        check_len("offset", offset, nv)?;
                        check_len("amplitude", amplitude, nv)?;
                        check_len("frequency", frequency, nv)?;
                        check_len("phase", phase, nv)
                    }
                    Reference::Spline(r) => check_nv("the reference", r.nv(), nv),
                    Reference::Fourier(f) => check_nv("the excitation", f.nv(), nv),
                }
            }
            Input::Controller(Controller::TaskSpace(_)) if multi => unsupported("the task-space controller"),
            Input::Controller(Controller::TaskSpace(c)) => c.check(model),
        }
    }

    /// Writes the torque `τ(t, q, q̇)` into `tau`. Uses `data` for g(q) and RNEA; allocates
    /// nothing. Lengths are checked by [`Input::check`] at setup.
    ///
    /// # Errors
    /// The task-space controller's ([`TaskSpaceController::torque`]); with coupled joints the
    /// full-tree routes' (which the checks at setup rule out).
    pub(crate) fn torque(
        &self,
        model: &Model,
        data: &mut Data,
        work: &mut InputWork,
        friction: Friction,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        match self {
            Input::Zero => tau.fill(0.0),
            Input::Constant(c) => tau.copy_from_slice(c),
            Input::Series(s) => s.eval(t, tau),
            Input::Actuators(c) => {
                c.eval(t, work.ctrl.as_mut_slice());
                model.actuator_torque(work.ctrl.as_slice(), q, qd, tau);
            }
            Input::Controller(Controller::Pd { gains, setpoint }) => {
                pd(model, &mut work.error, gains, setpoint, q, qd, tau)
            }
            Input::Controller(Controller::PdGravity { gains, setpoint }) => {
                pd(model, &mut work.error, gains, setpoint, q, qd, tau);
                if model.is_coupled() {
                    crate::gravity(model, data, q)?; // (the full-tree route)
                } else {
                    gravity_unchecked(model, data, q);
                }
                for (t, g) in tau.iter_mut().zip(data.gravity_torque.iter()) {
                    *t += g;
                }
            }
            Input::Controller(Controller::ComputedTorque { gains, reference }) => {
                let InputWork { q_ref, error, qd_ref, qdd_cmd, .. } = work;
                reference.eval(t, q_ref.as_mut_slice(), qd_ref.as_mut_slice(), qdd_cmd.as_mut_slice());
                // q̈_cmd = q̈_ref + K_d (q̇_ref − q̇) + K_p (q_ref − q)   (q_ref ⊖ q on the manifold)
                if model.is_one_axis() {
                    for j in 0..q.len() {
                        qdd_cmd[j] += gains.kd[j] * (qd_ref[j] - qd[j]) + gains.kp[j] * (q_ref[j] - q[j]);
                    }
                } else {
                    model.difference_unchecked(q, q_ref.as_slice(), error.as_mut_slice());
                    for j in 0..qd.len() {
                        qdd_cmd[j] += gains.kd[j] * (qd_ref[j] - qd[j]) + gains.kp[j] * error[j];
                    }
                }
                // τ = RNEA(q, q̇, q̈_cmd) + τ_friction(q̇)
                if model.is_coupled() {
                    crate::rnea(model, data, q, qd, qdd_cmd.as_slice(), Friction::None)?; // (the full-tree route)
                    crate::friction_torque(model, data, qd, friction)?;
                } else {
                    rnea_unchecked(model, data, q, qd, qdd_cmd.as_slice());
                    friction_unchecked(model, data, qd, friction);
                }
                for j in 0..qd.len() {
                    tau[j] = data.tau[j] + data.friction_torque[j];
                }
            }
            Input::Controller(Controller::TaskSpace(c)) => {
                let task = work.task.get_or_insert_with(|| Box::new(TaskSpaceWork::new(model)));
                c.torque(model, data, task, friction, t, q, qd, tau)?;
            }
        }
        Ok(())
    }
}

/// `τ = K_p (q* − q) − K_d q̇` (`K_p (q* ⊖ q) − K_d q̇` on a model with multi-dof joints, the
/// error in `error`).
#[inline]
fn pd(
    model: &Model,
    error: &mut DVector<f64>,
    gains: &Gains,
    setpoint: &[f64],
    q: &[f64],
    qd: &[f64],
    tau: &mut [f64],
) {
    if model.is_one_axis() {
        for j in 0..q.len() {
            tau[j] = gains.kp[j] * (setpoint[j] - q[j]) - gains.kd[j] * qd[j];
        }
        return;
    }
    model.difference_unchecked(q, setpoint, error.as_mut_slice());
    for j in 0..qd.len() {
        tau[j] = gains.kp[j] * error[j] - gains.kd[j] * qd[j];
    }
}
