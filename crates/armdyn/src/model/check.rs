//! The one input check of the algorithms: lengths (nq for configurations, nv for velocity-sized
//! vectors, one entry per joint for per-joint slices), unit quaternions, finiteness and handles,
//! each failure naming the argument and the joint.

use super::{Model, UNIT_TOLERANCE};
use crate::error::AlgorithmError;
use crate::scalar::Real;

impl Model {
    /// The one entry check of an algorithm's inputs: the configuration `q` has length nq and
    /// finite entries (and unit quaternions, see [`UNIT_TOLERANCE`]), the velocity-sized vectors
    /// `vectors` (`("qd", qd)`, …) have length nv and finite entries. The first failure is
    /// returned, naming the argument (and for a bad entry its index, joint and value).
    #[inline]
    pub(crate) fn check_state<S: Real>(
        &self,
        q: &[S],
        vectors: &[(&'static str, &[S])],
    ) -> std::result::Result<(), AlgorithmError> {
        self.check_configuration("q", q)?;
        self.check_vectors(vectors)
    }

    /// [`Model::check_state`] for velocity-sized vectors only.
    #[inline]
    pub(crate) fn check_vectors<S: Real>(
        &self,
        vectors: &[(&'static str, &[S])],
    ) -> std::result::Result<(), AlgorithmError> {
        vectors.iter().try_for_each(|(arg, x)| self.check_vector(arg, x))
    }

    /// Checks that an argument with an entry per velocity coordinate (`prescribed`, a
    /// workspace's columns) has length nv: [`AlgorithmError::Dimension`] naming it otherwise.
    #[inline]
    pub(crate) fn check_len(&self, arg: &'static str, got: usize) -> std::result::Result<(), AlgorithmError> {
        check_count(arg, self.nv(), got, dimension)
    }

    /// Checks that a per-joint term (springs, gravity compensation, actuator force ranges: one
    /// entry per joint of the full tree, coupled and multi-dof joints included) has one entry per
    /// joint (nv_full on a one-axis model, nv without coupled joints):
    /// [`AlgorithmError::Dimension`] naming it otherwise.
    pub(crate) fn check_full_len(
        &self,
        arg: &'static str,
        got: usize,
    ) -> std::result::Result<(), AlgorithmError> {
        check_count(arg, self.joints.len(), got, dimension)
    }

    /// Refuses joint `j` of several degrees of freedom for `what` (a per-joint term that acts on
    /// one-axis joints only: an actuator, a spring).
    pub(crate) fn require_one_axis_joint(
        &self,
        j: usize,
        what: &'static str,
    ) -> std::result::Result<(), AlgorithmError> {
        let joint = &self.joints[j];
        if joint.kind.is_one_axis() {
            Ok(())
        } else {
            Err(AlgorithmError::Unsupported {
                module: what,
                joint: joint.name.clone(),
                kind: joint.kind.as_str(),
            })
        }
    }

    /// Checks that a per-joint slice (friction, armature, bodies: one entry per joint, whatever
    /// its degrees of freedom) has one entry per joint.
    pub(crate) fn check_joint_len(
        &self,
        arg: &'static str,
        got: usize,
    ) -> std::result::Result<(), AlgorithmError> {
        check_count(arg, self.joints.len(), got, |arg, expected, got| AlgorithmError::JointCount {
            arg,
            expected,
            got,
        })
    }

    /// Checks that `i` is one of this model's joint indices.
    pub(crate) fn check_joint(&self, i: usize) -> std::result::Result<(), AlgorithmError> {
        check_handle("joint", i, self.joints.len())
    }

    /// Checks that `f` is one of this model's frame indices.
    pub(crate) fn check_frame(&self, f: usize) -> std::result::Result<(), AlgorithmError> {
        check_handle("frame", f, self.frames.len())
    }

    /// A configuration: length nq, finite entries, unit quaternions (and planar (cos, sin)).
    pub(crate) fn check_configuration<S: Real>(
        &self,
        arg: &'static str,
        q: &[S],
    ) -> std::result::Result<(), AlgorithmError> {
        if self.one_axis {
            return self.check_vector(arg, q);
        }
        if q.len() != self.nq() {
            return Err(AlgorithmError::ConfigurationDimension {
                arg,
                expected: self.nq(),
                nv: self.nv(),
                got: q.len(),
            });
        }
        self.check_finite(arg, q, &self.q_joint)?;
        for j in self.joints.iter() {
            let Some((at, len)) = j.kind.unit_part() else { continue };
            let part = &q[j.idx_q + at..j.idx_q + at + len];
            let norm2 = part.iter().fold(S::zero(), |a, x| a + *x * *x);
            // (q is finite here: no NaN to compare)
            let off = |n2: f64, _: f64| (n2.sqrt() - 1.0).abs() > UNIT_TOLERANCE;
            if norm2.any_lane(norm2, off) {
                let norm =
                    (0..S::LANES).map(|l| norm2.lane(l).sqrt()).find(|n| (n - 1.0).abs() > UNIT_TOLERANCE);
                return Err(AlgorithmError::NotUnit {
                    arg,
                    index: j.idx_q + at,
                    joint: j.name.clone(),
                    norm: norm.unwrap_or(f64::NAN),
                });
            }
        }
        Ok(())
    }

    /// One input vector: length nv, finite entries.
    pub(crate) fn check_vector<S: Real>(
        &self,
        arg: &'static str,
        x: &[S],
    ) -> std::result::Result<(), AlgorithmError> {
        if x.len() != self.nv() {
            return Err(AlgorithmError::Dimension { arg, expected: self.nv(), got: x.len() });
        }
        self.check_finite(arg, x, &self.dof_joint)
    }

    /// Finite entries; entry k belongs to joint `joint_of[k]`.
    pub(crate) fn check_finite<S: Real>(
        &self,
        arg: &'static str,
        x: &[S],
        joint_of: &[usize],
    ) -> std::result::Result<(), AlgorithmError> {
        let not_finite = |v: f64, _: f64| !v.is_finite();
        if x.iter().any(|v| v.any_lane(*v, not_finite)) {
            for (k, v) in x.iter().enumerate() {
                if let Some(value) = (0..S::LANES).map(|l| v.lane(l)).find(|v| !v.is_finite()) {
                    let joint = self.joints[joint_of[k]].name.clone();
                    return Err(AlgorithmError::NonFinite { arg, index: k, joint, value });
                }
            }
        }
        Ok(())
    }
}

/// Checks that a `kind` handle (`"joint"`, `"frame"`) `index` is below the model's `count`.
#[inline]
fn check_handle(kind: &'static str, index: usize, count: usize) -> std::result::Result<(), AlgorithmError> {
    if index < count {
        Ok(())
    } else {
        Err(AlgorithmError::Handle { kind, index, count })
    }
}

/// `Ok` when an argument has the `expected` number of entries, else the error `mismatch` makes
/// of (arg, expected, got): the one length comparison of [`Model::check_len`],
/// [`Model::check_full_len`] and [`Model::check_joint_len`].
#[inline]
fn check_count(
    arg: &'static str,
    expected: usize,
    got: usize,
    mismatch: fn(&'static str, usize, usize) -> AlgorithmError,
) -> std::result::Result<(), AlgorithmError> {
    if got == expected {
        Ok(())
    } else {
        Err(mismatch(arg, expected, got))
    }
}

/// [`AlgorithmError::Dimension`] of (arg, expected, got).
fn dimension(arg: &'static str, expected: usize, got: usize) -> AlgorithmError {
    AlgorithmError::Dimension { arg, expected, got }
}
