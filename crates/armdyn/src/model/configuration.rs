//! The configuration manifold of a model (Pinocchio `liegroup` algorithms: `integrate`,
//! `difference`, `interpolate`, `neutral`, `normalize`, `dIntegrate`): q ∈ Q, a product of one
//! space per joint (ℝ for one-axis joints, SO(3) for spherical, SE(3) for free-flyer, SE(2) for
//! planar joints), and its tangent vectors v ∈ ℝ^nv. The operations per joint kind live in
//! `joint::kind`.

use super::Model;
use crate::error::AlgorithmError;
use crate::joint::kind;
use nalgebra::DMatrix;

/// Which argument of `integrate(q, v)` a Jacobian is taken with respect to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegrateArgument {
    /// The configuration q (a tangent perturbation at q, carried to q ⊕ v).
    Configuration,
    /// The velocity v.
    Velocity,
}

impl Model {
    /// The neutral configuration (Pinocchio `neutral`): every one-axis joint at 0, every
    /// quaternion the identity (0, 0, 0, 1), every planar joint at (0, 0, 1, 0). Allocates.
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq()];
        for j in &self.joints {
            kind::neutral(j.kind, &mut q[j.idx_q..j.idx_q + j.kind.nq()]);
        }
        q
    }

    /// Computes `q ⊕ v` into `out` (length nq): the configuration reached from q by moving with
    /// velocity v for one unit of time (Pinocchio `integrate`). One-axis joints add; spherical,
    /// free-flyer and planar joints move by the exponential map in their own frame,
    /// `X_J ← X_J · Exp(v_j)` (for the free-flyer the SE(3) exponential, whose translation is
    /// coupled to the rotation). A new quaternion takes the sign closest to the old one.
    /// Allocates nothing.
    ///
    /// # Errors
    /// `q` (length nq, unit quaternions), `v` (length nv) or `out` (length nq) wrong, or not finite.
    pub fn integrate(&self, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<(), AlgorithmError> {
        self.check_state(q, &[("v", v)])?;
        self.check_out("out", out.len(), self.nq())?;
        self.integrate_unchecked(q, v, out);
        Ok(())
    }

    /// [`Model::integrate`] on checked inputs.
    pub(crate) fn integrate_unchecked(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        if self.one_axis {
            for ((o, q), v) in out.iter_mut().zip(q).zip(v) {
                *o = q + v;
            }
            return;
        }
        for j in &self.joints {
            let (iq, iv) = (j.idx_q..j.idx_q + j.kind.nq(), j.idx_v..j.idx_v + j.kind.nv());
            kind::integrate(j.kind, &q[iq.clone()], &v[iv], &mut out[iq]);
        }
    }

    /// Computes `q1 ⊖ q0` into `out` (length nv): the velocity v with `q0 ⊕ v = q1` (Pinocchio
    /// `difference`; rotations by the logarithm, the angle in [0, π]). Allocates nothing.
    ///
    /// # Errors
    /// `q0`, `q1` (length nq, unit quaternions) or `out` (length nv) wrong, or not finite.
    pub fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) -> Result<(), AlgorithmError> {
        self.check_configuration("q0", q0)?;
        self.check_configuration("q1", q1)?;
        self.check_out("out", out.len(), self.nv())?;
        self.difference_unchecked(q0, q1, out);
        Ok(())
    }

    /// [`Model::difference`] on checked inputs (allocates nothing).
    pub(crate) fn difference_unchecked(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) {
        for j in &self.joints {
            let (iq, iv) = (j.idx_q..j.idx_q + j.kind.nq(), j.idx_v..j.idx_v + j.kind.nv());
            kind::difference(j.kind, &q0[iq.clone()], &q1[iq], &mut out[iv]);
        }
    }

    /// Computes the configuration a fraction `u` of the way from q0 to q1 along the geodesic,
    /// `q0 ⊕ u (q1 ⊖ q0)`, into `out` (Pinocchio `interpolate`). Allocates.
    ///
    /// # Errors
    /// As [`Model::difference`], and `u` not finite.
    pub fn interpolate(&self, q0: &[f64], q1: &[f64], u: f64, out: &mut [f64]) -> Result<(), AlgorithmError> {
        let mut v = vec![0.0; self.nv()];
        self.difference(q0, q1, &mut v)?;
        if !u.is_finite() {
            return Err(AlgorithmError::NonFinite {
                arg: "u",
                index: 0,
                joint: self.joints[0].name.clone(),
                value: u,
            });
        }
        v.iter_mut().for_each(|x| *x *= u);
        self.check_out("out", out.len(), self.nq())?;
        self.integrate_unchecked(q0, &v, out);
        Ok(())
    }

    /// Divides every quaternion (and planar (cos θ, sin θ)) of `q` by its norm, in place
    /// (Pinocchio `normalize`); one-axis coordinates are untouched.
    ///
    /// # Errors
    /// `q` of length other than nq, not finite, or with a zero quaternion.
    pub fn normalize(&self, q: &mut [f64]) -> Result<(), AlgorithmError> {
        if q.len() != self.nq() {
            return Err(self.configuration_length("q", q.len()));
        }
        self.check_finite("q", q, &self.q_joint)?;
        for j in &self.joints {
            if !kind::normalize(j.kind, &mut q[j.idx_q..j.idx_q + j.kind.nq()]) {
                let index = j.idx_q + j.kind.unit_part().map_or(0, |p| p.0);
                return Err(AlgorithmError::NotUnit { arg: "q", index, joint: j.name.clone(), norm: 0.0 });
            }
        }
        Ok(())
    }

    /// Computes the Jacobian of `integrate(q, v)` in the tangent space (Pinocchio
    /// `dIntegrate`), nv × nv and block-diagonal by joint, into `out`: with respect to q, the
    /// map of a perturbation `q ⊕ δ` to the one at `q ⊕ v`; with respect to v, `d(q ⊕ (v + δ))`.
    /// For one-axis joints both are the identity. Allocates nothing once `out` is nv × nv.
    ///
    /// # Errors
    /// As [`Model::integrate`].
    pub fn integrate_jacobian(
        &self,
        q: &[f64],
        v: &[f64],
        argument: IntegrateArgument,
        out: &mut DMatrix<f64>,
    ) -> Result<(), AlgorithmError> {
        self.check_state(q, &[("v", v)])?;
        let n = self.nv();
        if out.nrows() != n || out.ncols() != n {
            *out = DMatrix::zeros(n, n);
        }
        self.integrate_jacobian_unchecked(v, argument, out);
        Ok(())
    }

    /// [`Model::integrate_jacobian`] on a checked v (length nv) into an nv × nv `out` (it does
    /// not depend on q). Allocates nothing.
    pub(crate) fn integrate_jacobian_unchecked(
        &self,
        v: &[f64],
        argument: IntegrateArgument,
        out: &mut DMatrix<f64>,
    ) {
        out.fill(0.0);
        let mut block = [0.0; 36];
        for j in &self.joints {
            let (k, nv) = (j.idx_v, j.kind.nv());
            let b = &mut block[..nv * nv];
            kind::integrate_jacobian(j.kind, &v[k..k + nv], argument == IntegrateArgument::Configuration, b);
            for r in 0..nv {
                for c in 0..nv {
                    out[(k + r, k + c)] = b[r * nv + c];
                }
            }
        }
    }

    /// The error of a configuration-sized argument of the wrong length.
    pub(crate) fn configuration_length(&self, arg: &'static str, got: usize) -> AlgorithmError {
        if self.one_axis {
            AlgorithmError::Dimension { arg, expected: self.nq(), got }
        } else {
            AlgorithmError::ConfigurationDimension { arg, expected: self.nq(), nv: self.nv(), got }
        }
    }

    /// An output buffer of length `expected`.
    fn check_out(&self, arg: &'static str, got: usize, expected: usize) -> Result<(), AlgorithmError> {
        match (got == expected, expected == self.nq() && expected != self.nv()) {
            (true, _) => Ok(()),
            (false, true) => Err(self.configuration_length(arg, got)),
            (false, false) => Err(AlgorithmError::Dimension { arg, expected, got }),
        }
    }
}
