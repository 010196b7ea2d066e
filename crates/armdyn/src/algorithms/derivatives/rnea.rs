//! Derivatives of inverse dynamics, `∂τ/∂q`, `∂τ/∂q̇` (and `∂τ/∂q̈ = M` on the way), by the chain
//! rule through the recursive Newton–Euler algorithm in the world frame.
//!
//! Carpentier & Mansard, RSS 2018, §III; Pinocchio `computeRNEADerivatives`. In the world frame a
//! change of q_k turns the subtree of joint k rigidly about the world axis S_k, which leaves
//! every torque of that subtree unchanged except through the motion of k's parent: what remains
//! are the rates ψ_k = Ṡ_k and α_k = S̈_k of the axis.

use crate::algorithms::rnea::{check_forces, external_force};
use crate::algorithms::topology::{angles, dispatch_tree, placement, Topology};
use crate::data::Data;
use crate::error::AlgorithmError;
use crate::model::Model;
use crate::spatial::{skew, Force, Inertia, Mat3, Motion, Se3, Vec3};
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
/// On a model with joints of several dofs the rows and columns are velocity indices (dofs) and
/// derivatives in q are in the tangent space (`q ⊕ ε e_k`, [`Model::integrate`]). Every dof of
/// a joint is attached to its child body: the joint's dofs share v = v_λ + Σ S_m q̇_m and
/// a = a_λ + Σ (S_m q̈_m + ψ_m q̇_m), ψ_k and α_k take the joint's parent v_λ, a_λ, "k ⪯ i"
/// holds for every k of i's own joint (those after i too: `∂S_i/∂q_k = S_k × S_i`), and in ∂τ/∂q̇
/// `2 ψ_k` becomes `χ_k = (v_λ + v) × S_k`; Λ_k = I^c_k χ_k + İ^c_k S_k + S_k ×* H^c_k.
///
/// Derivation: ∂S_i/∂q_k = S_k × S_i, ∂v_i/∂q_k = S_k × v_i + ψ_k and
/// ∂a_i/∂q_k = S_k × a_i + α_k + ψ_k × v_i for k ⪯ i; the terms S_k × (·) turn the subtree
/// rigidly and cancel in τ_i = S_iᵀ F_i when k ⪯ i; for k ≻ i they leave S_k ×* F_k. Likewise
/// ∂v_i/∂q̇_k = S_k and ∂a_i/∂q̇_k = S_k × v_i + 2 ψ_k.
///
/// Carpentier & Mansard (RSS 2018), Pinocchio `computeRNEADerivatives` (which also returns M).
/// With friction (`friction` ≠ `None`), viscous friction adds B = diag(b) to ∂τ/∂q̇; the
/// Coulomb term τ_c(q̇) is piecewise constant in q̇ (its derivative is zero for q̇ ≠ 0 and does
/// not exist at q̇ = 0, where zero is returned too); ∂τ/∂q̈ = M. `q` has length nq, `qd`,
/// `qdd` length nv. Results (nv × nv, row i = torque i, column k = coordinate k): ∂τ/∂q in
/// `derivatives.dtau_dq`, ∂τ/∂q̇ in `derivatives.dtau_dqd` (returned by name), M in
/// `data.mass_matrix` and the rigid-body τ in `data.tau`. Allocates nothing after the first call.
///
/// # Errors
/// [`AlgorithmError::Dimension`], [`AlgorithmError::ConfigurationDimension`],
/// [`AlgorithmError::NonFinite`] or [`AlgorithmError::NotUnit`] naming the argument (and joint);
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
    inverse_dynamics_derivatives(model, data, derivatives, (q, qd, qdd), None, friction)
}

/// Computes the derivatives of the inverse dynamics under external forces,
/// `τ = M q̈ + C q̇ + g + τ_f − Σ_j J_jᵀ f_j` ([`crate::rnea_with_forces`]), with respect to q
/// and q̇: Pinocchio's `computeRNEADerivatives(model, data, q, v, a, fext)`.
///
/// `fext[j]` is the spatial force on joint j's body, in joint j's frame about its origin, and
/// constant there: it turns with the body. In the world frame it enters the body force,
/// `f_b = I_b a_b + v_b ×* I_b v_b − ⁰X*_b f_ext,b`, and from there every term of
/// [`rnea_derivatives`] that reads F (the rigid turn `S_k ×* F_k` in Γ_k carries its
/// derivative); ∂τ/∂q̇ does not change. Results as [`rnea_derivatives`] (τ with the forces in
/// `data.tau`). Allocates nothing after the first call.
///
/// # Errors
/// As [`rnea_derivatives`]; `fext` of another length than the number of joints, or not finite.
///
/// ```
/// use armdyn::{builtin, spatial::Force, Data, Derivatives, Friction};
/// use armdyn::{rnea_derivatives, rnea_derivatives_with_forces};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let (mut data, mut derivatives) = (Data::new(&model), Derivatives::new(&model));
/// let (q, qd, qdd) = ([0.3, -0.2], [0.5, 1.0], [0.1, 0.2]);
/// // no force: the derivatives of rnea
/// let none = [Force::zero(); 2];
/// let d = rnea_derivatives_with_forces(&model, &mut data, &mut derivatives, &q, &qd, &qdd, &none, Friction::None)
///     .unwrap();
/// let (dq, dv) = (d.dtau_dq.clone(), d.dtau_dqd.clone());
/// let d = rnea_derivatives(&model, &mut data, &mut derivatives, &q, &qd, &qdd, Friction::None).unwrap();
/// assert!((&dq - d.dtau_dq).amax() < 1e-12 && (&dv - d.dtau_dqd).amax() < 1e-12);
/// ```
#[doc(alias = "computeRNEADerivatives")]
#[allow(clippy::too_many_arguments)]
pub fn rnea_derivatives_with_forces<'w>(
    model: &Model,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    fext: &[Force],
    friction: Friction,
) -> Result<InverseDynamicsDerivatives<'w>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("qdd", qdd)])?;
    check_forces(model, fext)?;
    inverse_dynamics_derivatives(model, data, derivatives, (q, qd, qdd), Some(fext), friction)
}

/// [`rnea_derivatives`] (with `fext`: [`rnea_derivatives_with_forces`]) on checked inputs: on
/// a model with coupled joints over the full tree (see [`super::coupled::inverse_dynamics`]).
fn inverse_dynamics_derivatives<'w>(
    model: &Model,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
    fext: Option<&[Force]>,
    friction: Friction,
) -> Result<InverseDynamicsDerivatives<'w>, AlgorithmError> {
    if let Some(r) = model.reduction.as_deref() {
        let body = |data: &mut Data, d: &mut Derivatives, q: &[f64], [qd, qdd]: [&[f64]; 2]| {
            rnea_derivatives_unchecked(model, data, d, q, qd, Some(qdd), true, fext);
            add_viscous(model, &mut d.dtau_dqd, friction);
        };
        return super::coupled::inverse_dynamics(model, r, data, derivatives, q, [qd, qdd], body);
    }
    data.reserve_mass_matrix()?;
    derivatives.reserve_inverse(model.nv_full())?;
    rnea_derivatives_unchecked(model, data, derivatives, q, qd, Some(qdd), true, fext);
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
    if let Some(r) = model.reduction.as_deref() {
        let body = |data: &mut Data, d: &mut Derivatives, q: &[f64], [qd, _]: [&[f64]; 2]| {
            rnea_derivatives_unchecked(model, data, d, q, qd, None, false, None)
        };
        return super::coupled::inverse_dynamics(model, r, data, derivatives, q, [qd, &[]], body);
    }
    data.reserve_mass_matrix()?;
    derivatives.reserve_inverse(model.nv_full())?;
    rnea_derivatives_unchecked(model, data, derivatives, q, qd, None, false, None);
    Ok(InverseDynamicsDerivatives { dtau_dq: &derivatives.dtau_dq, dtau_dqd: &derivatives.dtau_dqd })
}

/// Adds the viscous coefficients to the diagonal of ∂τ/∂q̇ (nothing for `Friction::None`); a
/// multi-dof joint's coefficient applies to each of its dofs, as in [`crate::friction_torque`].
pub(crate) fn add_viscous(model: &Model, dtau_dqd: &mut DMatrix<f64>, friction: Friction) {
    if friction != Friction::None {
        let joints = model.joints();
        for k in 0..model.nv_full() {
            dtau_dqd[(k, k)] += joints[model.dof_joint[k]].damping;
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

/// The passes of [`rnea_derivatives`]. `qdd = None`: q̈ = 0; `gravity = false`: a_0 = 0;
/// `fext`: external forces on the bodies (checked).
pub(crate) fn rnea_derivatives_unchecked(
    model: &Model,
    data: &mut Data,
    d: &mut Derivatives,
    q: &[f64],
    qd: &[f64],
    qdd: Option<&[f64]>,
    gravity: bool,
    fext: Option<&[Force]>,
) {
    passes(model, data, d, q, qd, qdd, gravity, fext);
    fill_mass_matrix(model, data, d);
    fill_derivatives(model, data, d);
}

/// The number of dofs of the joint whose first dof is `i` (1 on a one-axis model).
#[inline(always)]
pub(crate) fn joint_width<T: Topology>(model: &Model, i: usize) -> usize {
    if T::MULTI {
        model.joints()[model.dof_joint[i]].kind.nv()
    } else {
        1
    }
}

/// Whether a tangent motion of dof `k` turns dof `i` (its axis and its body): k's joint is an
/// ancestor of i's or is i's own joint. On a one-axis model `Model::is_ancestor(k, i)`; on a
/// multi-dof model every dof of a joint moves the child body, so all dofs of the joint count,
/// those after `i` included.
#[inline(always)]
pub(crate) fn turns<T: Topology>(model: &Model, k: usize, i: usize) -> bool {
    if T::MULTI {
        model.is_ancestor(model.joints()[model.dof_joint[k]].idx_v, i)
    } else {
        model.is_ancestor(k, i)
    }
}

/// The world motion subspace of a dof whose internal frame is at `o` (its z axis).
#[inline(always)]
pub(crate) fn world_subspace(prismatic: bool, o: &Se3) -> Motion {
    let axis: Vec3 = o.rot.column(2).into();
    if prismatic {
        Motion { w: Vec3::zeros(), v: axis }
    } else {
        Motion { w: axis, v: o.trans.cross(&axis) }
    }
}

/// The forward and backward passes: everything per dof that the entries need, τ in
/// `data.tau` (with q̈ = 0: the bias C q̇ + g; with `fext`, minus Σ Jᵀ f_ext).
#[allow(clippy::too_many_arguments)]
pub(crate) fn passes(
    model: &Model,
    data: &mut Data,
    d: &mut Derivatives,
    q: &[f64],
    qd: &[f64],
    qdd: Option<&[f64]>,
    gravity: bool,
    fext: Option<&[Force]>,
) {
    dispatch_tree!(model, passes_impl(model, data, d, q, qd, qdd, gravity, fext));
}

/// [`passes`] over a [`Topology`]: [`Tree`](crate::algorithms::topology::Tree) for one-axis
/// models (chains included), [`Multi`](crate::algorithms::topology::Multi) where a joint's dofs
/// go together. The forward pass takes one joint at a time (its nv_j dofs):
/// every dof of a joint is attached to the child body, so ψ_k, α_k use the joint's parent
/// v_λ, a_λ, and the body moves with the whole joint velocity
///
/// ```text
/// v = v_λ + Σ_k S_k q̇_k,   a = a_λ + Σ_k (S_k q̈_k + ψ_k q̇_k)   (k over the joint's dofs)
/// ```
///
/// (the cross terms `q̇_m q̇_k S_m × S_k` of `Σ_k v × S_k q̇_k` cancel pairwise).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn passes_impl<T: Topology>(
    model: &Model,
    data: &mut Data,
    d: &mut Derivatives,
    q: &[f64],
    qd: &[f64],
    qdd: Option<&[f64]>,
    gravity: bool,
    fext: Option<&[Force]>,
) {
    let n = model.nv_full();
    let a0 = Motion::new(Vec3::zeros(), if gravity { -model.gravity() } else { Vec3::zeros() });
    angles::<f64, T>(model, data, q);
    let mut i = 0;
    while i < n {
        let width = joint_width::<T>(model, i);
        let joint = i..i + width;
        // poses and world subspaces of the joint's dofs
        for k in joint.clone() {
            let x = placement::<f64, T>(model, data, q, k);
            let o = x.compose_onto(model.parent[k].map(|p| &data.o_m_i[p]));
            data.o_s[k] = world_subspace(model.jm[k].prismatic, &o);
            data.o_m_i[k] = o;
        }
        let (v_p, a_p) = match model.parent[i] {
            Some(p) => (d.v[p], d.a[p]),
            None => (Motion::zero(), a0),
        };
        let (mut v, mut a) = (v_p, a_p);
        for k in joint.clone() {
            let s = data.o_s[k];
            // ψ_k = v_λ × S_k,  α_k = a_λ × S_k + v_λ × ψ_k
            let psi = v_p.cross_motion(&s);
            d.alpha[k] = a_p.cross_motion(&s) + v_p.cross_motion(&psi);
            d.psi[k] = psi;
            // v = v_λ + Σ S_k q̇_k,  a = a_λ + Σ (S_k q̈_k + ψ_k q̇_k)
            v = v + s * qd[k];
            a = a + psi * qd[k];
            if let Some(qdd) = qdd {
                a = a + s * qdd[k];
            }
        }
        if T::MULTI {
            // χ_k = ∂a/∂q̇_k − S_k × v = (v_λ + v) × S_k (2 ψ_k for a one-axis joint)
            let both = v_p + v;
            for k in joint.clone() {
                d.chi[k] = both.cross_motion(&data.o_s[k]);
            }
        }
        let body = i + width - 1;
        for k in joint {
            d.v[k] = v;
            d.a[k] = a;
            if T::MULTI && k != body {
                // a multi-dof joint's inertia is its body's, on its last dof: the others carry none
                (d.o_i[k], d.i_c[k], d.di_c[k]) = (Inertia::zero(), Inertia::zero(), Inertia::zero());
                (d.h_c[k], d.f_c[k]) = (Force::zero(), Force::zero());
                continue;
            }
            // I_k in the world; h_k = I_k v; f_k = I_k a + v ×* h_k; İ_k
            let inertia = model.inertia[k].transformed(&data.o_m_i[k]);
            let h = inertia.mul_motion(&v);
            d.f_c[k] = inertia.mul_motion(&a) + v.cross_force(&h);
            d.h_c[k] = h;
            d.di_c[k] = inertia_rate(&inertia, &v);
            d.o_i[k] = inertia;
            d.i_c[k] = inertia;
        }
        i += width;
    }
    if let Some(fext) = fext {
        // f_b −= ⁰X*_b f_ext (the force in the world, about the origin)
        for (j, f) in fext.iter().enumerate() {
            let b = model.body_dof(j);
            d.f_c[b] = d.f_c[b] - data.o_m_i[b].act_force(&external_force(model, b, f));
        }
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
        // Γ_i = I^c α + İ^c ψ + ψ ×* H^c + S ×* F,  Λ_i = I^c χ + İ^c S + S ×* H^c (χ = 2ψ one-axis)
        d.gamma[i] =
            i_c.mul_motion(&alpha) + di_c.mul_motion(&psi) + psi.cross_force(&h_c) + s.cross_force(&f_c);
        d.lambda[i] = if T::MULTI {
            i_c.mul_motion(&d.chi[i]) + di_s + s_h
        } else {
            i_c.mul_motion(&psi) * 2.0 + di_s + s_h
        };
        if let Some(p) = model.parent[i] {
            d.i_c[p] += i_c;
            d.di_c[p] += di_c;
            d.h_c[p] += h_c;
            d.f_c[p] += f_c;
        }
    }
}

/// Adds what an acceleration `qdd` changes in [`passes`] run with q̈ = 0 (all of it is linear
/// in q̈): `Δa = Δa_λ + Σ_k S_k q̈_k` per joint, `Δα_k = Δa_λ × S_k`, `ΔF_i = Σ_subtree I_j Δa_j`,
/// `ΔΓ_i = I^c_i Δα_i + S_i ×* ΔF_i`, `Δτ_i = S_i·ΔF_i + armature_i q̈_i`.
pub(crate) fn add_acceleration(model: &Model, data: &mut Data, d: &mut Derivatives, qdd: &[f64]) {
    dispatch_tree!(model, add_acceleration_impl(model, data, d, qdd));
}

#[inline(always)]
fn add_acceleration_impl<T: Topology>(model: &Model, data: &mut Data, d: &mut Derivatives, qdd: &[f64]) {
    let n = model.nv_full();
    // (the passes' v, a and F are not needed any more: they hold Δa, Δα and ΔF here)
    let mut i = 0;
    while i < n {
        let width = joint_width::<T>(model, i);
        let da_p = match model.parent[i] {
            Some(p) => d.v[p],
            None => Motion::zero(),
        };
        let mut da = da_p;
        for k in i..i + width {
            let s = data.o_s[k];
            da = da + s * qdd[k];
            let dalpha = da_p.cross_motion(&s);
            d.alpha[k] = d.alpha[k] + dalpha;
            d.a[k] = dalpha;
        }
        for k in i..i + width {
            // (zero but on a joint's body dof, as in the passes)
            d.f_c[k] = if T::MULTI && k != i + width - 1 { Force::zero() } else { d.o_i[k].mul_motion(&da) };
            d.v[k] = da;
        }
        i += width;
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
    let n = model.nv_full();
    let m = data.mass_matrix.as_mut_slice();
    if !model.is_chain() {
        m.fill(0.0);
    }
    // M_ki = M_ik = S_k·U_i for i and each k ⪯ i, walking up from i
    for i in 0..n {
        let u_i = d.u[i];
        m[i * n + i] = data.o_s[i].dot(&u_i) + model.armature[i];
        let mut ancestor = model.parent[i];
        while let Some(k) = ancestor {
            let mki = data.o_s[k].dot(&u_i);
            m[i * n + k] = mki;
            m[k * n + i] = mki;
            ancestor = model.parent[k];
        }
    }
}

/// `dtau_dq`, `dtau_dqd` from the per-dof quantities of [`passes`] (the table of
/// [`rnea_derivatives`]; on a multi-dof model "k ⪯ i" reads "k's joint is an ancestor of i or
/// i's own joint", and 2ψ_k in ∂τ/∂q̇ is χ_k).
pub(crate) fn fill_derivatives(model: &Model, data: &Data, d: &mut Derivatives) {
    dispatch_tree!(model, fill_derivatives_impl(model, data, d));
}

#[inline(always)]
fn fill_derivatives_impl<T: Topology>(model: &Model, data: &Data, d: &mut Derivatives) {
    let n = model.nv_full();
    let (dq, dv) = (d.dtau_dq.as_mut_slice(), d.dtau_dqd.as_mut_slice());
    // ∂τ/∂q is zero along a free-flyer root's translations (`Model::root_translations`): those
    // columns are written as zeros, not summed from terms that cancel
    let still = model.root_translations();
    for k in 0..n {
        let (s_k, psi_k, alpha_k) = (data.o_s[k], d.psi[k], d.alpha[k]);
        let (gamma_k, lambda_k) = (d.gamma[k], d.lambda[k]);
        let chi_k = if T::MULTI { d.chi[k] } else { Motion::zero() };
        let moves = k >= still;
        let (cq, cv) = (&mut dq[k * n..(k + 1) * n], &mut dv[k * n..(k + 1) * n]);
        for i in 0..n {
            (cq[i], cv[i]) = if turns::<T>(model, k, i) {
                let (u, w) = (&d.u[i], &d.w[i]);
                let velocity = if T::MULTI { chi_k.dot(u) } else { 2.0 * psi_k.dot(u) };
                (if moves { alpha_k.dot(u) + psi_k.dot(w) } else { 0.0 }, velocity + s_k.dot(w))
            } else if model.is_ancestor(i, k) {
                let s_i = &data.o_s[i];
                (if moves { s_i.dot(&gamma_k) } else { 0.0 }, s_i.dot(&lambda_k))
            } else {
                (0.0, 0.0)
            };
        }
    }
}
