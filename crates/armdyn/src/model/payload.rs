//! Payloads: a rigid body (a tool, a part) attached to a frame of the arm, composed onto the body
//! of the joint that moves the frame by the parallel-axis theorem, and detached again exactly.
//!
//! ```text
//! payload in frame f:   m, c (m), I_c (kg·m², about c, axes of f)
//! in the joint frame:   I_j ← I_j + ʲX_f* I_payload   (Inertia::transformed: R Ī Rᵀ + 2 S(R h, t) + m S(t))
//! ```
//!
//! [`Model::with_payload`] keeps what it replaced, so [`Model::without_payload`] restores the
//! model bit for bit (a subtraction would not: `(a + b) − b ≠ a` in floating point).

use super::dofs::singular_joint_warnings;
use super::{check_inertial, Inertial, Model};
use crate::error::{AlgorithmError, Error, ModelError, PayloadError, Result};
use crate::spatial::{Inertia, Mat3, Se3, Vec3};

/// A payload attached by [`Model::with_payload`].
#[derive(Clone, Debug, PartialEq)]
pub struct Payload {
    /// The frame it is attached to (a link, a fixed joint or a joint, as named).
    pub frame: String,
    /// The moving joint whose body carries it.
    pub joint: usize,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the frame (m).
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, in the frame's axes (kg·m²).
    pub inertia: Mat3,
    /// The payload as a spatial inertia in the joint's frame: what was added to the body.
    pub in_joint_frame: Inertia,
    /// The body, its internal-frame inertia and the model's warnings before it was attached.
    before: (Inertia, Inertia, Vec<String>),
}

impl Model {
    /// The joint that moves the frame `frame` (a link, a fixed joint or a moving joint) and the
    /// frame's pose in that joint's frame.
    ///
    /// # Errors
    /// [`AlgorithmError::UnknownFrame`] for a name that is neither a frame nor a joint;
    /// [`PayloadError::FrameOnBase`] for a frame fixed to the base.
    pub fn moving_frame(&self, frame: &str) -> Result<(usize, Se3)> {
        if let Some(f) = self.frame_index(frame) {
            let fr = &self.frames()[f];
            return match fr.joint {
                Some(j) => Ok((j, fr.placement)),
                None => Err(PayloadError::FrameOnBase { frame: frame.into() }.into()),
            };
        }
        match self.joint_index(frame) {
            Some(j) => Ok((j, Se3::identity())),
            None => Err(AlgorithmError::UnknownFrame { name: frame.into() }.into()),
        }
    }

    /// Returns a copy carrying a payload rigidly attached to `frame` (a link, a fixed joint or a
    /// joint): `mass` (kg, ≥ 0) with its centre of mass at `com` and rotational inertia
    /// `inertia` about that centre, both in the frame's axes. The payload is added to the body of
    /// the joint that moves the frame by the parallel-axis theorem (see the module docs);
    /// [`Model::payloads`] lists it and [`Model::without_payload`] takes it off again.
    ///
    /// # Errors
    /// [`AlgorithmError::UnknownFrame`], [`PayloadError::FrameOnBase`], [`PayloadError::Mass`] (negative
    /// or not finite), [`PayloadError::Inertia`] (a non-finite centre of mass, an inertia that is
    /// not symmetric positive semi-definite or breaks the triangle inequality).
    ///
    /// ```
    /// use armdyn::spatial::{Mat3, Vec3};
    /// let arm = armdyn::load_model("ur5").unwrap();
    /// let tool = Mat3::from_diagonal(&Vec3::new(2e-3, 2e-3, 1e-3));
    /// let loaded = arm.clone().with_payload("tool0", 1.5, Vec3::new(0.02, 0.0, 0.05), tool).unwrap();
    /// assert!((loaded.total_mass() - arm.total_mass() - 1.5).abs() < 1e-12);
    /// let back = loaded.without_payload();
    /// assert_eq!(back.joints(), arm.joints());
    /// ```
    pub fn with_payload(mut self, frame: &str, mass: f64, com: Vec3, inertia: Mat3) -> Result<Model> {
        let (joint, placement) = self.moving_frame(frame)?;
        if !mass.is_finite() || mass < 0.0 {
            return Err(PayloadError::Mass { frame: frame.into(), mass }.into());
        }
        if let Err(e) = check_inertial(frame, &Inertial { mass, com, inertia }) {
            return Err(match e {
                Error::Model(m) => match *m {
                    ModelError::Inertia { problem, .. } => {
                        PayloadError::Inertia { frame: frame.into(), problem }.into()
                    }
                    other => other.into(),
                },
                other => other,
            });
        }
        let in_joint_frame = Inertia::from_com(mass, com, inertia).transformed(&placement);
        let dof = self.body_dof(joint);
        let before = (self.joints[joint].body, self.inertia[dof], self.warnings.clone());
        let body = self.joints[joint].body + in_joint_frame;
        self.joints[joint].body = body;
        self.inertia[dof] = body.transformed(&self.internal[dof].inverse());
        self.warnings = singular_joint_warnings(&self);
        self.payloads.push(Payload {
            frame: frame.into(),
            joint,
            mass,
            com,
            inertia,
            in_joint_frame,
            before,
        });
        Ok(self)
    }

    /// The payloads attached by [`Model::with_payload`], in the order they were attached.
    pub fn payloads(&self) -> &[Payload] {
        &self.payloads
    }

    /// Returns a copy without any payload: every body, and the warnings, exactly as they were
    /// before the first [`Model::with_payload`] (bit for bit). A model without payloads is
    /// returned as it is. ([`Model::with_bodies`] forgets the payloads: the bodies it sets
    /// include them.)
    pub fn without_payload(mut self) -> Model {
        while let Some(p) = self.payloads.pop() {
            let (body, inertia, warnings) = p.before;
            self.joints[p.joint].body = body;
            let dof = self.body_dof(p.joint);
            self.inertia[dof] = inertia;
            self.warnings = warnings;
        }
        self
    }
}
