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
//!
//! On a model with coupled joints every kernel takes and gives the reduced coordinates (nv the
//! independent joints'): the passes run on the full tree through `algorithms::coupled::run` and
//! the columns are projected as they are written (J = J_full G, J̇ = J̇_full G,
//! H_b = Σ_i G_ib H_full,i G), in lanes as in f64.

use super::kernel::Kernel;
use super::kernel_impl::impl_kernel;
use crate::algorithms::coupled::{self, reduced_dof};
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

/// Writes column k of the full tree's Jacobian-shaped result into a row-major, linear-first
/// 6 × nv `out`: as it is without coupled joints; with them added, times G's entry, into the
/// column of the reduced dof k is or follows (`out` zeroed first).
#[inline(always)]
fn put_row_major<S: Real>(model: &Model, out: &mut [S], nv: usize, k: usize, m: &Motion<S>) {
    let a = m.to_array();
    match reduced_dof::<S>(model, k) {
        None => {
            for (r, &row) in LINEAR_FIRST.iter().enumerate() {
                out[r * nv + k] = a[row];
            }
        }
        Some((b, g)) => {
            for (r, &row) in LINEAR_FIRST.iter().enumerate() {
                out[r * nv + b] += a[row] * g;
            }
        }
    }
}

/// Defines a frame kernel (a frame and a reference frame) and its [`Kernel`]: its inputs, its
/// width per state (of the model), its quantity, and the body that writes one state's result
/// into `out`.
macro_rules! frame_kernel {
    // A motion (6 numbers, linear first): the library's frame function `$f` of inputs `$i`.
    ($(#[$doc:meta])* $kernel:ident, $quantity:literal, $names:expr, $f:ident($($i:literal),*)) => {
        frame_kernel!($(#[$doc])* $kernel, $quantity, $names, |_model| 6, |model, data, x, frame, rf, out| {
            put(out, &$f(model, data, $(x[$i],)* frame, rf)?);
        });
    };
    (
        $(#[$doc:meta])* $kernel:ident, $quantity:literal, $names:expr, |$wm:ident| $width:expr,
        |$model:ident, $data:ident, $x:ident, $frame:ident, $rf:ident, $out:ident| $body:block
    ) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        pub struct $kernel(pub TaskFrame, pub ReferenceFrame);

        impl_kernel!(
            $kernel, inputs $names, width |$wm| $width, quantity $quantity,
            |this, $model, $data, $x, $out| {
                let ($frame, $rf) = (&this.0, this.1);
                $body
                Ok(None)
            }
        );
    };
}

frame_kernel!(
    /// The frame's twist `J q̇` ([`frame_velocity`]): inputs q, q̇; output 6, linear first.
    FrameVelocity, "the frame velocity", ["q", "qd"], frame_velocity(0, 1)
);
frame_kernel!(
    /// The frame's spatial acceleration ([`frame_acceleration`]): inputs q, q̇, q̈; output 6.
    FrameAcceleration, "the frame acceleration", ["q", "qd", "qdd"], frame_acceleration(0, 1, 2)
);
frame_kernel!(
    /// The frame's classical acceleration ([`frame_classical_acceleration`]): inputs q, q̇, q̈;
    /// output 6.
    FrameClassicalAcceleration, "the classical acceleration", ["q", "qd", "qdd"],
    frame_classical_acceleration(0, 1, 2)
);
frame_kernel!(
    /// The frame's classical bias acceleration ([`frame_bias_acceleration`]): inputs q, q̇;
    /// output 6.
    FrameBiasAcceleration, "the bias acceleration", ["q", "qd"], frame_bias_acceleration(0, 1)
);
frame_kernel!(
    /// The frame's Jacobian J: input q; output 6 × nv, row-major, rows linear first.
    FrameJacobian, "J", ["q"], |model| 6 * model.nv(), |model, data, x, frame, rf, out| {
        check(model, frame, x)?;
        let n = model.nv();
        out.fill(S::zero());
        coupled::run(model, data, x[0], [], &[], |data, q, []| {
            frame_passes(model, data, (q, None, None), frame, rf, |k, j, _| put_row_major(model, out, n, k, &j));
        })?;
    }
);
frame_kernel!(
    /// The frame's J̇ ([`crate::frame_jacobian_time_variation`]): inputs q, q̇; output 6 × nv.
    FrameJacobianDot, "dJ/dt", ["q", "qd"], |model| 6 * model.nv(), |model, data, x, frame, rf, out| {
        check(model, frame, x)?;
        let n = model.nv();
        out.fill(S::zero());
        coupled::run(model, data, x[0], [x[1]], &[], |data, q, [qd]| {
            frame_passes(model, data, (q, Some(qd), None), frame, rf, |k, _, jd| {
                put_row_major(model, out, n, k, &jd)
            });
        })?;
    }
);
frame_kernel!(
    /// The frame's kinematic Hessian ([`crate::kinematic_hessian`]): input q; output 6 nv², entry
    /// `(i nv + j) nv + k` = `∂J_ij/∂q_k` (rows i linear first).
    FrameKinematicHessian, "the kinematic Hessian", ["q"], |model| 6 * model.nv() * model.nv(),
    |model, data, x, frame, rf, out| {
        check(model, frame, x)?;
        let n = model.nv();
        out.fill(S::zero());
        coupled::run(model, data, x[0], [], &[], |data, q, []| {
            hessian_columns(model, data, q, frame, rf, |k, j, column| {
                let a = column.to_array();
                match (reduced_dof::<S>(model, k), reduced_dof::<S>(model, j)) {
                    // H_b[:, c] += g_k g_j H_full,k[:, j]
                    (Some((bk, gk)), Some((bj, gj))) => {
                        let g = gk * gj;
                        for (r, &row) in LINEAR_FIRST.iter().enumerate() {
                            out[(r * n + bj) * n + bk] += a[row] * g;
                        }
                    }
                    _ => {
                        for (r, &row) in LINEAR_FIRST.iter().enumerate() {
                            out[(r * n + j) * n + k] = a[row];
                        }
                    }
                }
            });
        })?;
    }
);
