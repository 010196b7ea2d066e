//! The last build phase: every joint expanded into its degrees of freedom (see
//! `joint::DofRole`), their internal frames, DH forms, inertias and the derived arrays of the
//! [`Model`].

use super::*;
use crate::spatial::Motion;

/// One degree of freedom of the expanded tree (see [`DofRole`]), before the frames are chosen.
struct DofSpec {
    joint: usize,
    parent: Option<usize>,
    /// Its axis in its joint's description frame (the child frame, for a multi-dof joint).
    axis: Vec3,
    /// Its placement in its parent dof's description frame at q = 0 (a follower's is the
    /// identity: every dof of a multi-dof joint is at the child frame).
    placement: Se3,
    prismatic: bool,
    role: DofRole,
}

/// The joint's motion frame in its description frame: a planar joint moves in the plane normal
/// to its axis, the others in their own frame.
fn motion_frame(j: &Joint) -> Se3 {
    match j.kind {
        JointKind::Planar => Se3::from_rotation(crate::spatial::rotation_z_to(&j.axis)),
        _ => Se3::identity(),
    }
}

/// Numbers the coordinates and dofs of every joint, and expands each into its dofs.
fn expand(joints: &mut [Joint]) -> (Vec<DofSpec>, Vec<usize>) {
    let (mut nq, mut dofs, mut q_joint) = (0, Vec::<DofSpec>::new(), Vec::new());
    let mut body_dof = vec![0; joints.len()];
    let mut heads = 0;
    for (k, j) in joints.iter_mut().enumerate() {
        j.idx_q = nq;
        j.idx_v = dofs.len();
        nq += j.kind.nq();
        q_joint.extend(std::iter::repeat_n(k, j.kind.nq()));
        let parent = j.parent.map(|p| body_dof[p]);
        if j.kind.is_one_axis() {
            let prismatic = j.kind == JointKind::Prismatic;
            let role = DofRole::Single { q: j.idx_q };
            dofs.push(DofSpec { joint: k, parent, axis: j.axis, placement: j.placement, prismatic, role });
        } else {
            let frame = motion_frame(j);
            for (d, (prismatic, axis)) in j.kind.dof_axes().iter().enumerate() {
                let axis = frame.rot * Vec3::from(*axis);
                let (role, parent, placement) = if d == 0 {
                    heads += 1;
                    (DofRole::Head { head: heads - 1 }, parent, j.placement)
                } else {
                    (DofRole::Follower { head: heads - 1 }, Some(dofs.len() - 1), Se3::identity())
                };
                dofs.push(DofSpec { joint: k, parent, axis, placement, prismatic: *prismatic, role });
            }
        }
        body_dof[k] = dofs.len() - 1;
    }
    (dofs, q_joint)
}

pub(super) fn finish(
    name: String,
    mut joints: Vec<Joint>,
    frames: Vec<Frame>,
    gravity: Option<Vec3>,
    base_link: String,
    (couplings, is_fixed): super::coupling::CouplingInput<'_>,
) -> Result<Model> {
    let gravity = gravity.unwrap_or(Vec3::new(0.0, 0.0, -STANDARD_GRAVITY));
    check_gravity(&gravity)?;
    let (dofs, q_joint) = expand(&mut joints);
    let n = dofs.len();
    let one_axis = joints.iter().all(|j| j.kind.is_one_axis());
    let parent: Vec<Option<usize>> = dofs.iter().map(|d| d.parent).collect();
    let axes: Vec<Vec3> = dofs.iter().map(|d| d.axis).collect();
    let placements: Vec<Se3> = dofs.iter().map(|d| d.placement).collect();
    let internal = internal_frames(&axes, &placements, &parent);
    let mut x_tree: Vec<Se3> = (0..n)
        .map(|i| {
            let c_p = parent[i].map(|p| internal[p]).unwrap_or_default();
            c_p.inverse() * placements[i] * internal[i]
        })
        .collect();
    // The root's parent frame is the world, which is not ours to choose: it keeps a general
    // placement. Every other DH-shaped placement is stored exactly in its DH form, so that the
    // general and the DH code paths see the same model. A head's placement moves with X_J(q).
    let is_head = |i: usize| matches!(dofs[i].role, DofRole::Head { .. });
    let dh: Vec<Option<Dh>> =
        (0..n).map(|i| parent[i].filter(|_| !is_head(i)).and_then(|_| Dh::from_se3(&x_tree[i]))).collect();
    for (x, d) in x_tree.iter_mut().zip(&dh) {
        if let Some(d) = d {
            *x = d.to_se3();
        }
    }
    let angle_offset: Vec<f64> = (0..n)
        .map(|i| match &dh[i] {
            Some(d) if !dofs[i].prismatic => d.theta,
            _ => 0.0,
        })
        .collect();
    let heads: Vec<HeadModel> = (0..n)
        .filter(|&i| is_head(i))
        .map(|i| {
            let j = &joints[dofs[i].joint];
            let frame = motion_frame(j);
            let c_p = parent[i].map(|p| internal[p]).unwrap_or_default();
            let to_head = internal[i].inverse();
            let s: Vec<Motion> = (i..i + j.kind.nv())
                .map(|k| {
                    let e = Vec3::z();
                    let local = if dofs[k].prismatic {
                        Motion::new(Vec3::zeros(), e)
                    } else {
                        Motion::new(e, Vec3::zeros())
                    };
                    (to_head * internal[k]).act_motion(&local)
                })
                .collect();
            let body = to_head * internal[i + j.kind.nv() - 1];
            let s_body: Vec<Motion> = s.iter().map(|s| body.inv_act_motion(s)).collect();
            let after = frame.inverse() * internal[i];
            HeadModel {
                kind: j.kind,
                idx_q: j.idx_q,
                nv: j.kind.nv(),
                before: c_p.inverse() * j.placement * frame,
                after,
                to_body: after * body,
                unit_axes: crate::joint::unit_axes(&s_body),
                s,
                dof: i,
                s_body,
            }
        })
        .collect();
    let body_dof: Vec<usize> = joints.iter().map(|j| j.idx_v + j.kind.nv() - 1).collect();
    let inertia: Vec<Inertia> = (0..n)
        .map(|i| {
            let k = dofs[i].joint;
            if body_dof[k] == i {
                joints[k].body.transformed(&internal[i].inverse())
            } else {
                Inertia::zero()
            }
        })
        .collect();
    let prismatic: Vec<bool> = dofs.iter().map(|d| d.prismatic).collect();
    let armature = dofs.iter().map(|d| joints[d.joint].armature).collect();
    let mut subtree_end: Vec<usize> = (0..n).map(|i| i + 1).collect();
    for i in (0..n).rev() {
        if let Some(p) = parent[i] {
            subtree_end[p] = subtree_end[p].max(subtree_end[i]);
        }
    }
    let chain = one_axis && (0..n).all(|i| parent[i] == i.checked_sub(1));
    let joint_chain = (0..joints.len()).all(|i| joints[i].parent == i.checked_sub(1));
    let dh_chain = chain && dh.iter().skip(1).all(Option::is_some);
    let floating_one_axis = matches!(heads.as_slice(), [h] if h.kind == JointKind::FreeFlyer
        && h.dof == 0 && parent[0].is_none() && parent[h.nv..].iter().all(Option::is_some))
        && joints.iter().filter(|j| !j.kind.is_one_axis()).count() == 1;
    let revolute_only = one_axis && joints.iter().all(|j| j.kind != JointKind::Prismatic);
    let roles = dofs.iter().map(|d| d.role).collect();
    let joint_q_full = joints.iter().map(|j| j.idx_q).collect();
    let joint_v_full = joints.iter().map(|j| j.idx_v).collect();
    let reduction = super::coupling::resolve(&mut joints, couplings, is_fixed)?.map(Box::new);
    let mut model = Model {
        name,
        frames,
        gravity,
        base_link,
        warnings: Vec::new(),
        visuals: Vec::new(),
        visual_frames: Vec::new(),
        payloads: Vec::new(),
        parent,
        jm: JointModel::from_parts(x_tree, dh, angle_offset, prismatic, roles),
        heads,
        dof_joint: dofs.iter().map(|d| d.joint).collect(),
        nq: q_joint.len(),
        q_joint,
        one_axis,
        joint_chain,
        floating_one_axis,
        joints,
        internal,
        inertia,
        armature,
        subtree_end,
        chain,
        dh_chain,
        revolute_only,
        passive: Default::default(),
        actuation: Default::default(),
        reduction,
        joint_q_full,
        joint_v_full,
    };
    model.warnings = singular_joint_warnings(&model);
    Ok(model)
}

/// Warns about joints whose subtree has no inertia along the joint's axis at q = 0 (the diagonal
/// entry of M vanishes there, so M is singular and forward dynamics will fail).
pub(super) fn singular_joint_warnings(model: &Model) -> Vec<String> {
    let n = model.nv_full();
    let mut i_c = model.inertia.clone();
    for i in (0..n).rev() {
        if let Some(p) = model.parent[i] {
            let moved = i_c[i].transformed(&model.jm[i].x_tree);
            i_c[p] += moved;
        }
    }
    let scale = i_c.iter().map(|c| c.mass + c.i_o.abs().max()).fold(0.0, f64::max).max(1e-300);
    let mut out = Vec::new();
    for i in 0..n {
        let m_ii = if model.jm[i].prismatic { i_c[i].mass } else { i_c[i].i_o[(2, 2)] } + model.armature[i];
        if m_ii <= 1e-12 * scale {
            let j = &model.joints[model.dof_joint[i]];
            out.push(format!(
                "joint '{}' moves no mass or inertia along its axis (link '{}' and its descendants): \
                 the mass matrix is singular, forward dynamics and simulation will fail",
                j.name, j.link
            ));
        }
    }
    out
}
