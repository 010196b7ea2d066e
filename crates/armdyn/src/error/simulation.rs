//! Why a simulation could not start or stopped: [`SimulationError`], carried by
//! [`Error::Simulation`](super::Error::Simulation).

use thiserror::Error;

use super::Error as ArmdynError;

/// What a setting must be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Requirement {
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
}

impl std::fmt::Display for Requirement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Requirement::Positive => "finite and > 0",
            Requirement::NonNegative => "finite and ≥ 0",
        })
    }
}

/// An output column of a sample, checked by the divergence guard.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum OutputQuantity {
    /// The applied torque of a joint.
    Torque {
        /// The joint.
        joint: String,
    },
    /// The kinetic energy.
    KineticEnergy,
    /// The potential energy.
    PotentialEnergy,
    /// The accumulated work of the applied torques.
    ActuatorWork,
    /// The accumulated work of friction.
    FrictionWork,
}

impl std::fmt::Display for OutputQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OutputQuantity::Torque { joint } => write!(f, "tau of joint '{joint}'"),
            OutputQuantity::KineticEnergy => f.write_str("the kinetic energy"),
            OutputQuantity::PotentialEnergy => f.write_str("the potential energy"),
            OutputQuantity::ActuatorWork => f.write_str("the work of the torques"),
            OutputQuantity::FrictionWork => f.write_str("the work of friction"),
        }
    }
}

/// How a state entry left the admissible range.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Divergence {
    /// Past the guard's bound ([`crate::simulate::Settings::max_state`]).
    ExceedsBound(f64),
    /// NaN or infinite after a step.
    NotFinite,
    /// NaN or infinite in a stage of the integrator (met by forward dynamics).
    NotFiniteInStage,
}

/// A simulation that could not start (bad settings or inputs) or stopped (divergence, a
/// singular mass matrix, a solver failure); each variant names step, time, joint and value
/// where they are known.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SimulationError {
    /// An integrator name that names none.
    #[error("unknown integrator '{name}' (known: euler, semi-implicit-euler, rk4, dopri5, implicit-euler)")]
    UnknownIntegrator {
        /// The name given.
        name: String,
    },
    /// A setting or argument that is not finite and in range.
    #[error("{name} = {value} must be {requirement}")]
    Setting {
        /// The setting (`dt`, `max_state`, `atol`, `rtol`, `duration`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        requirement: Requirement,
    },
    /// An output interval longer than the run.
    #[error(
        "dt = {dt} s is longer than the duration {duration} s: no output interval fits; give dt ≤ duration"
    )]
    DtLongerThanDuration {
        /// The output interval (s).
        dt: f64,
        /// The duration (s).
        duration: f64,
    },
    /// A negative or NaN torque limit.
    #[error("torque limit {value} of joint '{joint}' must be ≥ 0")]
    TorqueLimit {
        /// The joint.
        joint: String,
        /// The limit given.
        value: f64,
    },
    /// An initial position outside the joint's limits (with inelastic stops).
    #[error("q0 = {q0} of joint '{joint}' is outside its limits [{lower}, {upper}]")]
    OutsideLimits {
        /// The joint.
        joint: String,
        /// The initial position.
        q0: f64,
        /// The lower limit (−∞ if none).
        lower: f64,
        /// The upper limit (+∞ if none).
        upper: f64,
    },
    /// An input vector of the wrong length.
    #[error("{what} has {got} entries, but the model has {expected} joints")]
    InputLength {
        /// The input (`tau`, `kp`, `setpoint`, ...).
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of joints.
        expected: usize,
    },
    /// An input entry that is not finite.
    #[error("{what}[{index}] = {value} is not finite")]
    InputNotFinite {
        /// The input.
        what: &'static str,
        /// The entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Controls for another number of actuators than the model has.
    #[error("{what} has {got} entries, but the model has {expected} actuators")]
    ControlCount {
        /// The controls (`ctrl`, `the control series`).
        what: &'static str,
        /// Entries given.
        got: usize,
        /// The model's actuators.
        expected: usize,
    },
    /// The actuators as the input of a model without any.
    #[error("the model has no actuators (an MJCF <actuator> section) to drive it")]
    NoActuators,
    /// A series or reference for another number of joints.
    #[error("{what} has {got} joints, but the model has {expected}")]
    InputJoints {
        /// The input (`the torque series`, `the reference`, `the excitation`).
        what: &'static str,
        /// Its joints.
        got: usize,
        /// The model's joints.
        expected: usize,
    },
    /// A setting the batch simulator does not offer (it steps fixed-step Euler or RK4 with
    /// constant torques and no joint limits; use `Simulator` for the others).
    #[error("the batch simulator does not support {what}: use Simulator for it")]
    BatchUnsupported {
        /// The unsupported setting, e.g. "joint_limits = InelasticStop".
        what: &'static str,
    },
    /// A controller that a simulation route does not offer.
    #[error("{by} does not support the controller {controller}")]
    ControllerUnsupported {
        /// The controller (its `Debug` name).
        controller: String,
        /// The route (e.g. "the sampled-data simulation").
        by: &'static str,
    },
    /// An external wrench on a frame that no joint moves (the fixed base): it would do nothing.
    #[error("the wrench's frame '{frame}' is on the fixed base '{base}', which no joint moves: name a moving link")]
    WrenchOnFixedBase {
        /// The frame named.
        frame: String,
        /// The model's base link.
        base: String,
    },
    /// A target time before the current time, or not finite.
    #[error("cannot advance from t = {from} s to t = {to} s")]
    CannotAdvance {
        /// The current time (s).
        from: f64,
        /// The target time (s).
        to: f64,
    },
    /// A joint's position or velocity diverged.
    #[error(
        "simulation diverged at step {step} (t = {t:.6} s): joint '{joint}' has {}",
        diverged_words(quantity, *value, cause)
    )]
    Diverged {
        /// The step at which it was found.
        step: u64,
        /// The time (s).
        t: f64,
        /// The joint.
        joint: String,
        /// `q`, `qd` (after a step) or the forward-dynamics argument (in a stage).
        quantity: &'static str,
        /// The value.
        value: f64,
        /// How it diverged.
        cause: Divergence,
    },
    /// An output column of a sample (torque, energy, work) is not finite.
    #[error("simulation diverged at step {step} (t = {t:.6} s): {quantity} is {value}, which is not finite")]
    OutputDiverged {
        /// The step.
        step: u64,
        /// The time (s).
        t: f64,
        /// The column.
        quantity: OutputQuantity,
        /// The value.
        value: f64,
    },
    /// Forward dynamics failed during a step (a singular mass matrix).
    #[error("simulation stopped at step {step} (t = {t:.6} s): {cause}")]
    Stopped {
        /// The step.
        step: u64,
        /// The time (s).
        t: f64,
        /// The error of forward dynamics.
        cause: Box<ArmdynError>,
    },
    /// A sampled-data control interval (a simulation restarted at each controller sample, as
    /// the Python package's `controller_model="nominal"` runs) failed; the cause's step and time
    /// count from the interval's start.
    #[error(
        "in control interval {interval} (t = {from:.6} s to {to:.6} s; the step and time below count \
         from its start): {cause}"
    )]
    ControlInterval {
        /// The interval, 1-based.
        interval: u64,
        /// Its start time (s).
        from: f64,
        /// Its end time (s).
        to: f64,
        /// What failed in it.
        cause: Box<ArmdynError>,
    },
    /// A sampled-data controller failed between intervals (its torque, a sample).
    #[error("the sampled-data controller stopped: {cause}")]
    ControllerStopped {
        /// What failed.
        cause: Box<ArmdynError>,
    },
    /// dopri5's step size underflowed.
    #[error(
        "dopri5: the step size fell to {h:e} s at t = {t} s (step {step}); the problem is too stiff \
         for atol = {atol:e}, rtol = {rtol:e}"
    )]
    StepUnderflow {
        /// The step size (s).
        h: f64,
        /// The time (s).
        t: f64,
        /// The step.
        step: u64,
        /// The absolute tolerance.
        atol: f64,
        /// The relative tolerance.
        rtol: f64,
    },
    /// The step Jacobians of [`crate::linearize`] are not defined for this integrator.
    #[error(
        "the step Jacobians are defined for euler, semi-implicit-euler, rk4 and implicit-euler, not {integrator}"
    )]
    StepJacobianUnsupported {
        /// The integrator's name.
        integrator: &'static str,
    },
    /// Implicit Euler's step Jacobian `(1 − h A⁺)⁻¹` does not exist.
    #[error("implicit Euler: 1 − h A is singular at dt = {dt} s")]
    SingularStepMatrix {
        /// The step (s).
        dt: f64,
    },
    /// Implicit Euler's Newton matrix is singular.
    #[error("implicit Euler: singular Newton matrix at step {step}, t = {t} s")]
    SingularNewton {
        /// The step.
        step: u64,
        /// The time (s).
        t: f64,
    },
    /// Implicit Euler's Newton iteration did not converge.
    #[error(
        "implicit Euler: Newton's method did not converge at step {step}, t = {t} s \
         (last update {last_update:e} after {iterations} iterations); reduce dt"
    )]
    NewtonNotConverged {
        /// The step.
        step: u64,
        /// The time (s).
        t: f64,
        /// The size of the last Newton update.
        last_update: f64,
        /// The iterations taken.
        iterations: usize,
    },
}

fn diverged_words(quantity: &str, value: f64, cause: &Divergence) -> String {
    match cause {
        Divergence::ExceedsBound(bound) => {
            format!("{quantity} = {value:e}, which exceeds the bound {bound:e}")
        }
        Divergence::NotFinite => format!("{quantity} = {value:e}, which is not finite"),
        Divergence::NotFiniteInStage => {
            format!("{quantity} = {value} in a stage of the integrator, which is not finite")
        }
    }
}

impl SimulationError {
    /// The joint at fault, where the error names one.
    pub fn joint(&self) -> Option<&str> {
        match self {
            SimulationError::TorqueLimit { joint, .. }
            | SimulationError::OutsideLimits { joint, .. }
            | SimulationError::Diverged { joint, .. }
            | SimulationError::OutputDiverged { quantity: OutputQuantity::Torque { joint }, .. } => {
                Some(joint)
            }
            _ => None,
        }
    }
}
