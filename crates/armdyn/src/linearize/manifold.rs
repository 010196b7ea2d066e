//! The linearisation on the configuration manifold (models with multi-dof joints, nq ≠ nv), in
//! the tangent space (Pinocchio's and Crocoddyl's convention): the state x = (q, q̇) has nq + nv
//! numbers, its perturbation δx = (δq, δq̇) 2 nv, with `q ⊕ δq` ([`Model::integrate`]) and δq̇
//! added, and a perturbation at the end of a step measured by `q⁺ ⊖ q⁺_ref`
//! ([`Model::difference`]):
//!
//! ```text
//! A = [[−ad_q̇, 1], [∂q̈/∂q, ∂q̈/∂q̇]]        (δq̇ = q̇ + δq̇ − q̇; the rate of δq is δq̇ + [δq, q̇])
//! ```
//!
//! with ∂q̈/∂q in the tangent space ([`crate::aba_derivatives`]) and `ad_q̇` the adjoint of each
//! joint's group at its velocity (so(3): `[ω]×`, se(3), se(2); zero on one-axis joints, and on
//! every joint at rest). The step Jacobians `A_d = ∂δx⁺/∂δx` follow each integrator's step on the
//! manifold with J_q, J_v the Jacobians of `integrate` ([`Model::integrate_jacobian`]):
//!
//! ```text
//! euler               q⁺ = q ⊕ h q̇:         ∂δq⁺ = J_q(h q̇) δq + h J_v(h q̇) δq̇
//! semi-implicit-euler q⁺ = q ⊕ h q̇⁺:        ∂δq⁺ = J_q(h q̇⁺) δq + h J_v(h q̇⁺) δq̇⁺
//! rk4 (Munthe-Kaas)   q_s = q ⊕ δ_s:          δq_s = J_q(δ_s) δq + J_v(δ_s) ∂δ_s, the rate of δ
//!                                            dexp⁻¹_{−δ}(q̇) differentiated as the simulator's series
//! implicit-euler      q⁺ = q ⊕ h u, u = q̇⁺:  (1 − h ∂q̈/∂q̇ − h² ∂q̈/∂q J_v) δu = δq̇ + h ∂q̈/∂q J_q δq + h M⁻¹ δτ
//! ```
//!
//! (the derivatives of q̈ at each stage's, or at the new, state).

use super::continuous;
use crate::data::Data;
use crate::error::{Error, Result, SimulationError};
use crate::model::{Friction, IntegrateArgument, Model};
use crate::simulate::manifold::{bracket_of, tangent_rate_jacobians};
use crate::simulate::Integrator;
use nalgebra::{DMatrix, DVector};

/// Writes `−ad_q̇` of every multi-dof joint into A's upper-left block (the rate of δq).
pub(super) fn add_transport(model: &Model, qd: &[f64], a: &mut DMatrix<f64>) {
    for j in model.joints() {
        let Some(b) = bracket_of(j.kind) else { continue };
        let (k, nv) = (j.idx_v, j.kind.nv());
        let mut v = [0.0; 6];
        v[..nv].copy_from_slice(&qd[k..k + nv]);
        for c in 0..nv {
            let mut e = [0.0; 6];
            e[c] = 1.0;
            // −ad_v e = [e, v]
            let col = b(&e, &v);
            for r in 0..nv {
                a[(k + r, k + c)] = col[r];
            }
        }
    }
}

/// J_q or J_v of `integrate` at the tangent step `v`.
fn jacobian(model: &Model, v: &[f64], argument: IntegrateArgument) -> DMatrix<f64> {
    let n = model.nv();
    let mut out = DMatrix::zeros(n, n);
    model.integrate_jacobian_unchecked(v, argument, &mut out);
    out
}

/// The lower (q̈) rows of A and B at one state, and q̈ there.
struct Rows {
    /// ∂q̈/∂q (tangent), ∂q̈/∂q̇, M⁻¹.
    aq: DMatrix<f64>,
    av: DMatrix<f64>,
    minv: DMatrix<f64>,
    qdd: DVector<f64>,
}

/// The lower (q̈) rows of A and B at (q, q̇, τ).
fn acceleration_rows(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    friction: Friction,
) -> Result<Rows> {
    let n = model.nv();
    let x: Vec<f64> = q.iter().chain(qd).copied().collect();
    let (a, b, qdd) = continuous(model, data, &x, tau, friction)?;
    Ok(Rows {
        aq: a.view((n, 0), (n, n)).into_owned(),
        av: a.view((n, n), (n, n)).into_owned(),
        minv: b.rows(n, n).into_owned(),
        qdd,
    })
}

/// `(A_d, B_d)` of one step on the manifold from `x = (q, q̇)` (nq + nv) to `x_next`, see the
/// module documentation; `friction_next` and `tau_next` are implicit Euler's at the new state.
#[allow(clippy::too_many_arguments)]
pub(super) fn discrete(
    model: &Model,
    data: &mut Data,
    integrator: Integrator,
    h: f64,
    (x, x_next): (&[f64], &[f64]),
    tau: &[f64],
    friction: Friction,
    implicit: (&[f64], Friction),
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let (n, nq) = (model.nv(), model.nq());
    let (q, qd) = x.split_at(nq);
    let id = DMatrix::<f64>::identity(n, n);
    let unit_v = {
        let mut m = DMatrix::zeros(n, 2 * n);
        m.view_mut((0, n), (n, n)).copy_from(&id);
        m
    };
    let unit_q = {
        let mut m = DMatrix::zeros(n, 2 * n);
        m.view_mut((0, 0), (n, n)).copy_from(&id);
        m
    };
    // the tangent perturbation of q⁺ = q ⊕ step from ∂step: [J_q, 0] + J_v ∂step
    let assemble =
        |step: &[f64], dstep_x: &DMatrix<f64>, dv_x: DMatrix<f64>, dstep_t: &DMatrix<f64>, dv_t| {
            let (jq, jv) = (
                jacobian(model, step, IntegrateArgument::Configuration),
                jacobian(model, step, IntegrateArgument::Velocity),
            );
            let mut ad = DMatrix::zeros(2 * n, 2 * n);
            let mut top = &jv * dstep_x;
            top += &jq * &unit_q;
            ad.rows_mut(0, n).copy_from(&top);
            ad.rows_mut(n, n).copy_from(&dv_x);
            let mut bd = DMatrix::zeros(2 * n, n);
            bd.rows_mut(0, n).copy_from(&(&jv * dstep_t));
            bd.rows_mut(n, n).copy_from(&dv_t);
            (ad, bd)
        };
    Ok(match integrator {
        Integrator::Euler | Integrator::SemiImplicitEuler => {
            // q̇⁺ = q̇ + h q̈(q, q̇, τ); q⁺ = q ⊕ h q̇ (euler) or q ⊕ h q̇⁺ (semi-implicit)
            let Rows { aq, av, minv, qdd } = acceleration_rows(model, data, q, qd, tau, friction)?;
            let mut dv_x = DMatrix::zeros(n, 2 * n);
            dv_x.view_mut((0, 0), (n, n)).copy_from(&(&aq * h));
            dv_x.view_mut((0, n), (n, n)).copy_from(&(&id + &av * h));
            let dv_t = &minv * h;
            let (step, dstep_x, dstep_t) = if integrator == Integrator::Euler {
                (qd.iter().map(|v| h * v).collect::<Vec<_>>(), &unit_v * h, DMatrix::zeros(n, n))
            } else {
                let step = qd.iter().zip(&qdd).map(|(v, a)| h * (v + h * a)).collect::<Vec<_>>();
                (step, &dv_x * h, &dv_t * h)
            };
            assemble(&step, &dstep_x, dv_x, &dstep_t, dv_t)
        }
        Integrator::Rk4 => {
            // stages s: δ_s = c_s h k^δ_{s−1}, v_s = q̇ + c_s h k^v_{s−1}, q_s = q ⊕ δ_s;
            // k^δ_s = dexp⁻¹_{−δ_s}(v_s), k^v_s = q̈(q_s, v_s, τ)
            let (mut delta, mut v) = (vec![0.0; n], qd.to_vec());
            let (mut d_x, mut v_x) = (DMatrix::zeros(n, 2 * n), unit_v.clone());
            let (mut d_t, mut v_t) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
            let (mut sum_d, mut sum_v) = (vec![0.0; n], vec![0.0; n]);
            let (mut sd_x, mut sv_x) = (DMatrix::zeros(n, 2 * n), DMatrix::zeros(n, 2 * n));
            let (mut sd_t, mut sv_t) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
            let (mut rd, mut rv) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
            let mut qs = vec![0.0; nq];
            for (c_next, weight) in [(0.5, 1.0), (0.5, 2.0), (1.0, 2.0), (0.0, 1.0)] {
                model.integrate_unchecked(q, &delta, &mut qs);
                let (jq, jv) = (
                    jacobian(model, &delta, IntegrateArgument::Configuration),
                    jacobian(model, &delta, IntegrateArgument::Velocity),
                );
                let (q_x, q_t) = (&jq * &unit_q + &jv * &d_x, &jv * &d_t);
                let Rows { aq, av, minv, qdd } = acceleration_rows(model, data, &qs, &v, tau, friction)?;
                let kv_x = &aq * &q_x + &av * &v_x;
                let kv_t = &aq * &q_t + &av * &v_t + &minv;
                let mut kd = v.clone();
                crate::simulate::manifold::tangent_rate(model, &delta, &mut kd);
                tangent_rate_jacobians(model, &delta, &v, &mut rd, &mut rv);
                let kd_x = &rd * &d_x + &rv * &v_x;
                let kd_t = &rd * &d_t + &rv * &v_t;
                let w = h * weight / 6.0;
                for i in 0..n {
                    sum_d[i] += w * kd[i];
                    sum_v[i] += w * qdd[i];
                }
                (sd_x, sv_x, sd_t, sv_t) =
                    (sd_x + &kd_x * w, sv_x + &kv_x * w, sd_t + &kd_t * w, sv_t + &kv_t * w);
                let ch = c_next * h;
                for i in 0..n {
                    delta[i] = ch * kd[i];
                    v[i] = qd[i] + ch * qdd[i];
                }
                (d_x, v_x, d_t, v_t) = (kd_x * ch, &unit_v + kv_x * ch, kd_t * ch, kv_t * ch);
            }
            let dv_x = &unit_v + sv_x;
            assemble(&sum_d, &sd_x, dv_x, &sd_t, sv_t)
        }
        Integrator::ImplicitEuler => {
            // u = q̇⁺ = q̇ + h q̈(q ⊕ h u, u): (1 − h A_v − h² A_q J_v) δu = δq̇ + h A_q J_q δq + h M⁻¹ δτ
            let (q1, u) = x_next.split_at(nq);
            let Rows { aq, av, minv, .. } = acceleration_rows(model, data, q1, u, implicit.0, implicit.1)?;
            let step: Vec<f64> = u.iter().map(|v| h * v).collect();
            let (jq, jv) = (
                jacobian(model, &step, IntegrateArgument::Configuration),
                jacobian(model, &step, IntegrateArgument::Velocity),
            );
            let k = &id - &av * h - &aq * &jv * (h * h);
            let inv =
                k.lu().try_inverse().ok_or(Error::from(SimulationError::SingularStepMatrix { dt: h }))?;
            let mut rhs = unit_v.clone();
            rhs.view_mut((0, 0), (n, n)).copy_from(&(&aq * &jq * h));
            let du_x = &inv * rhs;
            let du_t = &inv * &minv * h;
            assemble(&step, &(&du_x * h), du_x, &(&du_t * h), du_t)
        }
        other => return Err(SimulationError::StepJacobianUnsupported { integrator: other.name() }.into()),
    })
}
