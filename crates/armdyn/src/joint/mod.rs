//! The joint layer: one [`JointModel`] per moving joint, with its `jcalc` (Featherstone 2008,
//! §4.4; spatial_v2 `jcalc.m`; Pinocchio `joint-revolute.hpp`): the placement at q, the motion
//! subspace S and its products (`S q̇`, `v × S q̇`, `I S`, `Sᵀ f`).
//!
//! Each joint moves about or along the z axis of its own internal frame (see [`crate::model`]),
//! so there are two joint types, revolute and prismatic, and S is `e_z` in the angular or the
//! linear half. The placement `λ(i)_M_i(q_i) = X_T(i) · X_J(q_i)` takes the cheapest form the
//! model allows ([`JointX`]): DH steps ([`dh_step`]) for a Denavit–Hartenberg-shaped placement,
//! else a general transform. Everything is generic over the number type ([`Real`]); the model's
//! constants stay f64 and are lifted where they meet the state.
//!
//! Build-time frame choice (common normals, the DH form) lives in [`frames`].

pub(crate) mod dh_step;
pub(crate) mod frames;
pub(crate) mod kind;
#[cfg(test)]
mod tests;

pub(crate) use dh_step::DhX;
pub(crate) use frames::{internal_frames, Dh};
pub use kind::{JointKind, UNIT_TOLERANCE};

use crate::scalar::Real;
use crate::spatial::{ArticulatedInertia, Force, Inertia, Motion, Se3, M3, V3};

/// What a degree of freedom is for its joint. A joint of nv_j > 1 degrees of freedom (spherical,
/// free-flyer, planar) is expanded into nv_j consecutive one-axis dofs at one point: the first
/// (the head) carries the joint's motion X_J(q) from its coordinates, the others (followers) sit
/// at constant placements; all of them are rigidly attached to the joint's child body, so they
/// all move with its velocity (see ARCHITECTURE.md, "Joints of several degrees of freedom").
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum DofRole {
    /// The one dof of a one-axis joint, whose coordinate is `q[q]`.
    Single {
        /// Index in q.
        q: usize,
    },
    /// The first dof of a multi-dof joint, whose motion is `heads[head]`.
    Head {
        /// Index in `Model::heads`.
        head: usize,
    },
    /// A later dof of a multi-dof joint: a constant placement on the previous dof.
    Follower {
        /// Index in `Model::heads` of its joint's head.
        head: usize,
    },
}

/// The constant model of a multi-dof joint's motion, kept by its head dof:
/// `λ_M_head(q) = before · X_J(q) · after`, with the joint's unit motions in the head's frame.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct HeadModel {
    /// The joint's kind (spherical, free-flyer, planar).
    pub kind: JointKind,
    /// Where the joint's coordinates start in q.
    pub idx_q: usize,
    /// The joint's number of degrees of freedom.
    pub nv: usize,
    /// The parent's internal frame to the joint's motion frame (constant).
    pub before: Se3,
    /// The joint's motion frame to the head dof's internal frame (constant).
    pub after: Se3,
    /// The joint's unit motions S_k (its dofs' axes) in the head dof's internal frame.
    pub s: Vec<Motion>,
    /// The head's dof index (the joint's dofs are `dof..dof + nv`).
    pub dof: usize,
    /// The unit motions S_k in the body dof's internal frame (the joint's last dof, the one its
    /// body sits on).
    pub s_body: Vec<Motion>,
    /// The joint's motion frame to its body dof's internal frame, `after · head_M_body` (constant:
    /// the followers' placements composed).
    pub to_body: Se3,
    /// When every `s_body[k]` is a signed unit vector (as the internal frames make them for a
    /// free-flyer or a spherical joint): for each, the index of its one entry in (ω, v) order
    /// and its sign, so that `S_kᵀ F` is one signed component of F (see [`force_component`]).
    pub unit_axes: Option<[(usize, f64); 6]>,
}

/// The signed unit vectors among `s` as [`HeadModel::unit_axes`] keeps them: `None` unless
/// each has exactly one non-zero entry, ±1.
pub(crate) fn unit_axes(s: &[Motion]) -> Option<[(usize, f64); 6]> {
    let mut axes = [(0, 0.0); 6];
    for (a, s) in axes.iter_mut().zip(s) {
        let e = [s.w.x, s.w.y, s.w.z, s.v.x, s.v.y, s.v.z];
        let mut nonzero = e.iter().enumerate().filter(|(_, x)| **x != 0.0);
        match (nonzero.next(), nonzero.next()) {
            (Some((k, &x)), None) if x.abs() == 1.0 => *a = (k, x),
            _ => return None,
        }
    }
    Some(axes)
}

/// Entry k of a force in (n, f) order: `e_kᵀ F`, the pairing of F with the unit motion k.
#[inline(always)]
pub(crate) fn force_component<S: Real>(f: &Force<S>, k: usize) -> S {
    [f.n.x, f.n.y, f.n.z, f.f.x, f.f.y, f.f.z][k]
}

impl HeadModel {
    /// `λ_M_head(q) = before · X_J(q) · after` (`q` the whole configuration).
    #[inline(always)]
    pub fn calc<S: Real>(&self, q: &[S]) -> JointX<S> {
        let xj = kind::motion_transform(self.kind, &q[self.idx_q..]);
        JointX::General(self.before.lift::<S>() * xj * self.after.lift::<S>())
    }
    /// `λ_M_body(q) = before · X_J(q) · to_body`: the joint's body dof (its last) in the head's
    /// parent frame, all its dofs crossed at once.
    #[inline(always)]
    pub fn calc_body<S: Real>(&self, q: &[S]) -> Se3<S> {
        let xj = kind::motion_transform(self.kind, &q[self.idx_q..]);
        self.before.lift::<S>() * xj * self.to_body.lift::<S>()
    }
    /// `S_kᵀ F` for the joint's dof k, F in the body dof's frame: one signed entry of F when the
    /// axes are unit vectors ([`HeadModel::unit_axes`]), else the pairing with `s_body[k]`.
    #[inline(always)]
    pub fn project<S: Real>(&self, k: usize, f: &Force<S>) -> S {
        match &self.unit_axes {
            Some(axes) => force_component(f, axes[k].0) * S::from_f64(axes[k].1),
            None => self.s_body[k].lift::<S>().dot(f),
        }
    }
    /// `I S_k` for the joint's dof k, I in the body dof's frame: a signed column of I when the
    /// axes are unit vectors ([`HeadModel::unit_axes`], [`Inertia::column`]), else the product.
    #[inline(always)]
    pub fn inertia_times_axis<S: Real>(&self, k: usize, inertia: &Inertia<S>) -> Force<S> {
        match &self.unit_axes {
            Some(axes) => inertia.column(axes[k].0) * S::from_f64(axes[k].1),
            None => inertia.mul_motion(&self.s_body[k].lift()),
        }
    }
    /// `Σ_k S_k x_k` in the body dof's frame (`x` the joint's rates or accelerations): the
    /// joint's velocity there, from the unit motions `s_body`.
    #[inline(always)]
    pub fn body_motion<S: Real>(&self, x: &[S]) -> Motion<S> {
        combination(&self.s_body, x)
    }
    /// The joint's velocity `Σ_k S_k q̇_k` in the head's frame (`qd` the joint's rates).
    #[inline(always)]
    pub fn velocity<S: Real>(&self, qd: &[S]) -> Motion<S> {
        combination(&self.s, qd)
    }
}

/// `Σ_k s_k x_k`: unit motions combined with rates or accelerations.
#[inline(always)]
fn combination<S: Real>(s: &[Motion], x: &[S]) -> Motion<S> {
    let mut m = Motion::zero();
    for (s, r) in s.iter().zip(x) {
        let s = s.lift::<S>();
        m.w += s.w * *r;
        m.v += s.v * *r;
    }
    m
}

/// A moving joint's constant model: its type and its placement in the parent's internal frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointModel {
    /// Prismatic (moves along local z) or revolute (turns about local z).
    pub prismatic: bool,
    /// Its place in its joint.
    pub role: DofRole,
    /// Added to q before taking sines and cosines: θ for a revolute joint with a DH placement,
    /// else 0.
    pub angle_offset: f64,
    /// The placement `X_T` at q = 0 (for a DH joint, built from the snapped DH values).
    pub x_tree: Se3,
    /// The DH form of `x_tree`, when it has one.
    pub dh: Option<Dh>,
}

impl JointModel {
    /// Zips the per-joint build results into joint models.
    pub fn from_parts(
        x_tree: Vec<Se3>,
        dh: Vec<Option<Dh>>,
        angle_offset: Vec<f64>,
        prismatic: Vec<bool>,
        role: Vec<DofRole>,
    ) -> Vec<Self> {
        (0..x_tree.len())
            .map(|i| JointModel {
                prismatic: prismatic[i],
                role: role[i],
                angle_offset: angle_offset[i],
                x_tree: x_tree[i],
                dh: dh[i],
            })
            .collect()
    }

    /// The rotation angle whose sine and cosine [`JointModel::calc`] takes: `q + θ`.
    #[inline(always)]
    pub fn angle<S: Real>(&self, q: S) -> S {
        q + S::from_f64(self.angle_offset)
    }

    /// `jcalc`: `λ(i)_M_i(q) = X_T · X_J(q)` in its cheapest form, `(s, c)` the sine and cosine
    /// of [`JointModel::angle`] (unused by a prismatic joint).
    #[inline(always)]
    pub fn calc<S: Real>(&self, q: S, s: S, c: S) -> JointX<S> {
        match &self.dh {
            Some(dh) => JointX::Dh(dh.at(q, s, c, self.prismatic)),
            None => {
                let xt = self.x_tree.lift::<S>();
                JointX::General(if self.prismatic {
                    Se3 { rot: xt.rot, trans: xt.trans + xt.rot.column(2) * q }
                } else {
                    let r = &xt.rot;
                    let c0 = r.column(0) * c + r.column(1) * s;
                    let c1 = r.column(1) * c - r.column(0) * s;
                    Se3 { rot: M3::from_columns(&[c0, c1, r.column(2).into()]), trans: xt.trans }
                })
            }
        }
    }

    /// The DH placement at q (`(s, c)` as for [`JointModel::calc`]); the joint must have one,
    /// else the identity is returned.
    #[inline(always)]
    pub fn dh_at<S: Real>(&self, q: S, s: S, c: S) -> DhX<S> {
        match &self.dh {
            Some(dh) => dh.at(q, s, c, self.prismatic),
            None => DhX::identity(),
        }
    }

    /// `m + S q̇`: adds the rate to the one component of `m` along the joint's axis (the
    /// other five of `S q̇` are zero, so nothing else is touched).
    #[inline(always)]
    pub fn plus_motion<S: Real>(&self, m: Motion<S>, rate: S) -> Motion<S> {
        let mut m = m;
        if self.prismatic {
            m.v.z += rate;
        } else {
            m.w.z += rate;
        }
        m
    }

    /// `v × S q̇`: the motion cross product with the joint's (sparse) velocity.
    #[inline(always)]
    pub fn cross_motion<S: Real>(&self, v: &Motion<S>, rate: S) -> Motion<S> {
        // w × (0, 0, r) = (w_y r, −w_x r, 0)
        let zc = |a: &V3<S>| V3::new(a.y * rate, -a.x * rate, S::zero());
        if self.prismatic {
            Motion { w: V3::zeros(), v: zc(&v.w) }
        } else {
            Motion { w: zc(&v.w), v: zc(&v.v) }
        }
    }

    /// `I S` for the unit motion subspace: the third column of the 6×6 inertia,
    /// `(Ī e_z; e_z × h)` for a revolute joint, `(h × e_z; m e_z)` for a prismatic one.
    #[inline(always)]
    pub fn inertia_times_axis<S: Real>(&self, inertia: &Inertia<S>) -> Force<S> {
        if self.prismatic {
            inertia.times_z_translation()
        } else {
            inertia.times_z_rotation()
        }
    }

    /// `U = I^A S` for the unit motion subspace: the third column of the articulated inertia
    /// `[[A, B], [Bᵀ, D]]`, entry by entry: `(A e_z; Bᵀ e_z)` for a revolute joint, `(B e_z; D e_z)`
    /// for a prismatic one.
    #[inline(always)]
    pub fn articulated_times_axis<S: Real>(&self, ia: &ArticulatedInertia<S>) -> Force<S> {
        let column_z = |m: &M3<S>| V3::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]);
        if self.prismatic {
            Force { n: column_z(&ia.b), f: column_z(&ia.d) }
        } else {
            Force { n: column_z(&ia.a), f: V3::new(ia.b[(2, 0)], ia.b[(2, 1)], ia.b[(2, 2)]) }
        }
    }

    /// `Sᵀ f`: the component of a force along the joint's axis.
    #[inline(always)]
    pub fn project<S: Real>(&self, f: &Force<S>) -> S {
        if self.prismatic {
            f.f.z
        } else {
            f.n.z
        }
    }
}

/// The sine and cosine of every joint's rotation angle `q_i + θ_i` (all joints at once, so that
/// f64 evaluates several per SIMD instruction); unused for prismatic joints.
#[inline(always)]
pub(crate) fn sin_cos_angles<S: Real>(
    joints: &[JointModel],
    q: &[S],
    angle: &mut [S],
    s: &mut [S],
    c: &mut [S],
) {
    let n = joints.len();
    for ((a, q), j) in angle[..n].iter_mut().zip(&q[..n]).zip(joints) {
        *a = j.angle(*q);
    }
    S::sin_cos_slice(&angle[..n], &mut s[..n], &mut c[..n]);
}

/// A joint placement evaluated at q: the DH form when the model has one, else a general transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum JointX<S: Real = f64> {
    Dh(DhX<S>),
    General(Se3<S>),
}

impl<S: Real> Default for JointX<S> {
    fn default() -> Self {
        JointX::General(Se3::identity())
    }
}

impl<S: Real> JointX<S> {
    /// `λX*_i f`: a force from the child frame into the parent frame.
    #[inline(always)]
    pub(crate) fn act_force(&self, f: &Force<S>) -> Force<S> {
        match self {
            JointX::Dh(x) => x.act_force(f),
            JointX::General(x) => x.act_force(f),
        }
    }
    /// `ⁱX_λ m`: a motion from the parent frame into the child frame.
    #[inline(always)]
    pub(crate) fn inv_act_motion(&self, m: &Motion<S>) -> Motion<S> {
        match self {
            JointX::Dh(x) => x.inv_act_motion(m),
            JointX::General(x) => x.inv_act_motion(m),
        }
    }
    /// `λX*_i I ⁱX_λ`: a rigid-body inertia from the child frame into the parent frame.
    #[inline(always)]
    pub(crate) fn act_inertia(&self, i: &Inertia<S>) -> Inertia<S> {
        match self {
            JointX::Dh(x) => x.act_inertia(i),
            JointX::General(x) => i.transformed(x),
        }
    }
    /// `λX*_i I^A ⁱX_λ`: an articulated-body inertia from the child frame into the parent frame.
    #[inline(always)]
    pub(crate) fn act_articulated(&self, ia: &ArticulatedInertia<S>) -> ArticulatedInertia<S> {
        match self {
            JointX::Dh(x) => x.act_articulated(ia),
            JointX::General(x) => ia.transformed(x),
        }
    }
    /// `0_M_i = 0_M_λ · λ_M_i` (`parent` is `0_M_λ`, `None` for the root).
    #[inline(always)]
    pub(crate) fn compose_onto(&self, parent: Option<&Se3<S>>) -> Se3<S> {
        match (self, parent) {
            (JointX::Dh(x), Some(p)) => x.compose_onto(p),
            (JointX::Dh(x), None) => x.to_se3(),
            (JointX::General(x), Some(p)) => *p * *x,
            (JointX::General(x), None) => *x,
        }
    }
    /// `R v` (child to parent).
    #[inline(always)]
    pub(crate) fn rotate(&self, v: &V3<S>) -> V3<S> {
        match self {
            JointX::Dh(x) => x.rotate(v),
            JointX::General(x) => x.rot * v,
        }
    }
    /// `Rᵀ v` (parent to child).
    #[inline(always)]
    pub(crate) fn rotate_inv(&self, v: &V3<S>) -> V3<S> {
        match self {
            JointX::Dh(x) => x.rotate_inv(v),
            JointX::General(x) => x.rot.tr_mul(v),
        }
    }
    /// The child origin in the parent frame.
    #[inline(always)]
    pub(crate) fn translation(&self) -> V3<S> {
        match self {
            JointX::Dh(x) => x.translation(),
            JointX::General(x) => x.trans,
        }
    }
}
