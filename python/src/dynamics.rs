//! The state functions of `armdyn.Model`, generated from one table: each row names the method,
//! its parameters, its Python signature and docstring, and the one call into the library that
//! it is (a batch kernel of `armdyn::batch::kernel`, or a per-state closure over an algorithm),
//! evaluated on one state or a batch by `arrays::Evaluator`.
//!
//! Every row is parsed by `call::parse` (keywords matched without decoding them) and every one
//! state given as float64 numpy vectors is read by `call::read_vector` (in place, or gathered
//! from its strides); see `call.rs` for why.

use crate::args::friction_arg;
use crate::arrays::write_row_major;
use crate::model::{pick, write_pose, PyModel, Target};
use armdyn::algorithms::kinematics::{frame_jacobian, joint_jacobian, ReferenceFrame};
use armdyn::algorithms::regressor::joint_torque_regressor;
use armdyn::batch::kernel;
use armdyn::Friction;
use pyo3::prelude::*;

/// The `reference` argument of the Jacobians.
fn reference_arg(reference: Option<&Bound<'_, PyAny>>) -> PyResult<ReferenceFrame> {
    let Some(reference) = reference else { return Ok(ReferenceFrame::LocalWorldAligned) };
    match reference.extract::<std::borrow::Cow<'_, str>>()?.as_ref() {
        "local_world_aligned" => Ok(ReferenceFrame::LocalWorldAligned),
        "world" => Ok(ReferenceFrame::World),
        "local" => Ok(ReferenceFrame::Local),
        other => Err(crate::errors::invalid(format!(
            "unknown reference '{other}' (known: local_world_aligned, world, local)"
        ))),
    }
}

/// A frame or joint by name (`frame`).
fn target_arg(model: &PyModel, frame: &Bound<'_, PyAny>) -> PyResult<Target> {
    model.target(&frame.extract::<std::borrow::Cow<'_, str>>()?)
}

crate::call::table! {
    PyModel, MODEL;

    /// The joint-space inertia matrix M(q) by CRBA (Pinocchio's `crba`, but the full symmetric
    /// matrix; alias `mass_matrix`), armature on its diagonal:
    ///
    ///     T = ½ q̇ᵀ M(q) q̇
    ///
    /// q: (nv,) or (N, nv) (rad, m). Returns (nv, nv) or (N, nv, nv) (kg·m², kg), or writes
    /// `out`: a float64, C-contiguous, writeable array of exactly that shape (returned).
    fn crba(q;; *out) "($self, q, *, out=None)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call_kernel(py, [("q", q)], &[nv, nv], kernel::MassMatrix, out.as_ref())
    };

    /// M(q): `crba` under the name of its quantity.
    ///
    /// q: (nv,) or (N, nv). Returns (nv, nv) or (N, nv, nv), or writes `out` (as `crba`).
    fn mass_matrix(q;; *out) "($self, q, *, out=None)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call_kernel(py, [("q", q)], &[nv, nv], kernel::MassMatrix, out.as_ref())
    };

    /// The Coriolis matrix C(q, q̇), the Christoffel-consistent factorisation (Ṁ = C + Cᵀ):
    ///
    ///     c_ij = Σ_k ½ (∂m_ij/∂q_k + ∂m_ik/∂q_j − ∂m_jk/∂q_i) q̇_k
    ///
    /// q, qd: (nv,) or (N, nv). Returns (nv, nv) or (N, nv, nv), or writes `out`.
    fn coriolis(q, qd;; *out) "($self, q, qd, *, out=None)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call_kernel(py, [("q", q), ("qd", qd)], &[nv, nv], kernel::Coriolis, out.as_ref())
    };

    /// The gravity torque g(q) = ∂P/∂q, P = −Σ m_i gᵀ c_i (N·m, N).
    ///
    /// q: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out`.
    fn gravity(q;; *out) "($self, q, *, out=None)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call_kernel(py, [("q", q)], &[nv], kernel::GravityTorque, out.as_ref())
    };

    /// The bias (nonlinear effects) C(q, q̇) q̇ + g(q): RNEA with q̈ = 0, no friction.
    ///
    /// q, qd: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out`.
    fn bias(q, qd;; *out) "($self, q, qd, *, out=None)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call_kernel(py, [("q", q), ("qd", qd)], &[nv], kernel::Bias, out.as_ref())
    };

    /// The inverse dynamics by the recursive Newton–Euler algorithm (the library's `rnea`;
    /// alias `inverse_dynamics`, whose friction defaults to "full"):
    ///
    ///     τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + τ_f(q̇),   τ_f = B q̇ + τ_c sign(q̇)
    ///
    /// friction: "none" (the default, Pinocchio's rnea), "viscous" or "full". q, qd, qdd:
    /// (nv,) or (N, nv). Returns (nv,) or (N, nv) (N·m, N), or writes `out`.
    fn rnea(q, qd, qdd; friction; *out) "($self, q, qd, qdd, friction='none', *, out=None)" => |this, py| {
        let kernel = kernel::InverseDynamics(friction_arg(friction.as_ref(), Friction::None)?);
        this.eval().call_kernel(py, [("q", q), ("qd", qd), ("qdd", qdd)], &[this.model.nv()], kernel, out.as_ref())
    };

    /// `rnea` under the name of its quantity, with friction "full" by default (the CLI's):
    ///
    ///     τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + τ_f(q̇)
    ///
    /// q, qd, qdd: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out`.
    fn inverse_dynamics(q, qd, qdd; friction; *out) "($self, q, qd, qdd, friction='full', *, out=None)" => |this, py| {
        let kernel = kernel::InverseDynamics(friction_arg(friction.as_ref(), Friction::Full)?);
        this.eval().call_kernel(py, [("q", q), ("qd", qd), ("qdd", qdd)], &[this.model.nv()], kernel, out.as_ref())
    };

    /// The forward dynamics by the articulated-body algorithm (the library's `aba`; alias
    /// `forward_dynamics`, whose friction defaults to "full"):
    ///
    ///     q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q) − τ_f(q̇))
    ///
    /// friction: "none" (the default, Pinocchio's aba), "viscous" or "full". q, qd, tau: (nv,)
    /// or (N, nv). Returns (nv,) or (N, nv) (rad/s², m/s²), or writes `out`. A singular M raises
    /// ValueError naming the joint.
    fn aba(q, qd, tau; friction; *out) "($self, q, qd, tau, friction='none', *, out=None)" => |this, py| {
        let kernel = kernel::ForwardDynamics(friction_arg(friction.as_ref(), Friction::None)?);
        this.eval().call_kernel(py, [("q", q), ("qd", qd), ("tau", tau)], &[this.model.nv()], kernel, out.as_ref())
    };

    /// `aba` under the name of its quantity, with friction "full" by default (the CLI's):
    ///
    ///     q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q) − τ_f(q̇))
    ///
    /// q, qd, tau: (nv,) or (N, nv). Returns (nv,) or (N, nv), or writes `out`.
    fn forward_dynamics(q, qd, tau; friction; *out) "($self, q, qd, tau, friction='full', *, out=None)" => |this, py| {
        let kernel = kernel::ForwardDynamics(friction_arg(friction.as_ref(), Friction::Full)?);
        this.eval().call_kernel(py, [("q", q), ("qd", qd), ("tau", tau)], &[this.model.nv()], kernel, out.as_ref())
    };

    /// The kinetic energy T = ½ q̇ᵀ M(q) q̇ (J).
    ///
    /// q, qd: (nv,) or (N, nv). Returns a float or (N,).
    fn kinetic_energy(q, qd;; *) "($self, q, qd)" => |this, py| {
        this.eval().call_kernel(py, [("q", q), ("qd", qd)], &[], kernel::KineticEnergy, None)
    };

    /// The potential energy P = −Σ_i m_i gᵀ c_i(q) (J), the world origin as zero.
    ///
    /// q: (nv,) or (N, nv). Returns a float or (N,).
    fn potential_energy(q;; *) "($self, q)" => |this, py| {
        this.eval().call_kernel(py, [("q", q)], &[], kernel::PotentialEnergy, None)
    };

    /// The friction torque τ_f(q̇) alone: 0 ("none"), B q̇ ("viscous") or B q̇ + τ_c sign(q̇)
    /// ("full", the default; τ_c⁺ while q̇ > 0, −τ_c⁻ while q̇ < 0, 0 at rest).
    ///
    /// qd: (nv,) or (N, nv). Returns (nv,) or (N, nv).
    fn friction_torque(qd; friction; *) "($self, qd, friction='full')" => |this, py| {
        let fr = friction_arg(friction.as_ref(), Friction::Full)?;
        this.eval().call(py, [("qd", qd)], &[this.model.nv()], &["tau_f"], move |m, w, [qd], out| {
            out.copy_from_slice(armdyn::friction_torque(m, &mut w.data, qd, fr)?.as_slice());
            Ok(())
        })
    };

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
    fn hybrid_dynamics(q, qd, qdd, tau, prescribed;; *) "($self, q, qd, qdd, tau, prescribed)" => |this, py| {
        let nv = this.model.nv();
        let prescribed: Vec<bool> = prescribed.extract()?;
        if prescribed.len() != nv {
            let names = this.model.joint_names().join(", ");
            return Err(crate::errors::invalid(format!(
                "prescribed has {} entries, but the model has nv = {nv} (joints {names})",
                prescribed.len()
            )));
        }
        let both = this.eval().call(
            py,
            [("q", q), ("qd", qd), ("qdd", qdd), ("tau", tau)],
            &[2, nv],
            &["qdd", "tau"],
            move |m, w, [q, qd, qdd, tau], out| {
                let (a, t) = armdyn::hybrid_dynamics(m, &mut w.data, q, qd, qdd, tau, &prescribed)?;
                out[..nv].copy_from_slice(a.as_slice());
                out[nv..].copy_from_slice(t.as_slice());
                Ok(())
            },
        )?;
        let row = |k: usize| both.get_item((pyo3::types::PyEllipsis::get(py), k, pyo3::types::PySlice::full(py)));
        Ok::<_, PyErr>((row(0)?, row(1)?))
    };

    /// The derivatives of inverse dynamics (Carpentier & Mansard 2018, Pinocchio's
    /// `computeRNEADerivatives`), with friction as `rnea` (viscous adds B to ∂τ/∂q̇; Coulomb
    /// friction has zero derivative away from q̇ = 0, taken as zero there too):
    ///
    ///     ∂τ/∂q, ∂τ/∂q̇   of   τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + τ_f(q̇)     (∂τ/∂q̈ = M)
    ///
    /// friction default "full". Row i = output joint i, column j = input joint j. q, qd, qdd:
    /// (nv,) or (N, nv). Returns the pair (dtau_dq, dtau_dqd), each (nv, nv) or (N, nv, nv).
    fn rnea_derivatives(q, qd, qdd; friction; *) "($self, q, qd, qdd, friction='full')" => |this, py| {
        let fr = friction_arg(friction.as_ref(), Friction::Full)?;
        let nv = this.model.nv();
        let both = this.eval().call(
            py,
            [("q", q), ("qd", qd), ("qdd", qdd)],
            &[2, nv, nv],
            &["dtau_dq", "dtau_dqd"],
            move |m, w, [q, qd, qdd], out| {
                let (d, dv) = w.with_derivatives(m);
                let r = armdyn::rnea_derivatives(m, d, dv, q, qd, qdd, fr)?;
                write_row_major(r.dtau_dq, &mut out[..nv * nv]);
                write_row_major(r.dtau_dqd, &mut out[nv * nv..]);
                Ok(())
            },
        )?;
        Ok::<_, PyErr>((pick(py, &both, 0)?, pick(py, &both, 1)?))
    };

    /// The derivatives of forward dynamics (Pinocchio's `computeABADerivatives`), with friction
    /// as `aba`:
    ///
    ///     ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M(q)⁻¹   of   q̈ = M⁻¹ (τ − C q̇ − g − τ_f)
    ///
    /// friction default "full". Row i = output joint i, column j = input joint j. q, qd, tau:
    /// (nv,) or (N, nv). Returns (dqdd_dq, dqdd_dqd, dqdd_dtau), each (nv, nv) or (N, nv, nv).
    fn aba_derivatives(q, qd, tau; friction; *) "($self, q, qd, tau, friction='full')" => |this, py| {
        let fr = friction_arg(friction.as_ref(), Friction::Full)?;
        let nv = this.model.nv();
        let all = this.eval().call(
            py,
            [("q", q), ("qd", qd), ("tau", tau)],
            &[3, nv, nv],
            &["dqdd_dq", "dqdd_dqd", "dqdd_dtau"],
            move |m, w, [q, qd, tau], out| {
                let (d, dv) = w.with_derivatives(m);
                let r = armdyn::aba_derivatives(m, d, dv, q, qd, tau, fr)?;
                write_row_major(r.dqdd_dq, &mut out[..nv * nv]);
                write_row_major(r.dqdd_dqd, &mut out[nv * nv..2 * nv * nv]);
                write_row_major(r.minv, &mut out[2 * nv * nv..]);
                Ok(())
            },
        )?;
        Ok::<_, PyErr>((pick(py, &all, 0)?, pick(py, &all, 1)?, pick(py, &all, 2)?))
    };

    /// The derivative of the gravity torque (Pinocchio's
    /// `computeGeneralizedGravityDerivatives`), ∂g/∂q.
    ///
    /// q: (nv,) or (N, nv). Returns (nv, nv) or (N, nv, nv).
    fn gravity_derivatives(q;; *) "($self, q)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call(py, [("q", q)], &[nv, nv], &["dg_dq"], |m, w, [q], out| {
            let (d, dv) = w.with_derivatives(m);
            write_row_major(armdyn::gravity_derivatives(m, d, dv, q)?, out);
            Ok(())
        })
    };

    /// The derivatives of the Coriolis and centrifugal torque C(q, q̇) q̇ (`rnea_derivatives` at
    /// q̈ = 0 without gravity or friction):
    ///
    ///     ∂(C q̇)/∂q, ∂(C q̇)/∂q̇   (the second is C + (∂C/∂q̇) q̇, not C)
    ///
    /// q, qd: (nv,) or (N, nv). Returns the pair, each (nv, nv) or (N, nv, nv).
    fn coriolis_derivatives(q, qd;; *) "($self, q, qd)" => |this, py| {
        let nv = this.model.nv();
        let both = this.eval().call(
            py,
            [("q", q), ("qd", qd)],
            &[2, nv, nv],
            &["d(C qd)/dq", "d(C qd)/dqd"],
            move |m, w, [q, qd], out| {
                let (d, dv) = w.with_derivatives(m);
                let r = armdyn::coriolis_derivatives(m, d, dv, q, qd)?;
                write_row_major(r.dtau_dq, &mut out[..nv * nv]);
                write_row_major(r.dtau_dqd, &mut out[nv * nv..]);
                Ok(())
            },
        )?;
        Ok::<_, PyErr>((pick(py, &both, 0)?, pick(py, &both, 1)?))
    };

    /// The joint-torque regressor Y(q, q̇, q̈), τ linear in the bodies' ten parameters each
    /// (Pinocchio's `computeJointTorqueRegressor`):
    ///
    ///     Y(q, q̇, q̈) @ m.parameters() = rnea(q, qd, qdd, friction="none")   (without armature)
    ///
    /// Column 10 j + k is parameter k of body j (`parameter_names`). q, qd, qdd: (nv,) or
    /// (N, nv). Returns (nv, 10 nv) or (N, nv, 10 nv).
    fn regressor(q, qd, qdd;; *) "($self, q, qd, qdd)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call(py, [("q", q), ("qd", qd), ("qdd", qdd)], &[nv, 10 * nv], &["Y"], |m, w, [q, qd, qdd], out| {
            let (d, r) = w.with_regressor(m);
            write_row_major(joint_torque_regressor(m, d, r, q, qd, qdd)?, out);
            Ok(())
        })
    };

    /// The world pose of every joint frame, as 4×4 homogeneous matrices `[[R, t], [0, 1]]`:
    ///
    ///     ⁰M_i = ⁰M_λ(i) · λ(i)M_i(q_i)       p_world = R p_i + t
    ///
    /// q: (nv,) or (N, nv). Returns (nv, 4, 4) or (N, nv, 4, 4), joints in `joint_names` order.
    fn forward_kinematics(q;; *) "($self, q)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call(py, [("q", q)], &[nv, 4, 4], &["the joint poses"], |m, w, [q], out| {
            let d = &mut w.data;
            armdyn::forward_kinematics(m, d, q)?;
            for i in 0..m.nv() {
                write_pose(&armdyn::joint_placement(m, d, i)?, &mut out[16 * i..16 * (i + 1)]);
            }
            Ok(())
        })
    };

    /// The world pose of a named frame (a link or fixed joint, see `frame_names`) or joint, as
    /// a 4×4 homogeneous matrix (p_world = R p + t).
    ///
    /// q: (nv,) or (N, nv). Returns (4, 4) or (N, 4, 4). An unknown name raises ValueError.
    fn frame_placement(q, frame;; *) "($self, q, frame)" => |this, py| {
        let target = target_arg(this, frame)?;
        this.eval().call(py, [("q", q)], &[4, 4], &["the frame pose"], move |m, w, [q], out| {
            let d = &mut w.data;
            armdyn::forward_kinematics(m, d, q)?;
            let x = match target {
                Target::Frame(f) => armdyn::frame_placement(m, d, f)?,
                Target::Joint(j) => armdyn::joint_placement(m, d, j)?,
            };
            write_pose(&x, out);
            Ok(())
        })
    };

    /// The geometric Jacobian of a named frame or joint, rows `[ω; v]` (angular first):
    ///
    ///     [ω; v] = J(q) q̇
    ///     reference = "local_world_aligned": world axes, velocity of the frame origin (default)
    ///                 "world": world axes, velocity of the point at the world origin
    ///                 "local": the frame's own axes
    ///
    /// q: (nv,) or (N, nv). Returns (6, nv) or (N, 6, nv); columns of joints that do not move
    /// the frame are zero.
    fn jacobian(q, frame; reference; *) "($self, q, frame, reference='local_world_aligned')" => |this, py| {
        let target = target_arg(this, frame)?;
        let rf = reference_arg(reference.as_ref())?;
        let nv = this.model.nv();
        this.eval().call(py, [("q", q)], &[6, nv], &["J"], move |m, w, [q], out| {
            let d = &mut w.data;
            let j = match target {
                Target::Frame(f) => frame_jacobian(m, d, q, f, rf)?,
                Target::Joint(i) => joint_jacobian(m, d, q, i, rf)?,
            };
            write_row_major(j, out);
            Ok(())
        })
    };
}
