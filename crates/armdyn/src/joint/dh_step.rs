//! The hot kernels of a DH-shaped joint placement: moving spatial vectors and inertias across
//! `Rx(α) · Tx(a) · Rz(φ) · Tz(d)` as four elementary steps (two planar rotations, two
//! axis-aligned shifts) instead of a general 3×3 rotation and a cross product (Featherstone 2008,
//! §4.2 and Table 4.2). Tested against the general transforms in `joint::tests`.

use crate::scalar::{lift3, Real};
use crate::spatial::{ArticulatedInertia, Force, Inertia, Motion, Se3, M3, V3};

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

/// A DH placement `Rx(α) Tx(a) Rz(φ) Tz(d)` at one joint position (φ, d include q).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DhX<S: Real = f64> {
    pub(super) ca: S,
    pub(super) sa: S,
    pub(super) twist: Twist,
    pub(super) cca: S,
    pub(super) ssa: S,
    pub(super) csa: S,
    pub(super) a: S,
    /// cos φ, sin φ
    pub(super) c: S,
    pub(super) s: S,
    pub(super) d: S,
}

/// `a b + c`, fused (one rounding, one instruction) where the CPU has FMA, else two operations.
/// The transforms below are chains of these; grouping them as written sets their latency.
#[inline(always)]
fn fma<S: Real>(a: S, b: S, c: S) -> S {
    a.mul_add(b, c)
}

/// `Rz(φ) v`
#[inline(always)]
fn rz<S: Real>(c: S, s: S, v: &V3<S>) -> V3<S> {
    V3::new(fma(c, v.x, -s * v.y), fma(s, v.x, c * v.y), v.z)
}
/// `Rz(φ)ᵀ v`
#[inline(always)]
fn rz_t<S: Real>(c: S, s: S, v: &V3<S>) -> V3<S> {
    V3::new(fma(c, v.x, s * v.y), fma(c, v.y, -s * v.x), v.z)
}
/// `Rx(α) v`
#[inline(always)]
fn rx<S: Real>(c: S, s: S, v: &V3<S>) -> V3<S> {
    V3::new(v.x, fma(c, v.y, -s * v.z), fma(s, v.y, c * v.z))
}
/// `Rx(α)ᵀ v`
#[inline(always)]
fn rx_t<S: Real>(c: S, s: S, v: &V3<S>) -> V3<S> {
    V3::new(v.x, fma(c, v.y, s * v.z), fma(c, v.z, -s * v.y))
}

impl<S: Real> DhX<S> {
    /// `Rx(α) v`
    #[inline(always)]
    fn rx(&self, v: &V3<S>) -> V3<S> {
        match self.twist {
            Twist::Zero => *v,
            Twist::HalfPi => V3::new(v.x, -v.z, v.y),
            Twist::MinusHalfPi => V3::new(v.x, v.z, -v.y),
            Twist::Pi => V3::new(v.x, -v.y, -v.z),
            Twist::General => rx(self.ca, self.sa, v),
        }
    }
    /// `Rx(α)ᵀ v`
    #[inline(always)]
    fn rx_t(&self, v: &V3<S>) -> V3<S> {
        match self.twist {
            Twist::Zero => *v,
            Twist::HalfPi => V3::new(v.x, v.z, -v.y),
            Twist::MinusHalfPi => V3::new(v.x, -v.z, v.y),
            Twist::Pi => V3::new(v.x, -v.y, -v.z),
            Twist::General => rx_t(self.ca, self.sa, v),
        }
    }

    /// The identity placement.
    pub(crate) fn identity() -> Self {
        let (o, l) = (S::zero(), S::one());
        DhX { ca: l, sa: o, twist: Twist::Zero, cca: l, ssa: o, csa: o, a: o, c: l, s: o, d: o }
    }

    /// The transform as a general `Se3` (`λ(i)_M_i`).
    #[inline]
    pub(crate) fn to_se3(self) -> Se3<S> {
        let (ca, sa, c, s) = (self.ca, self.sa, self.c, self.s);
        let rot = M3::new(c, -s, S::zero(), ca * s, ca * c, -sa, sa * s, sa * c, ca);
        Se3 { rot, trans: V3::new(self.a, -self.d * sa, self.d * ca) }
    }

    /// Rotates a free vector from the child frame into the parent frame, `R v`.
    #[inline(always)]
    pub(crate) fn rotate(&self, v: &V3<S>) -> V3<S> {
        self.rx(&rz(self.c, self.s, v))
    }

    /// The composition `0_M_λ · λ_M_i` (`parent` is `0_M_λ`): with p_k the columns of `0_R_λ`,
    /// `a₁ = cα p₁ + sα p₂`, `a₂ = cα p₂ − sα p₁`, `0_R_i = [c p₀ + s a₁, c a₁ − s p₀, a₂]` and
    /// `0_t_i = 0_t_λ + a p₀ + d a₂`.
    #[inline(always)]
    pub(crate) fn compose_onto(&self, parent: &Se3<S>) -> Se3<S> {
        let r = &parent.rot;
        let p0 = r.column(0).into_owned();
        let p1 = r.column(1).into_owned();
        let p2 = r.column(2).into_owned();
        // (a branch on the twist measured slower here than the four products)
        let a1 = p1 * self.ca + p2 * self.sa;
        let a2 = p2 * self.ca - p1 * self.sa;
        let r0 = p0 * self.c + a1 * self.s;
        let r1 = a1 * self.c - p0 * self.s;
        Se3 { rot: M3::from_columns(&[r0, r1, a2]), trans: parent.trans + p0 * self.a + a2 * self.d }
    }

    /// Rotates a free vector from the parent frame into the child frame, `Rᵀ v`.
    #[inline(always)]
    pub(crate) fn rotate_inv(&self, v: &V3<S>) -> V3<S> {
        rz_t(self.c, self.s, &self.rx_t(v))
    }

    /// The child origin in the parent frame, `(a, −d sα, d cα)`.
    #[inline(always)]
    pub(crate) fn translation(&self) -> V3<S> {
        V3::new(self.a, -self.d * self.sa, self.d * self.ca)
    }

    /// A force from the child frame into the parent frame (`λX*_i f`), step by step:
    /// `Tz(d)`: n += d e_z × f;  `Rz(φ)`;  `Tx(a)`: n += a e_x × f;  `Rx(α)`.
    #[inline(always)]
    pub(crate) fn act_force(&self, f: &Force<S>) -> Force<S> {
        let (d, a) = (self.d, self.a);
        let n = V3::new(f.n.x - d * f.f.y, f.n.y + d * f.f.x, f.n.z);
        let n = rz(self.c, self.s, &n);
        let ff = rz(self.c, self.s, &f.f);
        let n = V3::new(n.x, n.y - a * ff.z, n.z + a * ff.y);
        Force { n: self.rx(&n), f: self.rx(&ff) }
    }

    /// A motion from the parent frame into the child frame (`iX_λ v`), the steps of
    /// [`DhX::act_force`] undone in reverse order.
    #[inline(always)]
    pub(crate) fn inv_act_motion(&self, m: &Motion<S>) -> Motion<S> {
        let (d, a) = (self.d, self.a);
        let w = self.rx_t(&m.w);
        let v = self.rx_t(&m.v);
        let v = V3::new(v.x, v.y + a * w.z, v.z - a * w.y);
        let w = rz_t(self.c, self.s, &w);
        let v = rz_t(self.c, self.s, &v);
        Motion { v: V3::new(v.x + d * w.y, v.y - d * w.x, v.z), w }
    }

    /// A rigid-body inertia from the child frame into the parent frame (`λX*_i I iX_λ`):
    /// `h' = R h + m t`, `Ī' = R Ī Rᵀ + 2 S(R h, t) + m S(t)` (see [`Inertia::transformed`]),
    /// with `R = Rx(α) Rz(φ)` applied as two planar rotations and `t = (a, −d sα, d cα)`.
    #[inline(always)]
    pub(crate) fn act_inertia(&self, inertia: &Inertia<S>) -> Inertia<S> {
        self.act_inertia_plus(inertia, &Inertia::zero())
    }

    /// `plus + λX*_i I iX_λ` (see [`DhX::act_inertia`]): one step of a composite-inertia sweep,
    /// `I^c_λ = I_λ + λX*_i I^c_i iX_λ`.
    ///
    /// The sweep is a chain of these, so the rotation of Ī, the only part that waits for the
    /// previous step, is a few fused multiply-adds deep: the translation terms (h runs ahead of
    /// Ī) and `plus` are summed beside it and enter as the addends of its last products.
    #[inline(always)]
    pub(crate) fn act_inertia_plus(&self, inertia: &Inertia<S>, plus: &Inertia) -> Inertia<S> {
        let l = S::from_f64;
        let m = inertia.mass;
        let i = &inertia.i_o;
        let (xx, yy, zz) = (i[(0, 0)], i[(1, 1)], i[(2, 2)]);
        let (xy, xz, yz) = (i[(0, 1)], i[(0, 2)], i[(1, 2)]);
        // (h, and these terms from it, form a second chain beside Ī's: kept as short, with
        // everything that does not wait for R h summed first)
        let rh = self.rotate(&inertia.h);
        let t = self.translation();
        let mt = t * m;
        let h = rh + (lift3::<S>(&plus.h) + mt);
        let mass = l(plus.mass) + m;
        // u = plus + 2 S(R h, t) + m S(t): diagonal d − p_a t_a with d = p·t = 2 R h·t + m t·t,
        // p = 2 R h + m t; off-diagonal −(R h_a t_b + t_a R h_b + m t_a t_b)
        let two = S::from_f64(2.0);
        let p = rh * two + mt;
        let dd = fma(two, fma(rh.x, t.x, fma(rh.y, t.y, rh.z * t.z)), m * t.dot(&t));
        let j = &plus.i_o;
        let u00 = fma(-p.x, t.x, l(j[(0, 0)]) + dd);
        let u11 = fma(-p.y, t.y, l(j[(1, 1)]) + dd);
        let u22 = fma(-p.z, t.z, l(j[(2, 2)]) + dd);
        let u01 = fma(-rh.x, t.y, fma(-t.x, rh.y, l(j[(0, 1)]) - mt.x * t.y));
        let u02 = fma(-rh.x, t.z, fma(-t.x, rh.z, l(j[(0, 2)]) - mt.x * t.z));
        let u12 = fma(-rh.y, t.z, fma(-t.y, rh.z, l(j[(1, 2)]) - mt.y * t.z));
        // Rz(φ): the xy block turns by φ on both sides, (xz, yz) by φ once
        let (c, s) = (self.c, self.s);
        let (cc, ss, cs, cs2) = (c * c, s * s, c * s, two * c * s);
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
                let csa2 = two * csa;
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
        Inertia { mass, h, i_o: M3::new(xx2, xy2, xz2, xy2, yy2, yz2, xz2, yz2, zz2) }
    }
}

/// `R M Rᵀ` for a rotation by (c, s) in the plane of axes (p, q) (p → q), any 3×3 `M`.
#[inline(always)]
fn rotate_plane<S: Real>(m: &M3<S>, p: usize, q: usize, c: S, s: S) -> M3<S> {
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
fn shift_articulated<S: Real>(ia: &ArticulatedInertia<S>, t: S, k: usize) -> ArticulatedInertia<S> {
    // T M for T = t [e_k]×: with (p, q) the other two axes in cyclic order (k, p, q),
    // row p of T M is −t (row q of M), row q is t (row p of M), row k is zero.
    let (p, q) = ((k + 1) % 3, (k + 2) % 3);
    let half = S::from_f64(0.5);
    let (a, b, d) = (&ia.a, &ia.b, &ia.d);
    let mut b2 = *b;
    let mut c = *b;
    for j in 0..3 {
        b2[(p, j)] = fma(-t, d[(q, j)], b[(p, j)]);
        b2[(q, j)] = fma(t, d[(p, j)], b[(q, j)]);
        c[(p, j)] = fma(-half * t, d[(q, j)], b[(p, j)]);
        c[(q, j)] = fma(half * t, d[(p, j)], b[(q, j)]);
    }
    // G = T Cᵀ: G[p][j] = −t C[j][q], G[q][j] = t C[j][p], G[k][j] = 0;  A' = A + G + Gᵀ
    let g = |i: usize, j: usize| {
        if i == p {
            -t * c[(j, q)]
        } else if i == q {
            t * c[(j, p)]
        } else {
            S::zero()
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

impl<S: Real> DhX<S> {
    /// An articulated-body inertia from the child frame into the parent frame (`λX*_i I^a iX_λ`)
    /// by the four steps: shift by d along z, turn by φ about z, shift by a along x, turn by α
    /// about x (each block of a turn: `R M Rᵀ`; a shift: see `shift_articulated`).
    #[inline(always)]
    pub(crate) fn act_articulated(&self, ia: &ArticulatedInertia<S>) -> ArticulatedInertia<S> {
        let turn = |ia: &ArticulatedInertia<S>, p: usize, q: usize, c: S, s: S| ArticulatedInertia {
            a: rotate_plane(&ia.a, p, q, c, s),
            b: rotate_plane(&ia.b, p, q, c, s),
            d: rotate_plane(&ia.d, p, q, c, s),
        };
        let ia = shift_articulated(ia, self.d, 2);
        let ia = turn(&ia, 0, 1, self.c, self.s);
        let ia = shift_articulated(&ia, self.a, 0);
        // a special twist turns by a signed permutation of rows and columns y, z
        let sign = |negative: bool, x: S| if negative { -x } else { x };
        let perm = |m: &M3<S>, neg_y: bool, neg_z: bool, swap: bool| {
            // rows: y' = sign_y (swap ? z : y), z' = sign_z (swap ? y : z); then the same for columns
            let mut r = *m;
            for j in 0..3 {
                let (y, z) = if swap { (m[(2, j)], m[(1, j)]) } else { (m[(1, j)], m[(2, j)]) };
                r[(1, j)] = sign(neg_y, y);
                r[(2, j)] = sign(neg_z, z);
            }
            let mut out = r;
            for i in 0..3 {
                let (y, z) = if swap { (r[(i, 2)], r[(i, 1)]) } else { (r[(i, 1)], r[(i, 2)]) };
                out[(i, 1)] = sign(neg_y, y);
                out[(i, 2)] = sign(neg_z, z);
            }
            out
        };
        let turn_exact = |neg_y: bool, neg_z: bool, swap: bool| ArticulatedInertia {
            a: perm(&ia.a, neg_y, neg_z, swap),
            b: perm(&ia.b, neg_y, neg_z, swap),
            d: perm(&ia.d, neg_y, neg_z, swap),
        };
        match self.twist {
            Twist::Zero => ia,
            // Rx(π/2): y' = −z, z' = y
            Twist::HalfPi => turn_exact(true, false, true),
            // Rx(−π/2): y' = z, z' = −y
            Twist::MinusHalfPi => turn_exact(false, true, true),
            Twist::Pi => turn_exact(true, true, false),
            Twist::General => turn(&ia, 1, 2, self.ca, self.sa),
        }
    }
}
