//! The Euler–Lagrange route in closed form: the symbolic twin of [`crate::lagrange`].
//!
//! ```text
//! M(q)  = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ R_i I_i R_iᵀ J_ω,i + diag(armature),   K = ½ q̇ᵀ M q̇
//! P(q)  = −Σ_i m_i gᵀ c_i(q)
//! c_ijk = ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k),   C_kj = Σ_i c_ijk q̇_i,   g_k = ∂P/∂q_k
//! τ     = M q̈ + C q̇ + g  (+ B q̇ + τ_c sign(q̇))
//! ```
//! Spong, Hutchinson & Vidyasagar, *Robot Modeling and Control*, §7.2–7.4; Lynch & Park,
//! *Modern Robotics*, §8.1. Jacobian columns: revolute `J_v[:, j] = a_j × (c_i − p_j)`,
//! `J_ω[:, j] = a_j`; prismatic `J_v[:, j] = a_j`, `J_ω[:, j] = 0`.
//!
//! # Coupled joints
//! On a model with coupled joints (URDF `<mimic>`: joint j moves as θ_j = k q_i + c) the ring
//! keeps one angle θ_j per joint of the tree (sⱼ = sin θ_j, cⱼ = cos θ_j; qⱼ = θ_j prismatic)
//! and the closed forms are in the n independent coordinates q: with G the constant matrix of
//! the multipliers (row j: k_j in the column of the coordinate joint j moves with),
//!
//! ```text
//! M = Gᵀ M_tree G,   ∂/∂q_r = Σ_{j moves with r} k_j ∂/∂θ_j,   c_ijk, C from this M in q
//! g_r = ∂P/∂q_r,     τ_f,r = Σ_{j moves with r} k_j τ_f,j(k_j q̇_r)          (q̇_j = k_j q̇_r)
//! ```
//! the Lagrangian of the constrained system in its generalized coordinates (the body Jacobians
//! in q are J_tree G). A coupled joint's sine and cosine print as functions of q
//! (`sin(0.5*q1 + 0.1)`); its q̇ and q̈ never appear (they are k q̇_r, k q̈_r).
//!
//! M is formed from kinematics in which the rotation of every revolute root joint is left out:
//! every vector of the root's subtree then differs from the world one by the same rotation about
//! the root's axis, which changes no dot product, so M is the same (it does not depend on the
//! root angle) and the expansion is smaller. P uses the full kinematics.

use super::poly::{
    cross, dot, mat_mul, mat_vec, pvec_const, transpose, vadd, vsub, PMat, PVec, Poly, Ring, Var,
};
use super::SymModel;
use crate::error::Result;
use crate::Friction;

/// The closed forms of one model: M, ∂M/∂q, C, P, g and τ.
#[derive(Clone, Debug)]
pub struct ClosedForm {
    /// M(q), n × n (n = [`SymModel::nv`], the independent coordinates), symmetric.
    pub m: Vec<Vec<Poly>>,
    /// ∂M/∂q_i: `dm[i][k][j] = ∂m_kj/∂q_i` (q the independent coordinates).
    pub dm: Vec<Vec<Vec<Poly>>>,
    /// C(q, q̇), n × n (Christoffel-consistent).
    pub c: Vec<Vec<Poly>>,
    /// P(q), the potential energy.
    pub potential: Poly,
    /// g(q) = ∂P/∂q.
    pub g: Vec<Poly>,
    /// τ = M q̈ + C q̇ + g (+ the friction terms asked for).
    pub tau: Vec<Poly>,
}

/// World rotation, joint origin, joint axis and centre of mass of every body.
struct Kinematics {
    rot: Vec<PMat>,
    origin: Vec<PVec>,
    axis: Vec<PVec>,
    com: Vec<PVec>,
}

fn const_mat(ring: &Ring, m: &nalgebra::Matrix3<f64>) -> PMat {
    let mut out: PMat = Default::default();
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = Poly::constant(ring, m[(i, j)]);
        }
    }
    out
}

/// `Rot(a, q) = cos q (1 − a aᵀ) + sin q [a]× + a aᵀ` in sᵢ, cᵢ.
fn axis_rotation(ring: &Ring, a: &nalgebra::Vector3<f64>, i: usize) -> Result<PMat> {
    let s = Poly::var(ring, Var::Sin(i));
    let c = Poly::var(ring, Var::Cos(i));
    let aat = a * a.transpose();
    let ax = a.cross_matrix();
    let mut out: PMat = Default::default();
    for r in 0..3 {
        for k in 0..3 {
            let delta = if r == k { 1.0 } else { 0.0 };
            out[r][k] = c
                .scale(delta - aat[(r, k)])
                .add(&s.scale(ax[(r, k)]))?
                .add(&Poly::constant(ring, aat[(r, k)]))?;
        }
    }
    Ok(out)
}

/// Forward kinematics of every body; with `drop_root`, revolute root joints do not rotate.
///
/// ```text
/// R_i = R_λ R_P,i Rot(a_i, q_i),   p_i = p_λ + R_λ t_P,i                   (revolute)
/// R_i = R_λ R_P,i,                 p_i = p_λ + R_λ (t_P,i + R_P,i a_i q_i)   (prismatic)
/// c_i = p_i + R_i com_i,           a_i(world) = R_i a_i
/// ```
fn kinematics(model: &SymModel, drop_root: bool) -> Result<Kinematics> {
    // the polynomials are in sines and cosines of one angle per joint: no quaternions
    if let Some(j) = model.joints.iter().find(|j| !j.kind.is_one_axis()) {
        let (joint, kind) = (j.name.clone(), j.kind.as_str());
        return Err(
            crate::AlgorithmError::Unsupported { module: "the symbolic closed forms", joint, kind }.into()
        );
    }
    let ring = &model.ring;
    let mut k = Kinematics { rot: vec![], origin: vec![], axis: vec![], com: vec![] };
    let identity = const_mat(ring, &nalgebra::Matrix3::identity());
    for (i, joint) in model.joints.iter().enumerate() {
        let (r_parent, p_parent) = match joint.parent {
            Some(p) => (k.rot[p].clone(), k.origin[p].clone()),
            None => (identity.clone(), pvec_const(ring, &nalgebra::Vector3::zeros())),
        };
        let r_pre = mat_mul(&r_parent, &const_mat(ring, &joint.rot), ring)?;
        let a_local = pvec_const(ring, &joint.axis);
        let (rot, origin) = if joint.is_revolute() {
            let rot = if drop_root && joint.parent.is_none() {
                r_pre
            } else {
                mat_mul(&r_pre, &axis_rotation(ring, &joint.axis, i)?, ring)?
            };
            (rot, vadd(&p_parent, &mat_vec(&r_parent, &joint.trans, ring)?)?)
        } else {
            let q = Poly::var(ring, Var::Q(i));
            let slide = (joint.rot * joint.axis).map(|x| x);
            let slide = pvec_const(ring, &slide).map(|x| x.mul(&q, ring));
            let [a, b, c] = slide;
            let offset = vadd(&joint.trans, &[a?, b?, c?])?;
            (r_pre, vadd(&p_parent, &mat_vec(&r_parent, &offset, ring)?)?)
        };
        k.axis.push(mat_vec(&rot, &a_local, ring)?);
        k.com.push(vadd(&origin, &mat_vec(&rot, &joint.com, ring)?)?);
        k.rot.push(rot);
        k.origin.push(origin);
    }
    Ok(k)
}

/// The joints that move body i: i and its ancestors, from i towards the base.
fn supporting_joints(model: &SymModel, i: usize) -> Vec<usize> {
    let mut out = vec![i];
    let mut j = model.joints[i].parent;
    while let Some(p) = j {
        out.push(p);
        j = model.joints[p].parent;
    }
    out
}

/// Computes the mass matrix in closed form from the Jacobians of the centres of mass.
///
/// ```text
/// M_jk = Σ_i m_i J_v,i[:, j]·J_v,i[:, k] + (R_iᵀ a_j)ᵀ I_i (R_iᵀ a_k)   (+ armature on the diagonal)
/// ```
///
/// # Errors
/// [`crate::error::SymbolicError::TooManyTerms`] when the expansion is too large.
pub fn mass_matrix(model: &SymModel) -> Result<Vec<Vec<Poly>>> {
    let ring = &model.ring;
    let n = ring.n;
    let kin = kinematics(model, true)?;
    let mut m = vec![vec![Poly::zero(); n]; n];
    for (i, joint) in model.joints.iter().enumerate() {
        if joint.mass.is_zero() && joint.inertia.iter().flatten().all(Poly::is_zero) {
            continue;
        }
        let support = supporting_joints(model, i);
        let rot_t = transpose(&kin.rot[i]);
        // (J_v[:, j], R_iᵀ J_ω[:, j]) for every supporting joint j
        let mut cols = Vec::new();
        for &j in &support {
            let a = &kin.axis[j];
            if model.joints[j].is_revolute() {
                let lever = vsub(&kin.com[i], &kin.origin[j])?;
                let local = mat_vec(&rot_t, a, ring)?;
                let i_local = mat_vec(&joint.inertia, &local, ring)?;
                cols.push((cross(a, &lever, ring)?, Some((local, i_local))));
            } else {
                cols.push((a.clone(), None));
            }
        }
        for (r, &j) in support.iter().enumerate() {
            for (c, &k) in support.iter().enumerate().skip(r) {
                // M_jk += m J_v[:, j]·J_v[:, k] + ω_jᵀ I ω_k (joint frame of body i)
                let mut term = joint.mass.mul(&dot(&cols[r].0, &cols[c].0, ring)?, ring)?;
                if let (Some((wj, _)), Some((_, iwk))) = (&cols[r].1, &cols[c].1) {
                    term = term.add(&dot(wj, iwk, ring)?)?;
                }
                m[j][k] = m[j][k].add(&term)?;
            }
        }
    }
    for (k, joint) in model.joints.iter().enumerate() {
        m[k][k] = m[k][k].add(&joint.armature)?;
    }
    for j in 0..n {
        for k in 0..j {
            m[k][j] = m[j][k].clone();
        }
    }
    if model.nv() == n {
        return Ok(m);
    }
    // coupled joints: M = Gᵀ M_tree G, M_rs = Σ_{a moves with r} Σ_{b moves with s} k_a k_b m_ab
    let nv = model.nv();
    let mut reduced = vec![vec![Poly::zero(); nv]; nv];
    for r in 0..nv {
        for s in r..nv {
            let mut e = Poly::zero();
            for (a, ka) in model.group(r) {
                for (b, kb) in model.group(s) {
                    e = e.add_scaled(&m[a][b], ka * kb)?;
                }
            }
            reduced[s][r] = e.clone();
            reduced[r][s] = e;
        }
    }
    Ok(reduced)
}

/// Computes the world positions of the centres of mass `c_i(q)` in closed form.
///
/// # Errors
/// [`crate::error::SymbolicError::TooManyTerms`] when the expansion is too large.
pub fn com_positions(model: &SymModel) -> Result<Vec<PVec>> {
    Ok(kinematics(model, false)?.com)
}

/// Computes the potential energy `P = −Σ_i m_i gᵀ c_i(q)` in closed form.
///
/// # Errors
/// [`crate::error::SymbolicError::TooManyTerms`] when the expansion is too large.
pub fn potential_energy(model: &SymModel) -> Result<Poly> {
    let ring = &model.ring;
    let kin = kinematics(model, false)?;
    let mut p = Poly::zero();
    for (i, joint) in model.joints.iter().enumerate() {
        p = p.sub(&joint.mass.mul(&dot(&model.gravity, &kin.com[i], ring)?, ring)?)?;
    }
    Ok(p)
}

/// The friction torque of coordinate k as `friction` selects:
/// `b q̇ + ½(τ_c⁺ + τ_c⁻) sign(q̇) + ½(τ_c⁺ − τ_c⁻) sign(q̇)²` (= τ_c⁺ for q̇ > 0, −τ_c⁻ for q̇ < 0);
/// with coupled joints `Σ_j k_j τ_f,j(k_j q̇_k)` over the joints j that move with coordinate k
/// (`sign(k_j q̇_k) = sign(k_j) sign(q̇_k)`).
pub fn friction_torque(model: &SymModel, k: usize, friction: Friction) -> Result<Poly> {
    let ring = &model.ring;
    let own = model.dofs[k];
    let (qd, sign) = (Poly::var(ring, Var::Qd(own)), Poly::var(ring, Var::Sign(own)));
    let mut out = Poly::zero();
    for (j, kj) in model.group(k) {
        let joint = &model.joints[j];
        let viscous = joint.damping.mul(&qd, ring)?.scale(kj);
        let t = match friction {
            Friction::None => Poly::zero(),
            Friction::Viscous => viscous,
            Friction::Full => {
                let sign = sign.scale(kj.signum() * f64::from(u8::from(kj != 0.0)));
                let odd = joint.coulomb_pos.add(&joint.coulomb_neg)?.scale(0.5).mul(&sign, ring)?;
                let even = joint
                    .coulomb_pos
                    .sub(&joint.coulomb_neg)?
                    .scale(0.5)
                    .mul(&sign.mul(&sign, ring)?, ring)?;
                viscous.add(&odd)?.add(&even)?
            }
        };
        // projected by Gᵀ: k_j times joint j's torque (k_j = 1 for the coordinate's own joint)
        out = if kj == 1.0 { out.add(&t)? } else { out.add_scaled(&t, kj)? };
    }
    Ok(out)
}

/// Derives M, ∂M/∂q, C (Christoffel symbols), P, g = ∂P/∂q and τ in closed form.
///
/// ```text
/// C_kj = Σ_i ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k) q̇_i,   g_k = ∂P/∂q_k
/// τ_k  = Σ_j m_kj q̈_j + Σ_j C_kj q̇_j + g_k + τ_friction,k
/// ```
///
/// # Errors
/// [`crate::error::SymbolicError::TooManyTerms`] when an expression grows past
/// 200 000 terms, [`crate::error::SymbolicError::TooMuchWork`] when the
/// derivation would take more than 10⁹ term operations.
pub fn closed_form(model: &SymModel, friction: Friction) -> Result<ClosedForm> {
    let _budget = super::poly::WorkBudget::start();
    let ring = &model.ring;
    // the independent coordinates (every joint without coupled joints), their rate variables
    let n = model.nv();
    let (qd, qdd) = (|i: usize| Var::Qd(model.dofs[i]), |i: usize| Var::Qdd(model.dofs[i]));
    let m = mass_matrix(model)?;
    let mut dm = vec![vec![vec![Poly::zero(); n]; n]; n];
    for (i, dmi) in dm.iter_mut().enumerate() {
        for k in 0..n {
            for j in 0..=k {
                dmi[k][j] = model.diff(&m[k][j], i)?;
                dmi[j][k] = dmi[k][j].clone();
            }
        }
    }
    let mut c = vec![vec![Poly::zero(); n]; n];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let symbol = christoffel(&dm, i, j, k)?;
                if !symbol.is_zero() {
                    c[k][j] = c[k][j].add(&symbol.mul(&Poly::var(ring, qd(i)), ring)?)?;
                }
            }
        }
    }
    let potential = potential_energy(model)?;
    let g = (0..n).map(|k| model.diff(&potential, k)).collect::<Result<Vec<_>>>()?;
    let mut tau = Vec::with_capacity(n);
    for k in 0..n {
        let mut t = g[k].add(&friction_torque(model, k, friction)?)?;
        for j in 0..n {
            t = t.add(&m[k][j].mul(&Poly::var(ring, qdd(j)), ring)?)?;
            t = t.add(&c[k][j].mul(&Poly::var(ring, qd(j)), ring)?)?;
        }
        tau.push(t);
    }
    Ok(ClosedForm { m, dm, c, potential, g, tau })
}

/// The Christoffel symbol `c_ijk = ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k)` (0-based).
pub fn christoffel(dm: &[Vec<Vec<Poly>>], i: usize, j: usize, k: usize) -> Result<Poly> {
    Ok(dm[i][k][j].add(&dm[j][k][i])?.sub(&dm[k][i][j])?.scale(0.5))
}
