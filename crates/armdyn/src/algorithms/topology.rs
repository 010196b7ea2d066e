//! How a recursive pass reaches a joint's parent: the one place where a serial chain and a
//! branched tree differ.
//!
//! The textbook passes read "the parent's velocity" in the forward sweep and "add this force to
//! the parent's" in the backward sweep. On a tree the parent's value lives in `data` at index
//! λ(i). On a serial chain (λ(i) = i − 1) it is the value the loop computed one step earlier, so a
//! chain keeps it in registers instead of storing and reloading it: the forward pass passes its
//! last value along (`last`), and the backward pass carries the child's contribution down to the
//! next joint (`carried`) instead of adding it into `data` first. The algorithms are written once
//! over a [`Topology`] and instantiated for [`Chain`] and [`Tree`]; both give the same numbers,
//! operation for operation (tested below).
//!
//! A model with a joint of several degrees of freedom takes a third instantiation, [`Multi`]: a
//! tree whose passes read each dof's placement and velocity through [`placement`] and
//! [`velocity`] (a head dof from its joint's coordinates, a follower at its constant placement
//! and without a rate of its own in the velocity, see `joint::DofRole`). For [`Chain`] and
//! [`Tree`] those functions are exactly the one-axis code.

use crate::data::Data;
use crate::joint::{sin_cos_angles, DofRole, JointX};
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::Motion;

/// A tree shape known at compile time: [`Chain`], [`Tree`] or [`Multi`].
pub(crate) trait Topology {
    /// λ(i) = i − 1 for every joint.
    const CHAIN: bool;
    /// Some joint has several degrees of freedom (nq ≠ nv possible).
    const MULTI: bool = false;
}

/// A serial chain: joint i's parent is joint i − 1 (joint 0 is attached to the base).
pub(crate) struct Chain;
/// Any kinematic tree (`parent[i] < i`).
pub(crate) struct Tree;
/// Any tree whose joints may have several degrees of freedom.
pub(crate) struct Multi;

impl Topology for Chain {
    const CHAIN: bool = true;
}
impl Topology for Tree {
    const CHAIN: bool = false;
}
impl Topology for Multi {
    const CHAIN: bool = false;
    const MULTI: bool = true;
}

/// Calls `$f::<S, T, ..>($args)` with the model's [`Topology`]: [`Chain`], [`Tree`] or [`Multi`].
macro_rules! dispatch {
    ($model:expr, $f:ident::<$s:ty $(, $extra:ty)*>($($args:expr),* $(,)?)) => {
        if $model.chain {
            $f::<$s, $crate::algorithms::topology::Chain $(, $extra)*>($($args),*)
        } else if $model.one_axis {
            $f::<$s, $crate::algorithms::topology::Tree $(, $extra)*>($($args),*)
        } else {
            $f::<$s, $crate::algorithms::topology::Multi $(, $extra)*>($($args),*)
        }
    };
}
pub(crate) use dispatch;

/// Calls `$f::<S, T, ..>($args)` (`$f::<T>($args)` for a pass on f64 only) with [`Tree`] for a
/// one-axis model, else [`Multi`] (for the passes that treat chains as trees).
macro_rules! dispatch_tree {
    ($model:expr, $f:ident($($args:expr),* $(,)?)) => {
        if $model.one_axis {
            $f::<$crate::algorithms::topology::Tree>($($args),*)
        } else {
            $f::<$crate::algorithms::topology::Multi>($($args),*)
        }
    };
    ($model:expr, $f:ident::<$s:ty $(, $extra:ty)*>($($args:expr),* $(,)?)) => {
        if $model.one_axis {
            $f::<$s, $crate::algorithms::topology::Tree $(, $extra)*>($($args),*)
        } else {
            $f::<$s, $crate::algorithms::topology::Multi $(, $extra)*>($($args),*)
        }
    };
}
pub(crate) use dispatch_tree;

/// The sines and cosines of every dof's angle, into `data.sin_q`, `data.cos_q`. A one-axis
/// model's dof i has coordinate `q[i]`; otherwise each dof's coordinate is gathered first into
/// `data.q_dof` (a one-axis joint's `q[idx_q]`, 0 for the dofs of multi-dof joints).
#[inline(always)]
pub(crate) fn angles<S: Real, T: Topology>(model: &Model, data: &mut Data<S>, q: &[S]) {
    if T::MULTI {
        for (c, j) in data.q_dof.iter_mut().zip(&model.jm) {
            *c = match j.role {
                DofRole::Single { q: k } => q[k],
                _ => S::zero(),
            };
        }
        sin_cos_angles(&model.jm, &data.q_dof, &mut data.angle, &mut data.sin_q, &mut data.cos_q);
    } else {
        sin_cos_angles(&model.jm, q, &mut data.angle, &mut data.sin_q, &mut data.cos_q);
    }
}

/// The sines and cosines of the one-axis dofs' angles, from the first one-axis dof on (a
/// free-flyer root's dofs come first and need none: the joint-at-a-time kernels cross multi-dof
/// joints by `HeadModel::calc_body`, which reads q), into `data.q_dof`, `data.sin_q`, `data.cos_q`.
#[inline(always)]
pub(crate) fn one_axis_angles<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) {
    let n = model.nv_full();
    let first = model.jm.iter().position(|j| matches!(j.role, DofRole::Single { .. })).unwrap_or(n);
    for (c, j) in data.q_dof[first..n].iter_mut().zip(&model.jm[first..]) {
        *c = match j.role {
            DofRole::Single { q: k } => q[k],
            _ => S::zero(),
        };
    }
    sin_cos_angles(
        &model.jm[first..],
        &data.q_dof[first..],
        &mut data.angle[first..],
        &mut data.sin_q[first..],
        &mut data.cos_q[first..],
    );
}

/// `jcalc` of dof i, `λ(i)_M_i(q)`, after [`angles`]: a head's from its joint's coordinates.
#[inline(always)]
pub(crate) fn placement<S: Real, T: Topology>(model: &Model, data: &Data<S>, q: &[S], i: usize) -> JointX<S> {
    let joint = &model.jm[i];
    if T::MULTI {
        match joint.role {
            DofRole::Head { head } => model.heads[head].calc(q),
            _ => joint.calc(data.q_dof[i], data.sin_q[i], data.cos_q[i]),
        }
    } else {
        joint.calc(q[i], data.sin_q[i], data.cos_q[i])
    }
}

/// `v_i = ⁱX_λ v_λ + S_i q̇_i` from `moved = ⁱX_λ v_λ`. The dofs of a multi-dof joint all move
/// with its child body: the head adds the whole joint velocity `Σ_k S_k q̇_k`, the followers
/// add nothing (their velocity is the head's, in their frames).
#[inline(always)]
pub(crate) fn velocity<S: Real, T: Topology>(
    model: &Model,
    i: usize,
    moved: Motion<S>,
    qd: &[S],
) -> Motion<S> {
    let joint = &model.jm[i];
    if T::MULTI {
        match joint.role {
            DofRole::Single { .. } => joint.plus_motion(moved, qd[i]),
            DofRole::Head { head } => {
                let h = &model.heads[head];
                moved + h.velocity(&qd[i..i + h.nv])
            }
            DofRole::Follower { .. } => moved,
        }
    } else {
        joint.plus_motion(moved, qd[i])
    }
}

/// Forward sweep: joint i's parent's value, `values[λ(i)]`, or `root` for a joint on the base. A
/// chain reads `last`, the value of joint i − 1 (equal to `root` before the first joint).
#[inline(always)]
pub(crate) fn parent_value<T: Topology, V: Copy>(
    model: &Model,
    i: usize,
    values: &[V],
    last: V,
    root: V,
) -> V {
    if T::CHAIN {
        last
    } else {
        match model.parent[i] {
            Some(p) => values[p],
            None => root,
        }
    }
}

/// Backward sweep: joint i's own value plus everything its children sent up. A tree's children
/// have already added theirs into `own`; a chain's child left its contribution in `carried`.
#[inline(always)]
pub(crate) fn gathered<T: Topology, V: Copy + std::ops::Add<Output = V>>(own: V, carried: V) -> V {
    if T::CHAIN {
        own + carried
    } else {
        own
    }
}

/// Forward sweep: starts joint i's backward-sweep accumulator at `fresh` (its own value) on a
/// tree, where children add into it; a chain makes it in the backward sweep ([`gathered_fresh`]).
#[inline(always)]
pub(crate) fn start<T: Topology, V: Copy>(values: &mut [V], i: usize, fresh: impl FnOnce() -> V) {
    if !T::CHAIN {
        values[i] = fresh();
    }
}

/// Backward sweep: as [`gathered`] for an accumulator begun by [`start`]: `values[i]` on a tree,
/// `plus_own(carried)` (joint i's own value added to its child's contribution) on a chain.
#[inline(always)]
pub(crate) fn gathered_fresh<T: Topology, V: Copy>(
    values: &[V],
    i: usize,
    plus_own: impl FnOnce(V) -> V,
    carried: V,
) -> V {
    if T::CHAIN {
        plus_own(carried)
    } else {
        values[i]
    }
}

/// Backward sweep: sends joint i's contribution `up` (already in the parent's frame) to its
/// parent: into `values[λ(i)]` on a tree, into `carried` (for [`gathered`] at joint i − 1) on a
/// chain. Nothing for a joint on the base.
#[inline(always)]
pub(crate) fn send_up<T: Topology, V: Copy + std::ops::AddAssign>(
    model: &Model,
    i: usize,
    values: &mut [V],
    carried: &mut V,
    up: V,
) {
    if T::CHAIN {
        *carried = up;
    } else if let Some(p) = model.parent[i] {
        values[p] += up;
    }
}

#[cfg(test)]
mod tests {
    use crate::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
    use crate::Data;

    /// On a serial chain the chain instantiation and the tree instantiation of RNEA and ABA give
    /// the same numbers bit for bit (the same operations in the same order).
    #[test]
    fn chain_and_tree_instantiations_agree_bit_for_bit_on_chains() {
        for seed in 0..12 {
            let opts = crate::testing::RandomModelOptions {
                prismatic: seed % 2 == 0,
                friction: true,
                ..RandomModelOptions::chain(8, seed)
            };
            let model = random_model(&opts).unwrap();
            assert!(model.is_chain());
            let (q, qd, qdd, tau) = random_state(&model, &mut SplitMix64::new(seed));
            let (mut a, mut b) = (Data::new(&model), Data::new(&model));
            super::super::rnea::rnea_impl::<f64, super::Chain>(&model, &mut a, &q, &qd, Some(&qdd));
            super::super::rnea::rnea_impl::<f64, super::Tree>(&model, &mut b, &q, &qd, Some(&qdd));
            assert_eq!(a.tau, b.tau, "rnea, seed {seed}");
            super::super::aba::aba_impl::<f64, super::Chain, _>(&model, &mut a, &q, &qd, &tau, |_| None)
                .unwrap();
            super::super::aba::aba_impl::<f64, super::Tree, _>(&model, &mut b, &q, &qd, &tau, |_| None)
                .unwrap();
            assert_eq!(a.qdd, b.qdd, "aba, seed {seed}");
        }
    }
}
