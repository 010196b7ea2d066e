//! Batch kernels of the task-space quantities of one frame ([`super::kernel::Kernel`]s, so
//! that [`super::kernel::fill`] and [`super::kernel::par_fill`] evaluate them L states per SIMD
//! lane group): the twist, the spatial, classical and bias accelerations, J, J̇ and the
//! kinematic Hessian, each in a [`ReferenceFrame`], with 6-vectors and rows **linear first**
//! (`[v; ω]`, Pinocchio's order and the CLI's and the Python package's, through
//! [`LINEAR_FIRST`]).
//!
//! The operational-space quantities (Λ⁻¹, Λ, μ, p, J̄, N) have no kernel: they factorise M and
//! Λ⁻¹ (square roots, which [`Real`] does not have) and test σ_min by an eigenvalue solver on
//! f64; a batch of them runs state by state on the f64 path (the Python package: one state per
//! core, a `Data` per worker, an `OperationalSpace` per thread).
//!
//! | kernel | inputs | output (per state) |
//! |---|---|---|
//! | [`FrameVelocity`] | q, q̇ | 6 |
//! | [`FrameAcceleration`] | q, q̇, q̈ | 6 (spatial) |
//! | [`FrameClassicalAcceleration`] | q, q̇, q̈ | 6 |
//! | [`FrameBiasAcceleration`] | q, q̇ | 6 (classical at q̈ = 0) |
//! | [`FrameJacobian`] | q | 6 × nv, row-major |
//! | [`FrameJacobianDot`] | q, q̇ | 6 × nv, row-major |
//! | [`FrameKinematicHessian`] | q | 6 × nv × nv, `[i][j][k] = ∂J_ij/∂q_k` |

use super::kernel::Kernel;
use crate::algorithms::frame_motion::{
    frame_acceleration, frame_bias_acceleration, frame_classical_acceleration, frame_passes, frame_velocity,
    linear_first, TaskFrame, LINEAR_FIRST,
};
use crate::algorithms::hessian::hessian_columns;
use crate::algorithms::kinematics::ReferenceFrame;
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::Motion;

/// The frame's twist `J q̇` ([`frame_velocity`]): inputs q, q̇; output 6, linear first.
#[derive(Clone, Copy, Debug)]
pub struct FrameVelocity(pub TaskFrame, pub ReferenceFrame);

/// The frame's spatial acceleration ([`frame_acceleration`]): inputs q, q̇, q̈; output 6.
#[derive(Clone, Copy, Debug)]
pub struct FrameAcceleration(pub TaskFrame, pub ReferenceFrame);

/// The frame's classical acceleration ([`frame_classical_acceleration`]): inputs q, q̇, q̈;
/// output 6.
#[derive(Clone, Copy, Debug)]
pub struct FrameClassicalAcceleration(pub TaskFrame, pub ReferenceFrame);

/// The frame's classical bias acceleration ([`frame_bias_acceleration`]): inputs q, q̇;
/// output 6.
#[derive(Clone, Copy, Debug)]
pub struct FrameBiasAcceleration(pub TaskFrame, pub ReferenceFrame);

/// The frame's Jacobian J: input q; output 6 × nv, row-major, rows linear first.
#[derive(Clone, Copy, Debug)]
pub struct FrameJacobian(pub TaskFrame, pub ReferenceFrame);

/// The frame's J̇ ([`crate::frame_jacobian_time_variation`]): inputs q, q̇; output 6 × nv.
#[derive(Clone, Copy, Debug)]
pub struct FrameJacobianDot(pub TaskFrame, pub ReferenceFrame);

/// The frame's kinematic Hessian ([`crate::kinematic_hessian`]): input q; output 6 nv², entry
/// `(i nv + j) nv + k` = `∂J_ij/∂q_k` (rows i linear first).
#[derive(Clone, Copy, Debug)]
pub struct FrameKinematicHessian(pub TaskFrame, pub ReferenceFrame);

/// Writes a motion linear first into `out[..6]`.
#[inline(always)]
fn put<S: Real>(out: &mut [S], m: &Motion<S>) {
    out[..6].copy_from_slice(&linear_first(m));
}

/// Checks q (and q̇ where the kernel has it) and the handle, as the library's frame functions
/// do (the batch layer gives every kernel its `INPUTS` vectors).
fn check<S: Real>(model: &Model, frame: &TaskFrame, x: &[&[S]]) -> Result<()> {
    match x {
        [q] => model.check_state(q, &[])?,
        [q, qd, ..] => model.check_state(q, &[("qd", qd)])?,
        [] => model.check_state::<S>(&[], &[])?,
    }
    Ok(frame.check(model)?)
}

/// Writes column k of a Jacobian-shaped result into a row-major, linear-first 6 × nv `out`.
#[inline(always)]
fn put_row_major<S: Real>(out: &mut [S], nv: usize, k: usize, m: &Motion<S>) {
    let a = m.to_array();
    for (r, &row) in LINEAR_FIRST.iter().enumerate() {
        out[r * nv + k] = a[row];
    }
}

macro_rules! motion_kernel {
    ($kernel:ident, $quantity:literal, $names:expr, |$model:ident, $data:ident, $x:ident, $frame:ident, $rf:ident| $body:expr) => {
        impl Kernel for $kernel {
            const INPUTS: usize = $names.len();
            fn input_names(&self) -> &'static [&'static str] {
                &$names
            }
            fn width(&self, _model: &Model) -> usize {
                6
            }
            fn quantity(&self) -> &'static str {
                $quantity
            }
            #[inline]
            fn eval<'d, S: Real>(
                &self,
                $model: &Model,
                $data: &'d mut Data<S>,
                $x: &[&[S]],
                out: &mut [S],
            ) -> Result<Option<&'d [S]>> {
                let ($frame, $rf) = (&self.0, self.1);
                put(out, &$body);
                Ok(None)
            }
        }
    };
}

motion_kernel!(FrameVelocity, "the frame velocity", ["q", "qd"], |model, data, x, frame, rf| frame_velocity(
    model, data, x[0], x[1], frame, rf
)?);
motion_kernel!(
    FrameAcceleration,
    "the frame acceleration",
    ["q", "qd", "qdd"],
    |model, data, x, frame, rf| frame_acceleration(model, data, x[0], x[1], x[2], frame, rf)?
);
motion_kernel!(
    FrameClassicalAcceleration,
    "the classical acceleration",
    ["q", "qd", "qdd"],
    |model, data, x, frame, rf| { frame_classical_acceleration(model, data, x[0], x[1], x[2], frame, rf)? }
);
motion_kernel!(FrameBiasAcceleration, "the bias acceleration", ["q", "qd"], |model, data, x, frame, rf| {
    frame_bias_acceleration(model, data, x[0], x[1], frame, rf)?
});

impl Kernel for FrameJacobian {
    const INPUTS: usize = 1;
    fn input_names(&self) -> &'static [&'static str] {
        &["q"]
    }
    fn width(&self, model: &Model) -> usize {
        6 * model.nv()
    }
    fn quantity(&self) -> &'static str {
        "J"
    }
    #[inline]
    fn eval<'d, S: Real>(
        &self,
        model: &Model,
        data: &'d mut Data<S>,
        x: &[&[S]],
        out: &mut [S],
    ) -> Result<Option<&'d [S]>> {
        check(model, &self.0, x)?;
        let n = model.nv();
        out.fill(S::zero());
        frame_passes(model, data, (x[0], None, None), &self.0, self.1, |k, j, _| {
            put_row_major(out, n, k, &j)
        });
        Ok(None)
    }
}

impl Kernel for FrameJacobianDot {
    const INPUTS: usize = 2;
    fn input_names(&self) -> &'static [&'static str] {
        &["q", "qd"]
    }
    fn width(&self, model: &Model) -> usize {
        6 * model.nv()
    }
    fn quantity(&self) -> &'static str {
        "dJ/dt"
    }
    #[inline]
    fn eval<'d, S: Real>(
        &self,
        model: &Model,
        data: &'d mut Data<S>,
        x: &[&[S]],
        out: &mut [S],
    ) -> Result<Option<&'d [S]>> {
        check(model, &self.0, x)?;
        let n = model.nv();
        out.fill(S::zero());
        let qd = Some(x[1]);
        frame_passes(model, data, (x[0], qd, None), &self.0, self.1, |k, _, jd| {
            put_row_major(out, n, k, &jd)
        });
        Ok(None)
    }
}

impl Kernel for FrameKinematicHessian {
    const INPUTS: usize = 1;
    fn input_names(&self) -> &'static [&'static str] {
        &["q"]
    }
    fn width(&self, model: &Model) -> usize {
        6 * model.nv() * model.nv()
    }
    fn quantity(&self) -> &'static str {
        "the kinematic Hessian"
    }
    #[inline]
    fn eval<'d, S: Real>(
        &self,
        model: &Model,
        data: &'d mut Data<S>,
        x: &[&[S]],
        out: &mut [S],
    ) -> Result<Option<&'d [S]>> {
        check(model, &self.0, x)?;
        let n = model.nv();
        out.fill(S::zero());
        hessian_columns(model, data, x[0], &self.0, self.1, |k, j, column| {
            let a = column.to_array();
            for (r, &row) in LINEAR_FIRST.iter().enumerate() {
                out[(r * n + j) * n + k] = a[row];
            }
        });
        Ok(None)
    }
}
