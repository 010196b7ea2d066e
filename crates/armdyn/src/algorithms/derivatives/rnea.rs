//! Derivatives of inverse dynamics, `∂τ/∂q`, `∂τ/∂q̇` (and `∂τ/∂q̈ = M` on the way), by the chain
//! rule through the recursive Newton–Euler algorithm in the world frame.
//!
//! Carpentier & Mansard, RSS 2018, §III; Pinocchio `computeRNEADerivatives`. In the world frame a
//! change of q_k turns the subtree of joint k rigidly about the world axis S_k, which leaves
//! every torque of that subtree unchanged except through the motion of k's parent: what remains
//! are the rates ψ_k = Ṡ_k and α_k = S̈_k of the axis.

use crate::data::Data;
use crate::error::AlgorithmError;
use crate::model::Model;
use crate::spatial::{skew, Inertia, Mat3, Motion, Vec3};
use crate::Friction;
use nalgebra::DMatrix;

use super::{Derivatives, InverseDynamicsDerivatives};

/// Computes the derivatives of the rigid-body inverse dynamics
/// `τ(q, q̇, q̈) = M(q) q̈ + C(q, q̇) q̇ + g(q)` with respect to q and q̇.
///
/// World frame, about the world origin, S_i the world motion subspace, λ(k) the parent, a_0 = −g:
///
/// ```text
/// forward, i = 0..n:  ψ_i = v_λ × S_i                  α_i = a_λ × S_i + v_λ × ψ_i
///                     v_i = v_λ + S_i q̇_i               a_i = a_λ + S_i q̈_i + ψ_i q̇_i
///                     I_i = 0X*_i I_i iX_0   h_i = I_i v_i   f_i = I_i a_i + v_i ×* h_i
///                     İ_i = v_i ×* I_i − I_i v_i×     (the rate of the world inertia: mass part 0,
///                            ḣ = ω × h + m v,  dĪ = [ω]Ī − Ī[ω] + 2 (v·h) 1 − v hᵀ − h vᵀ)
/// backward, i = n..0: I^c, İ^c, H^c = Σ h_j, F = Σ f_j over the subtree of i
///                     U_i = I^c_i S_i                    W_i = İ^c_i S_i − S_i ×* H^c_i
///                     Γ_i = I^c_i α_i + İ^c_i ψ_i + ψ_i ×* H^c_i + S_i ×* F_i
///                     Λ_i = 2 I^c_i ψ_i + İ^c_i S_i + S_i ×* H^c_i
/// for k an ancestor of i or i itself (k ⪯ i), and for k a descendant of i (k ≻ i):
///     ∂τ_i/∂q_k = U_i·α_k + W_i·ψ_k   (k ⪯ i)         ∂τ_i/∂q_k = S_i·Γ_k   (k ≻ i)
///     ∂τ_i/∂q̇_k = 2 U_i·ψ_k + W_i·S_k (k ⪯ i)         ∂τ_i/∂q̇_k = S_i·Λ_k   (k ≻ i)
///     M_ik      = U_i·S_k             (k ⪯ i)         M_ik      = S_i·U_k   (k ≻ i)
/// and 0 for joints on different branches.
/// ```
///
/// Derivation: ∂S_i/∂q_k = S_k × S_i, ∂v_i/∂q_k = S_k × v_i + ψ_k and
/// ∂a_i/∂q_k = S_k × a_i + α_k + ψ_k × v_i for k ⪯ i; the terms S_k × (·) turn the subtree
/// rigidly and cancel in τ_i = S_iᵀ F_i when k ⪯ i; for k ≻ i they leave S_k ×* F_k. Likewise
/// ∂v_i/∂q̇_k = S_k and ∂a_i/∂q̇_k = S_k × v_i + 2 ψ_k.
///
/// Carpentier & Mansard (RSS 2018), Pinocchio `computeRNEADerivatives` (which also returns M).
/// With friction (`friction` ≠ `None`), viscous friction adds B = diag(b) to ∂τ/∂q̇; the
/// Coulomb term τ_c(q̇) is piecewise constant in q̇ (its derivative is zero for q̇ ≠ 0 and does
/// not exist at q̇ = 0, where zero is returned too); ∂τ/∂q̈ = M. `q`, `qd`, `qdd` have length
/// nv. Results (nv × nv, row i = torque i, column k = coordinate k): ∂τ/∂q in
/// `derivatives.dtau_dq`, ∂τ/∂q̇ in `derivatives.dtau_dqd` (returned by name), M in
/// `data.mass_matrix` and the rigid-body τ in `data.tau`. Allocates nothing after the first call.
///
/// # Errors
/// [`AlgorithmError::Dimension`] or [`AlgorithmError::NonFinite`] naming the argument;
/// [`AlgorithmError::Memory`] when the first call cannot allocate the results.
///
/// ```
/// use armdyn::{builtin, Data, Derivatives, Friction, rnea_derivatives};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let (mut data, mut derivatives) = (Data::new(&model), Derivatives::new(&model));
/// // At rest, the planar arm's torque changes only through gravity: ∂τ/∂q̇ = 0, and
/// // ∂τ_2/∂q_1 = ∂τ_2/∂q_2 = −g m2 L2 sin(q1 + q2) = 0 at q = 0.
/// let z = [0.0, 0.0];
/// let d = rnea_derivatives(&model, &mut data, &mut derivatives, &z, &z, &z, Friction::None).unwrap();
/// assert!(d.dtau_dqd.iter().all(|x| x.abs() < 1e-12));
/// assert!(d.dtau_dq[(1, 0)].abs() < 1e-12 && d.dtau_dq[(1, 1)].abs() < 1e-12);
/// ```
#[doc(alias = "computeRNEADerivatives")]
#[doc(alias = "inverse_dynamics_derivatives")]
pub fn rnea_derivatives<'w>(
    model: &Model,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    friction: Friction,
) -> Result<InverseDynamicsDerivatives<'w>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("qdd", qdd)])?;
    data.reserve_mass_matrix()?;
    derivatives.reserve_inverse(model.nv())?;
    rnea_derivatives_unchecked(model, data, derivatives, q, qd, Some(qdd), true);
    add_viscous(model, &mut derivatives.dtau_dqd, friction);
    Ok(InverseDynamicsDerivatives { dtau_dq: &derivatives.dtau_dq, dtau_dqd: &derivatives.dtau_dqd })
}

/// Computes the derivatives of the Coriolis and centrifugal torque C(q, q̇) q̇ with respect to q
/// and q̇: [`rnea_derivatives`] at q̈ = 0 without gravity.
///
/// ```text
/// ∂(C q̇)/∂q  (nv × nv)  in derivatives.dtau_dq
/// ∂(C q̇)/∂q̇  (nv × nv)  in derivatives.dtau_dqd   (= C + ∂C/∂q̇ · q̇, not C)
/// ```
///
/// Returned as an [`InverseDynamicsDerivatives`] (its `dtau_dq` is ∂(C q̇)/∂q). Allocates
/// nothing after the first call. `data.tau` holds C q̇ afterwards.
///
/// # Errors
/// As [`rnea_derivatives`].
pub fn coriolis_derivatives<'w>(
    model: &Model,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    q: &[f64],
    qd: &[f64],
) -> Result<InverseDynamicsDerivatives<'w>, AlgorithmError> {
    model.check_state(q, &[("qd", qd)])?;
    data.reserve_mass_matrix()?;
    derivatives.reserve_inverse(model.nv())?;
    rnea_derivatives_unchecked(model, data, derivatives, q, qd, None, false);
    Ok(InverseDynamicsDerivatives { dtau_dq: &derivatives.dtau_dq, dtau_dqd: &derivatives.dtau_dqd })
}

/// Adds the viscous coefficients to the diagonal of ∂τ/∂q̇ (nothing for `Friction::None`).
pub(crate) fn add_viscous(model: &Model, dtau_dqd: &mut DMatrix<f64>, friction: Friction) {
    if friction != Friction::None {
        for (k, j) in model.joints().iter().enumerate() {
            dtau_dqd[(k, k)] += j.damping;
        }
    }
}

/// `İ = v ×* I − I v×` of a rigid body of world inertia `i` moving with `v` (mass part zero).
#[inline(always)]
fn inertia_rate(i: &Inertia, v: &Motion) -> Inertia {
    let h = i.h;
    let p = skew(&v.w) * i.i_o;
    let vh = 2.0 * v.v.dot(&h);
    let sym = v.v * h.transpose();
    let i_o = p + p.transpose() - sym - sym.transpose() + Mat3::from_diagonal_element(vh);
    Inertia { mass: 0.0, h: v.w.cross(&h) + v.v * i.mass, i_o }
}

/// The passes of [`rnea_derivatives`]. `qdd = None`: q̈ = 0; `gravity = false`: a_0 = 0.
pub(crate) fn rnea_derivatives_unchecked(
    model: &Model,
    data: &mut Data,
    d: &mut Derivatives,
    q: &[f64],
    qd: &[f64],
    qdd: Option<&[f64]>,
    gravity: bool,
) {
    passes(model, data, d, q, qd, qdd, gravity);
    fill_mass_matrix(model, data, d);
    fill_derivatives(model, data, d);
}

/// The forward and backward passes: everything per joint that the entries need, τ in
/// `data.tau` (with q̈ = 0: the bias C q̇ + g).
pub(crate) fn passes(
    model: &Model,
    data: &mut Data,
    d: &mut Derivatives,
    q: &[f64],
    qd: &[f64],
    qdd: Option<&[f64]>,
    gravity: bool,
) {
    let n = model.nv();
    let a0 = Motion::new(Vec3::zeros(), if gravity { -model.gravity() } else { Vec3::zeros() });
    crate::joint::sin_cos_angles(&model.jm, q, &mut data.angle, &mut data.sin_q, &mut data.cos_q);
    for i in 0..n {
        let x = model.jm[i].calc(q[i], data.sin_q[i], data.cos_q[i]);
        let parent = model.parent[i];
        let o = x.compose_onto(parent.map(|p| &data.o_m_i[p]));
        let axis: Vec3 = o.rot.column(2).into();
        let s = if model.jm[i].prismatic {
            Motion { w: Vec3::zeros(), v: axis }
        } else {
            Motion { w: axis, v: o.trans.cross(&axis) }
        };
        let (v_p, a_p) = match parent {
            Some(p) => (d.v[p], d.a[p]),
            None => (Motion::zero(), a0),
        };
        // ψ_i = v_λ × S_i,  α_i = a_λ × S_i + v_λ × ψ_i
        let psi = v_p.cross_motion(&s);
        d.alpha[i] = a_p.cross_motion(&s) + v_p.cross_motion(&psi);
        // v_i = v_λ + S_i q̇_i,  a_i = a_λ + S_i q̈_i + ψ_i q̇_i
        let v = v_p + s * qd[i];
        let mut a = a_p + psi * qd[i];
        if let Some(qdd) = qdd {
            a = a + s * qdd[i];
        }
        // I_i in the world; h_i = I_i v_i; f_i = I_i a_i + v_i ×* h_i; İ_i
        let inertia = model.inertia[i].transformed(&o);
        let h = inertia.mul_motion(&v);
        d.f_c[i] = inertia.mul_motion(&a) + v.cross_force(&h);
        d.h_c[i] = h;
        d.di_c[i] = inertia_rate(&inertia, &v);
        d.o_i[i] = inertia;
        d.i_c[i] = inertia;
        d.psi[i] = psi;
        d.v[i] = v;
        d.a[i] = a;
        data.o_s[i] = s;
        data.o_m_i[i] = o;
    }
    for i in (0..n).rev() {
        let s = data.o_s[i];
        let (psi, alpha) = (d.psi[i], d.alpha[i]);
        let (i_c, di_c, h_c, f_c) = (d.i_c[i], d.di_c[i], d.h_c[i], d.f_c[i]);
        // τ_i = S_i·F_i (+ armature q̈_i)
        data.tau[i] = s.dot(&f_c) + qdd.map_or(0.0, |a| model.armature[i] * a[i]);
        // U_i = I^c S,  W_i = İ^c S − S ×* H^c
        d.u[i] = i_c.mul_motion(&s);
        let s_h = s.cross_force(&h_c);
        let di_s = di_c.mul_motion(&s);
        d.w[i] = di_s - s_h;
        // Γ_i = I^c α + İ^c ψ + ψ ×* H^c + S ×* F,  Λ_i = 2 I^c ψ + İ^c S + S ×* H^c
        d.gamma[i] =
            i_c.mul_motion(&alpha) + di_c.mul_motion(&psi) + psi.cross_force(&h_c) + s.cross_force(&f_c);
        d.lambda[i] = i_c.mul_motion(&psi) * 2.0 + di_s + s_h;
        if let Some(p) = model.parent[i] {
            d.i_c[p] += i_c;
            d.di_c[p] += di_c;
            d.h_c[p] += h_c;
            d.f_c[p] += f_c;
        }
    }
}

/// Adds what an acceleration `qdd` changes in [`passes`] run with q̈ = 0 (all of it is linear
/// in q̈): `Δa_i = Δa_λ + S_i q̈_i`, `Δα_i = Δa_λ × S_i`, `ΔF_i = Σ_subtree I_j Δa_j`,
/// `ΔΓ_i = I^c_i Δα_i + S_i ×* ΔF_i`, `Δτ_i = S_i·ΔF_i + armature_i q̈_i`.
pub(crate) fn add_acceleration(model: &Model, data: &mut Data, d: &mut Derivatives, qdd: &[f64]) {
    let n = model.nv();
    // (the passes' v, a and F are not needed any more: they hold Δa, Δα and ΔF here)
    for i in 0..n {
        let s = data.o_s[i];
        let da_p = match model.parent[i] {
            Some(p) => d.v[p],
            None => Motion::zero(),
        };
        let da = da_p + s * qdd[i];
        let dalpha = da_p.cross_motion(&s);
        d.alpha[i] = d.alpha[i] + dalpha;
        d.a[i] = dalpha;
        d.f_c[i] = d.o_i[i].mul_motion(&da);
        d.v[i] = da;
    }
    for i in (0..n).rev() {
        let s = data.o_s[i];
        let df = d.f_c[i];
        data.tau[i] += s.dot(&df) + model.armature[i] * qdd[i];
        d.gamma[i] += d.i_c[i].mul_motion(&d.a[i]) + s.cross_force(&df);
        if let Some(p) = model.parent[i] {
            d.f_c[p] += df;
        }
    }
}

/// `data.mass_matrix`: `M_ik = U_i·S_k` (k ⪯ i), `S_i·U_k` (k ≻ i), 0 across branches, plus
/// the armature on the diagonal.
pub(crate) fn fill_mass_matrix(model: &Model, data: &mut Data, d: &Derivatives) {
    let n = model.nv();
    let m = &mut data.mass_matrix;
    for k in 0..n {
        let (s_k, u_k) = (data.o_s[k], d.u[k]);
        let col = &mut m.as_mut_slice()[k * n..(k + 1) * n];
        for (i, c) in col.iter_mut().enumerate() {
            *c = if model.is_ancestor(k, i) {
                s_k.dot(&d.u[i])
            } else if model.is_ancestor(i, k) {
                data.o_s[i].dot(&u_k)
            } else {
                0.0
            };
        }
        col[k] += model.armature[k];
    }
}

/// `dtau_dq`, `dtau_dqd` from the per-joint quantities of [`passes`] (the table of
/// [`rnea_derivatives`]).
pub(crate) fn fill_derivatives(model: &Model, data: &Data, d: &mut Derivatives) {
    let n = model.nv();
    let (dq, dv) = (d.dtau_dq.as_mut_slice(), d.dtau_dqd.as_mut_slice());
    for k in 0..n {
        let (s_k, psi_k, alpha_k) = (data.o_s[k], d.psi[k], d.alpha[k]);
        let (gamma_k, lambda_k) = (d.gamma[k], d.lambda[k]);
        let (cq, cv) = (&mut dq[k * n..(k + 1) * n], &mut dv[k * n..(k + 1) * n]);
        for i in 0..n {
            (cq[i], cv[i]) = if model.is_ancestor(k, i) {
                let (u, w) = (&d.u[i], &d.w[i]);
                (alpha_k.dot(u) + psi_k.dot(w), 2.0 * psi_k.dot(u) + s_k.dot(w))
            } else if model.is_ancestor(i, k) {
                let s_i = &data.o_s[i];
                (s_i.dot(&gamma_k), s_i.dot(&lambda_k))
            } else {
                (0.0, 0.0)
            };
        }
    }
}
