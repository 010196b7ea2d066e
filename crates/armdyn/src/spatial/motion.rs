//! Spatial motion `[ω; v]` and force `[n; f]` vectors, and their cross products.

use super::{cross, dot, V3};
use crate::scalar::Real;

/// A spatial motion vector `[ω; v]` (angular velocity, linear velocity of the frame origin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<S: Real = f64> {
    /// Angular part ω.
    pub w: V3<S>,
    /// Linear part v (velocity of the point at the frame origin).
    pub v: V3<S>,
}

/// A spatial force vector `[n; f]` (moment about the frame origin, force).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<S: Real = f64> {
    /// Moment n about the frame origin.
    pub n: V3<S>,
    /// Linear force f.
    pub f: V3<S>,
}

/// `Default` (zero), `+`, `−` and the product by a scalar of the spatial vector `$t { $a, $b }`,
/// part by part.
macro_rules! vector_ops {
    ($t:ident { $a:ident, $b:ident }) => {
        impl<S: Real> Default for $t<S> {
            fn default() -> Self {
                Self::zero()
            }
        }
        impl<S: Real> std::ops::Add for $t<S> {
            type Output = $t<S>;
            #[inline(always)]
            fn add(self, o: $t<S>) -> $t<S> {
                $t { $a: self.$a + o.$a, $b: self.$b + o.$b }
            }
        }
        impl<S: Real> std::ops::Sub for $t<S> {
            type Output = $t<S>;
            #[inline(always)]
            fn sub(self, o: $t<S>) -> $t<S> {
                $t { $a: self.$a - o.$a, $b: self.$b - o.$b }
            }
        }
        impl<S: Real> std::ops::Mul<S> for $t<S> {
            type Output = $t<S>;
            #[inline(always)]
            fn mul(self, s: S) -> $t<S> {
                $t { $a: self.$a * s, $b: self.$b * s }
            }
        }
    };
}

vector_ops!(Motion { w, v });
vector_ops!(Force { n, f });

impl<S: Real> Motion<S> {
    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Self { w: V3::zeros(), v: V3::zeros() }
    }
    /// Builds `[w; v]`.
    #[inline(always)]
    pub fn new(w: V3<S>, v: V3<S>) -> Self {
        Self { w, v }
    }
    /// Motion cross product `self ×ₘ m` (Featherstone's `crm(self) * m`).
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion<S>) -> Motion<S> {
        Motion { w: cross(&self.w, &m.w), v: cross(&self.w, &m.v) + cross(&self.v, &m.w) }
    }
    /// Force cross product `self ×* f` (Featherstone's `crf(self) * f = −crm(self)ᵀ f`).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force<S>) -> Force<S> {
        Force { n: cross(&self.w, &f.n) + cross(&self.v, &f.f), f: cross(&self.w, &f.f) }
    }
    /// Power pairing `m · f = ω·n + v·f` (frame invariant).
    #[inline(always)]
    pub fn dot(&self, f: &Force<S>) -> S {
        dot(&self.w, &f.n) + dot(&self.v, &f.f)
    }
    /// The six entries, angular first.
    pub fn to_array(&self) -> [S; 6] {
        [self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z]
    }
}

impl Motion {
    /// A motion of f64 lifted into `S` (a constant: zero derivative part).
    #[inline(always)]
    pub fn lift<S: Real>(&self) -> Motion<S> {
        Motion { w: crate::scalar::lift3(&self.w), v: crate::scalar::lift3(&self.v) }
    }
}

impl<S: Real> Force<S> {
    /// The zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Self { n: V3::zeros(), f: V3::zeros() }
    }
    /// Builds `[n; f]`.
    #[inline(always)]
    pub fn new(n: V3<S>, f: V3<S>) -> Self {
        Self { n, f }
    }
    /// The six entries, angular (moment) first.
    pub fn to_array(&self) -> [S; 6] {
        [self.n.x, self.n.y, self.n.z, self.f.x, self.f.y, self.f.z]
    }
}
impl<S: Real> std::ops::AddAssign for Force<S> {
    #[inline(always)]
    fn add_assign(&mut self, o: Force<S>) {
        self.n += o.n;
        self.f += o.f;
    }
}
