//! The joint-space mass matrix by the Composite Rigid Body Algorithm.
//!
//! Featherstone (2008) §6.2, Table 6.2; spatial_v2 `HandC.m`; Pinocchio `crba`
//! (`Convention::LOCAL`). Everything stays in the joint frames: with the DH-shaped internal frames
//! of the joint layer (`joint`), carrying an inertia or a force across a joint is four elementary steps, and
//! `S_jᵀ F` is one component of F, so no forward kinematics is needed.

use crate::data::Data;
use crate::error::{AlgorithmError, Result};
use crate::model::Model;
use crate::scalar::Real;
use nalgebra::DMatrix;

use super::coupled::{self, Out};
use super::topology::{angles, one_axis_angles, placement, Multi, Topology, Tree};
use crate::joint::{force_component, DofRole, JointX};
use crate::spatial::Force;

/// Computes the mass matrix M(q), full and symmetric (both triangles filled).
///
/// ```text
/// forward:   λ(i)X_i(q_i)
/// backward:  I^c_i = I_i + Σ_{children c} λ(c)X*_c I^c_c cX_λ(c)
///            F = I^c_i S_i
///            M_ii = S_iᵀ F + armature_i
///            for every ancestor j of i, walking up from i: F = λ(k)X*_k F (k the child of j on
///            the path), M_ji = M_ij = S_jᵀ F
/// ```
/// Stored in `data.mass_matrix` (nv × nv) and returned. Allocates nothing.
///
/// # Errors
/// `q` of the wrong length or not finite.
///
/// ```
/// use armdyn::{builtin, crba, Data};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let mut data = Data::new(&model);
/// let m = crba(&model, &mut data, &[0.3, 0.0]).unwrap();
/// // q2 = 0: M11 = m1 L1² + m2 (L1 + L2)² = 5, M12 = m2 (L2² + L1 L2) = 2, M22 = m2 L2² = 1.
/// assert!((m[(0, 0)] - 5.0).abs() < 1e-12 && (m[(0, 1)] - 2.0).abs() < 1e-12 && (m[(1, 1)] - 1.0).abs() < 1e-12);
/// ```
#[doc(alias = "mass_matrix")]
#[doc(alias = "M")]
pub fn crba<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
) -> Result<&'d DMatrix<S>, AlgorithmError> {
    model.check_state(q, &[])?;
    coupled::run(model, data, q, [], &[Out::Mass], |data, q, []| {
        data.reserve_mass_matrix().map(|()| crba_unchecked(model, data, q))
    })??;
    Ok(&data.mass_matrix)
}

/// [`crba`] on a checked q, M reserved.
pub(crate) fn crba_unchecked<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) {
    if model.dh_chain {
        super::crba_chain::crba_dh_chain(model, data, q)
    } else if model.one_axis {
        crba_tree::<S, Tree>(model, data, q)
    } else if model.floating_one_axis {
        crba_floating(model, data, q)
    } else {
        crba_joints(model, data, q)
    }
}

/// The CRBA as in Featherstone's Table 6.2, for any tree (the reference the chain kernel
/// `crba_chain` is tested against).
pub(crate) fn crba_tree<S: Real, T: Topology>(model: &Model, data: &mut Data<S>, q: &[S]) {
    let n = model.nv_full();
    angles::<S, T>(model, data, q);
    for i in 0..n {
        // λ(i)_M_i(q_i); the root's is never needed (no parent to carry inertia or force to)
        if model.parent[i].is_some() {
            data.xj[i] = placement::<S, T>(model, data, q, i);
        }
        data.i_c[i] = model.inertia[i].lift();
    }
    let m = data.mass_matrix.as_mut_slice();
    for i in (0..n).rev() {
        // every child has a larger index, so I^c_i is complete here
        let ic = data.i_c[i];
        // F = I^c_i S_i
        let mut f = model.jm[i].inertia_times_axis(&ic);
        m[i * n + i] = model.jm[i].project(&f) + S::from_f64(model.armature[i]);
        let mut j = i;
        while let Some(k) = model.parent[j] {
            // F = λ(j)X*_j F;  M_ki = M_ik = S_kᵀ F  (column-major: (k, i) is k + i n)
            f = data.xj[j].act_force(&f);
            let mki = model.jm[k].project(&f);
            m[i * n + k] = mki;
            m[k * n + i] = mki;
            j = k;
        }
        if let Some(p) = model.parent[i] {
            // I^c_λ += λ(i)X*_i I^c_i iX_λ(i)
            let moved = data.xj[i].act_inertia(&ic);
            data.i_c[p] += moved;
        }
    }
    // Entries of joints in different branches are zero; clear them (they are never written above).
    clear_unrelated(model, data);
}

/// The CRBA a joint at a time, for a model with multi-dof joints: Featherstone's Table 6.2 with
/// the motion subspace S_i of width n_i (Pinocchio's `crba` over its joints), the speed kernel
/// tested against [`crba_tree`], which takes such a joint's dofs one by one.
///
/// A multi-dof joint's dofs all move with its body, so they share the body dof's frame b: its
/// composite inertia is projected on its n_i unit motions there (`HeadModel::s_body`), and a
/// force crosses the whole joint in one transform `λX_b = λX_h(q) · hX_b` (`HeadModel::calc_body`)
/// instead of one per dof.
///
/// ```text
/// forward:   λ(i)X_i(q) for one-axis joints, λ(h)X_b(q) for multi-dof joints
/// backward, joint i:  F = I^c_i S_i;  M_ii = S_iᵀ F (+ armature)
///            for every ancestor joint j, walking up from i: F = λX*_k F (k the joint below j),
///            M_ji = M_ijᵀ = S_jᵀ F
///            I^c_λ(i) += λX*_i I^c_i iX_λ
/// ```
pub(crate) fn crba_joints<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) {
    let n = model.nv_full();
    one_axis_angles(model, data, q);
    for i in 0..n {
        match model.jm[i].role {
            DofRole::Single { .. } if model.parent[i].is_some() => {
                data.xj[i] = placement::<S, Multi>(model, data, q, i);
            }
            DofRole::Follower { head } => {
                let h = &model.heads[head];
                if i == h.dof + h.nv - 1 && model.parent[h.dof].is_some() {
                    data.xj[i] = JointX::General(h.calc_body(q));
                }
            }
            _ => {}
        }
        data.i_c[i] = model.inertia[i].lift();
    }
    let m = data.mass_matrix.as_mut_slice();
    // entries of joints on different branches are never written: zero
    m.fill(S::zero());
    let mut i = n;
    while i > 0 {
        i -= 1;
        // every child has a larger index, so I^c_i is complete here
        let ic = data.i_c[i];
        let up = match model.jm[i].role {
            DofRole::Follower { head } => {
                // i is the body dof of a multi-dof joint: its columns, all from its body frame
                let h = &model.heads[head];
                for c in 0..h.nv {
                    let col = h.dof + c;
                    let f = h.inertia_times_axis(c, &ic);
                    for r in 0..=c {
                        let mrc = h.project(r, &f);
                        m[col * n + h.dof + r] = mrc;
                        m[(h.dof + r) * n + col] = mrc;
                    }
                    m[col * n + col] += S::from_f64(model.armature[col]);
                    carry_up(model, &data.xj, m, col, i, f);
                }
                let up = model.parent[h.dof];
                i = h.dof;
                up
            }
            _ => {
                let f = model.jm[i].inertia_times_axis(&ic);
                m[i * n + i] = model.jm[i].project(&f) + S::from_f64(model.armature[i]);
                carry_up(model, &data.xj, m, i, i, f);
                model.parent[i]
            }
        };
        if let Some(p) = up {
            // I^c_λ += λX*_i I^c_i iX_λ (through the whole joint)
            let moved = data.xj[i_body(model, i)].act_inertia(&ic);
            data.i_c[p] += moved;
        }
    }
}

/// The CRBA on a floating base carrying one-axis joints (`Model::floating_one_axis`: legged
/// robots, mobile manipulators, humanoids), the speed kernel tested against [`crba_joints`].
///
/// Below the base b (the free-flyer's body dof) it is [`crba_tree`]'s sweep, each column's walk
/// stopping at b with that column's force in b's frame kept aside (`data.f`). The base's rows
/// are then written in one pass. Its axes are signed unit vectors `S_r = σ_r e_{a_r}` in b when
/// the internal frames make them so (`HeadModel::unit_axes`, as for axis-aligned URDFs), so
/// that every entry is a signed entry of a force or of the composite inertia; otherwise the
/// forces and I^c_b are first carried into the base's motion frame, where they are the unit
/// vectors of Pinocchio's order (linear, angular).
///
/// ```text
/// joint i > b:  F = I^c_i S_i;  M_ii = S_iᵀ F (+ armature)
///               walking up from i: F = λX*_k F;  M_ki = M_ik = S_kᵀ F  for k > b
///               F_b,i = F on reaching b;  I^c_λ(i) += λX*_i I^c_i iX_λ
/// base:         M_rc = σ_r σ_c (I^c_b)_{a_r a_c}   (the 6 × 6 composite inertia, (ω, v) order)
///               M_ri = M_ir = σ_r (F_b,i)_{a_r}
/// ```
pub(crate) fn crba_floating<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) {
    let n = model.nv_full();
    let h = &model.heads[0];
    let b = h.nv - 1;
    one_axis_angles(model, data, q);
    for i in 0..n {
        if i > b {
            data.xj[i] = placement::<S, Multi>(model, data, q, i);
        }
        data.i_c[i] = model.inertia[i].lift();
    }
    let m = data.mass_matrix.as_mut_slice();
    // entries of joints on different branches are never written: zero
    m.fill(S::zero());
    for i in (b + 1..n).rev() {
        // every child has a larger index, so I^c_i is complete here
        let ic = data.i_c[i];
        let mut f = model.jm[i].inertia_times_axis(&ic);
        m[i * n + i] = model.jm[i].project(&f) + S::from_f64(model.armature[i]);
        let mut j = i;
        let mut k = model.parent[i].expect("floating_one_axis: every joint hangs from the base");
        loop {
            f = data.xj[j].act_force(&f);
            if k == b {
                break;
            }
            let mki = model.jm[k].project(&f);
            m[i * n + k] = mki;
            m[k * n + i] = mki;
            j = k;
            k = model.parent[k].expect("floating_one_axis: every joint hangs from the base");
        }
        data.f[i] = f;
        let p = model.parent[i].expect("floating_one_axis: every joint hangs from the base");
        let moved = data.xj[i].act_inertia(&ic);
        data.i_c[p] += moved;
    }
    // the base's block and rows: signed entries of I^c_b and of each column's force F_b,i, in
    // the base's motion frame when its axes in b are not signed unit vectors
    let to_motion = h.unit_axes.is_none().then(|| h.to_body.lift::<S>());
    let axes = h.unit_axes.unwrap_or(MOTION_FRAME_AXES);
    let sign = axes.map(|(_, s)| S::from_f64(s));
    let ic = match &to_motion {
        Some(x) => data.i_c[b].transformed(x),
        None => data.i_c[b],
    };
    for c in 0..=b {
        let column = ic.column(axes[c].0) * sign[c];
        for r in 0..=b {
            m[c * n + r] = force_component(&column, axes[r].0) * sign[r];
        }
        m[c * n + c] += S::from_f64(model.armature[c]);
    }
    for i in b + 1..n {
        let f = match &to_motion {
            Some(x) => x.act_force(&data.f[i]),
            None => data.f[i],
        };
        let fb = force_component_array(&f);
        for r in 0..=b {
            let mri = fb[axes[r].0] * sign[r];
            m[i * n + r] = mri;
            m[r * n + i] = mri;
        }
    }
}

/// A free-flyer's axes in its motion frame, as [`HeadModel::unit_axes`] gives axes: the linear
/// velocity's three (entries 3..6 of a spatial vector in (ω, v) order), then the angular ones.
const MOTION_FRAME_AXES: [(usize, f64); 6] = [(3, 1.0), (4, 1.0), (5, 1.0), (0, 1.0), (1, 1.0), (2, 1.0)];

/// The dof whose frame holds joint i's body: i itself, or a multi-dof joint's last dof when i is
/// its head.
#[inline(always)]
fn i_body(model: &Model, i: usize) -> usize {
    match model.jm[i].role {
        DofRole::Head { head } => i + model.heads[head].nv - 1,
        _ => i,
    }
}

/// [`crba_joints`]' walk up the tree from joint `j` (its body dof, or a one-axis dof) with the
/// force `F` in j's body frame: `M_k,col = M_col,k = S_kᵀ F` for the dofs k of every ancestor
/// joint, F carried across each joint in one transform.
#[inline(always)]
fn carry_up<S: Real>(model: &Model, xj: &[JointX<S>], m: &mut [S], col: usize, j: usize, f: Force<S>) {
    let n = model.nv_full();
    let (mut j, mut f) = (j, f);
    loop {
        // the joint below the next ancestor: a multi-dof joint is left from its head
        let below = match model.jm[j].role {
            DofRole::Follower { head } => model.heads[head].dof,
            _ => j,
        };
        let Some(k) = model.parent[below] else { break };
        f = xj[j].act_force(&f);
        match model.jm[k].role {
            DofRole::Follower { head } => {
                let h = &model.heads[head];
                for c in 0..h.nv {
                    let mkc = h.project(c, &f);
                    m[col * n + h.dof + c] = mkc;
                    m[(h.dof + c) * n + col] = mkc;
                }
            }
            _ => {
                let mkc = model.jm[k].project(&f);
                m[col * n + k] = mkc;
                m[k * n + col] = mkc;
            }
        }
        j = k;
    }
}

/// A force's entries in (n, f) order, the order of [`HeadModel::unit_axes`]' indices.
#[inline(always)]
fn force_component_array<S: Real>(f: &Force<S>) -> [S; 6] {
    [f.n.x, f.n.y, f.n.z, f.f.x, f.f.y, f.f.z]
}

/// Zeroes M_ij for joints i, j on different branches (neither is an ancestor of the other).
#[inline]
pub(crate) fn clear_unrelated<S: Real>(model: &Model, data: &mut Data<S>) {
    if model.chain {
        return;
    }
    let n = model.nv_full();
    for i in 0..n {
        for k in 0..i {
            if !model.is_ancestor(k, i) {
                data.mass_matrix[(k, i)] = S::zero();
                data.mass_matrix[(i, k)] = S::zero();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{random_model, random_state, RandomModelOptions, SplitMix64};

    /// The floating-base kernel gives the joint-at-a-time kernel's M to round-off, on random
    /// trees of one-axis joints (prismatic ones, armature, fixed joints) on a free-flyer root,
    /// with random and with axis-aligned joint axes; every entry written, M exactly symmetric.
    #[test]
    fn crba_floating_is_crba_joints() {
        let mut unit = [0; 2];
        for (seed, model) in crate::testing::floating_test_models() {
            assert!(model.floating_one_axis, "seed {seed}");
            unit[usize::from(model.heads[0].unit_axes.is_some())] += 1;
            let (q, ..) = random_state(&model, &mut SplitMix64::new(seed));
            let (mut a, mut b) = (Data::new(&model), Data::new(&model));
            a.reserve_mass_matrix().unwrap();
            b.reserve_mass_matrix().unwrap();
            a.mass_matrix.fill(f64::NAN);
            crba_floating(&model, &mut a, &q);
            crba_joints(&model, &mut b, &q);
            let scale = b.mass_matrix.amax();
            for (x, y) in a.mass_matrix.iter().zip(b.mass_matrix.iter()) {
                assert!((x - y).abs() <= 1e-13 * scale, "seed {seed}: {x} against {y}");
            }
            assert_eq!(a.mass_matrix, a.mass_matrix.transpose(), "seed {seed}");
        }
        // both ways of reading the base's rows ran: unit axes in b, and the motion frame's
        assert!(unit[0] > 0 && unit[1] > 0, "{unit:?}");
    }

    /// The joint-at-a-time kernel gives the per-dof sweep's M (Table 6.2 on every dof, a
    /// multi-dof joint's followers crossed one by one) to round-off, on random trees with a
    /// free-flyer root and spherical and planar joints, with armature and prismatic joints.
    #[test]
    fn crba_joints_is_the_per_dof_sweep() {
        for seed in 0..40 {
            let opts = RandomModelOptions {
                tree: seed % 3 != 0,
                prismatic: true,
                fixed: seed % 2 == 0,
                friction: true,
                multi_dof: true,
                aligned_axes: seed % 4 == 1,
                ..RandomModelOptions::chain(3 + seed as usize % 9, seed)
            };
            let model = random_model(&opts).unwrap();
            assert!(!model.one_axis, "seed {seed}");
            let (q, ..) = random_state(&model, &mut SplitMix64::new(seed));
            let (mut a, mut b) = (Data::new(&model), Data::new(&model));
            a.reserve_mass_matrix().unwrap();
            b.reserve_mass_matrix().unwrap();
            crba_joints(&model, &mut a, &q);
            crba_tree::<f64, Multi>(&model, &mut b, &q);
            let scale = b.mass_matrix.amax();
            for (x, y) in a.mass_matrix.iter().zip(b.mass_matrix.iter()) {
                assert!((x - y).abs() <= 1e-13 * scale, "seed {seed}: {x} against {y}");
            }
            // the joint kernel writes every entry: both triangles, zeros across branches
            assert_eq!(a.mass_matrix, a.mass_matrix.transpose(), "seed {seed}");
        }
    }
}
