//! The robot model: a constant description of a fixed-base kinematic tree, and its builder.
//!
//! A [`Model`] is built once by [`ModelBuilder`] from links and joints (the URDF view of a robot:
//! links carry inertia, joints connect a parent link to a child link). Building
//!
//! 1. checks the graph (unique names, existing links, one parent per link, one root, no loops),
//!    every axis and every inertia;
//! 2. orders the moving joints depth-first from the root, children in insertion (document) order,
//!    so that `parent[i] < i`;
//! 3. merges fixed joints: every link rigidly attached to a moving joint's child link adds its
//!    inertia, exactly transformed, to that joint's body; the root and everything fixed to it form
//!    the fixed base, which carries no dynamics;
//! 4. records a [`Frame`] for every link and every fixed joint.
//!
//! Internally each joint has its own frame, with z on the joint axis (so the algorithms see one
//! revolute and one prismatic joint type) and x along the common normal to its first child's axis
//! (so that placements take the Denavit–Hartenberg form, see the crate-private `dh` module). Everything public
//! (placements, inertias, poses, Jacobians) is expressed in the frames of the description.

use crate::error::{AlgorithmError, Error, Result};
use crate::joint::{internal_frames, Dh, DofRole, HeadModel, JointModel};
pub use crate::joint::{JointKind, UNIT_TOLERANCE};
use crate::spatial::{Inertia, Mat3, Se3, Vec3};

mod actuator;
mod build;
mod check;
mod configuration;
mod coupling;
mod dofs;
mod friction;
mod passive;
mod payload;
mod visual;
pub use actuator::{Actuator, Keyframe};
use build::check_coefficient;
pub(crate) use build::check_inertial_allowing;
pub use build::*;
pub use configuration::IntegrateArgument;
pub use coupling::Coupling;
pub(crate) use coupling::Reduction;
use dofs::singular_joint_warnings;
pub use friction::Friction;
pub(crate) use friction::{full_friction, FrictionCoefficients};
pub use passive::{GravityCompensation, JointSpring};
pub use payload::Payload;
pub use visual::*;

/// Position, velocity and effort limits of a joint (`None`: unlimited).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Limits {
    /// Lower position limit (rad or m).
    pub lower: Option<f64>,
    /// Upper position limit (rad or m).
    pub upper: Option<f64>,
    /// Velocity limit (rad/s or m/s).
    pub velocity: Option<f64>,
    /// Effort limit (N·m or N).
    pub effort: Option<f64>,
}

impl Limits {
    /// The position nearest to `q` within the position limits: `q` itself inside them (or
    /// without them), else the limit it passes.
    ///
    /// ```
    /// let limits = armdyn::model::Limits { lower: Some(1.0), ..Default::default() };
    /// assert_eq!((limits.clamp_position(0.5), limits.clamp_position(2.0)), (1.0, 2.0));
    /// ```
    pub fn clamp_position(&self, q: f64) -> f64 {
        let q = self.lower.map_or(q, |lo| lo.max(q));
        self.upper.map_or(q, |hi| hi.min(q))
    }
}

/// A link of a description: a name and an optional inertia (none = massless, as in URDF).
#[derive(Clone, Debug, PartialEq)]
pub struct LinkSpec {
    /// Unique link name.
    pub name: String,
    /// Mass (kg), centre of mass (m) and inertia about the centre of mass (kg·m²),
    /// all in the link frame.
    pub inertial: Option<Inertial>,
}

/// Mass properties of a link, in the link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m).
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, axes of the link frame (kg·m²).
    pub inertia: Mat3,
}

/// A joint of a description, connecting `parent` link to `child` link.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Unique joint name.
    pub name: String,
    /// Joint kind.
    pub kind: JointKind,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Pose of the joint (= child link) frame in the parent link frame at q = 0.
    pub origin: Se3,
    /// Joint axis in the joint frame (normalised at build; zero is an error for moving joints).
    pub axis: Vec3,
    /// Limits.
    pub limits: Limits,
    /// Viscous friction coefficient b (N·m·s/rad or N·s/m): τ_f = b q̇.
    pub damping: f64,
    /// Coulomb friction τ_c (N·m or N): τ_f = τ_c sign(q̇), or τ_c⁺ while q̇ > 0 when
    /// `friction_negative` is set.
    pub friction: f64,
    /// For direction-dependent Coulomb friction, the magnitude τ_c⁻ ≥ 0 while q̇ < 0
    /// (τ_f = −τ_c⁻; Corke's `Tc = [Tc⁺, Tc⁻]` with `Tc⁻ = −τ_c⁻`). `None`: symmetric, τ_c⁻ = τ_c.
    pub friction_negative: Option<f64>,
    /// Armature (reflected rotor inertia G² J_m), added to M's diagonal.
    pub armature: f64,
}

impl JointSpec {
    /// A joint of `kind` from `parent` to `child` about/along `axis`, at the identity origin,
    /// with no limits and no friction.
    pub fn new(name: &str, kind: JointKind, parent: &str, child: &str, axis: Vec3) -> Self {
        Self {
            name: name.into(),
            kind,
            parent: parent.into(),
            child: child.into(),
            origin: Se3::identity(),
            axis,
            limits: Limits::default(),
            damping: 0.0,
            friction: 0.0,
            friction_negative: None,
            armature: 0.0,
        }
    }
    /// Sets the origin (pose of the joint frame in the parent link frame).
    pub fn origin(mut self, origin: Se3) -> Self {
        self.origin = origin;
        self
    }
    /// Sets the position limits.
    pub fn position_limits(mut self, lower: f64, upper: f64) -> Self {
        self.limits.lower = Some(lower);
        self.limits.upper = Some(upper);
        self
    }
    /// Sets viscous friction b.
    pub fn damping(mut self, b: f64) -> Self {
        self.damping = b;
        self
    }
    /// Sets symmetric Coulomb friction τ_c: τ_f = τ_c sign(q̇).
    pub fn friction(mut self, tau_c: f64) -> Self {
        self.friction = tau_c;
        self.friction_negative = None;
        self
    }
    /// Sets direction-dependent Coulomb friction, as Corke's toolbox writes it: the torque is
    /// `tc_pos` (≥ 0) while q̇ > 0 and `tc_neg` (≤ 0) while q̇ < 0, zero at q̇ = 0.
    pub fn coulomb(mut self, tc_pos: f64, tc_neg: f64) -> Self {
        self.friction = tc_pos;
        self.friction_negative = Some(0.0 - tc_neg); // (not −tc_neg: no −0.0 for tc_neg = 0)
        self
    }
    /// Sets the armature.
    pub fn armature(mut self, armature: f64) -> Self {
        self.armature = armature;
        self
    }
}

/// A moving joint of a built [`Model`] with the body it carries.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Joint name.
    pub name: String,
    /// Revolute, continuous, prismatic, spherical, free-flyer or planar.
    pub kind: JointKind,
    /// Index of the parent moving joint (`None`: attached to the fixed base).
    pub parent: Option<usize>,
    /// Where the joint's coordinates start in q (`q[idx_q..idx_q + kind.nq()]`).
    pub idx_q: usize,
    /// Where the joint's rates start in q̇, q̈, τ and the rows of M (`idx_v..idx_v + kind.nv()`).
    pub idx_v: usize,
    /// Pose of this joint frame in the parent joint frame (or the world) at q = 0,
    /// with every fixed joint in between composed in.
    pub placement: Se3,
    /// Unit axis in this joint's frame (a planar joint's plane normal; unused by spherical and
    /// free-flyer joints).
    pub axis: Vec3,
    /// Limits (of a free-flyer's or planar joint's translations: each coordinate's bounds).
    pub limits: Limits,
    /// Viscous friction b (of each of the joint's degrees of freedom).
    pub damping: f64,
    /// Coulomb friction τ_c⁺ ≥ 0: the friction torque while q̇ > 0.
    pub friction: f64,
    /// Coulomb friction magnitude τ_c⁻ ≥ 0: the friction torque is −τ_c⁻ while q̇ < 0
    /// (equal to `friction` for symmetric friction).
    pub friction_negative: f64,
    /// Armature (of each of the joint's degrees of freedom).
    pub armature: f64,
    /// The combined inertia of every link rigidly attached to this joint, in this joint's frame.
    pub body: Inertia,
    /// The child link's name.
    pub link: String,
}

/// A named frame rigidly attached to a joint (or to the fixed base).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The link's or fixed joint's name.
    pub name: String,
    /// The moving joint it moves with (`None`: the fixed base / world).
    pub joint: Option<usize>,
    /// Its pose in that joint's frame (or in the world).
    pub placement: Se3,
}

/// Standard gravity used by default, as in Pinocchio, MuJoCo and Drake (m/s²).
pub const STANDARD_GRAVITY: f64 = 9.81;

/// A constant, validated robot model (fixed-base kinematic tree). `Send + Sync`; build with
/// [`ModelBuilder`], a loader or [`crate::builtin`], then create a [`crate::Data`] per thread.
#[derive(Clone, Debug)]
pub struct Model {
    /// A human name for the robot.
    pub name: String,
    joints: Vec<Joint>,
    frames: Vec<Frame>,
    gravity: Vec3,
    base_link: String,
    warnings: Vec<String>,
    /// The shapes a viewer draws, and the index in `frames` of each one's link.
    visuals: Vec<Visual>,
    visual_frames: Vec<usize>,
    /// The payloads attached by `with_payload`, with what they replaced.
    payloads: Vec<Payload>,
    // Derived, per degree of freedom (a one-axis joint is one; a multi-dof joint is several
    // consecutive ones, see `joint::DofRole`), in the internal frames whose z axis is the dof's axis.
    pub(crate) parent: Vec<Option<usize>>,
    /// Dof i's type and placement in its parent's internal frame, with its `jcalc`.
    pub(crate) jm: Vec<JointModel>,
    /// The motions of the multi-dof joints, kept by their head dofs.
    pub(crate) heads: Vec<HeadModel>,
    /// The joint of each dof.
    pub(crate) dof_joint: Vec<usize>,
    /// The joint of each configuration coordinate.
    pub(crate) q_joint: Vec<usize>,
    /// The number of configuration coordinates.
    pub(crate) nq: usize,
    /// Every joint has one axis (nq = nv, dofs = joints): the algorithms' fast path.
    pub(crate) one_axis: bool,
    /// The joints (not the dofs) form one serial chain.
    pub(crate) joint_chain: bool,
    /// A floating base and one-axis joints: a free-flyer root on dofs 0..6 (its body on dof 5),
    /// every other joint one-axis
    /// (the floating-base kernels' fast path, as `one_axis` is the fixed-base one).
    pub(crate) floating_one_axis: bool,
    /// Internal frame of dof i in the description's frame of its joint (z on the axis).
    pub(crate) internal: Vec<Se3>,
    pub(crate) inertia: Vec<Inertia>,
    pub(crate) armature: Vec<f64>,
    /// Joints `i..subtree_end[i]` form the subtree of joint i (depth-first numbering).
    pub(crate) subtree_end: Vec<usize>,
    /// The dofs form one serial chain of one-axis joints (the `Chain` instantiation).
    pub(crate) chain: bool,
    /// A chain whose every placement but the root's has a DH form.
    pub(crate) dh_chain: bool,
    /// Every joint is revolute.
    pub(crate) revolute_only: bool,
    /// Joint springs and gravity compensation (`passive`).
    pub(crate) passive: passive::Passive,
    /// Actuators and keyframes (`actuator`).
    pub(crate) actuation: actuator::Actuation,
    /// The coupled joints (`coupling`): `None` without.
    pub(crate) reduction: Option<Box<Reduction>>,
    /// Where each joint's coordinates and rates start in the full tree's q and q̇.
    pub(crate) joint_q_full: Vec<usize>,
    pub(crate) joint_v_full: Vec<usize>,
}

impl Model {
    /// Number of degrees of freedom: the length of q̇, q̈, τ and the size of M (a coupled joint
    /// has none of its own, see [`Model::couplings`] and [`Model::nv_full`]).
    #[inline]
    pub fn nv(&self) -> usize {
        self.reduction.as_deref().map_or(self.jm.len(), |r| r.nv)
    }
    /// Number of configuration coordinates: the length of q (nv, plus one per spherical or
    /// planar joint and per free-flyer, whose quaternion has four numbers for three rotations).
    #[inline]
    pub fn nq(&self) -> usize {
        self.reduction.as_deref().map_or(self.nq, |r| r.nq)
    }
    /// Whether every joint has one axis and one coordinate (revolute, continuous, prismatic), so
    /// that nq = nv and velocity index k is joint k.
    pub fn is_one_axis(&self) -> bool {
        self.one_axis
    }
    /// The first joint with more than one degree of freedom, if any: what a module that handles
    /// one-axis joints only names when it refuses the model.
    pub fn first_multi_dof_joint(&self) -> Option<&Joint> {
        self.joints.iter().find(|j| !j.kind.is_one_axis())
    }
    /// Refuses a model with a joint of several degrees of freedom, for `module`, which handles
    /// one-axis joints only.
    ///
    /// # Errors
    /// [`AlgorithmError::Unsupported`] naming the first such joint, its kind and `module`.
    pub fn require_one_axis(&self, module: &'static str) -> std::result::Result<(), AlgorithmError> {
        match self.first_multi_dof_joint() {
            None => Ok(()),
            Some(j) => {
                Err(AlgorithmError::Unsupported { module, joint: j.name.clone(), kind: j.kind.as_str() })
            }
        }
    }
    /// The moving joints, in model order (depth-first, `parent[i] < i`).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// The named frames (every link and fixed joint).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    /// Gravity acceleration in the world frame (m/s²), default `(0, 0, −9.81)`.
    pub fn gravity(&self) -> Vec3 {
        self.gravity
    }
    /// The root link's name.
    pub fn base_link(&self) -> &str {
        &self.base_link
    }
    /// Warnings found while building (e.g. a joint that moves no mass, so M is singular).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// The visual shapes of the links (what a viewer draws; no effect on the dynamics), in the
    /// order the description gives them.
    pub fn visuals(&self) -> &[Visual] {
        &self.visuals
    }
    /// The index in [`Model::frames`] of the frame of visual `k`'s link: the shape's pose in the
    /// world is `frame_placement(.., visual_frame(k)) · visuals()[k].origin`.
    ///
    /// # Panics
    /// If `k ≥ visuals().len()`.
    pub fn visual_frame(&self, k: usize) -> usize {
        self.visual_frames[k]
    }
    /// Index of the joint named `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
    /// Index of the frame named `name`.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }
    /// Total mass of the moving bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.body.mass).sum()
    }
    /// The joint names in model order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }
    /// Returns a copy with the friction coefficients replaced (`damping`, `friction` per joint;
    /// the Coulomb friction becomes symmetric).
    ///
    /// # Errors
    /// A slice of the wrong length (one entry per joint) or a negative or non-finite coefficient.
    pub fn with_friction(mut self, damping: &[f64], friction: &[f64]) -> Result<Self> {
        self.check_joint_len("damping", damping.len())?;
        self.check_joint_len("friction", friction.len())?;
        for (k, j) in self.joints.iter_mut().enumerate() {
            check_coefficient(&j.name, "damping", damping[k])?;
            check_coefficient(&j.name, "friction", friction[k])?;
            j.damping = damping[k];
            j.friction = friction[k];
            j.friction_negative = friction[k];
        }
        Ok(self)
    }
    /// Returns a copy with the armature (reflected rotor inertia `G² J_m`) of every joint replaced.
    ///
    /// # Errors
    /// A slice of the wrong length (one entry per joint) or a negative or non-finite entry.
    pub fn with_armature(mut self, armature: &[f64]) -> Result<Self> {
        self.check_joint_len("armature", armature.len())?;
        for (k, j) in self.joints.iter_mut().enumerate() {
            check_coefficient(&j.name, "armature", armature[k])?;
            j.armature = armature[k];
        }
        self.armature = self.dof_joint.iter().map(|&j| armature[j]).collect();
        self.warnings = singular_joint_warnings(&self);
        Ok(self)
    }
    /// Returns a copy with every moving body's inertia replaced (`bodies`, in the joint frames, as
    /// [`Joint::body`]) and, where given, the damping, the (symmetric) Coulomb friction and the
    /// armature of every joint: the model an identification describes.
    ///
    /// # Errors
    /// A slice of the wrong length, a body that is not physical (negative or non-finite mass, an
    /// inertia about the centre of mass that is not positive semi-definite or breaks the triangle
    /// inequality), or a negative or non-finite coefficient.
    pub fn with_bodies(
        mut self,
        bodies: &[Inertia],
        damping: Option<&[f64]>,
        friction: Option<&[f64]>,
        armature: Option<&[f64]>,
    ) -> Result<Self> {
        for (arg, len) in [
            ("bodies", Some(bodies.len())),
            ("damping", damping.map(<[f64]>::len)),
            ("friction", friction.map(<[f64]>::len)),
            ("armature", armature.map(<[f64]>::len)),
        ] {
            if let Some(len) = len {
                self.check_joint_len(arg, len)?;
            }
        }
        for (k, body) in bodies.iter().enumerate() {
            let inertial = Inertial { mass: body.mass, com: body.com(), inertia: body.inertia_com() };
            check_inertial(&self.joints[k].link, &inertial)?;
            self.joints[k].body = *body;
            let i = self.body_dof(k);
            self.inertia[i] = body.transformed(&self.internal[i].inverse());
        }
        self.payloads.clear();
        if let Some(d) = damping {
            for (k, j) in self.joints.iter_mut().enumerate() {
                check_coefficient(&j.name, "damping", d[k])?;
                j.damping = d[k];
            }
        }
        if let Some(f) = friction {
            for (k, j) in self.joints.iter_mut().enumerate() {
                check_coefficient(&j.name, "friction", f[k])?;
                (j.friction, j.friction_negative) = (f[k], f[k]);
            }
        }
        match armature {
            Some(a) => self.with_armature(a),
            None => {
                self.warnings = singular_joint_warnings(&self);
                Ok(self)
            }
        }
    }
    /// Whether velocity index (dof) `k` is an ancestor of (or equal to) dof `i`: whether a
    /// motion of dof k moves the body of dof i. (For one-axis models dofs are joints.)
    #[inline]
    pub fn is_ancestor(&self, k: usize, i: usize) -> bool {
        k <= i && i < self.subtree_end[k]
    }
    /// Whether the joints form one serial chain (`parent[i] = i − 1`).
    pub fn is_chain(&self) -> bool {
        self.joint_chain
    }
    /// The joint that velocity index (dof) `k` belongs to (with coupled joints: the independent
    /// joint whose rate q̇_k is).
    ///
    /// # Panics
    /// If `k ≥ nv`.
    pub fn joint_of_dof(&self, k: usize) -> usize {
        match self.reduction.as_deref() {
            None => self.dof_joint[k],
            Some(r) => r.v_joint[k],
        }
    }
    /// How many leading dofs are a free-flyer root's translations: 3 when dof 0 starts a
    /// free-flyer attached to the world (its linear velocity first, as Pinocchio's), else 0.
    /// Moving such a root along its own axes moves every body rigidly through the uniform
    /// gravity field, so no joint torque depends on those coordinates.
    #[inline]
    pub(crate) fn root_translations(&self) -> usize {
        match self.heads.first() {
            Some(h) if h.kind == JointKind::FreeFlyer && h.dof == 0 && self.parent[0].is_none() => 3,
            _ => 0,
        }
    }
    /// The dof that carries joint `j`'s body (its last degree of freedom).
    #[inline]
    pub(crate) fn body_dof(&self, j: usize) -> usize {
        self.joint_v_full[j] + self.joints[j].kind.nv() - 1
    }
    /// Whether any joint has viscous or Coulomb friction.
    pub fn has_friction(&self) -> bool {
        self.joints.iter().any(|j| j.damping != 0.0 || j.friction != 0.0 || j.friction_negative != 0.0)
    }
    /// World pose of dof i's joint's public frame from the dof's internal frame's pose.
    #[inline]
    pub(crate) fn public_pose(&self, i: usize, o_m_internal: &Se3) -> Se3 {
        *o_m_internal * self.internal[i].inverse()
    }
    /// Frame pose relative to its joint's body dof's internal frame.
    pub(crate) fn frame_in_internal(&self, f: &Frame) -> Se3 {
        match f.joint {
            Some(j) => self.internal[self.body_dof(j)].inverse() * f.placement,
            None => f.placement,
        }
    }
}
