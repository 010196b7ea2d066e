//! The joint-torque regressor: τ is linear in the dynamic parameters, τ = Y(q, q̇, q̈) π.
//!
//! Atkeson, An & Hollerbach, "Estimation of inertial parameters of manipulator loads and links",
//! IJRR 5(3), 1986; Khalil & Dombre, *Modeling, Identification and Control of Robots* (2002),
//! ch. 12; Pinocchio `computeJointTorqueRegressor`. The body force of the RNEA is linear in the
//! body's ten inertial parameters, `f_j = I_j a_j + v_j ×* I_j v_j = A(v_j, a_j) π_j`, and joint
//! i carries the forces of its subtree, so block j of row i is `S_iᵀ ⁱX_j* A(v_j, a_j)` for every
//! ancestor i of j (and zero elsewhere).
//!
//! Rows are degrees of freedom (nv), column blocks joints (one body each, fixed links merged), as
//! Pinocchio's on a floating base: a joint of several dofs (free-flyer, spherical, planar) has
//! one block, its body's, and the rows of its dofs; the body sits on the joint's last dof and
//! its force climbs through the joint's other dofs (constant placements) as through any
//! ancestor (ARCHITECTURE.md, "the dof expansion"). On a one-axis model dof j is joint j.

use super::coupled;
use crate::data::Data;
use crate::error::{AlgorithmError, Result};
use crate::model::Model;
use crate::spatial::{Force, Inertia, Mat3, Vec3};
use nalgebra::{DMatrix, DVector};

/// Parameters per body, in Pinocchio's order.
pub const BODY_PARAMETERS: usize = 10;

/// The names of the ten parameters of a body, in the order of [`body_parameters`].
pub const BODY_PARAMETER_NAMES: [&str; BODY_PARAMETERS] =
    ["m", "mc_x", "mc_y", "mc_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz"];

/// The ten inertial parameters of one body, as Pinocchio's `Inertia::toDynamicParameters`:
///
/// ```text
/// π = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]
/// ```
///
/// in the body's joint frame (the URDF joint frame), the rotational inertia about the joint-frame
/// origin (`I = I_c + m (|c|² 1 − c cᵀ)`).
pub fn body_parameters(body: &Inertia) -> [f64; BODY_PARAMETERS] {
    let (h, i) = (body.h, body.i_o);
    [body.mass, h.x, h.y, h.z, i[(0, 0)], i[(0, 1)], i[(1, 1)], i[(0, 2)], i[(1, 2)], i[(2, 2)]]
}

/// The body whose parameters are `p` (the inverse of [`body_parameters`]; no physical check).
pub fn body_from_parameters(p: &[f64]) -> Inertia {
    let i_o = Mat3::new(p[4], p[5], p[7], p[5], p[6], p[8], p[7], p[8], p[9]);
    Inertia { mass: p[0], h: Vec3::new(p[1], p[2], p[3]), i_o }
}

/// The parameter vector π of a model: [`body_parameters`] of every moving body (joint order,
/// fixed links merged), 10 per joint (10·nv on a one-axis model), so that `Y π = rnea(q, q̇, q̈)`
/// without armature. [`Model::with_bodies`] takes the bodies back in the same order.
pub fn parameters(model: &Model) -> DVector<f64> {
    let mut pi = DVector::zeros(BODY_PARAMETERS * model.joints().len());
    for (j, joint) in model.joints().iter().enumerate() {
        pi.rows_mut(BODY_PARAMETERS * j, BODY_PARAMETERS).copy_from_slice(&body_parameters(&joint.body));
    }
    pi
}

/// The unit "inertia" of parameter k: the spatial inertia whose parameter vector is e_k.
fn unit_inertia(k: usize) -> Inertia {
    let mut p = [0.0; BODY_PARAMETERS];
    p[k] = 1.0;
    body_from_parameters(&p)
}

/// Workspace and result of [`joint_torque_regressor`]: Y is nv × 10·(joints), which a [`Data`] does
/// not hold (it would be quadratic in size for every user of `Data`). Allocate it once with
/// [`Regressor::new`]; the algorithm then allocates nothing.
#[derive(Clone, Debug)]
pub struct Regressor {
    /// The regressor Y (nv × 10 per joint): row i is dof i, column 10 j + k parameter k of joint
    /// j's body.
    pub y: DMatrix<f64>,
    /// The ten forces A(v_j, a_j) e_k of the body being propagated, in the current joint frame.
    forces: [Force; BODY_PARAMETERS],
    /// With coupled joints, the full tree's Y (nv_full rows), of which `y` = Gᵀ Y_full.
    y_full: DMatrix<f64>,
}

impl Regressor {
    /// Allocates Y for `model` (nv × 10 per joint: 10·nv on a one-axis model).
    pub fn new(model: &Model) -> Self {
        let cols = BODY_PARAMETERS * model.joints().len();
        let full_rows = if model.is_coupled() { model.nv_full() } else { 0 };
        Self {
            y: DMatrix::zeros(model.nv(), cols),
            forces: [Force::zero(); BODY_PARAMETERS],
            y_full: DMatrix::zeros(full_rows, cols),
        }
    }
}

/// Computes the joint-torque regressor Y(q, q̇, q̈), with `Y π = τ` for the rigid bodies
/// (π = [`parameters`], τ = [`crate::rnea`] without the armature term).
///
/// ```text
/// forward (as RNEA):  v_b, a_b  in the frame of dof b = the last dof of joint j (a_0 = −g)
/// per body j, parameter k:  f = I(e_k) a_b + v_b ×* I(e_k) v_b        (A(v_b, a_b) e_k)
///                           for i = b, λ(b), λ(λ(b)), …:  Y[i, 10 j + k] = S_iᵀ f;  f ← λX_i* f
/// ```
///
/// Rows are dofs (velocity indices), columns `10 j + k` parameter k of joint j's body in
/// Pinocchio's order ([`BODY_PARAMETER_NAMES`]), in its URDF joint frame; on a floating base
/// the free-flyer's six rows are the wrench on the trunk and its block the trunk's parameters
/// (Pinocchio's `computeJointTorqueRegressor`). `q` of length nq (unit quaternions), `qd`,
/// `qdd` of length nv, checked at entry. Result in `regressor.y`; O(10 n d) for depth d;
/// allocates nothing. With coupled joints ([`Model::couplings`]) the rows are the independent
/// joints', `Y = Gᵀ Y_full(G q + c, G q̇, G q̈)`: a follower's body is moved by its primary.
///
/// # Errors
/// [`crate::AlgorithmError::Dimension`], [`crate::AlgorithmError::ConfigurationDimension`],
/// [`crate::AlgorithmError::NotUnit`] or [`crate::AlgorithmError::NonFinite`] naming the
/// argument, or a `regressor` made for a model of another size.
///
/// ```
/// use armdyn::algorithms::regressor::{joint_torque_regressor, parameters, Regressor};
/// let model = armdyn::load_model("ur5").unwrap();
/// let (mut data, mut reg) = (armdyn::Data::new(&model), Regressor::new(&model));
/// let (q, qd, qdd) = ([0.1, -0.5, 0.3, 0.2, 0.4, 0.1], [0.5; 6], [1.0; 6]);
/// let y = joint_torque_regressor(&model, &mut data, &mut reg, &q, &qd, &qdd).unwrap();
/// let tau = armdyn::rnea(&model, &mut data, &q, &qd, &qdd, armdyn::Friction::None).unwrap();
/// assert!((y * parameters(&model) - tau).amax() < 1e-10);
/// ```
pub fn joint_torque_regressor<'r>(
    model: &Model,
    data: &mut Data,
    regressor: &'r mut Regressor,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'r DMatrix<f64>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("qdd", qdd)])?;
    let (n, bodies) = (model.nv(), model.joints().len());
    let full_rows = if model.is_coupled() { model.nv_full() } else { 0 };
    if regressor.y.nrows() != n || regressor.y_full.nrows() != full_rows {
        return Err(AlgorithmError::Dimension { arg: "regressor", expected: n, got: regressor.y.nrows() });
    }
    if regressor.y.ncols() != BODY_PARAMETERS * bodies {
        return Err(AlgorithmError::JointCount {
            arg: "regressor",
            expected: bodies,
            got: regressor.y.ncols() / BODY_PARAMETERS,
        });
    }
    let Regressor { y, forces, y_full } = regressor;
    match model.reduction.as_deref() {
        None => regressor_full(model, data, y, forces, q, qd, qdd),
        Some(r) => {
            let target = &mut *y_full;
            coupled::run(model, data, q, [qd, qdd], &[], |data, q, [qd, qdd]| {
                regressor_full(model, data, target, forces, q, qd, qdd)
            })?;
            r.project_rows(y_full.as_slice(), y_full.ncols(), y.as_mut_slice());
        }
    }
    Ok(&regressor.y)
}

/// The regressor of the full tree (every joint free) into `y`, inputs checked.
fn regressor_full(
    model: &Model,
    data: &mut Data,
    y: &mut DMatrix<f64>,
    forces: &mut [Force; BODY_PARAMETERS],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) {
    let bodies = model.joints().len();
    // v_j, a_j in the internal joint frames, as the RNEA computes them (a_0 = −g)
    crate::algorithms::rnea::rnea_per_dof(model, data, q, qd, qdd);
    y.fill(0.0);
    for j in 0..bodies {
        // body j sits on dof b, its joint's last (b = j on a one-axis model)
        let b = model.body_dof(j);
        // the public (URDF) joint frame of body j holds π_j: v, a there, forces back to internal
        let public_m_internal = &model.internal[b];
        let v = public_m_internal.act_motion(&data.v[b]);
        let a = public_m_internal.act_motion(&data.a[b]);
        for k in 0..BODY_PARAMETERS {
            let unit = unit_inertia(k);
            // f = I(e_k) a_j + v_j ×* I(e_k) v_j
            let f = unit.mul_motion(&a) + v.cross_force(&unit.mul_motion(&v));
            forces[k] = public_m_internal.inv_act_force(&f);
        }
        let mut i = b;
        loop {
            for k in 0..BODY_PARAMETERS {
                // Y[i, 10 j + k] = S_iᵀ f;  f ← λX_i* f
                y[(i, BODY_PARAMETERS * j + k)] = model.jm[i].project(&forces[k]);
                forces[k] = data.xj[i].act_force(&forces[k]);
            }
            match model.parent[i] {
                Some(p) => i = p,
                None => break,
            }
        }
    }
}
