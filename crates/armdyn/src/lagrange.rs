//! The Euler–Lagrange route: M, C and g from the kinetic and potential energy, literally as in the
//! textbooks, as a second implementation independent of the recursive algorithms.
//!
//! Spong, Hutchinson & Vidyasagar, *Robot Modeling and Control* (2006), ch. 7 (§7.2 kinetic
//! and potential energy from the link Jacobians, §7.3 equations of motion and Christoffel
//! symbols, §7.4 the two-link arm, §7.5 skew symmetry of Ṁ − 2C); Lynch & Park, *Modern
//! Robotics* (2017), §8.1 (Lagrangian formulation, the mass matrix, Christoffel symbols). With body i of mass m_i, centre of mass c_i(q) (world), world rotation R_i(q) and
//! rotational inertia I_i about its centre of mass (body axes), and J_v,i, J_ω,i the linear and
//! angular Jacobians of its centre of mass,
//!
//! ```text
//! K(q, q̇) = ½ q̇ᵀ M(q) q̇
//! M(q)    = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ R_i I_i R_iᵀ J_ω,i + diag(armature)
//! P(q)    = −Σ_i m_i gᵀ c_i(q)                                  (world origin at zero)
//! c_ijk   = ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k)            (Christoffel symbols, 1st kind)
//! C_kj    = Σ_i c_ijk q̇_i,   g_k = ∂P/∂q_k
//! τ       = M q̈ + C q̇ + B q̇ + τ_c sign(q̇) + g
//! ```
//!
//! The Jacobian column of joint j (an ancestor of body i, or i itself) is, with a_j the joint
//! axis and p_j the joint origin in the world,
//!
//! ```text
//! revolute:   J_v,i[:, j] = a_j × (c_i − p_j),   J_ω,i[:, j] = a_j
//! prismatic:  J_v,i[:, j] = a_j,                 J_ω,i[:, j] = 0
//! ```
//! and zero for every other joint.
//!
//! # Coupled joints
//! A model with coupled joints ([`Model::couplings`], URDF `<mimic>`: joint j moves as
//! q_j = k q_i + c) has the n = [`Model::nv`] independent coordinates q; every joint of the tree
//! (n_full of them) sits at q_full = G q + c, with G the constant n_full × n matrix whose row j
//! has a 1 in the column of an independent joint j, or k in the column of the joint a coupled
//! joint j follows. The body Jacobians in the independent coordinates are J_i G, so
//!
//! ```text
//! M(q)  = Σ_i (J_v,i G)ᵀ (J_v,i G) m_i + (J_ω,i G)ᵀ R_i I_i R_iᵀ (J_ω,i G) + Gᵀ diag(armature) G
//! P(q)  = −Σ_i m_i gᵀ c_i(G q + c),   g = ∂P/∂q,   C from the Christoffel symbols of this M in q
//! τ_f   = Gᵀ τ_f,full(G q̇)                                      (each joint's friction at its rate)
//! ```
//! (Spong et al. §7.1: the Lagrangian in generalized coordinates of the constrained system). The
//! kinematics at q_full and the derivatives with respect to q follow from the same code: q_full is
//! formed from q in the dual numbers, so ∂/∂q is the chain rule through G, exactly. Without
//! coupled joints G = 1 and c = 0.
//!
//! The derivatives ∂M/∂q_k, ∂P/∂q_k and Ṁ are exact: the same code is evaluated on forward-mode
//! dual numbers ([`num_dual::Dual64`]) with q_k (or q + ε q̇) seeded, not by finite differences.
//!
//! This module reads only the public description of the [`Model`] (each joint's parent,
//! placement, axis, kind, body inertia, armature and friction, and the gravity vector). It calls
//! none of the recursive algorithms ([`crate::rnea`], [`crate::crba`], [`crate::coriolis`],
//! [`crate::aba`]) and uses none of their internal joint frames, so it can check them.
//!
//! # Cost
//! Every function allocates its result and its work space. With n joints and depth d ≤ n, M costs
//! O(n d²) (O(n³) on a serial chain), Ṁ and K the same, ∂M/∂q n times that (O(n⁴)), the
//! Christoffel symbols, C, the bias and forward dynamics O(n² d² + n³) (O(n⁴)), g O(n²), P O(n).
//! Measured on a 7-joint chain (release build, one core of a 2 GHz Zen 1): M ≈ 11 µs, g ≈ 52 µs,
//! C ≈ 170 µs, forward dynamics ≈ 220 µs, against 3–7 µs for CRBA, Coriolis and ABA. This route
//! is meant for checking, teaching and small models, not for speed: use the recursive algorithms
//! in loops.

use crate::error::{AlgorithmError, Result};
use crate::model::{JointKind, Model};
use crate::Friction;
use nalgebra::{DMatrix, DVector, Matrix3, RealField, Vector3};
use num_dual::Dual64;

/// The scalars the kinematics and the mass matrix are written for: `f64` and dual numbers.
trait Real: RealField + Copy + From<f64> {}
impl<T: RealField + Copy + From<f64>> Real for T {}

/// Body i's world rotation, joint origin, joint axis and centre of mass at one q.
struct Kinematics<T> {
    /// R_i: world rotation of joint i's frame.
    rot: Vec<Matrix3<T>>,
    /// p_i: world position of joint i's origin (a point on its axis).
    origin: Vec<Vector3<T>>,
    /// a_i: joint i's unit axis in the world.
    axis: Vec<Vector3<T>>,
    /// c_i: world centre of mass of body i.
    com: Vec<Vector3<T>>,
}

/// Where every joint of the tree sits in the independent coordinates: joint j (model order) at
/// `q_full[j] = k q[r] + c` as `(r, k, c)` (`(idx_v, 1, 0)` for an independent joint), read from
/// the model's couplings. The rows of G and c.
fn coordinates(model: &Model) -> Vec<(usize, f64, f64)> {
    let joints = model.joints();
    joints
        .iter()
        .map(|joint| match model.coupling_of(&joint.name) {
            None => (joint.idx_v, 1.0, 0.0),
            Some(c) => {
                let primary = joints.iter().find(|j| j.name == c.follows).map_or(joint.idx_v, |j| j.idx_v);
                (primary, c.multiplier, c.offset)
            }
        })
        .collect()
}

/// `q_full = G q + c` (length: the joints of the tree) in the scalar `T`.
fn full_coordinates<T: Real>(coords: &[(usize, f64, f64)], q: &[T]) -> Vec<T> {
    coords.iter().map(|&(r, k, c)| q[r] * T::from(k) + T::from(c)).collect()
}

/// The entry check of every function here: the state, and a model of one-axis joints (the route
/// differentiates in one coordinate per joint; coupled joints follow theirs).
fn check(model: &Model, q: &[f64], vectors: &[(&'static str, &[f64])]) -> Result<()> {
    model.check_state(q, vectors)?;
    model.require_one_axis("the Euler–Lagrange route")?;
    Ok(())
}

fn lift3<T: Real>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(T::from)
}

fn lift33<T: Real>(m: &Matrix3<f64>) -> Matrix3<T> {
    m.map(T::from)
}

/// Computes the forward kinematics of every body at `q` (one coordinate per joint of the tree:
/// q_full, unchecked).
///
/// ```text
/// R_i = R_λ R_P,i Rot(a_i, q_i)              p_i = p_λ + R_λ t_P,i          (revolute)
/// R_i = R_λ R_P,i                            p_i = p_λ + R_λ (t_P,i + R_P,i a_i q_i)  (prismatic)
/// c_i = p_i + R_i h_i / m_i
/// ```
/// with (R_P,i, t_P,i) = `joints[i].placement` and Rot the Rodrigues rotation
/// `1 + sin q [a]× + (1 − cos q) [a]×²`.
fn kinematics<T: Real>(model: &Model, q: &[T]) -> Kinematics<T> {
    let n = model.joints().len();
    let mut k = Kinematics {
        rot: Vec::with_capacity(n),
        origin: Vec::with_capacity(n),
        axis: Vec::with_capacity(n),
        com: Vec::with_capacity(n),
    };
    for (i, joint) in model.joints().iter().enumerate() {
        let (r_parent, p_parent) = match joint.parent {
            Some(p) => (k.rot[p], k.origin[p]),
            None => (Matrix3::identity(), Vector3::zeros()),
        };
        let r_place: Matrix3<T> = lift33(&joint.placement.rot);
        let t_place: Vector3<T> = lift3(&joint.placement.trans);
        let a_local: Vector3<T> = lift3(&joint.axis);
        let r_pre = r_parent * r_place;
        let (rot, origin) = if joint.kind == JointKind::Prismatic {
            (r_pre, p_parent + r_parent * (t_place + r_place * a_local * q[i]))
        } else {
            let (s, c) = q[i].sin_cos();
            let ax = a_local.cross_matrix();
            let rot_j = Matrix3::identity() + ax * s + ax * ax * (T::one() - c);
            (r_pre * rot_j, p_parent + r_parent * t_place)
        };
        let com_local: Vector3<T> = lift3(&joint.body.com());
        k.axis.push(rot * a_local);
        k.com.push(origin + rot * com_local);
        k.rot.push(rot);
        k.origin.push(origin);
    }
    k
}

/// The joints that move body i: i and its ancestors, from i towards the base.
fn supporting_joints(model: &Model, i: usize) -> Vec<usize> {
    let mut out = vec![i];
    let mut j = model.joints()[i].parent;
    while let Some(p) = j {
        out.push(p);
        j = model.joints()[p].parent;
    }
    out
}

/// Assembles `M(q) = Σ_i m_i (J_v,i G)ᵀ (J_v,i G) + (J_ω,i G)ᵀ R_i I_i R_iᵀ (J_ω,i G) +
/// Gᵀ diag(armature) G` at `q` (length nv, unchecked), in the scalar `T` (G = 1 without coupled
/// joints).
#[allow(non_snake_case)]
fn mass_matrix_generic<T: Real>(model: &Model, q: &[T]) -> DMatrix<T> {
    let n = model.nv();
    let coords = coordinates(model);
    let kin = kinematics(model, &full_coordinates(&coords, q));
    let mut M = DMatrix::<T>::zeros(n, n);
    for (i, joint) in model.joints().iter().enumerate() {
        let m = T::from(joint.body.mass);
        let I_com: Matrix3<T> = lift33(&joint.body.inertia_com());
        // Rotational inertia about the centre of mass in world axes: R_i I_i R_iᵀ
        let I_world = kin.rot[i] * I_com * kin.rot[i].transpose();
        // Jacobian columns of the centre of mass of body i in the independent coordinates,
        // (r, J_v G[:, r], J_ω G[:, r]): column j of the tree's Jacobian enters column r = the
        // coordinate joint j follows, times its multiplier k
        let mut cols: Vec<(usize, Vector3<T>, Vector3<T>)> = Vec::new();
        for j in supporting_joints(model, i) {
            let a = kin.axis[j];
            let (jv, jw) = if model.joints()[j].kind == JointKind::Prismatic {
                (a, Vector3::zeros())
            } else {
                (a.cross(&(kin.com[i] - kin.origin[j])), a)
            };
            let (r, k, _) = coords[j];
            let k = T::from(k);
            match cols.iter_mut().find(|c| c.0 == r) {
                Some(c) => {
                    c.1 += jv * k;
                    c.2 += jw * k;
                }
                None => cols.push((r, jv * k, jw * k)),
            }
        }
        // I_world J_ω[:, s], reused for every row r
        let i_jw: Vec<Vector3<T>> = cols.iter().map(|(_, _, w)| I_world * w).collect();
        // each unordered pair once, the same value into (r, s) and (s, r): M exactly symmetric
        // (so are ∂M/∂q_k and Ṁ)
        for (a, (r, jv_r, jw_r)) in cols.iter().enumerate() {
            for (b, (s, jv_s, _)) in cols.iter().enumerate().skip(a) {
                // M_rs += m J_v[:, r]·J_v[:, s] + J_ω[:, r]ᵀ (R I Rᵀ) J_ω[:, s]
                let term = m * jv_r.dot(jv_s) + jw_r.dot(&i_jw[b]);
                M[(*r, *s)] += term;
                if r != s {
                    M[(*s, *r)] += term;
                }
            }
        }
    }
    // Gᵀ diag(armature) G: k² I_a on the diagonal entry of the coordinate each joint follows
    for (joint, &(r, k, _)) in model.joints().iter().zip(&coords) {
        M[(r, r)] += T::from(k * k * joint.armature);
    }
    M
}

/// `P(q) = −Σ_i m_i gᵀ c_i(G q + c)` at `q` (length nv, unchecked), in the scalar `T`.
fn potential_generic<T: Real>(model: &Model, q: &[T]) -> T {
    let kin = kinematics(model, &full_coordinates(&coordinates(model), q));
    let g: Vector3<T> = lift3(&model.gravity());
    let mut p = T::zero();
    for (i, joint) in model.joints().iter().enumerate() {
        p -= T::from(joint.body.mass) * g.dot(&kin.com[i]);
    }
    p
}

/// q as dual numbers with the derivative part `seed`: `q + ε seed`.
fn dual_state(q: &[f64], seed: impl Fn(usize) -> f64) -> Vec<Dual64> {
    q.iter().enumerate().map(|(l, &x)| Dual64::new(x, seed(l))).collect()
}

/// Computes the mass matrix on the Euler–Lagrange route, from the centre-of-mass Jacobians.
///
/// ```text
/// M(q) = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ R_i I_i R_iᵀ J_ω,i + diag(armature),   K = ½ q̇ᵀ M q̇
/// ```
/// Spong et al. §7.2; Lynch & Park §8.1. n × n, exactly symmetric (the lower triangle is
/// computed and mirrored).
/// Allocates; O(n d²) with d the depth of the tree (O(n³) on a chain). The fast route is
/// [`crate::crba`].
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q`.
///
/// ```
/// use armdyn::{builtin, lagrange};
/// // The two-link planar arm, m = 1 kg, L = 1 m, point masses at the link ends:
/// // M = [[3 + 2 cos q2, 1 + cos q2], [1 + cos q2, 1]].
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let q2 = 0.7f64;
/// let m = lagrange::mass_matrix(&model, &[0.3, q2]).unwrap();
/// assert!((m[(0, 0)] - (3.0 + 2.0 * q2.cos())).abs() < 1e-12);
/// assert!((m[(0, 1)] - (1.0 + q2.cos())).abs() < 1e-12);
/// assert!((m[(1, 1)] - 1.0).abs() < 1e-12);
/// ```
#[doc(alias = "M")]
pub fn mass_matrix(model: &Model, q: &[f64]) -> Result<DMatrix<f64>> {
    check(model, q, &[])?;
    Ok(mass_matrix_generic(model, q))
}

/// Computes the partial derivatives of the mass matrix, `∂M/∂q_k` for k = 0..n, exactly by
/// forward-mode automatic differentiation.
///
/// ```text
/// M(q + ε e_k) = M(q) + ε ∂M/∂q_k      (dual numbers, ε² = 0; one evaluation per k)
/// ```
/// Returns n matrices, `out[k][(i, j)] = ∂m_ij/∂q_k`. Allocates; n evaluations of
/// [`mass_matrix`], O(n² d²) (O(n⁴) on a chain).
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q`.
pub fn mass_matrix_derivatives(model: &Model, q: &[f64]) -> Result<Vec<DMatrix<f64>>> {
    check(model, q, &[])?;
    Ok(mass_matrix_derivatives_unchecked(model, q))
}

fn mass_matrix_derivatives_unchecked(model: &Model, q: &[f64]) -> Vec<DMatrix<f64>> {
    (0..model.nv())
        .map(|k| {
            let qk = dual_state(q, |l| if l == k { 1.0 } else { 0.0 });
            mass_matrix_generic(model, &qk).map(|x| x.eps)
        })
        .collect()
}

/// Computes the time derivative of the mass matrix along q̇, `Ṁ = Σ_k ∂M/∂q_k q̇_k`, exactly
/// as one directional derivative on dual numbers.
///
/// ```text
/// M(q + ε q̇) = M(q) + ε Ṁ(q, q̇)
/// ```
/// For checking `Ṁ = C + Cᵀ` (equivalently, `Ṁ − 2C` is skew-symmetric; Spong et al. §7.5).
/// n × n. Allocates; one evaluation of [`mass_matrix`], O(n d²).
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q` or `qd`.
#[doc(alias = "Mdot")]
pub fn mass_matrix_dot(model: &Model, q: &[f64], qd: &[f64]) -> Result<DMatrix<f64>> {
    check(model, q, &[("qd", qd)])?;
    let dir = dual_state(q, |l| qd[l]);
    Ok(mass_matrix_generic(model, &dir).map(|x| x.eps))
}

/// Computes the Christoffel symbols of the first kind of the mass matrix,
/// `c_ijk = ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k)`.
///
/// ```text
/// out[k][(i, j)] = c_ijk,      C_kj = Σ_i c_ijk q̇_i   (row k of C is q̇ᵀ out[k])
/// ```
/// Index order: the **outer** index is k (the row of C, the equation the symbol enters); the
/// matrix `out[k]` is indexed by (i, j) and is symmetric, `c_ijk = c_jik` (Spong et al. §7.3;
/// Lynch & Park §8.1 write the same symbols as Γ_kij). ∂M/∂q by dual numbers ([`mass_matrix_derivatives`]). Allocates n matrices of
/// n × n; O(n² d² + n³).
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q`.
///
/// ```
/// use armdyn::{builtin, lagrange};
/// // Two-link arm (m = L = 1): c_121 = c_211 = c_221 = −sin q2, c_112 = sin q2, the rest zero
/// // (1-based indices as in the textbook).
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let q2 = 0.7f64;
/// let c = lagrange::christoffel(&model, &[0.3, q2]).unwrap();
/// assert!((c[0][(0, 1)] + q2.sin()).abs() < 1e-12 && (c[0][(1, 0)] + q2.sin()).abs() < 1e-12);
/// assert!((c[0][(1, 1)] + q2.sin()).abs() < 1e-12 && (c[1][(0, 0)] - q2.sin()).abs() < 1e-12);
/// assert!(c[0][(0, 0)].abs() < 1e-12 && c[1][(1, 1)].abs() < 1e-12);
/// ```
#[doc(alias = "christoffel_symbols")]
pub fn christoffel(model: &Model, q: &[f64]) -> Result<Vec<DMatrix<f64>>> {
    check(model, q, &[])?;
    let dm = mass_matrix_derivatives_unchecked(model, q);
    let n = model.nv();
    Ok((0..n)
        .map(|k| DMatrix::from_fn(n, n, |i, j| 0.5 * (dm[i][(k, j)] + dm[j][(k, i)] - dm[k][(i, j)])))
        .collect())
}

/// Computes the Coriolis matrix from the Christoffel symbols of M,
/// `C_kj = Σ_i ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k) q̇_i`.
///
/// ```text
/// C(q, q̇) q̇ = Ṁ q̇ − ∂K/∂q,     Ṁ = C + Cᵀ
/// ```
/// Spong et al. §7.3; Lynch & Park §8.1. The same (Christoffel-consistent)
/// factorisation as [`crate::coriolis`] and Pinocchio's `computeCoriolisMatrix`. n × n.
/// Allocates; ∂M/∂q by dual numbers, O(n² d² + n³).
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q` or `qd`.
///
/// ```
/// use armdyn::{builtin, lagrange};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let (q, qd) = ([0.1, 0.7], [0.4, -1.1]);
/// let c = lagrange::coriolis(&model, &q, &qd).unwrap();
/// // h = m2 L1 L2 sin q2:  C = [[−h q̇2, −h (q̇1 + q̇2)], [h q̇1, 0]]
/// let h = 0.7f64.sin();
/// assert!((c[(0, 0)] + h * qd[1]).abs() < 1e-12 && (c[(0, 1)] + h * (qd[0] + qd[1])).abs() < 1e-12);
/// assert!((c[(1, 0)] - h * qd[0]).abs() < 1e-12 && c[(1, 1)].abs() < 1e-12);
/// ```
#[doc(alias = "C")]
pub fn coriolis(model: &Model, q: &[f64], qd: &[f64]) -> Result<DMatrix<f64>> {
    check(model, q, &[("qd", qd)])?;
    Ok(coriolis_unchecked(model, q, qd))
}

fn coriolis_unchecked(model: &Model, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
    let dm = mass_matrix_derivatives_unchecked(model, q);
    let n = model.nv();
    DMatrix::from_fn(n, n, |k, j| {
        (0..n).map(|i| 0.5 * (dm[i][(k, j)] + dm[j][(k, i)] - dm[k][(i, j)]) * qd[i]).sum()
    })
}

/// Computes the gravity torque as the gradient of the potential energy, `g_k = ∂P/∂q_k`.
///
/// ```text
/// P(q) = −Σ_i m_i gᵀ c_i(q),    g_k = ∂P/∂q_k   (dual numbers, one evaluation of P per k)
/// ```
/// Spong et al. §7.2–7.3; Lynch & Park §8.1. Length n. Allocates; O(n²). The fast route
/// is [`crate::gravity`].
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q`.
///
/// ```
/// use armdyn::{builtin, lagrange};
/// // At q = 0 the arm is horizontal: g = [g (m1 + m2) L1 + g m2 L2, g m2 L2] = [29.43, 9.81].
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let g = lagrange::gravity(&model, &[0.0, 0.0]).unwrap();
/// assert!((g[0] - 29.43).abs() < 1e-12 && (g[1] - 9.81).abs() < 1e-12);
/// ```
#[doc(alias = "g")]
pub fn gravity(model: &Model, q: &[f64]) -> Result<DVector<f64>> {
    check(model, q, &[])?;
    Ok(gravity_unchecked(model, q))
}

fn gravity_unchecked(model: &Model, q: &[f64]) -> DVector<f64> {
    DVector::from_fn(model.nv(), |k, _| {
        let qk = dual_state(q, |l| if l == k { 1.0 } else { 0.0 });
        potential_generic(model, &qk).eps
    })
}

/// Computes the bias (nonlinear effects) on the Euler–Lagrange route, `C(q, q̇) q̇ + g(q)`.
///
/// Length n. Allocates; O(n² d² + n³). The fast route is [`crate::bias`].
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q` or `qd`.
#[doc(alias = "nle")]
pub fn bias(model: &Model, q: &[f64], qd: &[f64]) -> Result<DVector<f64>> {
    check(model, q, &[("qd", qd)])?;
    Ok(bias_unchecked(model, q, qd))
}

fn bias_unchecked(model: &Model, q: &[f64], qd: &[f64]) -> DVector<f64> {
    coriolis_unchecked(model, q, qd) * DVector::from_column_slice(qd) + gravity_unchecked(model, q)
}

/// `B q̇ + τ_c sign(q̇)` as selected by `friction`, with `sign(0) = 0`; with coupled joints
/// `Gᵀ τ_f,full(G q̇)`: each joint's friction at its own rate k q̇_r, projected by its multiplier.
fn friction_generic(model: &Model, qd: &[f64], friction: Friction) -> DVector<f64> {
    let mut out = DVector::zeros(model.nv());
    for (joint, (r, k, _)) in model.joints().iter().zip(coordinates(model)) {
        out[r] += k * friction.torque(joint, k * qd[r]);
    }
    out
}

/// Computes the joint torques on the Euler–Lagrange route, `τ = M q̈ + C q̇ + g + τ_f(q̇)`.
///
/// M from [`mass_matrix`], C q̇ + g from [`bias`], the friction terms selected by `friction`
/// (as in [`crate::rnea`]; `Friction::None` gives Pinocchio's `rnea`). Length n. Allocates;
/// O(n² d² + n³). The fast route is [`crate::rnea`].
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q`, `qd` or `qdd`.
///
/// ```
/// use armdyn::{builtin, lagrange, rnea, Data, Friction};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let (q, qd, qdd) = ([0.4, -0.3], [1.0, 0.5], [0.2, -1.0]);
/// let tau = lagrange::inverse_dynamics(&model, &q, &qd, &qdd, Friction::Full).unwrap();
/// let mut data = Data::new(&model);
/// let fast = rnea(&model, &mut data, &q, &qd, &qdd, Friction::Full).unwrap();
/// assert!((tau - fast).amax() < 1e-12);
/// ```
#[doc(alias = "rnea")]
pub fn inverse_dynamics(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    friction: Friction,
) -> Result<DVector<f64>> {
    model.check_state(q, &[("qd", qd), ("qdd", qdd)])?;
    Ok(mass_matrix_generic(model, q) * DVector::from_column_slice(qdd)
        + bias_unchecked(model, q, qd)
        + friction_generic(model, qd, friction))
}

/// Computes the joint accelerations on the Euler–Lagrange route by a Cholesky solve,
/// `q̈ = M⁻¹ (τ − C q̇ − B q̇ − τ_c sign(q̇) − g)`.
///
/// ```text
/// M = L Lᵀ,   L y = τ − C q̇ − τ_friction − g,   Lᵀ q̈ = y
/// ```
/// M from [`mass_matrix`], C from [`coriolis`], g from [`gravity`]; the friction terms are those
/// selected by `friction` (as in [`crate::forward_dynamics`]; `Friction::None` gives Pinocchio's
/// `aba`). Length n. Allocates; O(n² d² + n³). The fast route is [`crate::aba`].
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q`, `qd` or `tau`;
/// [`AlgorithmError::SingularMassMatrix`] naming the first joint whose Cholesky pivot is not positive
/// (relative to the largest diagonal entry of M, as in [`crate::forward_dynamics_cholesky`]).
///
/// ```
/// use armdyn::{builtin, lagrange, Friction};
/// // Holding torque at rest gives zero acceleration.
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let q = [0.4, -0.3];
/// let g = lagrange::gravity(&model, &q).unwrap();
/// let qdd = lagrange::forward_dynamics(&model, &q, &[0.0, 0.0], g.as_slice(), Friction::Full).unwrap();
/// assert!(qdd.norm() < 1e-12);
/// ```
pub fn forward_dynamics(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    friction: Friction,
) -> Result<DVector<f64>> {
    check(model, q, &[("qd", qd), ("tau", tau)])?;
    let m = mass_matrix_generic(model, q);
    let rhs = DVector::from_column_slice(tau)
        - bias_unchecked(model, q, qd)
        - friction_generic(model, qd, friction);
    // pivot k is the independent joint of coordinate k
    let l = cholesky(&m).map_err(|(k, pivot)| AlgorithmError::SingularMassMatrix {
        joint: model
            .joints()
            .iter()
            .find(|j| j.idx_v == k && model.is_independent(j))
            .map_or_else(String::new, |j| j.name.clone()),
        pivot,
    })?;
    Ok(cholesky_solve(&l, rhs))
}

/// Factorises `m = L Lᵀ` (lower triangle); `Err((k, pivot))` at the first pivot that is NaN or
/// `≤ 1e-12 · max_k |m_kk|`.
fn cholesky(m: &DMatrix<f64>) -> std::result::Result<DMatrix<f64>, (usize, f64)> {
    let n = m.nrows();
    let scale = (0..n).map(|k| m[(k, k)].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let mut l = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        // l_jj² = m_jj − Σ_{k<j} l_jk²
        let d = m[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)]).sum::<f64>();
        if d.is_nan() || d <= 1e-12 * scale {
            return Err((j, d));
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in j + 1..n {
            // l_ij = (m_ij − Σ_{k<j} l_ik l_jk) / l_jj
            l[(i, j)] = (m[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum::<f64>()) / d;
        }
    }
    Ok(l)
}

/// Solves `L Lᵀ x = b` by forward and back substitution.
fn cholesky_solve(l: &DMatrix<f64>, mut x: DVector<f64>) -> DVector<f64> {
    let n = l.nrows();
    for i in 0..n {
        x[i] = (x[i] - (0..i).map(|k| l[(i, k)] * x[k]).sum::<f64>()) / l[(i, i)];
    }
    for i in (0..n).rev() {
        x[i] = (x[i] - (i + 1..n).map(|k| l[(k, i)] * x[k]).sum::<f64>()) / l[(i, i)];
    }
    x
}

/// Computes the kinetic energy from the mass matrix, `K = ½ q̇ᵀ M(q) q̇` (J, armature included).
///
/// Allocates; O(n d²). The fast route is [`crate::kinetic_energy`].
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q` or `qd`.
pub fn kinetic_energy(model: &Model, q: &[f64], qd: &[f64]) -> Result<f64> {
    check(model, q, &[("qd", qd)])?;
    let qd = DVector::from_column_slice(qd);
    Ok(0.5 * qd.dot(&(mass_matrix_generic(model, q) * &qd)))
}

/// Computes the potential energy `P(q) = −Σ_i m_i gᵀ c_i(q)` (J) from the forward kinematics of
/// the centres of mass, the world origin at zero and the fixed base left out.
///
/// Allocates; O(n). The fast route is [`crate::potential_energy`].
///
/// # Errors
/// [`AlgorithmError::Dimension`] / [`AlgorithmError::NonFinite`] naming `q`.
///
/// ```
/// use armdyn::{builtin, lagrange};
/// // Two-link arm (m = L = 1, gravity along −y): P = g (2 sin q1 + sin(q1 + q2)).
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let p = lagrange::potential_energy(&model, &[0.5, 0.25]).unwrap();
/// assert!((p - 9.81 * (2.0 * 0.5f64.sin() + 0.75f64.sin())).abs() < 1e-12);
/// ```
pub fn potential_energy(model: &Model, q: &[f64]) -> Result<f64> {
    check(model, q, &[])?;
    Ok(potential_generic(model, q))
}
