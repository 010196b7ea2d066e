//! Build time: the joints' internal frames (common normals) and their Denavit–Hartenberg form.
//!
//! Every joint's internal frame has its z axis on the joint axis (see [`crate::model`]). That
//! leaves two free choices per body: the direction of x (any rotation about z) and the origin's
//! place on the axis (any slide along z). armdyn spends them the way Denavit and Hartenberg did
//! (Craig's modified convention): for a body with a child joint, x points along the **common
//! normal** from this joint's axis to the child's axis, and the origin sits at the normal's foot.
//! The child's placement in its parent then has the four-parameter form
//!
//! ```text
//! λ(i)_M_i(q_i) = Rx(α_i) · Tx(a_i) · Rz(θ_i + q_i) · Tz(d_i)      (revolute)
//! λ(i)_M_i(q_i) = Rx(α_i) · Tx(a_i) · Rz(θ_i) · Tz(d_i + q_i)      (prismatic)
//! ```
//!
//! so moving a spatial vector or an inertia across a joint is four elementary steps (two planar
//! rotations, two axis-aligned shifts) instead of a general 3×3 rotation and a cross product
//! (Featherstone 2008, §4.2 and Table 4.2). A joint that is not its parent's first child, and the
//! root joint (whose parent frame is the fixed world), keep a general placement.
//!
//! The choice is invisible outside: M, C, g, τ and q̈ do not depend on the frames, and every pose
//! the library reports is mapped back to the description's frames.

use super::dh_step::{DhX, Twist};
use crate::scalar::Real;
use crate::spatial::{rotation_z_to, sin_cos, Mat3, Se3, Vec3};

/// Constant Denavit–Hartenberg parameters of one joint placement
/// `Rx(α) · Tx(a) · Rz(θ) · Tz(d)`, with the trigonometric values the transforms need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dh {
    /// cos α, sin α
    pub ca: f64,
    pub sa: f64,
    pub twist: Twist,
    /// cos²α, sin²α, cos α sin α (an inertia's yz block turns by α on both sides)
    pub cca: f64,
    pub ssa: f64,
    pub csa: f64,
    /// common-normal length a (m)
    pub a: f64,
    /// joint-angle offset θ (rad)
    pub theta: f64,
    /// cos θ, sin θ (used for prismatic joints, whose angle is fixed)
    pub ct: f64,
    pub st: f64,
    /// offset d along the joint axis (m)
    pub d: f64,
}

impl Dh {
    /// The placement `Rx(α) Tx(a) Rz(θ) Tz(d)`. A twist within 1e-14 rad of 0, ±π/2 or π is
    /// snapped to it (`cos(π/2)` in floating point is 6e-17, not 0), so that the special cases of
    /// [`Twist`] apply; the model's general transforms are built from the snapped values too.
    pub(crate) fn new(alpha: f64, a: f64, theta: f64, d: f64) -> Self {
        let (sa, ca) = sin_cos(alpha);
        const SNAP: f64 = 1e-14;
        let (twist, ca, sa) = if sa.abs() <= SNAP {
            if ca > 0.0 {
                (Twist::Zero, 1.0, 0.0)
            } else {
                (Twist::Pi, -1.0, 0.0)
            }
        } else if ca.abs() <= SNAP {
            if sa > 0.0 {
                (Twist::HalfPi, 0.0, 1.0)
            } else {
                (Twist::MinusHalfPi, 0.0, -1.0)
            }
        } else {
            (Twist::General, ca, sa)
        };
        let (st, ct) = sin_cos(theta);
        Dh { ca, sa, twist, cca: ca * ca, ssa: sa * sa, csa: ca * sa, a, theta, ct, st, d }
    }

    /// Recognises a placement of the form `Rx(α) Tx(a) Rz(θ) Tz(d)`:
    /// rotation `[[cθ, −sθ, 0], [cα sθ, cα cθ, −sα], [sα sθ, sα cθ, cα]]`, translation
    /// `(a, −d sα, d cα)`. Returns `None` when `x` is not of that form (to 1e-12).
    pub(crate) fn from_se3(x: &Se3) -> Option<Dh> {
        let r = &x.rot;
        let t = &x.trans;
        let scale = 1.0 + t.norm();
        // the third column is Rx(α) e_z = (0, −sα, cα); (t_y, t_z) must be parallel to it
        if r[(0, 2)].abs() > 1e-12 || (t.y * r[(2, 2)] - t.z * r[(1, 2)]).abs() > 1e-12 * scale {
            return None;
        }
        let alpha = (-r[(1, 2)]).atan2(r[(2, 2)]);
        let theta = (-r[(0, 1)]).atan2(r[(0, 0)]);
        let d = t.y * r[(1, 2)] + t.z * r[(2, 2)];
        let dh = Dh::new(alpha, t.x, theta, d);
        let back = dh.to_se3();
        let err_r = (back.rot - r).abs().max();
        let err_t = (back.trans - t).abs().max();
        (err_r <= 1e-12 && err_t <= 1e-12 * scale).then_some(dh)
    }

    /// The placement as a general transform.
    pub(crate) fn to_se3(self) -> Se3 {
        let (ca, sa, ct, st) = (self.ca, self.sa, self.ct, self.st);
        let rot = Mat3::new(ct, -st, 0.0, ca * st, ca * ct, -sa, sa * st, sa * ct, ca);
        Se3 { rot, trans: Vec3::new(self.a, -self.d * sa, self.d * ca) }
    }

    /// The placement at joint position `q`: `Rx(α) Tx(a) Rz(θ + q) Tz(d)` (revolute, with
    /// `(s, c) = (sin, cos)(θ + q)`) or `Rx(α) Tx(a) Rz(θ) Tz(d + q)` (prismatic, `s`, `c` unused).
    #[inline(always)]
    pub(crate) fn at<S: Real>(&self, q: S, s: S, c: S, prismatic: bool) -> DhX<S> {
        let l = S::from_f64;
        let (s, c, d) = if prismatic { (l(self.st), l(self.ct), l(self.d) + q) } else { (s, c, l(self.d)) };
        DhX {
            twist: self.twist,
            ca: l(self.ca),
            sa: l(self.sa),
            cca: l(self.cca),
            ssa: l(self.ssa),
            csa: l(self.csa),
            a: l(self.a),
            c,
            s,
            d,
        }
    }
}

/// Chooses every joint's internal frame `c_i` (its pose in the description's joint frame): z on
/// the unit joint axis `axis[i]`, and, when the joint has a child joint, x along the common normal
/// to the first child's axis with the origin at the normal's foot. `placement[k]` is joint k's
/// frame in its parent's joint frame (the description's).
pub(crate) fn internal_frames(axis: &[Vec3], placement: &[Se3], parent: &[Option<usize>]) -> Vec<Se3> {
    let n = axis.len();
    let mut first_child = vec![None; n];
    for k in (0..n).rev() {
        if let Some(p) = parent[k] {
            first_child[p] = Some(k);
        }
    }
    (0..n)
        .map(|i| {
            let z = axis[i];
            let default = Se3::from_rotation(rotation_z_to(&z));
            let Some(k) = first_child[i] else { return default };
            // the child's axis line in joint i's (description) frame: p + t u
            let p = placement[k].trans;
            let u = placement[k].rot * axis[k];
            let w = z.cross(&u);
            let (x, foot) = if w.norm() > 1e-9 {
                // skew or intersecting lines: x = z × u / |z × u|, foot s z with
                // s = ((p × u) · w) / |w|²
                let x = w.normalize();
                let s = p.cross(&u).dot(&w) / w.norm_squared();
                (x, z * s)
            } else {
                // parallel lines: x along the perpendicular from the origin to the child's line
                let r = p - z * p.dot(&z);
                if r.norm() <= 1e-12 * (1.0 + p.norm()) {
                    return default; // the same line: any x will do
                }
                (r.normalize(), Vec3::zeros())
            };
            let y = z.cross(&x);
            Se3 { rot: Mat3::from_columns(&[x, y, z]), trans: foot }
        })
        .collect()
}
