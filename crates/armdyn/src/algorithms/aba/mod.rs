//! Forward dynamics by the Articulated Body Algorithm, O(n).
//!
//! Featherstone (2008) §7.3, Table 7.1; spatial_v2 `FDab.m`; Pinocchio `aba`.

use crate::data::{ArticulatedInertia, Data};
use crate::error::AlgorithmError;
use crate::model::Model;
use crate::scalar::{lift3, Real};
use crate::spatial::{Force, Motion, V3};
use nalgebra::DVector;

use super::coupled;
use super::crba::crba_unchecked;
use super::rnea::bias_unchecked;
use super::rnea::friction_unchecked;
use super::topology::{
    angles, dispatch, gathered, gathered_fresh, parent_value, placement, send_up, start, velocity, Topology,
};
use crate::model::Friction;

/// Computes the joint accelerations, `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q) − τ_f(q̇))`, in O(n) by
/// the articulated-body algorithm, with the friction terms `τ_f` that `friction` selects.
///
/// ```text
/// pass 1, i = 0..n:  ⁱX_λ, v_i = ⁱX_λ v_λ + S_i q̇_i, c_i = v_i × S_i q̇_i
///                    I^A_i = I_i,  p^A_i = v_i ×* I_i v_i
/// pass 2, i = n..0:  U_i = I^A_i S_i,  D_i = S_iᵀ U_i + armature_i,  u_i = τ_i − S_iᵀ p^A_i
///                    I^a = I^A_i − U_i U_iᵀ / D_i,  p^a = p^A_i + I^a c_i + U_i u_i / D_i
///                    I^A_λ += λX_i* I^a ⁱX_λ,  p^A_λ += λX_i* p^a
/// pass 3, i = 0..n:  a' = ⁱX_λ a_λ + c_i  (a_0 = −g)
///                    q̈_i = (u_i − U_iᵀ a') / D_i,  a_i = a' + S_i q̈_i
/// ```
/// Featherstone (2008) Table 7.1, spatial_v2 `FDab.m`, Pinocchio `aba` (which is
/// `Friction::None`); with friction, ABA runs on `τ − τ_f(q̇)` ([`crate::friction_torque`]).
/// Stored in `data.qdd`; allocates nothing.
///
/// # Errors
/// Wrong lengths or non-finite inputs; [`AlgorithmError::SingularMassMatrix`] naming the joint
/// whose articulated inertia D_i vanishes (a joint that moves no mass).
#[doc(alias = "forward_dynamics")]
#[doc(alias = "FDab")]
pub fn aba<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
    tau: &[S],
    friction: Friction,
) -> Result<&'d DVector<S>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("tau", tau)])?;
    if model.is_coupled() {
        coupled::forward_dynamics(model, data, q, qd, tau, |data, q, qd| {
            crba_unchecked(model, data, q);
            bias_unchecked(model, data, q, qd);
            friction_unchecked(model, data, qd, friction);
        })?;
        return Ok(&data.qdd);
    }
    if friction == Friction::None {
        aba_unchecked(model, data, q, qd, tau)?;
    } else {
        let mut net = std::mem::take(&mut data.scratch);
        net_torque_unchecked(model, data, qd, tau, friction, net.as_mut_slice());
        let r = aba_unchecked(model, data, q, qd, net.as_slice());
        data.scratch = net;
        r?;
    }
    Ok(&data.qdd)
}

/// Computes the joint accelerations under external forces,
/// `q̈ = M⁻¹ (τ − C q̇ − g − τ_f + Σ_j J_jᵀ f_j)` (Pinocchio's `aba(model, data, q, v, tau,
/// fext)`), `fext` as in [`crate::rnea_with_forces`]: one spatial force per joint on its body,
/// in its joint frame about its origin. ABA's pass 1 takes them off the bias forces,
/// `p^A_i = v_i ×* I_i v_i − f_ext,i`; the other passes are [`aba`]'s. Stored in `data.qdd`;
/// allocates nothing.
///
/// # Errors
/// As [`aba`]; `fext` of another length than the number of joints, or not finite.
pub fn aba_with_forces<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
    tau: &[S],
    fext: &[Force<S>],
    friction: Friction,
) -> Result<&'d DVector<S>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("tau", tau)])?;
    super::rnea::check_forces(model, fext)?;
    if model.is_coupled() {
        // the bias with the external forces: RNEA's τ(q, q̇, 0, f_ext)
        coupled::forward_dynamics(model, data, q, qd, tau, |data, q, qd| {
            crba_unchecked(model, data, q);
            zero_acceleration_rnea_with_forces(model, data, q, qd, fext);
            friction_unchecked(model, data, qd, friction);
        })?;
        return Ok(&data.qdd);
    }
    let mut net = std::mem::take(&mut data.scratch);
    net_torque_unchecked(model, data, qd, tau, friction, net.as_mut_slice());
    let r = dispatch!(model, hybrid_forces_impl::<S, _>(model, data, q, qd, net.as_slice(), fext, |_| None));
    data.scratch = net;
    r?;
    Ok(&data.qdd)
}

/// Relative size under which an articulated inertia D_i counts as singular.
const SINGULAR_PIVOT: f64 = 1e-12;

/// The bias under external forces, `data.bias = τ(q, q̇, 0, f_ext)` by RNEA (of the full tree,
/// for the coupled routes).
fn zero_acceleration_rnea_with_forces<S: Real>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    fext: &[Force<S>],
) {
    let mut zero = std::mem::take(&mut data.scratch);
    zero.fill(S::zero());
    super::rnea::rnea_with_forces_unchecked(model, data, q, qd, zero.as_slice(), fext);
    data.scratch = zero;
    data.bias.copy_from(&data.tau);
}

pub(crate) fn aba_unchecked<S: Real>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    tau: &[S],
) -> Result<(), AlgorithmError> {
    if model.is_coupled() {
        // (the net torque: friction is in tau already)
        return coupled::forward_dynamics(model, data, q, qd, tau, |data, q, qd| {
            crba_unchecked(model, data, q);
            bias_unchecked(model, data, q, qd);
            data.friction_torque.fill(S::zero());
        });
    }
    dispatch!(model, aba_impl::<S, _>(model, data, q, qd, tau, |_| None))
}

/// The three passes of [`aba`] (Featherstone Table 7.1) over a [`Topology`], and of
/// [`hybrid_dynamics`] (§9.2): `prescribed(i)` is `Some(q̈_i)` for a joint whose acceleration is
/// given (its torque is computed into `data.tau[i]`), `None` for one whose torque `tau[i]` is
/// given. ABA itself passes `|_| None`, which compiles to Table 7.1 alone.
#[inline(always)]
pub(crate) fn aba_impl<S: Real, T: Topology, P: Fn(usize) -> Option<S>>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    tau: &[S],
    prescribed: P,
) -> Result<(), AlgorithmError> {
    aba_velocity_pass::<S, T>(model, data, q, qd);
    aba_articulated_pass::<S, T, _>(model, data, tau, &prescribed)?;
    aba_acceleration_pass::<S, T, _>(model, data, tau, &prescribed);
    Ok(())
}

/// ABA's pass 1: placements, velocities, velocity-product accelerations and bias forces,
///
/// ```text
/// i = 0..n:  ⁱX_λ(i) = X_J(q_i) X_T(i),  v_i = ⁱX_λ v_λ + S_i q̇_i,  c_i = v_i × S_i q̇_i
///            I^A_i = I_i,  p^A_i = v_i ×* I_i v_i
/// ```
/// into `data.xj`, `data.v`, `data.c`, `data.i_a`, `data.p_a` (Pinocchio's `AbaForwardStep1`).
#[inline(always)]
fn aba_velocity_pass<S: Real, T: Topology>(model: &Model, data: &mut Data<S>, q: &[S], qd: &[S]) {
    let mut v_last = Motion::zero();
    angles::<S, T>(model, data, q);
    for i in 0..model.nv_full() {
        let joint = &model.jm[i];
        // ⁱX_λ(i) = X_J(q_i) X_T(i)
        let x = placement::<S, T>(model, data, q, i);
        data.xj[i] = x;
        // v_i = ⁱX_λ v_λ + S_i q̇_i
        let v_p = parent_value::<T, _>(model, i, &data.v, v_last, Motion::zero());
        let v = velocity::<S, T>(model, i, x.inv_act_motion(&v_p), qd);
        data.v[i] = v;
        v_last = v;
        // c_i = v_i × S_i q̇_i
        data.c[i] = joint.cross_motion(&v, qd[i]);
        // I^A_i = I_i,  p^A_i = v_i ×* I_i v_i
        let inertia = model.inertia[i].lifted::<S>();
        start::<T, _>(&mut data.i_a, i, || ArticulatedInertia::from_rigid(&*inertia));
        data.p_a[i] = v.cross_force(&inertia.mul_motion(&v));
    }
}

/// ABA's pass 2: the articulated-body inertias and bias forces, tip to base,
///
/// ```text
/// i = n..0:  U_i = I^A_i S_i,  D_i = S_iᵀ U_i + armature_i,  u_i = τ_i − S_iᵀ p^A_i
///            I^a = I^A_i − U_i U_iᵀ / D_i,  p^a = p^A_i + I^a c_i + U_i u_i / D_i
///            I^A_λ += λX_i* I^a ⁱX_λ,  p^A_λ += λX_i* p^a
/// ```
/// into `data.u_big`, `data.d`, `data.u` (Pinocchio's `AbaBackwardStep`). A joint of prescribed
/// acceleration passes I^A on as [`pivot_terms`] says; every other D_i is tested by
/// [`check_pivot`].
#[inline(always)]
fn aba_articulated_pass<S: Real, T: Topology, P: Fn(usize) -> Option<S>>(
    model: &Model,
    data: &mut Data<S>,
    tau: &[S],
    prescribed: &P,
) -> Result<(), AlgorithmError> {
    // Scale for the singularity test: the largest trace of A and D seen so far (both are
    // positive semi-definite, so the trace bounds every entry).
    let mut scale = S::zero();
    let (mut carried_ia, mut carried_pa) = (ArticulatedInertia::default(), Force::zero());
    for i in (0..model.nv_full()).rev() {
        let joint = &model.jm[i];
        // I^A_i and p^A_i with every child's contribution
        let ia = gathered_fresh::<T, _>(&data.i_a, i, |c| c.plus_rigid(&model.inertia[i]), carried_ia);
        let pa_i = gathered::<T, _>(data.p_a[i], carried_pa);
        // U_i = I^A_i S_i
        let u_big = joint.articulated_times_axis(&ia);
        // D_i = S_iᵀ U_i + armature_i
        let d = joint.project(&u_big) + S::from_f64(model.armature[i]);
        scale = scale.max_value(ia.a.trace() + ia.d.trace());
        let given = prescribed(i);
        if given.is_none() {
            check_pivot(model, i, d, scale)?;
        }
        // u_i = τ_i − S_iᵀ p^A_i
        let u = tau[i] - joint.project(&pa_i);
        data.u_big[i] = u_big;
        data.d[i] = d;
        data.u[i] = u;
        if model.parent[i].is_some() {
            let (inv_d, u_over_d) = pivot_terms(d, u, given);
            // I^a = I^A − U Uᵀ / D
            let un = u_big.n * inv_d;
            let uf = u_big.f * inv_d;
            let i_a = ArticulatedInertia {
                a: ia.a - un * u_big.n.transpose(),
                b: ia.b - un * u_big.f.transpose(),
                d: ia.d - uf * u_big.f.transpose(),
            };
            // p^a = p^A + I^a c + U u / D
            let pa = pa_i + i_a.mul_motion(&data.c[i]) + u_big * u_over_d;
            // I^A_λ += λX_i* I^a ⁱX_λ,  p^A_λ += λX_i* p^a
            let x = &data.xj[i];
            let (up_ia, up_pa) = (x.act_articulated(&i_a), x.act_force(&pa));
            send_up::<T, _>(model, i, &mut data.i_a, &mut carried_ia, up_ia);
            send_up::<T, _>(model, i, &mut data.p_a, &mut carried_pa, up_pa);
        }
    }
    Ok(())
}

/// The singularity test of ABA's pivot D_i, lane-aware: an error naming joint i when D_i is NaN
/// or `D_i ≤ 1e-12 · scale` in any lane (the message gives the first such lane's pivot).
#[inline(always)]
fn check_pivot<S: Real>(model: &Model, i: usize, d: S, scale: S) -> Result<(), AlgorithmError> {
    // `|`, not `||`: both comparisons, no branch
    let singular = |dv: f64, scale: f64| dv.is_nan() | (dv <= SINGULAR_PIVOT * scale.max(f64::MIN_POSITIVE));
    if d.any_lane(scale, singular) {
        let l = (0..S::LANES).find(|l| singular(d.lane(*l), scale.lane(*l))).unwrap_or(0);
        return Err(AlgorithmError::SingularMassMatrix {
            joint: model.joints()[model.dof_joint[i]].name.clone(),
            pivot: d.lane(l),
        });
    }
    Ok(())
}

/// `(1/D_i, u_i/D_i)` for ABA's pass 2, or for a joint of given acceleration q̈_i (hybrid
/// dynamics) `(0, q̈_i)`: it passes its articulated inertia on unprojected, as if D_i were
/// infinite (1/D_i → 0, u_i/D_i → q̈_i), so that `I^a = I^A`, `p^a = p^A + I^A (c_i + S_i q̈_i)`.
#[inline(always)]
fn pivot_terms<S: Real>(d: S, u: S, given: Option<S>) -> (S, S) {
    match given {
        None => {
            let inv_d = S::one() / d;
            (inv_d, u * inv_d)
        }
        Some(qdd) => (S::zero(), qdd),
    }
}

/// ABA's pass 3: the accelerations, base to tip,
///
/// ```text
/// i = 0..n:  a' = ⁱX_λ a_λ + c_i  (a_0 = −g)
///            q̈_i = (u_i − U_iᵀ a') / D_i,  a_i = a' + S_i q̈_i
/// ```
/// into `data.qdd` and `data.a` (Pinocchio's `AbaForwardStep2`); a joint of prescribed q̈_i gets
/// its torque `τ_i = U_iᵀ a' + D_i q̈_i + S_iᵀ p^A_i` into `data.tau[i]` instead.
#[inline(always)]
fn aba_acceleration_pass<S: Real, T: Topology, P: Fn(usize) -> Option<S>>(
    model: &Model,
    data: &mut Data<S>,
    tau: &[S],
    prescribed: &P,
) {
    // a_0 = −g
    let a0 = Motion::new(V3::zeros(), -lift3::<S>(&model.gravity()));
    let mut a_last = a0;
    for i in 0..model.nv_full() {
        // a' = ⁱX_λ a_λ + c_i
        let a_parent = parent_value::<T, _>(model, i, &data.a, a_last, a0);
        let a_p = data.xj[i].inv_act_motion(&a_parent) + data.c[i];
        let qdd = match prescribed(i) {
            // q̈_i = (u_i − U_iᵀ a') / D_i
            None => (data.u[i] - a_p.dot(&data.u_big[i])) / data.d[i],
            // hybrid dynamics: τ_i = Uᵢᵀ a' + D_i q̈_i + S_iᵀ p^A_i,  S_iᵀ p^A_i = τ_i⁰ − u_i
            Some(qdd) => {
                data.tau[i] = a_p.dot(&data.u_big[i]) + data.d[i] * qdd + (tau[i] - data.u[i]);
                qdd
            }
        };
        data.qdd[i] = qdd;
        // a_i = a' + S_i q̈_i
        let a = model.jm[i].plus_motion(a_p, qdd);
        data.a[i] = a;
        a_last = a;
    }
}

/// Hybrid dynamics: joints with `prescribed[k]` move with the given acceleration `qdd[k]`, the
/// others under the given torque `tau[k]`; returns the full q̈ and τ, so that
/// `M(q) q̈ + C(q, q̇) q̇ + g(q) = τ` holds for both.
///
/// ABA with the prescribed joints passing their articulated inertia on unprojected
/// (Featherstone (2008) §9.2; spatial_v2 `HD.m`):
///
/// ```text
/// pass 2, prescribed i:  I^a = I^A_i,  p^a = p^A_i + I^A_i (c_i + S_i q̈_i)
/// pass 3, prescribed i:  a_i = a' + S_i q̈_i,  τ_i = S_iᵀ (I^A_i a_i + p^A_i) + armature_i q̈_i
/// ```
/// the other joints as in [`aba`]. With nothing prescribed it is [`aba`] bit for bit; with
/// everything prescribed it is the inverse dynamics. `qdd` is read at the prescribed joints
/// and `tau` at the others (both must be finite throughout). The simulator holds a joint resting
/// on its limit this way (q̈_k = 0, see [`crate::simulate`]). Friction is not included.
/// Stored in `data.qdd` and `data.tau`; allocates nothing.
///
/// # Errors
/// Wrong lengths or non-finite inputs; [`AlgorithmError::SingularMassMatrix`] naming a joint of given
/// torque whose articulated inertia D_i vanishes.
pub fn hybrid_dynamics<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    tau: &[S],
    prescribed: &[bool],
) -> Result<(&'d DVector<S>, &'d DVector<S>), AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("qdd", qdd), ("tau", tau)])?;
    model.check_len("prescribed", prescribed.len())?;
    hybrid_dynamics_unchecked(model, data, q, qd, qdd, tau, prescribed)?;
    for k in (0..model.nv()).filter(|k| !prescribed[*k]) {
        data.tau[k] = tau[k];
    }
    Ok((&data.qdd, &data.tau))
}

/// The passes of [`hybrid_dynamics`] on unchecked inputs: `data.qdd` in full, `data.tau` for the
/// prescribed joints only.
pub(crate) fn hybrid_dynamics_unchecked<S: Real>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    tau: &[S],
    prescribed: &[bool],
) -> Result<(), AlgorithmError> {
    if model.is_coupled() {
        return coupled::hybrid_dynamics(model, data, q, qd, qdd, tau, prescribed, |data, q, qd| {
            crba_unchecked(model, data, q);
            bias_unchecked(model, data, q, qd);
        });
    }
    let n = model.nv_full();
    let (prescribed, qdd) = (&prescribed[..n], &qdd[..n]);
    let given = |i: usize| prescribed[i].then(|| qdd[i]);
    dispatch!(model, aba_impl::<S, _>(model, data, q, qd, tau, given))
}

/// Hybrid dynamics under external forces: [`hybrid_dynamics`] with `fext` as in
/// [`aba_with_forces`] (one spatial force per joint on its body, in its joint frame about its
/// origin), so that `M q̈ + C q̇ + g − Σ_j J_jᵀ f_j = τ` holds for both the prescribed and the
/// other dofs. Pass 1 takes the forces off the bias forces, `p^A_i = v_i ×* I_i v_i − f_ext,i`;
/// the other passes are [`hybrid_dynamics`]'s. With nothing prescribed it is
/// [`aba_with_forces`] without friction; with everything prescribed, [`crate::rnea_with_forces`].
/// Stored in `data.qdd` and `data.tau`; allocates nothing.
///
/// # Errors
/// As [`hybrid_dynamics`]; `fext` of another length than the number of joints, or not finite.
#[allow(clippy::too_many_arguments)]
pub fn hybrid_dynamics_with_forces<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    tau: &[S],
    prescribed: &[bool],
    fext: &[Force<S>],
) -> Result<(&'d DVector<S>, &'d DVector<S>), AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("qdd", qdd), ("tau", tau)])?;
    model.check_len("prescribed", prescribed.len())?;
    super::rnea::check_forces(model, fext)?;
    if model.is_coupled() {
        coupled::hybrid_dynamics(model, data, q, qd, qdd, tau, prescribed, |data, q, qd| {
            crba_unchecked(model, data, q);
            zero_acceleration_rnea_with_forces(model, data, q, qd, fext);
        })?;
        for k in (0..model.nv()).filter(|k| !prescribed[*k]) {
            data.tau[k] = tau[k];
        }
        return Ok((&data.qdd, &data.tau));
    }
    let n = model.nv_full();
    let (prescribed, qdd) = (&prescribed[..n], &qdd[..n]);
    let given = |i: usize| prescribed[i].then(|| qdd[i]);
    dispatch!(model, hybrid_forces_impl::<S, _>(model, data, q, qd, tau, fext, given))?;
    for k in (0..n).filter(|k| !prescribed[*k]) {
        data.tau[k] = tau[k];
    }
    Ok((&data.qdd, &data.tau))
}

/// [`hybrid_dynamics_with_forces`]'s passes (and [`aba_with_forces`]'s, nothing prescribed):
/// [`aba_impl`]'s with the external forces in the bias forces.
fn hybrid_forces_impl<S: Real, T: Topology, P: Fn(usize) -> Option<S>>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    tau: &[S],
    fext: &[Force<S>],
    prescribed: P,
) -> Result<(), AlgorithmError> {
    aba_velocity_pass::<S, T>(model, data, q, qd);
    for (j, f) in fext.iter().enumerate() {
        let b = model.body_dof(j);
        data.p_a[b] = data.p_a[b] - super::rnea::external_force(model, b, f);
    }
    aba_articulated_pass::<S, T, _>(model, data, tau, &prescribed)?;
    aba_acceleration_pass::<S, T, _>(model, data, tau, &prescribed);
    Ok(())
}

/// Solves `M x = b` in place with the articulated-body factorisation that the last [`aba`] call
/// on `data` left behind (`I^A_i`, `U_i`, `D_i` and the joint transforms depend on q only):
/// ABA's bias and acceleration passes with q̇ = 0, no gravity and τ = b.
///
/// ```text
/// backward, i = n..1:  u_i = b_i − S_iᵀ p_i,   p_λ(i) += λX_i* (p_i + U_i u_i / D_i)
/// forward,  i = 1..n:  a' = ⁱX_λ a_λ,   x_i = (u_i − U_iᵀ a') / D_i,   a_i = a' + S_i x_i
/// ```
///
/// O(n) per right-hand side whatever the tree (a dense Cholesky solve is O(n²) after an O(n³)
/// factorisation): the impacts of the simulator take their columns of M⁻¹ this way. Uses
/// `data.p_a`, `data.a` and `data.u` as scratch; allocates nothing.
pub(crate) fn aba_solve_in_place(model: &Model, data: &mut Data, b: &mut [f64]) {
    if model.is_coupled() {
        return coupled::solve_in_place(data, b);
    }
    let n = model.nv_full();
    for p in &mut data.p_a[..n] {
        *p = Force::zero();
    }
    for i in (0..n).rev() {
        let u = b[i] - model.jm[i].project(&data.p_a[i]);
        data.u[i] = u;
        if let Some(p) = model.parent[i] {
            let pa = data.p_a[i] + data.u_big[i] * (u / data.d[i]);
            let f = data.xj[i].act_force(&pa);
            data.p_a[p] += f;
        }
    }
    for i in 0..n {
        let a_p = match model.parent[i] {
            Some(p) => data.xj[i].inv_act_motion(&data.a[p]),
            None => Motion::zero(),
        };
        let x = (data.u[i] - a_p.dot(&data.u_big[i])) / data.d[i];
        b[i] = x;
        data.a[i] = model.jm[i].plus_motion(a_p, x);
    }
}

/// The joint accelerations with friction: [`aba`] with `friction`.
///
/// # Errors
/// As [`aba`].
#[deprecated(since = "0.2.0", note = "use `aba(model, data, q, qd, tau, friction)`")]
pub fn forward_dynamics<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
    tau: &[S],
    friction: Friction,
) -> Result<&'d DVector<S>, AlgorithmError> {
    aba(model, data, q, qd, tau, friction)
}

/// The torque forward dynamics accelerates the arm with, `τ − τ_f(q̇)`, into `net`; the friction
/// torque is left in `data.friction_torque`. Inputs unchecked.
pub(crate) fn net_torque_unchecked<S: Real>(
    model: &Model,
    data: &mut Data<S>,
    qd: &[S],
    tau: &[S],
    friction: Friction,
    net: &mut [S],
) {
    friction_unchecked(model, data, qd, friction);
    for (net, (t, f)) in net.iter_mut().zip(tau.iter().zip(data.friction_torque.as_slice())) {
        *net = *t - *f;
    }
}

#[cfg(test)]
mod tests;
