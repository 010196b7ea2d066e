//! The algebra: polynomials in sᵢ = sin qᵢ, cᵢ = cos qᵢ (revolute joints), qᵢ (prismatic
//! joints), q̇ᵢ, q̈ᵢ, sign(q̇ᵢ) and named parameters, with f64 coefficients.
//!
//! # Canonical form
//! A polynomial is a sum of monomials with nonzero coefficients, each monomial a vector of
//! exponents, one per variable. The identity sᵢ² + cᵢ² = 1 is applied on every product:
//!
//! ```text
//! cᵢᵏ = cᵢᵏ⁻² (1 − sᵢ²)      for k ≥ 2
//! ```
//! so that no monomial holds cᵢ to a power above one. Polynomials in (sᵢ, cᵢ) modulo
//! sᵢ² + cᵢ² − 1 have exactly one such representation (the monomials sᵢᵃ and sᵢᵃ cᵢ are a basis of
//! the quotient ring), so two expressions are equal exactly when their canonical forms are.
//!
//! # Coefficients
//! Coefficients are `f64`. The built-in planar arms' closed forms have small integer and
//! half-integer coefficients, which f64 holds and combines exactly. With numeric parameters
//! folded in, a coefficient that cancels to within 1e-13 of the size of the terms that made it
//! (the rounding error of the sum) is dropped as zero: `cos(π/2)` noise does not survive.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::error::{Result, SymbolicError};

/// The most terms one polynomial may hold; past it the expansion is refused.
pub const MAX_TERMS: usize = 200_000;
/// The most term products one multiplication may form (|a|·|b|); past it it is refused.
pub const MAX_PRODUCTS: usize = 20_000_000;
/// Relative size under which a cancelled coefficient counts as zero (see the module docs).
const CANCEL: f64 = 1e-13;

/// A variable of the algebra.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Var {
    /// sᵢ = sin qᵢ (0-based joint index).
    Sin(usize),
    /// cᵢ = cos qᵢ.
    Cos(usize),
    /// qᵢ of a prismatic joint.
    Q(usize),
    /// q̇ᵢ.
    Qd(usize),
    /// q̈ᵢ.
    Qdd(usize),
    /// sign(q̇ᵢ) (Coulomb friction).
    Sign(usize),
    /// A named parameter (index into the parameter list).
    Param(usize),
}

/// Slots per joint in an exponent vector: s, c, q, q̇, q̈, sign.
const PER_JOINT: usize = 6;

/// The most work one derivation ([`super::closed_form`]) may spend, in term operations (term
/// products of multiplications, terms of sums and derivatives) times the length of a monomial
/// (6 per joint plus the parameters): some seconds on one core. Past it, or past
/// [`MAX_SECONDS`], the derivation is refused. The Panda's full M, C, g, τ take 4 % of it.
pub const MAX_WORK: u64 = 1_000_000_000;
/// The longest one derivation may run, in seconds, whatever its work count.
pub const MAX_SECONDS: u64 = 30;

thread_local! {
    /// The term operations left to the derivation running on this thread (`None`: no limit).
    static WORK_LEFT: std::cell::Cell<Option<u64>> = const { std::cell::Cell::new(None) };
    /// When the derivation running on this thread started.
    static WORK_START: std::cell::Cell<Option<std::time::Instant>> = const { std::cell::Cell::new(None) };
}

/// Spends `ops` term operations on monomials of `width` slots of the running derivation's budget.
fn spend(ops: usize, width: usize) -> Result<()> {
    let cost = (ops as u64).saturating_mul(width.max(1) as u64);
    let late = WORK_START.with(|t| t.get()).is_some_and(|t| t.elapsed().as_secs() >= MAX_SECONDS);
    WORK_LEFT.with(|w| match w.get() {
        None => Ok(()),
        Some(left) if left >= cost && !late => {
            w.set(Some(left - cost));
            Ok(())
        }
        Some(_) => Err(SymbolicError::TooMuchWork { limit: MAX_WORK, seconds: MAX_SECONDS }.into()),
    })
}

/// Limits the work of the polynomial operations on this thread to [`MAX_WORK`] while it lives.
pub struct WorkBudget(Option<u64>);

impl WorkBudget {
    /// Starts a budget of [`MAX_WORK`] (nested budgets keep the outer one).
    pub fn start() -> Self {
        let outer = WORK_LEFT.with(|w| w.get());
        if outer.is_none() {
            WORK_LEFT.with(|w| w.set(Some(MAX_WORK)));
            WORK_START.with(|t| t.set(Some(std::time::Instant::now())));
        }
        WorkBudget(outer)
    }
}

impl Drop for WorkBudget {
    fn drop(&mut self) {
        if self.0.is_none() {
            WORK_LEFT.with(|w| w.set(None));
            WORK_START.with(|t| t.set(None));
        }
    }
}

/// The variables of one model: n joints and the parameter names.
#[derive(Clone, Debug, PartialEq)]
pub struct Ring {
    /// Number of joints.
    pub n: usize,
    /// Parameter names, in order.
    pub params: Vec<String>,
}

impl Ring {
    /// The ring of `n` joints with the parameters `params`.
    pub fn new(n: usize, params: Vec<String>) -> Self {
        Ring { n, params }
    }
    /// The number of exponent slots.
    pub fn len(&self) -> usize {
        PER_JOINT * self.n + self.params.len()
    }
    /// Whether the ring has no variables.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The slot of `v`.
    pub(crate) fn slot(&self, v: Var) -> usize {
        match v {
            Var::Sin(i) => PER_JOINT * i,
            Var::Cos(i) => PER_JOINT * i + 1,
            Var::Q(i) => PER_JOINT * i + 2,
            Var::Qd(i) => PER_JOINT * i + 3,
            Var::Qdd(i) => PER_JOINT * i + 4,
            Var::Sign(i) => PER_JOINT * i + 5,
            Var::Param(k) => PER_JOINT * self.n + k,
        }
    }
    /// The variable of slot `k`.
    pub fn var(&self, k: usize) -> Var {
        if k >= PER_JOINT * self.n {
            return Var::Param(k - PER_JOINT * self.n);
        }
        let i = k / PER_JOINT;
        match k % PER_JOINT {
            0 => Var::Sin(i),
            1 => Var::Cos(i),
            2 => Var::Q(i),
            3 => Var::Qd(i),
            4 => Var::Qdd(i),
            _ => Var::Sign(i),
        }
    }
    /// The index of the parameter `name`.
    pub(crate) fn param(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p == name)
    }
}

/// A monomial: one exponent per slot of its [`Ring`].
pub type Mono = Box<[u8]>;

/// A fast hasher for exponent vectors (FNV-1a over the bytes).
#[derive(Default)]
pub struct Fnv(u64);

impl Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        let mut h = if self.0 == 0 { 0xcbf2_9ce4_8422_2325 } else { self.0 };
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        self.0 = h;
    }
}

/// A hash map keyed by monomials.
pub type MonoMap<V> = HashMap<Mono, V, BuildHasherDefault<Fnv>>;

/// A polynomial in canonical form (see the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Poly {
    /// Monomial → coefficient, no zero coefficients, no cᵢ², every monomial of the ring's length.
    pub terms: MonoMap<f64>,
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Self {
        Self::default()
    }
    /// The constant `c`.
    pub fn constant(ring: &Ring, c: f64) -> Self {
        let mut p = Self::zero();
        if c != 0.0 {
            p.terms.insert(vec![0u8; ring.len()].into_boxed_slice(), c);
        }
        p
    }
    /// The variable `v`.
    pub fn var(ring: &Ring, v: Var) -> Self {
        let mut m = vec![0u8; ring.len()];
        m[ring.slot(v)] = 1;
        let mut p = Self::zero();
        p.terms.insert(m.into_boxed_slice(), 1.0);
        p
    }
    /// Whether the polynomial is zero.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }
    /// The number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }
    /// Whether there are no terms (the zero polynomial).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }
    /// The value, when the polynomial is a constant.
    pub(crate) fn as_constant(&self) -> Option<f64> {
        match self.terms.len() {
            0 => Some(0.0),
            1 => self.terms.iter().next().filter(|(m, _)| m.iter().all(|&e| e == 0)).map(|(_, &c)| c),
            _ => None,
        }
    }
    /// Whether variable slot `k` occurs in any term.
    pub(crate) fn depends_on_slot(&self, k: usize) -> bool {
        self.terms.keys().any(|m| m[k] > 0)
    }
    fn largest(&self) -> f64 {
        self.terms.values().fold(0.0, |a, c| a.max(c.abs()))
    }
    fn check(self, quantity: &'static str) -> Result<Self> {
        if self.terms.len() > MAX_TERMS {
            return Err(
                SymbolicError::TooManyTerms { quantity, terms: self.terms.len(), limit: MAX_TERMS }.into()
            );
        }
        Ok(self)
    }
    fn drop_cancelled(&mut self, scale: f64) {
        let tiny = CANCEL * scale;
        self.terms.retain(|_, c| c.abs() > tiny);
    }

    /// `a + k b`.
    pub(crate) fn add_scaled(&self, b: &Poly, k: f64) -> Result<Poly> {
        let width = self.terms.keys().chain(b.terms.keys()).next().map_or(1, |m| m.len());
        spend(self.len() + b.len(), width)?;
        let mut out = self.clone();
        for (m, c) in &b.terms {
            *out.terms.entry(m.clone()).or_insert(0.0) += k * c;
        }
        out.drop_cancelled(self.largest().max(k.abs() * b.largest()));
        out.check("a sum")
    }
    /// `a + b`.
    pub fn add(&self, b: &Poly) -> Result<Poly> {
        self.add_scaled(b, 1.0)
    }
    /// `a − b`.
    pub(crate) fn sub(&self, b: &Poly) -> Result<Poly> {
        self.add_scaled(b, -1.0)
    }
    /// `k a`.
    pub fn scale(&self, k: f64) -> Poly {
        if k == 0.0 {
            return Poly::zero();
        }
        Poly { terms: self.terms.iter().map(|(m, c)| (m.clone(), k * c)).collect() }
    }
    /// `a b`, reduced by sᵢ² + cᵢ² = 1.
    ///
    /// # Errors
    /// [`SymbolicError::TooManyTerms`] past [`MAX_PRODUCTS`] products or [`MAX_TERMS`] terms.
    pub(crate) fn mul(&self, b: &Poly, ring: &Ring) -> Result<Poly> {
        if self.is_zero() || b.is_zero() {
            return Ok(Poly::zero());
        }
        let pairs = self.len().saturating_mul(b.len());
        if pairs > MAX_PRODUCTS {
            return Err(SymbolicError::TooManyTerms {
                quantity: "a product",
                terms: pairs,
                limit: MAX_PRODUCTS,
            }
            .into());
        }
        spend(pairs, ring.len())?;
        let mut out = Poly::zero();
        let mut e = vec![0u8; ring.len()];
        for (ma, ca) in &self.terms {
            for (mb, cb) in &b.terms {
                for k in 0..e.len() {
                    e[k] = ma[k].saturating_add(mb[k]);
                }
                accumulate_reduced(ring, &mut e, ca * cb, &mut out.terms);
            }
        }
        out.drop_cancelled(self.largest() * b.largest());
        out.check("a product")
    }

    /// ∂/∂qᵢ: `∂sᵢ/∂qᵢ = cᵢ`, `∂cᵢ/∂qᵢ = −sᵢ` (revolute), `∂qᵢ/∂qᵢ = 1` (prismatic).
    pub(crate) fn diff_q(&self, ring: &Ring, i: usize) -> Result<Poly> {
        spend(self.len(), ring.len())?;
        let (ks, kc, kq) = (ring.slot(Var::Sin(i)), ring.slot(Var::Cos(i)), ring.slot(Var::Q(i)));
        let mut out = Poly::zero();
        for (m, &c) in &self.terms {
            let (a, b, p) = (m[ks], m[kc], m[kq]);
            if a > 0 {
                // ∂(sᵃ cᵇ)/∂q ∋ a sᵃ⁻¹ cᵇ⁺¹
                let mut e = m.to_vec();
                e[ks] -= 1;
                e[kc] += 1;
                accumulate_reduced(ring, &mut e, c * f64::from(a), &mut out.terms);
            }
            if b > 0 {
                // ∂(sᵃ cᵇ)/∂q ∋ −b sᵃ⁺¹ cᵇ⁻¹
                let mut e = m.to_vec();
                e[kc] -= 1;
                e[ks] += 1;
                accumulate_reduced(ring, &mut e, -c * f64::from(b), &mut out.terms);
            }
            if p > 0 {
                let mut e = m.to_vec();
                e[kq] -= 1;
                accumulate_reduced(ring, &mut e, c * f64::from(p), &mut out.terms);
            }
        }
        out.drop_cancelled(self.largest());
        out.check("a derivative")
    }

    /// Substitutes the value of every variable: `values[slot]`.
    pub fn eval(&self, values: &[f64]) -> f64 {
        self.terms
            .iter()
            .map(|(m, c)| {
                m.iter()
                    .enumerate()
                    .filter(|(_, &e)| e > 0)
                    .fold(*c, |acc, (k, &e)| acc * values[k].powi(i32::from(e)))
            })
            .sum()
    }
}

/// Adds `coef · e` to `out`, rewriting cᵢᵏ (k ≥ 2) as cᵢᵏ⁻² − cᵢᵏ⁻² sᵢ² until no cᵢ² is left.
fn accumulate_reduced(ring: &Ring, e: &mut [u8], coef: f64, out: &mut MonoMap<f64>) {
    for i in 0..ring.n {
        let (ks, kc) = (ring.slot(Var::Sin(i)), ring.slot(Var::Cos(i)));
        if e[kc] >= 2 {
            e[kc] -= 2;
            let mut with_s = e.to_vec();
            with_s[ks] += 2;
            accumulate_reduced(ring, e, coef, out);
            accumulate_reduced(ring, &mut with_s, -coef, out);
            e[kc] += 2;
            return;
        }
    }
    *out.entry(e.to_vec().into_boxed_slice()).or_insert(0.0) += coef;
}

/// A 3-vector of polynomials.
pub type PVec = [Poly; 3];

/// A 3 × 3 matrix of polynomials, rows first.
pub type PMat = [[Poly; 3]; 3];

/// The constant vector `v`.
pub fn pvec_const(ring: &Ring, v: &nalgebra::Vector3<f64>) -> PVec {
    [Poly::constant(ring, v[0]), Poly::constant(ring, v[1]), Poly::constant(ring, v[2])]
}

/// `a · b`.
pub fn dot(a: &PVec, b: &PVec, ring: &Ring) -> Result<Poly> {
    let mut s = a[0].mul(&b[0], ring)?;
    s = s.add(&a[1].mul(&b[1], ring)?)?;
    s.add(&a[2].mul(&b[2], ring)?)
}

/// `a × b`.
pub fn cross(a: &PVec, b: &PVec, ring: &Ring) -> Result<PVec> {
    let comp = |i: usize, j: usize| -> Result<Poly> { a[i].mul(&b[j], ring)?.sub(&a[j].mul(&b[i], ring)?) };
    Ok([comp(1, 2)?, comp(2, 0)?, comp(0, 1)?])
}

/// `a + b`.
pub fn vadd(a: &PVec, b: &PVec) -> Result<PVec> {
    Ok([a[0].add(&b[0])?, a[1].add(&b[1])?, a[2].add(&b[2])?])
}

/// `a − b`.
pub fn vsub(a: &PVec, b: &PVec) -> Result<PVec> {
    Ok([a[0].sub(&b[0])?, a[1].sub(&b[1])?, a[2].sub(&b[2])?])
}

/// `A v`.
pub fn mat_vec(a: &PMat, v: &PVec, ring: &Ring) -> Result<PVec> {
    Ok([dot(&a[0], v, ring)?, dot(&a[1], v, ring)?, dot(&a[2], v, ring)?])
}

/// `A B`.
pub fn mat_mul(a: &PMat, b: &PMat, ring: &Ring) -> Result<PMat> {
    let col = |j: usize| [b[0][j].clone(), b[1][j].clone(), b[2][j].clone()];
    let mut out: PMat = Default::default();
    for j in 0..3 {
        let c = col(j);
        for i in 0..3 {
            out[i][j] = dot(&a[i], &c, ring)?;
        }
    }
    Ok(out)
}

/// `Aᵀ`.
pub fn transpose(a: &PMat) -> PMat {
    let mut out: PMat = Default::default();
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[j][i].clone();
        }
    }
    out
}
