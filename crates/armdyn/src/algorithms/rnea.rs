//! Inverse dynamics by the Recursive Newton–Euler Algorithm.
//!
//! Featherstone, *Rigid Body Dynamics Algorithms* (2008), §5.3, Table 5.1; spatial_v2 `ID.m`;
//! Pinocchio `rnea`. Bodies are treated in their own (local) frames.

use crate::data::Data;
use crate::error::AlgorithmError;
use crate::model::{Friction, Model};
use crate::scalar::{lift3, Real};
use crate::spatial::{Force, Motion, V3};

use super::coupled::{self, Out};
use super::topology::{
    angles, dispatch, gathered, one_axis_angles, parent_value, placement, send_up, velocity, Multi, Topology,
};
use crate::joint::JointX;
use nalgebra::DVector;

/// Computes the joint torques, `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + τ_f(q̇)`, by the recursive
/// Newton–Euler algorithm, with the friction terms `τ_f` that `friction` selects.
///
/// ```text
/// forward, i = 0..n:   ⁱX_λ(i) = X_J(q_i) X_T(i)
///                      v_i = ⁱX_λ v_λ + S_i q̇_i                 (v_0 = 0)
///                      a_i = ⁱX_λ a_λ + S_i q̈_i + v_i × S_i q̇_i  (a_0 = −g, gravity)
///                      f_i = I_i a_i + v_i ×* I_i v_i
/// backward, i = n..0:  τ_i = S_iᵀ f_i + armature_i q̈_i (+ τ_f,i)
///                      f_λ(i) += λX_i* f_i
/// ```
///
/// Featherstone (2008) Table 5.1, spatial_v2 `ID.m`, Pinocchio `rnea` (which is
/// `Friction::None`); with friction, [`friction_torque`] is added. `q`, `qd`, `qdd` have length
/// nv; the result is stored in `data.tau` and returned. Checks lengths and finiteness at entry;
/// allocates nothing.
///
/// # Errors
/// [`AlgorithmError::Dimension`] or [`AlgorithmError::NonFinite`] naming the argument.
///
/// ```
/// use armdyn::{builtin, Data, Friction, rnea};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let mut data = Data::new(&model);
/// // At rest, horizontal arm: τ = g(q) = [g (m1 + m2) L1 + g m2 L2, g m2 L2] = [29.43, 9.81].
/// let tau = rnea(&model, &mut data, &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0], Friction::None).unwrap();
/// assert!((tau[0] - 29.43).abs() < 1e-12 && (tau[1] - 9.81).abs() < 1e-12);
/// ```
#[doc(alias = "inverse_dynamics")]
#[doc(alias = "ID")]
pub fn rnea<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    friction: Friction,
) -> Result<&'d DVector<S>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("qdd", qdd)])?;
    coupled::run(model, data, q, [qd, qdd], with_friction(friction), |data, q, [qd, qdd]| {
        rnea_unchecked(model, data, q, qd, qdd);
        add_friction(model, data, qd, friction);
    })?;
    Ok(&data.tau)
}

/// [`rnea`] without friction and without the entry checks (lengths must be nv).
/// On a floating base carrying one-axis joints it takes [`rnea_floating`], which keeps the
/// free-flyer's values on its body dof only; [`rnea_per_dof`] fills every dof's.
pub(crate) fn rnea_unchecked<S: Real>(model: &Model, data: &mut Data<S>, q: &[S], qd: &[S], qdd: &[S]) {
    if model.floating_one_axis {
        rnea_floating(model, data, q, qd, Some(qdd));
    } else {
        rnea_per_dof(model, data, q, qd, qdd);
    }
}

/// [`rnea_unchecked`] with every dof's placement, velocity, acceleration and force left in
/// `data` (`xj`, `v`, `a`, `f`), a multi-dof joint's followers included, for the walks that read
/// them dof by dof (the regressor's).
pub(crate) fn rnea_per_dof<S: Real>(model: &Model, data: &mut Data<S>, q: &[S], qd: &[S], qdd: &[S]) {
    dispatch!(model, rnea_impl::<S>(model, data, q, qd, Some(qdd)));
}

/// The RNEA of [`rnea`] (Featherstone Table 5.1) over a [`Topology`]: [`rnea_forward_pass`],
/// then [`rnea_backward_pass`]; `qdd = None` computes the bias (q̈ = 0) into `data.bias`.
#[inline(always)]
pub(crate) fn rnea_impl<S: Real, T: Topology>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: Option<&[S]>,
) {
    rnea_forward_pass::<S, T>(model, data, q, qd, qdd);
    rnea_backward_pass::<S, T>(model, data, qdd);
}

/// RNEA's forward pass: the placements, velocities, accelerations and body forces,
///
/// ```text
/// i = 0..n:  ⁱX_λ(i) = X_J(q_i) X_T(i)
///            v_i = ⁱX_λ v_λ + S_i q̇_i                 (v_0 = 0)
///            a_i = ⁱX_λ a_λ + S_i q̈_i + v_i × S_i q̇_i  (a_0 = −g)
///            f_i = I_i a_i + v_i ×* I_i v_i
/// ```
/// into `data.xj`, `data.v`, `data.a`, `data.f` (Pinocchio's `RneaForwardStep`).
#[inline(always)]
fn rnea_forward_pass<S: Real, T: Topology>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: Option<&[S]>,
) {
    angles::<S, T>(model, data, q);
    rnea_forward_steps::<S, T>(model, data, q, qd, qdd, 0);
}

/// The steps of [`rnea_forward_pass`] for the dofs `from..n`, after the sines and cosines, the
/// dofs before `from` done by the caller (their `data.v`, `data.a` read by their children; the
/// floating-base kernel's base).
#[inline(always)]
fn rnea_forward_steps<S: Real, T: Topology>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: Option<&[S]>,
    from: usize,
) {
    let a0 = gravity_acceleration::<S>(model);
    let (mut v_last, mut a_last) = (Motion::zero(), a0);
    for i in from..model.nv_full() {
        let joint = &model.jm[i];
        // ⁱX_λ(i) = X_J(q_i) X_T(i)
        let x = placement::<S, T>(model, data, q, i);
        data.xj[i] = x;
        let v_p = parent_value::<T, _>(model, i, &data.v, v_last, Motion::zero());
        let a_p = parent_value::<T, _>(model, i, &data.a, a_last, a0);
        // v_i = ⁱX_λ v_λ + S_i q̇_i
        let v = velocity::<S, T>(model, i, x.inv_act_motion(&v_p), qd);
        // a_i = ⁱX_λ a_λ + S_i q̈_i + v_i × S_i q̇_i
        let mut a = x.inv_act_motion(&a_p) + joint.cross_motion(&v, qd[i]);
        if let Some(qdd) = qdd {
            a = joint.plus_motion(a, qdd[i]);
        }
        // f_i = I_i a_i + v_i ×* I_i v_i
        let inertia = model.inertia[i].lifted::<S>();
        data.f[i] = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
        data.v[i] = v;
        data.a[i] = a;
        v_last = v;
        a_last = a;
    }
}

/// RNEA's backward pass: the subtree forces and their projections,
///
/// ```text
/// i = n..0:  τ_i = S_iᵀ f_i + armature_i q̈_i
///            f_λ(i) += λX_i* f_i
/// ```
/// from the forward pass's `data.f` and `data.xj`, into `data.tau` (`data.bias` when
/// `qdd = None`) (Pinocchio's `RneaBackwardStep`).
#[inline(always)]
fn rnea_backward_pass<S: Real, T: Topology>(model: &Model, data: &mut Data<S>, qdd: Option<&[S]>) {
    rnea_backward_steps::<S, T>(model, data, qdd, 0);
}

/// The steps of [`rnea_backward_pass`] for the dofs `n..from` (those before `from` are the
/// caller's: their forces have received their children's).
#[inline(always)]
fn rnea_backward_steps<S: Real, T: Topology>(
    model: &Model,
    data: &mut Data<S>,
    qdd: Option<&[S]>,
    from: usize,
) {
    let out = if qdd.is_some() { &mut data.tau } else { &mut data.bias };
    let mut carried = Force::zero();
    for i in (from..model.nv_full()).rev() {
        let f = gathered::<T, _>(data.f[i], carried);
        data.f[i] = f;
        // τ_i = S_iᵀ f_i + armature_i q̈_i
        out[i] = model.jm[i].project(&f) + qdd.map_or(S::zero(), |a| S::from_f64(model.armature[i]) * a[i]);
        // f_λ(i) += λX*_i f_i
        let up = data.xj[i].act_force(&f);
        send_up::<T, _>(model, i, &mut data.f, &mut carried, up);
    }
}

/// The RNEA on a free-flyer carrying one-axis joints (`Model::floating_one_axis`: legged
/// robots, mobile manipulators), the speed kernel tested against the per-dof passes
/// (`rnea_impl::<_, Multi>`): the free-flyer's six dofs in one step in the base's body frame b,
/// the one-axis tree's passes below it.
///
/// ```text
/// base:      ᵇX_0 = (⁰M_b(q))⁻¹,  v_b = S_b q̇_b,  a_b = ᵇX_0 a_0 + S_b q̈_b   (a_0 = −g; the
///            velocity product v_b × S_b q̇_b = v_b × v_b is zero)
///            f_b = I_b a_b + v_b ×* I_b v_b
/// i > b:     as rnea_forward_pass, rnea_backward_pass
/// base:      τ_b = S_bᵀ f_b (+ armature q̈_b)
/// ```
/// Into `data.tau` (`data.bias` when `qdd = None`); the per-joint values of the base are kept on
/// its body dof b (`data.xj[b]`, `data.v[b]`, `data.a[b]`, `data.f[b]`).
pub(crate) fn rnea_floating<S: Real>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: Option<&[S]>,
) {
    let h = &model.heads[0];
    let b = h.nv - 1;
    one_axis_angles(model, data, q);
    // the base, all six dofs at once in its body frame
    let x = JointX::General(h.calc_body(q));
    let v = h.body_motion(&qd[..=b]);
    let mut a = x.inv_act_motion(&gravity_acceleration::<S>(model));
    if let Some(qdd) = qdd {
        a = a + h.body_motion(&qdd[..=b]);
    }
    let inertia = model.inertia[b].lifted::<S>();
    data.f[b] = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
    (data.xj[b], data.v[b], data.a[b]) = (x, v, a);
    // the one-axis joints below it: the passes' own steps (every parent is in `data`)
    rnea_forward_steps::<S, Multi>(model, data, q, qd, qdd, b + 1);
    rnea_backward_steps::<S, Multi>(model, data, qdd, b + 1);
    let out = if qdd.is_some() { &mut data.tau } else { &mut data.bias };
    for k in 0..=b {
        out[k] = h.project(k, &data.f[b]) + qdd.map_or(S::zero(), |a| S::from_f64(model.armature[k]) * a[k]);
    }
}

/// `a_0 = −g`: gravity enters as an acceleration of the base.
#[inline(always)]
fn gravity_acceleration<S: Real>(model: &Model) -> Motion<S> {
    Motion::new(V3::zeros(), -lift3::<S>(&model.gravity()))
}

/// Computes the joint torques under external forces, `τ = M q̈ + C q̇ + g + τ_f − Σ_j J_jᵀ f_j`
/// (Pinocchio's `rnea(model, data, q, v, a, fext)`): `fext[j]` is the spatial force on joint j's
/// body (one per joint, model order), expressed in joint j's frame and taken about its origin
/// (Pinocchio's convention; `Force { n, f }`, torque then force), and `J_j` is that frame's
/// `Local` Jacobian. The forces help the motion: RNEA subtracts them from the body forces,
///
/// ```text
/// forward:   as rnea;  f_i = I_i a_i + v_i ×* I_i v_i − f_ext,i
/// backward:  as rnea
/// ```
/// Stored in `data.tau`; allocates nothing.
///
/// # Errors
/// As [`rnea`]; `fext` of another length than the number of joints, or not finite.
pub fn rnea_with_forces<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    fext: &[Force<S>],
    friction: Friction,
) -> Result<&'d DVector<S>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("qdd", qdd)])?;
    check_forces(model, fext)?;
    coupled::run(model, data, q, [qd, qdd], with_friction(friction), |data, q, [qd, qdd]| {
        dispatch!(model, rnea_forces_impl::<S>(model, data, q, qd, qdd, fext));
        add_friction(model, data, qd, friction);
    })?;
    Ok(&data.tau)
}

/// The results of an inverse dynamics with `friction` (τ, and τ_f when there is friction).
#[inline]
fn with_friction(friction: Friction) -> &'static [Out] {
    if friction == Friction::None {
        &[Out::Tau]
    } else {
        &[Out::Tau, Out::Friction]
    }
}

/// `τ += τ_f(q̇)` unless `friction` is [`Friction::None`].
#[inline]
fn add_friction<S: Real>(model: &Model, data: &mut Data<S>, qd: &[S], friction: Friction) {
    if friction != Friction::None {
        friction_unchecked(model, data, qd, friction);
        data.tau += &data.friction_torque;
    }
}

/// [`rnea_with_forces`]'s passes: RNEA's forward pass, the external forces taken off the body
/// forces, RNEA's backward pass.
fn rnea_forces_impl<S: Real, T: Topology>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    fext: &[Force<S>],
) {
    rnea_forward_pass::<S, T>(model, data, q, qd, Some(qdd));
    for (j, f) in fext.iter().enumerate() {
        let b = model.body_dof(j);
        data.f[b] = data.f[b] - external_force(model, b, f);
    }
    rnea_backward_pass::<S, T>(model, data, Some(qdd));
}

/// [`rnea_with_forces`] without friction and without the entry checks.
pub(crate) fn rnea_with_forces_unchecked<S: Real>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    fext: &[Force<S>],
) {
    dispatch!(model, rnea_forces_impl::<S>(model, data, q, qd, qdd, fext));
}

/// An external force given in joint frame of dof `b`'s joint, in dof b's internal frame.
#[inline]
pub(crate) fn external_force<S: Real>(model: &Model, b: usize, f: &Force<S>) -> Force<S> {
    model.internal[b].lift::<S>().inv_act_force(f)
}

/// `fext`: one finite force per joint.
pub(crate) fn check_forces<S: Real>(model: &Model, fext: &[Force<S>]) -> Result<(), AlgorithmError> {
    let n = model.joints().len();
    if fext.len() != n {
        return Err(AlgorithmError::JointCount { arg: "fext", expected: n, got: fext.len() });
    }
    for (j, f) in fext.iter().enumerate() {
        for (k, x) in f.to_array().iter().enumerate() {
            if let Some(value) = (0..S::LANES).map(|l| x.lane(l)).find(|v| !v.is_finite()) {
                let joint = model.joints()[j].name.clone();
                return Err(AlgorithmError::NonFinite { arg: "fext", index: 6 * j + k, joint, value });
            }
        }
    }
    Ok(())
}

/// Computes the bias (nonlinear effects) `C(q, q̇) q̇ + g(q)` = RNEA with q̈ = 0.
///
/// Pinocchio `nonLinearEffects`. Stored in `data.bias`; allocates nothing.
///
/// # Errors
/// As [`rnea`].
#[doc(alias = "nle")]
#[doc(alias = "nonLinearEffects")]
#[doc(alias = "nonlinear_effects")]
pub fn bias<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
) -> Result<&'d DVector<S>, AlgorithmError> {
    model.check_state(q, &[("qd", qd)])?;
    coupled::run(model, data, q, [qd], &[Out::Bias], |data, q, [qd]| bias_unchecked(model, data, q, qd))?;
    Ok(&data.bias)
}

pub(crate) fn bias_unchecked<S: Real>(model: &Model, data: &mut Data<S>, q: &[S], qd: &[S]) {
    if model.floating_one_axis {
        rnea_floating(model, data, q, qd, None);
    } else {
        dispatch!(model, rnea_impl::<S>(model, data, q, qd, None));
    }
}

/// Computes the friction torque `τ_f = B q̇ + τ_c sign(q̇)` selected by `friction`.
///
/// Viscous friction `b_i q̇_i` and Coulomb friction per joint,
///
/// ```text
/// τ_c(q̇) = τ_c⁺   if q̇ > 0        (Joint::friction)
///        = −τ_c⁻  if q̇ < 0        (Joint::friction_negative; τ_c⁻ = τ_c⁺ unless direction-dependent)
///        = 0      if q̇ = 0
/// ```
///
/// as Corke's Robotics Toolbox models `Tc = [Tc⁺, Tc⁻]` ([`Friction::torque`]). At exactly zero
/// velocity Coulomb friction exerts no torque (no stiction is modelled). Stored in
/// `data.friction_torque`; allocates nothing.
///
/// # Errors
/// [`AlgorithmError::Dimension`] or [`AlgorithmError::NonFinite`] naming `qd`.
pub fn friction_torque<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    qd: &[S],
    friction: Friction,
) -> Result<&'d DVector<S>, AlgorithmError> {
    model.check_vectors(&[("qd", qd)])?;
    coupled::run(model, data, &[], [qd], &[Out::Friction], |data, _, [qd]| {
        friction_unchecked(model, data, qd, friction)
    })?;
    Ok(&data.friction_torque)
}

/// The Coulomb part of `friction`'s torque, `τ_f(q̇) − B q̇` (zero unless [`Friction::Full`]),
/// into `out`: the part the implicit integrator takes at the step's initial velocity. With
/// coupled joints `Gᵀ τ_c(G q̇)`, every joint's own law at its own rate ([`friction_torque`]
/// twice; `data.friction_torque` is left at the viscous part). Allocates nothing.
///
/// # Errors
/// As [`friction_torque`].
pub(crate) fn coulomb_torque(
    model: &Model,
    data: &mut Data,
    qd: &[f64],
    friction: Friction,
    out: &mut [f64],
) -> Result<(), AlgorithmError> {
    if friction != Friction::Full {
        out.fill(0.0);
        return Ok(());
    }
    out.copy_from_slice(friction_torque(model, data, qd, Friction::Full)?.as_slice());
    for (o, b) in out.iter_mut().zip(friction_torque(model, data, qd, Friction::Viscous)?.iter()) {
        *o -= b;
    }
    Ok(())
}

pub(crate) fn friction_unchecked<S: Real>(model: &Model, data: &mut Data<S>, qd: &[S], friction: Friction) {
    #[inline(always)]
    fn each<S: Real>(joints: &[crate::model::Joint], qd: &[S], tau_f: &mut [S], friction: Friction) {
        for ((t, j), v) in tau_f.iter_mut().zip(joints).zip(qd) {
            *t = friction.torque(j, *v);
        }
    }
    let (joints, tau_f) = (model.joints(), data.friction_torque.as_mut_slice());
    if !model.one_axis {
        // a joint's coefficients apply to each of its degrees of freedom
        for (k, (t, v)) in tau_f.iter_mut().zip(qd).enumerate() {
            *t = friction.torque(&joints[model.dof_joint[k]], *v);
        }
        return;
    }
    // one loop per setting, each with its friction law inlined
    match friction {
        Friction::None => tau_f.fill(S::zero()),
        Friction::Viscous => each(joints, qd, tau_f, Friction::Viscous),
        Friction::Full => each(joints, qd, tau_f, Friction::Full),
    }
}

/// The joint torques including friction: [`rnea`] with `friction`.
///
/// # Errors
/// As [`rnea`].
#[deprecated(since = "0.2.0", note = "use `rnea(model, data, q, qd, qdd, friction)`")]
pub fn inverse_dynamics<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    friction: Friction,
) -> Result<&'d DVector<S>, AlgorithmError> {
    rnea(model, data, q, qd, qdd, friction)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{full_friction, FrictionCoefficients};
    use crate::testing::{random_model, RandomModelOptions, SplitMix64};

    /// The floating-base kernel gives the per-dof passes' τ and bias to round-off, on solo12
    /// and b1-z1 (on a free-flyer: the base's axes unit vectors in b) and on random trees of
    /// one-axis joints (prismatic ones, armature, fixed joints) on a free-flyer root, with random
    /// and with axis-aligned axes, also on lanes of four states.
    #[test]
    fn rnea_floating_is_the_per_dof_passes() {
        use crate::scalar::Lanes;
        use crate::testing::random_state;
        for (seed, model) in crate::testing::floating_test_models() {
            assert!(model.floating_one_axis, "seed {seed}");
            let mut rng = SplitMix64::new(seed);
            let (q, qd, qdd, _) = random_state(&model, &mut rng);
            let (mut a, mut b) = (Data::new(&model), Data::new(&model));
            rnea_floating(&model, &mut a, &q, &qd, Some(&qdd));
            rnea_impl::<f64, Multi>(&model, &mut b, &q, &qd, Some(&qdd));
            rnea_floating(&model, &mut a, &q, &qd, None);
            rnea_impl::<f64, Multi>(&model, &mut b, &q, &qd, None);
            for (what, x, y) in [("τ", &a.tau, &b.tau), ("bias", &a.bias, &b.bias)] {
                let scale = y.amax().max(1.0);
                for (k, (x, y)) in x.iter().zip(y.iter()).enumerate() {
                    assert!((x - y).abs() <= 1e-13 * scale, "seed {seed} {what}[{k}]: {x} against {y}");
                }
            }
            // four states in lanes: each lane the f64 kernel's bits
            let states: Vec<_> = (0..4).map(|_| random_state(&model, &mut rng)).collect();
            // entry k of part `part` (0 q, 1 q̇, 2 q̈) of each state, as lanes
            let lanes_of = |part: usize, len: usize| -> Vec<Lanes<4>> {
                let pick =
                    |s: &(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>), k: usize| [&s.0, &s.1, &s.2][part][k];
                (0..len).map(|k| Lanes::<4>(std::array::from_fn(|l| pick(&states[l], k)))).collect()
            };
            let (ql, qdl, qddl) = (lanes_of(0, model.nq()), lanes_of(1, model.nv()), lanes_of(2, model.nv()));
            let mut lanes = Data::<Lanes<4>>::with_scalar(&model);
            rnea_floating(&model, &mut lanes, &ql, &qdl, Some(&qddl));
            for (l, s) in states.iter().enumerate() {
                rnea_floating(&model, &mut a, &s.0, &s.1, Some(&s.2));
                for k in 0..model.nv() {
                    assert_eq!(
                        lanes.tau[k].0[l].to_bits(),
                        a.tau[k].to_bits(),
                        "seed {seed} lane {l} τ[{k}]"
                    );
                }
            }
        }
    }

    /// The arrays' friction torque is `Friction::torque` joint by joint, bit for bit, for every
    /// setting: on random trees with friction and on the Puma 560 (direction-dependent Coulomb
    /// friction), at velocities of both signs and exactly zero.
    #[test]
    fn friction_coefficients_give_the_joint_by_joint_torque() {
        let mut models: Vec<Model> = (0..6)
            .map(|seed| random_model(&RandomModelOptions::everything(3 + 4 * seed as usize, seed)).unwrap())
            .collect();
        models.push(crate::load_model("puma560").unwrap());
        let mut rng = SplitMix64::new(3);
        for model in &models {
            assert!(model.has_friction());
            let mut data = Data::new(model);
            for friction in [Friction::None, Friction::Viscous, Friction::Full] {
                let law = FrictionCoefficients::new(model);
                for trial in 0..20 {
                    let qd: Vec<f64> = (0..model.nv_full())
                        .map(|k| if (k + trial) % 3 == 0 { 0.0 } else { rng.uniform(-3.0, 3.0) })
                        .collect();
                    let (b, pos, neg) = law.arrays();
                    let fast: Vec<f64> = (0..model.nv_full())
                        .map(|k| match friction {
                            Friction::None => 0.0,
                            Friction::Viscous => b[k] * qd[k],
                            Friction::Full => full_friction(b[k], pos[k], neg[k], qd[k]),
                        })
                        .collect();
                    friction_unchecked(model, &mut data, &qd, friction);
                    for (k, (a, b)) in fast.iter().zip(data.friction_torque.iter()).enumerate() {
                        assert_eq!(a.to_bits(), b.to_bits(), "{friction:?}, joint {k}, q̇ = {}", qd[k]);
                    }
                }
            }
        }
    }
}
