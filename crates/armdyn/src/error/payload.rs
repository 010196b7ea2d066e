//! Why a payload cannot be attached ([`crate::Model::with_payload`]) or estimated
//! ([`crate::identify::estimate_payload`]). Each variant carries its culprit.

use thiserror::Error;

use super::{echo, InertiaProblem};

/// A payload problem.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum PayloadError {
    /// The frame is fixed to the base: nothing there moves, so a payload has no dynamics.
    #[error("frame '{}' is fixed to the base: a payload there moves with no joint", echo(frame))]
    FrameOnBase {
        /// The frame's name.
        frame: String,
    },
    /// A negative or non-finite payload mass.
    #[error("payload mass = {mass} kg on frame '{}' must be finite and ≥ 0", echo(frame))]
    Mass {
        /// The frame's name.
        frame: String,
        /// The mass given.
        mass: f64,
    },
    /// A centre of mass or inertia that is not physical (see [`crate::model::check_inertial`]).
    #[error("payload on frame '{}': {problem}", echo(frame))]
    Inertia {
        /// The frame's name.
        frame: String,
        /// What is wrong.
        problem: InertiaProblem,
    },
    /// A log with fewer equations than unknowns.
    #[error(
        "the log has {samples} samples ({equations} equations) for {unknowns} unknowns: at least \
         {unknowns} equations, and in practice many more, are needed"
    )]
    TooFewSamples {
        /// Samples in the log.
        samples: usize,
        /// Torque equations (samples × joints).
        equations: usize,
        /// Parameters to estimate.
        unknowns: usize,
    },
    /// A sample of the log that the dynamics cannot take (a non-finite entry).
    #[error("sample {sample} of the log (t = {t} s): {cause}")]
    Sample {
        /// The sample, 0-based.
        sample: usize,
        /// Its time (s).
        t: f64,
        /// What is wrong with it.
        cause: Box<super::Error>,
    },
    /// A log along which no payload parameter changes the torques (the frame never moves, or
    /// gravity and the motion leave every payload column zero).
    #[error(
        "the log does not move frame '{}' in any way that the torques could reveal a payload by",
        echo(frame)
    )]
    NotExcited {
        /// The frame's name.
        frame: String,
    },
}
