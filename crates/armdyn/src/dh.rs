//! Denavit–Hartenberg-shaped internal frames and the cheap joint transforms they allow.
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

use crate::data::ArticulatedInertia;
use crate::spatial::{rotation_z_to, sin_cos, Force, Inertia, Mat3, Motion, Se3, Vec3};

/// The twist α of a DH placement, when it is one of the four angles of real arms' axis layouts.
/// For those, `Rx(α)` is a signed permutation of y and z, free of arithmetic and of latency.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Twist {
    /// α = 0: parallel axes
    Zero,
    /// α = π/2
    HalfPi,
    /// α = −π/2
    MinusHalfPi,
    /// α = π: antiparallel axes
    Pi,
    /// any other α
    General,
}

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
    fn new(alpha: f64, a: f64, theta: f64, d: f64) -> Self {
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
    pub(crate) fn at(&self, q: f64, s: f64, c: f64, prismatic: bool) -> DhX {
        let (s, c, d) = if prismatic { (self.st, self.ct, self.d + q) } else { (s, c, self.d) };
        DhX {
            twist: self.twist,
            ca: self.ca,
            sa: self.sa,
            cca: self.cca,
            ssa: self.ssa,
            csa: self.csa,
            a: self.a,
            c,
            s,
            d,
        }
    }
}

/// A DH placement `Rx(α) Tx(a) Rz(φ) Tz(d)` at one joint position (φ, d include q).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DhX {
    ca: f64,
    sa: f64,
    twist: Twist,
    cca: f64,
    ssa: f64,
    csa: f64,
    a: f64,
    /// cos φ, sin φ
    c: f64,
    s: f64,
    d: f64,
}

/// `a b + c`, fused (one rounding, one instruction) where the CPU has FMA, else two operations.
/// The transforms below are chains of these; grouping them as written sets their latency.
#[inline(always)]
fn fma(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(target_feature = "fma")]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(target_feature = "fma"))]
    {
        a * b + c
    }
}

/// `Rz(φ) v`
#[inline(always)]
fn rz(c: f64, s: f64, v: &Vec3) -> Vec3 {
    Vec3::new(fma(c, v.x, -s * v.y), fma(s, v.x, c * v.y), v.z)
}
/// `Rz(φ)ᵀ v`
#[inline(always)]
fn rz_t(c: f64, s: f64, v: &Vec3) -> Vec3 {
    Vec3::new(fma(c, v.x, s * v.y), fma(c, v.y, -s * v.x), v.z)
}
/// `Rx(α) v`
#[inline(always)]
fn rx(c: f64, s: f64, v: &Vec3) -> Vec3 {
    Vec3::new(v.x, fma(c, v.y, -s * v.z), fma(s, v.y, c * v.z))
}
/// `Rx(α)ᵀ v`
#[inline(always)]
fn rx_t(c: f64, s: f64, v: &Vec3) -> Vec3 {
    Vec3::new(v.x, fma(c, v.y, s * v.z), fma(c, v.z, -s * v.y))
}

impl DhX {
    /// `Rx(α) v`
    #[inline(always)]
    fn rx(&self, v: &Vec3) -> Vec3 {
        match self.twist {
            Twist::Zero => *v,
            Twist::HalfPi => Vec3::new(v.x, -v.z, v.y),
            Twist::MinusHalfPi => Vec3::new(v.x, v.z, -v.y),
            Twist::Pi => Vec3::new(v.x, -v.y, -v.z),
            Twist::General => rx(self.ca, self.sa, v),
        }
    }
    /// `Rx(α)ᵀ v`
    #[inline(always)]
    fn rx_t(&self, v: &Vec3) -> Vec3 {
        match self.twist {
            Twist::Zero => *v,
            Twist::HalfPi => Vec3::new(v.x, v.z, -v.y),
            Twist::MinusHalfPi => Vec3::new(v.x, -v.z, v.y),
            Twist::Pi => Vec3::new(v.x, -v.y, -v.z),
            Twist::General => rx_t(self.ca, self.sa, v),
        }
    }

    /// The identity placement.
    pub(crate) const IDENTITY: DhX = DhX {
        ca: 1.0,
        sa: 0.0,
        twist: Twist::Zero,
        cca: 1.0,
        ssa: 0.0,
        csa: 0.0,
        a: 0.0,
        c: 1.0,
        s: 0.0,
        d: 0.0,
    };

    /// The transform as a general `Se3` (`λ(i)_M_i`).
    #[inline]
    pub(crate) fn to_se3(self) -> Se3 {
        let (ca, sa, c, s) = (self.ca, self.sa, self.c, self.s);
        let rot = Mat3::new(c, -s, 0.0, ca * s, ca * c, -sa, sa * s, sa * c, ca);
        Se3 { rot, trans: Vec3::new(self.a, -self.d * sa, self.d * ca) }
    }

    /// Rotates a free vector from the child frame into the parent frame, `R v`.
    #[inline(always)]
    pub(crate) fn rotate(&self, v: &Vec3) -> Vec3 {
        self.rx(&rz(self.c, self.s, v))
    }

    /// The composition `0_M_λ · λ_M_i` (`parent` is `0_M_λ`): with p_k the columns of `0_R_λ`,
    /// `a₁ = cα p₁ + sα p₂`, `a₂ = cα p₂ − sα p₁`, `0_R_i = [c p₀ + s a₁, c a₁ − s p₀, a₂]` and
    /// `0_t_i = 0_t_λ + a p₀ + d a₂`.
    #[inline(always)]
    pub(crate) fn compose_onto(&self, parent: &Se3) -> Se3 {
        let r = &parent.rot;
        let p0 = r.column(0).into_owned();
        let p1 = r.column(1).into_owned();
        let p2 = r.column(2).into_owned();
        // (a branch on the twist measured slower here than the four products)
        let a1 = p1 * self.ca + p2 * self.sa;
        let a2 = p2 * self.ca - p1 * self.sa;
        let r0 = p0 * self.c + a1 * self.s;
        let r1 = a1 * self.c - p0 * self.s;
        Se3 { rot: Mat3::from_columns(&[r0, r1, a2]), trans: parent.trans + p0 * self.a + a2 * self.d }
    }

    /// Rotates a free vector from the parent frame into the child frame, `Rᵀ v`.
    #[inline(always)]
    pub(crate) fn rotate_inv(&self, v: &Vec3) -> Vec3 {
        rz_t(self.c, self.s, &self.rx_t(v))
    }

    /// The child origin in the parent frame, `(a, −d sα, d cα)`.
    #[inline(always)]
    pub(crate) fn translation(&self) -> Vec3 {
        Vec3::new(self.a, -self.d * self.sa, self.d * self.ca)
    }

    /// A force from the child frame into the parent frame (`λX*_i f`), step by step:
    /// `Tz(d)`: n += d e_z × f;  `Rz(φ)`;  `Tx(a)`: n += a e_x × f;  `Rx(α)`.
    #[inline(always)]
    pub(crate) fn act_force(&self, f: &Force) -> Force {
        let (d, a) = (self.d, self.a);
        let n = Vec3::new(f.n.x - d * f.f.y, f.n.y + d * f.f.x, f.n.z);
        let n = rz(self.c, self.s, &n);
        let ff = rz(self.c, self.s, &f.f);
        let n = Vec3::new(n.x, n.y - a * ff.z, n.z + a * ff.y);
        Force { n: self.rx(&n), f: self.rx(&ff) }
    }

    /// A motion from the parent frame into the child frame (`iX_λ v`), the steps of
    /// [`DhX::act_force`] undone in reverse order.
    #[inline(always)]
    pub(crate) fn inv_act_motion(&self, m: &Motion) -> Motion {
        let (d, a) = (self.d, self.a);
        let w = self.rx_t(&m.w);
        let v = self.rx_t(&m.v);
        let v = Vec3::new(v.x, v.y + a * w.z, v.z - a * w.y);
        let w = rz_t(self.c, self.s, &w);
        let v = rz_t(self.c, self.s, &v);
        Motion { v: Vec3::new(v.x + d * w.y, v.y - d * w.x, v.z), w }
    }

    /// A rigid-body inertia from the child frame into the parent frame (`λX*_i I iX_λ`):
    /// `h' = R h + m t`, `Ī' = R Ī Rᵀ + 2 S(R h, t) + m S(t)` (see [`Inertia::transformed`]),
    /// with `R = Rx(α) Rz(φ)` applied as two planar rotations and `t = (a, −d sα, d cα)`.
    #[inline(always)]
    pub(crate) fn act_inertia(&self, inertia: &Inertia) -> Inertia {
        self.act_inertia_plus(inertia, &Inertia::zero())
    }

    /// `plus + λX*_i I iX_λ` (see [`DhX::act_inertia`]): one step of a composite-inertia sweep,
    /// `I^c_λ = I_λ + λX*_i I^c_i iX_λ`.
    ///
    /// The sweep is a chain of these, so the rotation of Ī, the only part that waits for the
    /// previous step, is a few fused multiply-adds deep: the translation terms (h runs ahead of
    /// Ī) and `plus` are summed beside it and enter as the addends of its last products.
    #[inline(always)]
    pub(crate) fn act_inertia_plus(&self, inertia: &Inertia, plus: &Inertia) -> Inertia {
        let m = inertia.mass;
        let i = &inertia.i_o;
        let (xx, yy, zz) = (i[(0, 0)], i[(1, 1)], i[(2, 2)]);
        let (xy, xz, yz) = (i[(0, 1)], i[(0, 2)], i[(1, 2)]);
        // (h, and these terms from it, form a second chain beside Ī's: kept as short, with
        // everything that does not wait for R h summed first)
        let rh = self.rotate(&inertia.h);
        let t = self.translation();
        let mt = t * m;
        let h = rh + (plus.h + mt);
        let mass = plus.mass + m;
        // u = plus + 2 S(R h, t) + m S(t): diagonal d − p_a t_a with d = p·t = 2 R h·t + m t·t,
        // p = 2 R h + m t; off-diagonal −(R h_a t_b + t_a R h_b + m t_a t_b)
        let p = rh * 2.0 + mt;
        let dd = fma(2.0, fma(rh.x, t.x, fma(rh.y, t.y, rh.z * t.z)), m * t.norm_squared());
        let j = &plus.i_o;
        let u00 = fma(-p.x, t.x, j[(0, 0)] + dd);
        let u11 = fma(-p.y, t.y, j[(1, 1)] + dd);
        let u22 = fma(-p.z, t.z, j[(2, 2)] + dd);
        let u01 = fma(-rh.x, t.y, fma(-t.x, rh.y, j[(0, 1)] - mt.x * t.y));
        let u02 = fma(-rh.x, t.z, fma(-t.x, rh.z, j[(0, 2)] - mt.x * t.z));
        let u12 = fma(-rh.y, t.z, fma(-t.y, rh.z, j[(1, 2)] - mt.y * t.z));
        // Rz(φ): the xy block turns by φ on both sides, (xz, yz) by φ once
        let (c, s) = (self.c, self.s);
        let (cc, ss, cs, cs2) = (c * c, s * s, c * s, 2.0 * c * s);
        let xx1 = fma(cc, xx, fma(ss, yy, -cs2 * xy));
        let yy1 = fma(cc, yy, fma(ss, xx, cs2 * xy));
        let xy1 = fma(cs, xx - yy, (cc - ss) * xy);
        let xz1 = fma(c, xz, -s * yz);
        let yz1 = fma(s, xz, c * yz);
        // Rx(α): the yz block and (xy, xz) (a signed permutation for the special twists), + u
        let (xx2, yy2, zz2, xy2, xz2, yz2) = match self.twist {
            Twist::Zero => (xx1 + u00, yy1 + u11, zz + u22, xy1 + u01, xz1 + u02, yz1 + u12),
            Twist::HalfPi => (xx1 + u00, zz + u11, yy1 + u22, u01 - xz1, xy1 + u02, u12 - yz1),
            Twist::MinusHalfPi => (xx1 + u00, zz + u11, yy1 + u22, xz1 + u01, u02 - xy1, u12 - yz1),
            Twist::Pi => (xx1 + u00, yy1 + u11, zz + u22, u01 - xy1, u02 - xz1, yz1 + u12),
            Twist::General => {
                let (ca, sa) = (self.ca, self.sa);
                let (cca, ssa, csa) = (self.cca, self.ssa, self.csa);
                let csa2 = 2.0 * csa;
                (
                    xx1 + u00,
                    fma(cca, yy1, fma(-csa2, yz1, fma(ssa, zz, u11))),
                    fma(ssa, yy1, fma(csa2, yz1, fma(cca, zz, u22))),
                    fma(ca, xy1, fma(-sa, xz1, u01)),
                    fma(sa, xy1, fma(ca, xz1, u02)),
                    fma(csa, yy1, fma(cca - ssa, yz1, fma(-csa, zz, u12))),
                )
            }
        };
        Inertia { mass, h, i_o: Mat3::new(xx2, xy2, xz2, xy2, yy2, yz2, xz2, yz2, zz2) }
    }
}

/// `R M Rᵀ` for a rotation by (c, s) in the plane of axes (p, q) (p → q), any 3×3 `M`.
#[inline(always)]
fn rotate_plane(m: &Mat3, p: usize, q: usize, c: f64, s: f64) -> Mat3 {
    let mut r = *m;
    // rows of R M
    for j in 0..3 {
        let (mp, mq) = (m[(p, j)], m[(q, j)]);
        r[(p, j)] = fma(c, mp, -s * mq);
        r[(q, j)] = fma(s, mp, c * mq);
    }
    // columns of (R M) Rᵀ
    let mut out = r;
    for i in 0..3 {
        let (rp, rq) = (r[(i, p)], r[(i, q)]);
        out[(i, p)] = fma(c, rp, -s * rq);
        out[(i, q)] = fma(s, rp, c * rq);
    }
    out
}

/// An articulated-body inertia `[[A, B], [Bᵀ, D]]` shifted by `t` along axis `k` (z: k = 2,
/// x: k = 0), axes fixed: `B' = B + T D`, `A' = A + T Cᵀ + C Tᵀ` with `T = [t e_k]×`,
/// `C = B + T D / 2` (the expansion of `A + T Bᵀ + B Tᵀ + T D Tᵀ`).
#[inline(always)]
fn shift_articulated(ia: &ArticulatedInertia, t: f64, k: usize) -> ArticulatedInertia {
    // T M for T = t [e_k]×: with (p, q) the other two axes in cyclic order (k, p, q),
    // row p of T M is −t (row q of M), row q is t (row p of M), row k is zero.
    let (p, q) = ((k + 1) % 3, (k + 2) % 3);
    let (a, b, d) = (&ia.a, &ia.b, &ia.d);
    let mut b2 = *b;
    let mut c = *b;
    for j in 0..3 {
        b2[(p, j)] = fma(-t, d[(q, j)], b[(p, j)]);
        b2[(q, j)] = fma(t, d[(p, j)], b[(q, j)]);
        c[(p, j)] = fma(-0.5 * t, d[(q, j)], b[(p, j)]);
        c[(q, j)] = fma(0.5 * t, d[(p, j)], b[(q, j)]);
    }
    // G = T Cᵀ: G[p][j] = −t C[j][q], G[q][j] = t C[j][p], G[k][j] = 0;  A' = A + G + Gᵀ
    let g = |i: usize, j: usize| {
        if i == p {
            -t * c[(j, q)]
        } else if i == q {
            t * c[(j, p)]
        } else {
            0.0
        }
    };
    let mut a2 = *a;
    for i in 0..3 {
        for j in i..3 {
            let v = a[(i, j)] + g(i, j) + g(j, i);
            a2[(i, j)] = v;
            a2[(j, i)] = v;
        }
    }
    ArticulatedInertia { a: a2, b: b2, d: *d }
}

impl DhX {
    /// An articulated-body inertia from the child frame into the parent frame (`λX*_i I^a iX_λ`)
    /// by the four steps: shift by d along z, turn by φ about z, shift by a along x, turn by α
    /// about x (each block of a turn: `R M Rᵀ`; a shift: see `shift_articulated`).
    #[inline(always)]
    pub(crate) fn act_articulated(&self, ia: &ArticulatedInertia) -> ArticulatedInertia {
        let turn = |ia: &ArticulatedInertia, p: usize, q: usize, c: f64, s: f64| ArticulatedInertia {
            a: rotate_plane(&ia.a, p, q, c, s),
            b: rotate_plane(&ia.b, p, q, c, s),
            d: rotate_plane(&ia.d, p, q, c, s),
        };
        let ia = shift_articulated(ia, self.d, 2);
        let ia = turn(&ia, 0, 1, self.c, self.s);
        let ia = shift_articulated(&ia, self.a, 0);
        // a special twist turns by a signed permutation of rows and columns y, z
        let perm = |m: &Mat3, sign_y: f64, sign_z: f64, swap: bool| {
            // rows: y' = sign_y (swap ? z : y), z' = sign_z (swap ? y : z); then the same for columns
            let mut r = *m;
            for j in 0..3 {
                let (y, z) = if swap { (m[(2, j)], m[(1, j)]) } else { (m[(1, j)], m[(2, j)]) };
                r[(1, j)] = sign_y * y;
                r[(2, j)] = sign_z * z;
            }
            let mut out = r;
            for i in 0..3 {
                let (y, z) = if swap { (r[(i, 2)], r[(i, 1)]) } else { (r[(i, 1)], r[(i, 2)]) };
                out[(i, 1)] = sign_y * y;
                out[(i, 2)] = sign_z * z;
            }
            out
        };
        let turn_exact = |sign_y: f64, sign_z: f64, swap: bool| ArticulatedInertia {
            a: perm(&ia.a, sign_y, sign_z, swap),
            b: perm(&ia.b, sign_y, sign_z, swap),
            d: perm(&ia.d, sign_y, sign_z, swap),
        };
        match self.twist {
            Twist::Zero => ia,
            // Rx(π/2): y' = −z, z' = y
            Twist::HalfPi => turn_exact(-1.0, 1.0, true),
            // Rx(−π/2): y' = z, z' = −y
            Twist::MinusHalfPi => turn_exact(1.0, -1.0, true),
            Twist::Pi => turn_exact(-1.0, -1.0, false),
            Twist::General => turn(&ia, 1, 2, self.ca, self.sa),
        }
    }
}

/// A joint placement evaluated at q: the DH form when the model has one, else a general transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum JointX {
    Dh(DhX),
    General(Se3),
}

impl Default for JointX {
    fn default() -> Self {
        JointX::General(Se3::identity())
    }
}

impl JointX {
    /// See [`DhX::act_force`].
    #[inline(always)]
    pub(crate) fn act_force(&self, f: &Force) -> Force {
        match self {
            JointX::Dh(x) => x.act_force(f),
            JointX::General(x) => x.act_force(f),
        }
    }
    /// See [`DhX::inv_act_motion`].
    #[inline(always)]
    pub(crate) fn inv_act_motion(&self, m: &Motion) -> Motion {
        match self {
            JointX::Dh(x) => x.inv_act_motion(m),
            JointX::General(x) => x.inv_act_motion(m),
        }
    }
    /// See [`DhX::act_inertia`].
    #[inline(always)]
    pub(crate) fn act_inertia(&self, i: &Inertia) -> Inertia {
        match self {
            JointX::Dh(x) => x.act_inertia(i),
            JointX::General(x) => i.transformed(x),
        }
    }
    /// See [`DhX::act_articulated`] (general: [`ArticulatedInertia::transformed`]).
    #[inline(always)]
    pub(crate) fn act_articulated(&self, ia: &ArticulatedInertia) -> ArticulatedInertia {
        match self {
            JointX::Dh(x) => x.act_articulated(ia),
            JointX::General(x) => ia.transformed(x),
        }
    }
    /// `0_M_i = 0_M_λ · λ_M_i` (`parent` is `0_M_λ`, `None` for the root).
    #[inline(always)]
    pub(crate) fn compose_onto(&self, parent: Option<&Se3>) -> Se3 {
        match (self, parent) {
            (JointX::Dh(x), Some(p)) => x.compose_onto(p),
            (JointX::Dh(x), None) => x.to_se3(),
            (JointX::General(x), Some(p)) => *p * *x,
            (JointX::General(x), None) => *x,
        }
    }
    /// `R v` (child to parent).
    #[inline(always)]
    pub(crate) fn rotate(&self, v: &Vec3) -> Vec3 {
        match self {
            JointX::Dh(x) => x.rotate(v),
            JointX::General(x) => x.rot * v,
        }
    }
    /// `Rᵀ v` (parent to child).
    #[inline(always)]
    pub(crate) fn rotate_inv(&self, v: &Vec3) -> Vec3 {
        match self {
            JointX::Dh(x) => x.rotate_inv(v),
            JointX::General(x) => x.rot.tr_mul(v),
        }
    }
    /// The child origin in the parent frame.
    #[inline(always)]
    pub(crate) fn translation(&self) -> Vec3 {
        match self {
            JointX::Dh(x) => x.translation(),
            JointX::General(x) => x.trans,
        }
    }
    /// As a general transform.
    #[inline]
    pub(crate) fn to_se3(self) -> Se3 {
        match self {
            JointX::Dh(x) => x.to_se3(),
            JointX::General(x) => x,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;
    use crate::spatial::{axis_angle, Inertia};

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-13 * (1.0 + x.abs()))
    }

    /// A random twist: half of the time one of the special ones (as a URDF would write it).
    fn random_alpha(rng: &mut SplitMix64) -> f64 {
        use std::f64::consts::{FRAC_PI_2, PI};
        match rng.below(8) {
            0 => 0.0,
            1 => FRAC_PI_2,
            2 => -FRAC_PI_2,
            3 => PI,
            _ => rng.uniform(-3.0, 3.0),
        }
    }

    fn random_dhx(rng: &mut SplitMix64) -> DhX {
        let dh = Dh::new(
            random_alpha(rng),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.0, 1.0),
        );
        let q = rng.uniform(-3.0, 3.0);
        let (s, c) = sin_cos(dh.theta + q);
        dh.at(q, s, c, rng.uniform(0.0, 1.0) < 0.3)
    }

    fn v3(rng: &mut SplitMix64) -> Vec3 {
        Vec3::new(rng.normal(), rng.normal(), rng.normal())
    }

    #[test]
    fn dh_steps_equal_the_general_transform() {
        let mut rng = SplitMix64::new(7);
        for _ in 0..200 {
            let x = random_dhx(&mut rng);
            let g = x.to_se3();
            let f = Force::new(v3(&mut rng), v3(&mut rng));
            let m = Motion::new(v3(&mut rng), v3(&mut rng));
            assert!(close(&x.act_force(&f).to_array(), &g.act_force(&f).to_array()));
            assert!(close(&x.inv_act_motion(&m).to_array(), &g.inv_act_motion(&m).to_array()));
            let r = axis_angle(&v3(&mut rng).normalize(), rng.uniform(-3.0, 3.0));
            let ic = Mat3::from_diagonal(&Vec3::new(0.3, 0.4, 0.5));
            let inertia = Inertia::from_com(rng.uniform(0.1, 3.0), v3(&mut rng), r * ic * r.transpose());
            let a = x.act_inertia(&inertia);
            let b = inertia.transformed(&g);
            let plus = Inertia::from_com(0.7, v3(&mut rng), Mat3::from_diagonal(&Vec3::new(0.2, 0.3, 0.4)));
            let ab = x.act_inertia_plus(&inertia, &plus);
            let ba = plus + b;
            assert!((ab.mass - ba.mass).abs() < 1e-15);
            assert!(close(ab.h.as_slice(), ba.h.as_slice()));
            assert!(close(ab.i_o.as_slice(), ba.i_o.as_slice()), "{:?} vs {:?}", ab.i_o, ba.i_o);
            assert!((a.mass - b.mass).abs() < 1e-15);
            assert!(close(a.h.as_slice(), b.h.as_slice()));
            assert!(close(a.i_o.as_slice(), b.i_o.as_slice()), "{:?} vs {:?}", a.i_o, b.i_o);
            let parent = Se3::new(axis_angle(&v3(&mut rng).normalize(), 0.7), v3(&mut rng));
            let (a, b) = (x.compose_onto(&parent), parent * g);
            assert!(
                close(a.rot.as_slice(), b.rot.as_slice()) && close(a.trans.as_slice(), b.trans.as_slice())
            );
            // an articulated inertia: a rigid one minus a rank-one term, as in aba
            let u = Force::new(v3(&mut rng), v3(&mut rng));
            let mut ia = ArticulatedInertia::from_rigid(&inertia);
            let un = u.n * 0.1;
            let uf = u.f * 0.1;
            ia.a -= un * u.n.transpose() * 0.1;
            ia.b -= un * u.f.transpose() * 0.1;
            ia.d -= uf * u.f.transpose() * 0.1;
            let (p, q) = (x.act_articulated(&ia), ia.transformed(&g));
            for (m1, m2) in [(p.a, q.a), (p.b, q.b), (p.d, q.d)] {
                assert!(close(m1.as_slice(), m2.as_slice()), "{m1:?} vs {m2:?}");
            }
            let v = v3(&mut rng);
            assert!(close(x.rotate(&v).as_slice(), (g.rot * v).as_slice()));
            assert!(close(x.rotate_inv(&v).as_slice(), g.rot.tr_mul(&v).as_slice()));
        }
    }

    #[test]
    fn dh_form_is_recognised_and_general_placements_are_not() {
        let mut rng = SplitMix64::new(8);
        for _ in 0..100 {
            let dh = Dh::new(
                random_alpha(&mut rng),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.0, 1.0),
            );
            let back = Dh::from_se3(&dh.to_se3()).expect("a DH placement");
            assert!(close(back.to_se3().rot.as_slice(), dh.to_se3().rot.as_slice()));
            assert!(close(back.to_se3().trans.as_slice(), dh.to_se3().trans.as_slice()));
            let general = Se3::new(axis_angle(&v3(&mut rng).normalize(), 1.0), v3(&mut rng));
            assert!(Dh::from_se3(&general).is_none());
        }
    }

    #[test]
    fn common_normal_frames_give_dh_placements() {
        let mut rng = SplitMix64::new(9);
        for case in 0..300 {
            // two joints; the second's axis skew, intersecting, parallel or coincident with the first
            let a0 = v3(&mut rng).normalize();
            let mut a1 = v3(&mut rng).normalize();
            let mut p1 = v3(&mut rng);
            let r1 = axis_angle(&v3(&mut rng).normalize(), rng.uniform(-3.0, 3.0));
            match case % 4 {
                1 => p1 = a0 * rng.normal(),   // intersecting at a point of the first axis
                2 => a1 = r1.transpose() * a0, // parallel
                3 => {
                    a1 = r1.transpose() * a0;
                    p1 = a0 * rng.normal(); // coincident
                }
                _ => {}
            }
            let placement = [Se3::new(rotation_z_to(&a0), v3(&mut rng)), Se3::new(r1, p1)];
            let c = internal_frames(&[a0, a1], &placement, &[None, Some(0)]);
            for (k, ck) in c.iter().enumerate() {
                let axis = [a0, a1][k];
                assert!(close((ck.rot * Vec3::z()).as_slice(), axis.as_slice()));
                assert!(ck.trans.cross(&axis).norm() < 1e-12, "origin off the axis");
            }
            let x1 = c[0].inverse() * placement[1] * c[1];
            assert!(Dh::from_se3(&x1).is_some(), "case {case}: {x1:?}");
        }
    }
}
#[cfg(test)]
mod reference_arms {
    /// Every joint but the root of the real arms gets a DH placement, so their crba takes the
    /// fast path (a regression here costs speed, not accuracy).
    #[test]
    fn real_arms_have_dh_placements_after_the_root() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/robots");
        for robot in ["panda_fixed_fingers", "ur5_robot", "kinova", "xarm7", "z1", "talos_left_arm"] {
            let m = crate::loaders::load_model(&format!("{dir}/{robot}.urdf")).unwrap();
            assert!(m.dh[0].is_none(), "{robot}: the root keeps a general placement");
            assert!(m.dh[1..].iter().all(Option::is_some), "{robot}: {:?}", m.dh);
            assert!(m.dh_chain, "{robot}");
        }
        // random chains (as in tests/invariants.rs) take it too, prismatic joints and every
        // special twist included
        use crate::random::{random_model, RandomModelOptions};
        let mut kinds = std::collections::HashSet::new();
        let mut with_prismatic = 0;
        for seed in 400..408 {
            let mut o = RandomModelOptions::everything(12, seed);
            o.tree = false;
            o.aligned_axes = seed % 2 == 0;
            let m = random_model(&o).unwrap();
            assert!(m.dh_chain, "seed {seed}");
            with_prismatic += usize::from(!m.revolute_only);
            kinds.extend(m.dh.iter().flatten().map(|d| format!("{:?}", d.twist)));
        }
        assert!(with_prismatic >= 4, "{with_prismatic} of 8 chains with a prismatic joint");
        // (the common normal is z × u, so sin α > 0 for skew axes: MinusHalfPi does not arise
        // from these frames, and is covered by the step tests above)
        for k in ["Zero", "HalfPi", "Pi", "General"] {
            assert!(kinds.contains(k), "no {k} twist among {kinds:?}");
        }
        // the Panda with its two fingers is a tree (the general path)
        let m = crate::loaders::load_model(&format!("{dir}/panda.urdf")).unwrap();
        assert!(!m.is_chain() && !m.dh_chain);
    }
}
