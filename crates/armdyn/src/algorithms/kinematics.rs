//! Forward kinematics, frame poses and geometric Jacobians.
//!
//! Featherstone (2008) §4.1; Pinocchio `forwardKinematics`, `computeJointJacobians`,
//! `getFrameJacobian`. World Jacobians are built from the world motion subspaces
//! `S_i = [a_i; p_i × a_i]` (axis a_i through joint origin p_i) for revolute joints and
//! `S_i = [0; a_i]` for prismatic joints.

use crate::data::Data;
use crate::error::AlgorithmError;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::{Motion, Se3};
use crate::spatial::{Vec3, V3};
use nalgebra::{Matrix3xX, Matrix6xX};

use super::coupled::{self, Out};
use super::topology::{angles, dispatch_tree, placement, Topology};

/// Where a Jacobian's rows are expressed (Pinocchio's `ReferenceFrame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum ReferenceFrame {
    /// World axes, velocity of the point at the **world origin** (spatial velocity).
    World,
    /// World axes, velocity of the frame origin (the usual "geometric Jacobian").
    #[default]
    LocalWorldAligned,
    /// The frame's own axes, velocity of the frame origin (body velocity).
    Local,
}

/// Computes the world pose of every joint frame, `0_M_i = 0_M_λ(i) · λ(i)_M_i(q_i)`.
///
/// Stored in `data.o_m_i` (internal frames; use [`joint_placement`] and [`frame_placement`]
/// for the description's frames). Also fills the world motion subspaces `data.o_s`. Allocates nothing.
///
/// # Errors
/// `q` of the wrong length or not finite.
pub fn forward_kinematics<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) -> Result<(), AlgorithmError> {
    model.check_state(q, &[])?;
    coupled::run(model, data, q, [], &[], |data, q, []| world_pass(model, data, q))
}

/// The world forward pass shared by kinematics, crba, coriolis and gravity.
#[inline]
pub(crate) fn world_pass<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) {
    dispatch_tree!(model, world_pass_impl::<S>(model, data, q));
}

/// [`world_pass`] over a [`Topology`] (one-axis or multi-dof).
#[inline(always)]
fn world_pass_impl<S: Real, T: Topology>(model: &Model, data: &mut Data<S>, q: &[S]) {
    angles::<S, T>(model, data, q);
    for i in 0..model.nv_full() {
        let x = placement::<S, T>(model, data, q, i);
        let o = x.compose_onto(model.parent[i].map(|p| &data.o_m_i[p]));
        let axis: V3<S> = o.rot.column(2).into();
        data.o_s[i] = if model.jm[i].prismatic {
            Motion { w: V3::zeros(), v: axis }
        } else {
            Motion { w: axis, v: o.trans.cross(&axis) }
        };
        data.o_m_i[i] = o;
    }
}

/// World pose of joint `i`'s frame (as described, e.g. Pinocchio's `oMi`) after
/// [`forward_kinematics`].
///
/// # Errors
/// [`AlgorithmError::Handle`] when `i` is not a joint index of `model`.
pub fn joint_placement(model: &Model, data: &Data, i: usize) -> Result<Se3, AlgorithmError> {
    model.check_joint(i)?;
    let b = model.body_dof(i);
    Ok(model.public_pose(b, &data.o_m_i[b]))
}

/// World pose of frame `frame` (an index of [`Model::frames`], e.g. from
/// [`Model::frame_index`]) after [`forward_kinematics`].
///
/// # Errors
/// [`AlgorithmError::Handle`] when `frame` is not a frame index of `model`.
pub fn frame_placement(model: &Model, data: &Data, frame: usize) -> Result<Se3, AlgorithmError> {
    model.check_frame(frame)?;
    Ok(frame_pose(model, data, frame))
}

/// [`frame_placement`] of a checked index.
fn frame_pose(model: &Model, data: &Data, frame: usize) -> Se3 {
    let f = &model.frames()[frame];
    let local = model.frame_in_internal(f);
    match f.joint {
        Some(j) => data.o_m_i[model.body_dof(j)] * local,
        None => local,
    }
}

/// Computes the geometric Jacobian of frame `frame` at `q` (rows `[ω; v]`, angular first), as
/// Pinocchio's `computeFrameJacobian`: the forward kinematics at q first (so `data.o_m_i` holds
/// the poses at q afterwards), then the columns.
///
/// ```text
/// J = [S_j for j ∈ ancestors(frame)]   (World: about the world origin)
/// LocalWorldAligned: v rows shifted to the frame origin p: v_p = v_0 + ω × p
/// Local: both rows rotated into the frame axes: Rᵀ
/// ```
/// Columns of joints that do not move the frame are zero. Stored in `data.jacobian`; allocates
/// nothing.
///
/// # Errors
/// `q` of the wrong length or not finite; [`AlgorithmError::Handle`] when `frame` is not a frame
/// index of `model`.
pub fn frame_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    frame: usize,
    rf: ReferenceFrame,
) -> Result<&'d Matrix6xX<f64>, AlgorithmError> {
    model.check_frame(frame)?;
    model.check_state(q, &[])?;
    coupled::run(model, data, q, [], &[Out::Jacobian], |data, q, []| {
        world_pass(model, data, q);
        let pose = frame_pose(model, data, frame);
        let dof = model.frames()[frame].joint.map(|j| model.body_dof(j));
        jacobian_at(model, data, dof, &pose, rf);
    })?;
    Ok(&data.jacobian)
}

/// Jacobian of a point rigidly attached to dof `dof`'s body with world pose `pose`.
fn jacobian_at(model: &Model, data: &mut Data, dof: Option<usize>, pose: &Se3, rf: ReferenceFrame) {
    data.jacobian.fill(0.0);
    let mut k = dof;
    while let Some(j) = k {
        let s = data.o_s[j];
        let col = match rf {
            ReferenceFrame::World => s,
            ReferenceFrame::LocalWorldAligned => Motion { w: s.w, v: s.v + s.w.cross(&pose.trans) },
            ReferenceFrame::Local => pose.inv_act_motion(&s),
        };
        data.jacobian.fixed_view_mut::<3, 1>(0, j).copy_from(&col.w);
        data.jacobian.fixed_view_mut::<3, 1>(3, j).copy_from(&col.v);
        k = model.parent[j];
    }
}

/// Computes the Jacobian of joint `i`'s frame at `q` (see [`frame_jacobian`]; Pinocchio's
/// `computeJointJacobian`).
///
/// # Errors
/// `q` of the wrong length or not finite; [`AlgorithmError::Handle`] when `i` is not a joint
/// index of `model`.
pub fn joint_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    i: usize,
    rf: ReferenceFrame,
) -> Result<&'d Matrix6xX<f64>, AlgorithmError> {
    model.check_joint(i)?;
    model.check_state(q, &[])?;
    coupled::run(model, data, q, [], &[Out::Jacobian], |data, q, []| {
        world_pass(model, data, q);
        let b = model.body_dof(i);
        let pose = model.public_pose(b, &data.o_m_i[b]);
        jacobian_at(model, data, Some(b), &pose, rf);
    })?;
    Ok(&data.jacobian)
}

/// Computes the linear-velocity Jacobian of body `i`'s centre of mass (world axes) at `q`,
/// `ċ_i = J q̇` (the forward kinematics at q first). Stored in `data.com_jacobian`; allocates
/// nothing.
///
/// # Errors
/// `q` of the wrong length or not finite; [`AlgorithmError::Handle`] when `i` is not a joint
/// index of `model`.
pub fn body_com_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    i: usize,
) -> Result<&'d Matrix3xX<f64>, AlgorithmError> {
    model.check_joint(i)?;
    model.check_state(q, &[])?;
    coupled::run(model, data, q, [], &[Out::ComJacobian], |data, q, []| {
        world_pass(model, data, q);
        let b = model.body_dof(i);
        let c = data.o_m_i[b].act_point(&model.inertia[b].com());
        data.com_jacobian.fill(0.0);
        let mut k = Some(b);
        while let Some(j) = k {
            let s = data.o_s[j];
            let v = s.v + s.w.cross(&c);
            data.com_jacobian.fixed_view_mut::<3, 1>(0, j).copy_from(&v);
            k = model.parent[j];
        }
    })?;
    Ok(&data.com_jacobian)
}

/// Computes the world position of the whole robot's centre of mass at `q`,
/// `c = Σ_i m_i c_i / Σ_i m_i` over the moving bodies (Pinocchio's `centerOfMass`; the fixed base
/// carries no mass; a floating base's body counts). The forward kinematics first, so that
/// `data.o_m_i` holds the poses at q afterwards. Allocates nothing.
///
/// # Errors
/// `q` of the wrong length, not finite, or with a quaternion that is not unit.
pub fn center_of_mass(model: &Model, data: &mut Data, q: &[f64]) -> Result<Vec3, AlgorithmError> {
    forward_kinematics(model, data, q)?;
    let (mut m, mut h) = (0.0, Vec3::zeros());
    for (i, b) in model.inertia.iter().enumerate() {
        let o = &data.o_m_i[i];
        h += o.rot * b.h + o.trans * b.mass;
        m += b.mass;
    }
    Ok(if m > 0.0 { h / m } else { Vec3::zeros() })
}

/// Looks up a frame (link or fixed joint) or, failing that, a moving joint by name and returns
/// its world pose after [`forward_kinematics`].
///
/// # Errors
/// [`AlgorithmError::UnknownFrame`] when no frame or joint has that name.
pub fn placement_by_name(model: &Model, data: &Data, name: &str) -> Result<Se3, AlgorithmError> {
    if let Some(f) = model.frame_index(name) {
        return Ok(frame_pose(model, data, f));
    }
    if let Some(j) = model.joint_index(name) {
        let b = model.body_dof(j);
        return Ok(model.public_pose(b, &data.o_m_i[b]));
    }
    Err(AlgorithmError::UnknownFrame { name: name.into() })
}
