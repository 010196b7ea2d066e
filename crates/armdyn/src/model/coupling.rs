//! Coupled joints: a joint j that follows joint i as `q_j = k q_i + c` (URDF `<mimic>`, MJCF
//! `<equality><joint polycoef>` of degree one), exactly, as Pinocchio's `JointModelMimic`.
//!
//! The model keeps every joint in its tree (the *full* tree of the independent-joint model, the
//! one the algorithms sweep), and its q, q̇, q̈ and τ are the *reduced* coordinates of the
//! independent joints. With G the constant nv_full × nv matrix of the couplings (row of an
//! independent dof: a 1 in its own column; row of a coupled dof: k in its primary's column),
//!
//! ```text
//! q_full = G q + c        q̇_full = G q̇        q̈_full = G q̈
//! τ = Gᵀ τ_full           M = Gᵀ M_full G      C = Gᵀ C_full G     g = Gᵀ g_full     J = J_full G
//! ```
//!
//! (Gᵀ is the principle of virtual work: a unit rate of the primary moves its followers at k.)
//! [`Reduction`] holds G and c per dof and per coordinate of the full tree; the algorithms map
//! their inputs through it and project their results back (`algorithms::coupled`).

use super::{Joint, Model, ModelBuilder};
use crate::error::{ModelError, Result};
use crate::scalar::Real;

/// One coupled joint of a [`Model`]: `joint` moves as `q = multiplier · q_follows + offset`
/// (and `q̇ = multiplier · q̇_follows`). In [`Model::couplings`] `follows` is an independent joint:
/// a chain of couplings (a mimic of a mimic) is resolved to its root.
#[derive(Clone, Debug, PartialEq)]
pub struct Coupling {
    /// The coupled (mimic) joint.
    pub joint: String,
    /// The independent joint it follows.
    pub follows: String,
    /// k in q = k q_follows + c (rad/rad, m/m, m/rad or rad/m).
    pub multiplier: f64,
    /// c in q = k q_follows + c (rad or m).
    pub offset: f64,
}

/// A coupling as the builder records it: (joint, follows, multiplier, offset).
pub(crate) type CouplingSpec = (String, String, f64, f64);

/// The couplings a build resolves, with the test of whether a joint name is a fixed joint's.
pub(crate) type CouplingInput<'a> = (&'a [CouplingSpec], &'a dyn Fn(&str) -> bool);

/// The map between the reduced coordinates and the full tree's (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Reduction {
    /// Reduced sizes.
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    /// Per full dof: (reduced dof, multiplier): q̇_full[i] = k q̇[r].
    pub(crate) v: Vec<(usize, f64)>,
    /// Per full coordinate: (reduced coordinate, multiplier, offset): q_full[i] = k q[r] + c.
    pub(crate) q: Vec<(usize, f64, f64)>,
    /// The resolved table, in joint order.
    pub(crate) table: Vec<Coupling>,
    /// Per reduced dof: its (independent) joint.
    pub(crate) v_joint: Vec<usize>,
}

impl Reduction {
    /// q_full = G q + c.
    pub(crate) fn expand_q<S: Real>(&self, q: &[S], out: &mut [S]) {
        for (o, &(r, k, c)) in out.iter_mut().zip(&self.q) {
            *o = q[r] * S::from_f64(k) + S::from_f64(c);
        }
    }
    /// q̇_full = G q̇ (any velocity-like vector).
    pub(crate) fn expand_v<S: Real>(&self, v: &[S], out: &mut [S]) {
        for (o, &(r, k)) in out.iter_mut().zip(&self.v) {
            *o = v[r] * S::from_f64(k);
        }
    }
    /// out = Gᵀ x for an nv_full × cols column-major `x` (out nv × cols): generalized forces, and
    /// the rows of M.
    pub(crate) fn project_rows<S: Real>(&self, x: &[S], cols: usize, out: &mut [S]) {
        let (n, nv) = (self.v.len(), self.nv);
        for c in 0..cols {
            let (x, o) = (&x[c * n..(c + 1) * n], &mut out[c * nv..(c + 1) * nv]);
            o.iter_mut().for_each(|e| *e = S::zero());
            for (xi, &(r, k)) in x.iter().zip(&self.v) {
                o[r] += *xi * S::from_f64(k);
            }
        }
    }
    /// out = x G for a rows × nv_full column-major `x` (out rows × nv): Jacobians, and the
    /// columns of M.
    pub(crate) fn project_columns<S: Real>(&self, x: &[S], rows: usize, out: &mut [S]) {
        out.iter_mut().for_each(|e| *e = S::zero());
        for (i, &(r, k)) in self.v.iter().enumerate() {
            let (src, dst) = (&x[i * rows..(i + 1) * rows], &mut out[r * rows..(r + 1) * rows]);
            for (d, s) in dst.iter_mut().zip(src) {
                *d += *s * S::from_f64(k);
            }
        }
    }
}

/// Resolves the couplings `(joint, follows, multiplier, offset)` on the built joints (full
/// indices in `idx_q`/`idx_v`), and renumbers `idx_q`/`idx_v` in the reduced coordinates: an
/// independent joint's own, a coupled joint's its root primary's (as Pinocchio's).
///
/// # Errors
/// [`ModelError::Coupling`] naming both joints: an unknown or fixed joint on either side, a joint
/// of several degrees of freedom, a joint coupled twice, a cycle, a non-finite multiplier or offset.
pub(crate) fn resolve(
    joints: &mut [Joint],
    couplings: &[CouplingSpec],
    fixed: &dyn Fn(&str) -> bool,
) -> Result<Option<Reduction>> {
    if couplings.is_empty() {
        return Ok(None);
    }
    let err = |joint: &str, follows: &str, problem: String| ModelError::Coupling {
        joint: joint.into(),
        follows: follows.into(),
        problem,
    };
    let index = |name: &str| joints.iter().position(|j| j.name == name);
    // follows[j] = (primary, k, c) for every coupled joint
    let mut direct: Vec<Option<(usize, f64, f64)>> = vec![None; joints.len()];
    for (joint, follows, k, c) in couplings {
        let problem = |p: &str| Err(err(joint, follows, p.into()).into());
        if !k.is_finite() || !c.is_finite() {
            return problem(&format!("the multiplier {k} and the offset {c} must be finite"));
        }
        if joint == follows {
            return problem("a joint cannot follow itself");
        }
        let j = match index(joint) {
            Some(j) => j,
            None if fixed(joint) => return problem("the coupled joint is fixed (a fixed joint cannot move)"),
            None => return problem("the coupled joint does not exist"),
        };
        let i = match index(follows) {
            Some(i) => i,
            None if fixed(follows) => return problem("the joint it follows is fixed"),
            None => return problem("the joint it follows does not exist"),
        };
        for (who, at) in [("the coupled joint", j), ("the joint it follows", i)] {
            if !joints[at].kind.is_one_axis() {
                let kind = joints[at].kind.as_str();
                return problem(&format!("{who} is a {kind} joint; only one-axis joints can be coupled"));
            }
        }
        if direct[j].is_some() {
            return problem("the joint is coupled twice");
        }
        direct[j] = Some((i, *k, *c));
    }
    // resolve chains to their roots: q_j = k_j (k_i q_r + c_i) + c_j
    let mut root: Vec<Option<(usize, f64, f64)>> = vec![None; joints.len()];
    for j in 0..joints.len() {
        let (mut at, mut k, mut c, mut steps) = (j, 1.0, 0.0, 0);
        while let Some((i, kj, cj)) = direct[at] {
            (k, c) = (k * kj, k * cj + c);
            at = i;
            steps += 1;
            if steps > joints.len() {
                let names: Vec<&str> = (0..joints.len())
                    .filter(|&x| direct[x].is_some())
                    .map(|x| joints[x].name.as_str())
                    .collect();
                let (a, b) = (&joints[j].name, &joints[direct[j].map_or(j, |d| d.0)].name);
                return Err(
                    err(a, b, format!("the couplings form a cycle (among {})", names.join(", "))).into()
                );
            }
        }
        if at != j {
            root[j] = Some((at, k, c));
        }
    }
    // reduced numbering of the independent joints
    let full: Vec<(usize, usize)> = joints.iter().map(|j| (j.idx_q, j.idx_v)).collect();
    let (mut nq, mut nv) = (0, 0);
    let mut reduced = vec![(0, 0); joints.len()];
    for (k, j) in joints.iter().enumerate() {
        if root[k].is_none() {
            reduced[k] = (nq, nv);
            nq += j.kind.nq();
            nv += j.kind.nv();
        }
    }
    let nq_full = joints.iter().map(|j| j.kind.nq()).sum();
    let nv_full = joints.iter().map(|j| j.kind.nv()).sum();
    let (mut q, mut v) = (vec![(0, 1.0, 0.0); nq_full], vec![(0, 1.0); nv_full]);
    let mut table = Vec::new();
    let mut v_joint = vec![0; nv];
    for (k, j) in joints.iter_mut().enumerate() {
        let (fq, fv) = full[k];
        match root[k] {
            None => {
                for d in 0..j.kind.nq() {
                    q[fq + d] = (reduced[k].0 + d, 1.0, 0.0);
                }
                for d in 0..j.kind.nv() {
                    v[fv + d] = (reduced[k].1 + d, 1.0);
                    v_joint[reduced[k].1 + d] = k;
                }
                (j.idx_q, j.idx_v) = reduced[k];
            }
            Some((r, m, c)) => {
                q[fq] = (reduced[r].0, m, c);
                v[fv] = (reduced[r].1, m);
                (j.idx_q, j.idx_v) = reduced[r];
            }
        }
    }
    for (k, r) in root.iter().enumerate() {
        if let Some((r, m, c)) = *r {
            let follows = joints[r].name.clone();
            table.push(Coupling { joint: joints[k].name.clone(), follows, multiplier: m, offset: c });
        }
    }
    Ok(Some(Reduction { nq, nv, v, q, table, v_joint }))
}

impl Model {
    /// The coupled joints (URDF `<mimic>`, MJCF joint equalities), in joint order: each follows an
    /// independent joint as `q = multiplier · q_follows + offset`. Empty for a model without.
    ///
    /// ```
    /// let hand = armdyn::load_model("panda_with_hand").unwrap();
    /// let c = &hand.couplings()[0];
    /// assert_eq!((c.joint.as_str(), c.follows.as_str()), ("panda_finger_joint2", "panda_finger_joint1"));
    /// assert_eq!((hand.nv(), hand.nv_full()), (8, 9));
    /// ```
    pub fn couplings(&self) -> &[Coupling] {
        self.reduction.as_deref().map_or(&[], |r| &r.table)
    }
    /// Whether the model has coupled joints.
    #[inline]
    pub fn is_coupled(&self) -> bool {
        self.reduction.is_some()
    }
    /// The coupling of joint `name`, if it is a coupled joint.
    pub fn coupling_of(&self, name: &str) -> Option<&Coupling> {
        self.couplings().iter().find(|c| c.joint == name)
    }
    /// Number of velocity coordinates of the full tree, every joint counted as free: nv plus one
    /// per coupled joint (= [`Model::nv`] without coupled joints).
    #[inline]
    pub fn nv_full(&self) -> usize {
        self.jm.len()
    }
    /// Number of configuration coordinates of the full tree (= [`Model::nq`] without coupled
    /// joints).
    #[inline]
    pub fn nq_full(&self) -> usize {
        self.nq
    }
    /// Every joint's coordinates from the reduced configuration: `q_full = G q + c`, length
    /// [`Model::nq_full`], sliced by [`Model::full_index`] (a coupled joint at
    /// `multiplier · q_follows + offset`). Without coupled joints, q itself.
    ///
    /// # Errors
    /// [`crate::AlgorithmError::Dimension`] when `q` does not have nq entries.
    pub fn full_configuration(&self, q: &[f64]) -> std::result::Result<Vec<f64>, crate::AlgorithmError> {
        if q.len() != self.nq() {
            return Err(self.configuration_length("q", q.len()));
        }
        let mut out = q.to_vec();
        if let Some(r) = &self.reduction {
            out.resize(self.nq, 0.0);
            r.expand_q(q, &mut out);
        }
        Ok(out)
    }
    /// Every joint's rates from the reduced ones: `q̇_full = G q̇`, length [`Model::nv_full`] (also
    /// for q̈). Without coupled joints, q̇ itself.
    ///
    /// # Errors
    /// [`crate::AlgorithmError::Dimension`] when `qd` does not have nv entries.
    pub fn full_velocity(&self, qd: &[f64]) -> std::result::Result<Vec<f64>, crate::AlgorithmError> {
        self.check_len("qd", qd.len())?;
        let mut out = qd.to_vec();
        if let Some(r) = &self.reduction {
            out.resize(self.nv_full(), 0.0);
            r.expand_v(qd, &mut out);
        }
        Ok(out)
    }
    /// Where joint `j`'s coordinates and rates start in the full tree's q and q̇ (those of
    /// [`Model::full_configuration`], [`Model::full_velocity`], [`Data::o_m_i`](crate::Data)):
    /// `(idx_q_full, idx_v_full)`. Without coupled joints, the joint's `idx_q` and `idx_v`.
    ///
    /// # Panics
    /// If `j` is not a joint index.
    pub fn full_index(&self, j: usize) -> (usize, usize) {
        (self.joint_q_full[j], self.joint_v_full[j])
    }
    /// Refuses a model with coupled joints, for `module`, which does not take them.
    ///
    /// # Errors
    /// [`crate::AlgorithmError::Coupled`] naming the first coupled joint and `module`.
    pub fn require_uncoupled(&self, module: &'static str) -> std::result::Result<(), crate::AlgorithmError> {
        match self.couplings().first() {
            None => Ok(()),
            Some(c) => Err(crate::AlgorithmError::Coupled {
                module,
                joint: c.joint.clone(),
                follows: c.follows.clone(),
            }),
        }
    }
    /// Joint `j`'s position limits as bounds on its coordinate in q (`q[j.idx_q]`), ±∞ where it
    /// has none: its own limits for an independent joint; for a coupled one (q_j = k q_i + c) the
    /// bounds on its primary's coordinate that keep it within its own, `[(lo − c)/k, (hi − c)/k]`
    /// (ends exchanged for k < 0; unbounded for k = 0).
    pub(crate) fn limits_in_q(&self, j: &Joint) -> (f64, f64) {
        let (lo, hi) = (j.limits.lower.unwrap_or(f64::NEG_INFINITY), j.limits.upper.unwrap_or(f64::INFINITY));
        match self.coupling_of(&j.name) {
            None => (lo, hi),
            Some(c) if c.multiplier == 0.0 => (f64::NEG_INFINITY, f64::INFINITY),
            Some(c) => {
                let (a, b) = ((lo - c.offset) / c.multiplier, (hi - c.offset) / c.multiplier);
                (a.min(b), a.max(b))
            }
        }
    }
    /// Where one-axis joint `j`'s coordinate comes from: `q_j = k q[r] + c` and `q̇_j = k q̇[r]`,
    /// as `(r, k, c)` (`(j.idx_q, 1, 0)` for an independent joint). For the per-joint terms of a
    /// one-axis model (springs, actuators), which act on each joint of the full tree.
    #[inline]
    pub(crate) fn one_axis_map(&self, j: usize) -> (usize, f64, f64) {
        match self.reduction.as_deref() {
            None => (self.joints[j].idx_q, 1.0, 0.0),
            Some(r) => r.q[self.joint_q_full[j]],
        }
    }
    /// Where one-axis joint `j`'s coordinate and rate come from on any model (multi-dof joints
    /// beside it): `q_j = k q[iq] + c`, `q̇_j = k q̇[iv]` and its torque reaches `τ[iv]` times k,
    /// as `(iq, iv, k, c)` (`(j.idx_q, j.idx_v, 1, 0)` for an independent joint). For the
    /// per-joint terms (springs, actuators), which act on each one-axis joint of the full tree.
    #[inline]
    pub(crate) fn one_axis_dof(&self, j: usize) -> (usize, usize, f64, f64) {
        match self.reduction.as_deref() {
            None => (self.joints[j].idx_q, self.joints[j].idx_v, 1.0, 0.0),
            Some(r) => {
                let (iq, k, c) = r.q[self.joint_q_full[j]];
                (iq, r.v[self.joint_v_full[j]].0, k, c)
            }
        }
    }
    /// The independent joint of reduced dof `r` of a one-axis model (`r` itself without coupled
    /// joints).
    #[inline]
    pub(crate) fn independent_joint(&self, r: usize) -> usize {
        self.reduction.as_deref().map_or(r, |x| x.v_joint[r])
    }
    /// The joint whose rate is reduced dof `v` (on any model; `dof_joint[v]` without couplings).
    #[inline]
    pub(crate) fn joint_of_rate(&self, v: usize) -> usize {
        self.reduction.as_deref().map_or_else(|| self.dof_joint[v], |x| x.v_joint[v])
    }
    /// Whether joint `j` is independent (not coupled to another).
    pub fn is_independent(&self, j: &Joint) -> bool {
        self.coupling_of(&j.name).is_none()
    }
    /// The joints whose coordinate is independent joint `j`'s: `j` itself, then its followers
    /// (in joint order).
    fn group_of<'m>(&'m self, j: &'m Joint) -> impl Iterator<Item = &'m Joint> + 'm {
        std::iter::once(j).chain(
            self.joints
                .iter()
                .filter(move |f| self.coupling_of(&f.name).is_some_and(|c| c.follows == j.name)),
        )
    }
    /// The bounds on independent joint `j`'s coordinate that keep it and every joint following
    /// it within their position limits: [`Model::limits_in_q`] intersected over the group, ±∞
    /// where none. Followers whose limits leave no common range give `j`'s own limits.
    pub(crate) fn coordinate_limits(&self, j: &Joint) -> (f64, f64) {
        let (lo, hi) = self
            .group_of(j)
            .map(|g| self.limits_in_q(g))
            .fold((f64::NEG_INFINITY, f64::INFINITY), |(lo, hi), (a, b)| (lo.max(a), hi.min(b)));
        if lo <= hi {
            (lo, hi)
        } else {
            self.limits_in_q(j)
        }
    }
    /// The bound on independent joint `j`'s rate that keeps it and every joint following it
    /// within their velocity limits (`v_f / |k_f|` for a follower), ∞ where none.
    pub(crate) fn rate_limit(&self, j: &Joint) -> f64 {
        self.group_of(j)
            .filter_map(|g| {
                let v = g.limits.velocity.filter(|v| *v > 0.0)?;
                let k = self.coupling_of(&g.name).map_or(1.0, |c| c.multiplier.abs());
                (k > 0.0).then(|| v / k)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

impl ModelBuilder {
    /// Couples joint `joint` to joint `follows`: `q_joint = multiplier · q_follows + offset`
    /// (URDF `<mimic joint="follows" multiplier offset>`), exactly (see [`Model::couplings`]):
    /// the model's coordinates are then those of the independent joints.
    ///
    /// # Errors (at [`ModelBuilder::build`])
    /// [`crate::error::ModelError::Coupling`] naming both joints: an unknown or fixed joint, a
    /// joint of several degrees of freedom, a joint coupled twice, a cycle of couplings, a
    /// multiplier or offset that is not finite.
    ///
    /// ```
    /// use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder};
    /// use armdyn::spatial::{Mat3, Se3, Vec3};
    /// let mut b = ModelBuilder::new("two");
    /// let body = Inertial { mass: 1.0, com: Vec3::new(0.5, 0.0, 0.0), inertia: Mat3::identity() * 0.01 };
    /// b.add_link("base", None).add_link("l1", Some(body)).add_link("l2", Some(body));
    /// b.add_joint(JointSpec::new("j1", JointKind::Revolute, "base", "l1", Vec3::z()));
    /// let x = Se3::from_translation(Vec3::new(1.0, 0.0, 0.0));
    /// b.add_joint(JointSpec::new("j2", JointKind::Revolute, "l1", "l2", Vec3::z()).origin(x));
    /// b.couple("j2", "j1", 1.0, 0.0);
    /// let model = b.build().unwrap();
    /// assert_eq!((model.nv(), model.nv_full()), (1, 2));
    /// ```
    pub fn couple(&mut self, joint: &str, follows: &str, multiplier: f64, offset: f64) -> &mut Self {
        self.couplings.push((joint.into(), follows.into(), multiplier, offset));
        self
    }
    /// The couplings added so far: (joint, follows, multiplier, offset).
    pub fn coupling_specs(&self) -> &[(String, String, f64, f64)] {
        &self.couplings
    }
}
