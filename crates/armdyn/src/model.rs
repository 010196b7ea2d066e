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

use crate::data::Data;
use crate::dh::{internal_frames, Dh, DhX, JointX};
use crate::error::{Error, Result};
use crate::spatial::{Inertia, Mat3, Se3, Vec3};

/// The kind of a joint in a description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about an axis, with position limits.
    Revolute,
    /// Rotation about an axis without position limits (one angle, not a (cos, sin) pair).
    Continuous,
    /// Translation along an axis.
    Prismatic,
    /// No motion: the child link is merged into the parent body.
    Fixed,
}

impl JointKind {
    /// The URDF spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }
    /// Whether the joint rotates.
    pub fn is_rotational(&self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }
}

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
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Index of the parent moving joint (`None`: attached to the fixed base).
    pub parent: Option<usize>,
    /// Pose of this joint frame in the parent joint frame (or the world) at q = 0,
    /// with every fixed joint in between composed in.
    pub placement: Se3,
    /// Unit axis in this joint's frame.
    pub axis: Vec3,
    /// Limits.
    pub limits: Limits,
    /// Viscous friction b.
    pub damping: f64,
    /// Coulomb friction τ_c⁺ ≥ 0: the friction torque while q̇ > 0.
    pub friction: f64,
    /// Coulomb friction magnitude τ_c⁻ ≥ 0: the friction torque is −τ_c⁻ while q̇ < 0
    /// (equal to `friction` for symmetric friction).
    pub friction_negative: f64,
    /// Armature.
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
    // Derived, in the internal joint frames whose z axis is the joint axis.
    pub(crate) parent: Vec<Option<usize>>,
    pub(crate) x_tree: Vec<Se3>,
    /// The DH form of `x_tree[i]` when it has one (see the crate-private `dh` module).
    pub(crate) dh: Vec<Option<Dh>>,
    /// Added to q_i before taking sines and cosines: θ_i for revolute joints with a DH
    /// placement, else 0.
    pub(crate) angle_offset: Vec<f64>,
    /// Internal frame of joint i in the description's joint frame (z on the axis).
    pub(crate) internal: Vec<Se3>,
    pub(crate) prismatic: Vec<bool>,
    pub(crate) inertia: Vec<Inertia>,
    pub(crate) armature: Vec<f64>,
    /// Joints `i..subtree_end[i]` form the subtree of joint i (depth-first numbering).
    pub(crate) subtree_end: Vec<usize>,
    pub(crate) chain: bool,
    /// A chain whose every placement but the root's has a DH form.
    pub(crate) dh_chain: bool,
    /// Every joint is revolute.
    pub(crate) revolute_only: bool,
}

impl Model {
    /// Number of degrees of freedom (moving joints).
    pub fn nv(&self) -> usize {
        self.joints.len()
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
    /// Returns a copy with another gravity vector.
    pub fn with_gravity(mut self, gravity: Vec3) -> Self {
        self.gravity = gravity;
        self
    }
    /// Returns a copy with the friction coefficients replaced (`damping`, `friction` per joint;
    /// the Coulomb friction becomes symmetric).
    ///
    /// # Errors
    /// A slice of the wrong length or a negative or non-finite coefficient.
    pub fn with_friction(mut self, damping: &[f64], friction: &[f64]) -> Result<Self> {
        let n = self.nv();
        for (arg, v) in [("damping", damping), ("friction", friction)] {
            if v.len() != n {
                return Err(Error::Dimension { arg, expected: n, got: v.len() });
            }
        }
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
    /// A slice of the wrong length or a negative or non-finite entry.
    pub fn with_armature(mut self, armature: &[f64]) -> Result<Self> {
        if armature.len() != self.nv() {
            return Err(Error::Dimension { arg: "armature", expected: self.nv(), got: armature.len() });
        }
        for (k, j) in self.joints.iter_mut().enumerate() {
            check_coefficient(&j.name, "armature", armature[k])?;
            j.armature = armature[k];
        }
        self.armature = armature.to_vec();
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
        let n = self.nv();
        for (arg, len) in [
            ("bodies", Some(bodies.len())),
            ("damping", damping.map(<[f64]>::len)),
            ("friction", friction.map(<[f64]>::len)),
            ("armature", armature.map(<[f64]>::len)),
        ] {
            if let Some(len) = len.filter(|&l| l != n) {
                return Err(Error::Dimension { arg, expected: n, got: len });
            }
        }
        for (k, body) in bodies.iter().enumerate() {
            let inertial = Inertial { mass: body.mass, com: body.com(), inertia: body.inertia_com() };
            check_inertial(&self.joints[k].link, &inertial)?;
            self.joints[k].body = *body;
            self.inertia[k] = body.transformed(&self.internal[k].inverse());
        }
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
    /// Whether joint `k` is an ancestor of (or equal to) joint `i`.
    #[inline]
    pub fn is_ancestor(&self, k: usize, i: usize) -> bool {
        k <= i && i < self.subtree_end[k]
    }
    /// Whether the joints form one serial chain (`parent[i] = i − 1`).
    pub fn is_chain(&self) -> bool {
        self.chain
    }
    /// Whether any joint has viscous or Coulomb friction.
    pub fn has_friction(&self) -> bool {
        self.joints.iter().any(|j| j.damping != 0.0 || j.friction != 0.0 || j.friction_negative != 0.0)
    }
    /// World pose of joint i's public frame from its internal frame's pose.
    #[inline]
    pub(crate) fn public_pose(&self, i: usize, o_m_internal: &Se3) -> Se3 {
        *o_m_internal * self.internal[i].inverse()
    }
    /// Frame pose relative to its joint's internal frame.
    pub(crate) fn frame_in_internal(&self, f: &Frame) -> Se3 {
        match f.joint {
            Some(j) => self.internal[j].inverse() * f.placement,
            None => f.placement,
        }
    }
}

/// The largest length a model may hold (m): every coordinate of a joint origin or centre of
/// mass, every position limit (m or rad). Bounds like these keep every derived quantity (poses,
/// inertias, M, energies) far from floating-point overflow, even on a chain of [`MAX_JOINTS`].
pub const MAX_LENGTH: f64 = 1e6;
/// The largest mass of a link (kg).
pub const MAX_MASS: f64 = 1e9;
/// The largest entry of an inertia tensor (kg·m²): [`MAX_MASS`] · [`MAX_LENGTH`]².
pub const MAX_INERTIA: f64 = 1e21;
/// The largest friction coefficient or armature (SI units of each).
pub const MAX_COEFFICIENT: f64 = 1e21;
/// The largest gravity component (m/s²).
pub const MAX_GRAVITY: f64 = 1e6;
/// The most links (and so joints) a description may have.
pub const MAX_JOINTS: usize = 1_000_000;

fn check_coefficient(joint: &str, what: &str, v: f64) -> Result<()> {
    if !v.is_finite() || v < 0.0 {
        return Err(Error::Model(format!("joint '{joint}': {what} = {v} must be finite and ≥ 0")));
    }
    if v > MAX_COEFFICIENT {
        return Err(Error::Model(format!(
            "joint '{joint}': {what} = {v:e} exceeds the limit {MAX_COEFFICIENT:e}"
        )));
    }
    Ok(())
}

/// Names are printed in tables and messages: no control characters (newline, CR, ESC, ...),
/// which could break a line or drive a terminal.
fn check_name(what: &str, name: &str) -> Result<()> {
    match name.chars().find(|c| c.is_control()) {
        Some(c) => Err(Error::Model(format!(
            "{what} name '{}' contains the control character U+{:04X}: names must be printable",
            crate::error::echo(name),
            c as u32
        ))),
        None => Ok(()),
    }
}

/// Every limit given must be finite (omit it for no limit); position limits within
/// ±[`MAX_LENGTH`].
fn check_limits(joint: &str, l: &Limits) -> Result<()> {
    let given = [("lower", l.lower), ("upper", l.upper), ("velocity", l.velocity), ("effort", l.effort)];
    for (what, v) in given.into_iter().filter_map(|(w, v)| v.map(|v| (w, v))) {
        if !v.is_finite() {
            return Err(Error::Model(format!(
                "joint '{joint}': {what} limit {v} is not finite (omit it for no limit)"
            )));
        }
        if (what == "lower" || what == "upper") && v.abs() > MAX_LENGTH {
            return Err(Error::Model(format!(
                "joint '{joint}': {what} limit {v:e} exceeds the limit ±{MAX_LENGTH:e} (omit it for no limit)"
            )));
        }
    }
    Ok(())
}

/// Checks that a link's mass properties describe a physical rigid body.
///
/// Mass finite, ≥ 0 and ≤ [`MAX_MASS`]; centre of mass finite, within [`MAX_LENGTH`]; inertia
/// entries within [`MAX_INERTIA`]; inertia symmetric, positive semi-definite, and its
/// principal moments obey the triangle inequality `I₁ + I₂ ≥ I₃` (relative tolerance 1e-6).
pub fn check_inertial(link: &str, i: &Inertial) -> Result<()> {
    check_inertial_allowing(link, i, false).map(|_| ())
}

/// [`check_inertial`], but with `allow_triangle` a violated triangle inequality is returned as a
/// warning (`Ok(Some(message))`) instead of an error.
fn check_inertial_allowing(link: &str, i: &Inertial, allow_triangle: bool) -> Result<Option<String>> {
    let bad = |msg: String| Err(Error::Model(format!("link '{link}': {msg}")));
    if !i.mass.is_finite() {
        return bad(format!("mass {} is not finite", i.mass));
    }
    if i.mass < 0.0 {
        return bad(format!("negative mass {}", i.mass));
    }
    if !i.com.iter().all(|x| x.is_finite()) || !i.inertia.iter().all(|x| x.is_finite()) {
        return bad("centre of mass or inertia tensor is not finite".into());
    }
    if i.mass > MAX_MASS {
        return bad(format!("mass {:e} kg exceeds the limit {MAX_MASS:e} kg", i.mass));
    }
    if i.com.amax() > MAX_LENGTH {
        return bad(format!(
            "centre of mass {:?} is farther than {MAX_LENGTH:e} m from the link frame",
            i.com.as_slice()
        ));
    }
    if i.inertia.amax() > MAX_INERTIA {
        return bad(format!(
            "inertia tensor entry {:e} exceeds the limit {MAX_INERTIA:e} kg·m²",
            i.inertia.amax()
        ));
    }
    let scale = i.inertia.abs().max().max(f64::MIN_POSITIVE);
    if (i.inertia - i.inertia.transpose()).abs().max() > 1e-9 * scale {
        return bad(format!("inertia tensor is not symmetric: {:?}", i.inertia));
    }
    let ev = i.inertia.symmetric_eigenvalues();
    let mut e = [ev[0], ev[1], ev[2]];
    e.sort_by(|a, b| a.total_cmp(b));
    let tol = 1e-6 * scale;
    if e[0] < -tol {
        return bad(format!(
            "inertia tensor is not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e})",
            e[0], e[1], e[2]
        ));
    }
    if i.mass == 0.0 && scale > f64::MIN_POSITIVE && e[2] > 0.0 {
        return bad("zero mass with a non-zero inertia tensor".into());
    }
    if e[0] + e[1] < e[2] - tol {
        let msg = format!(
            "principal moments {:.6e}, {:.6e}, {:.6e} violate the triangle inequality I1 + I2 >= I3",
            e[0], e[1], e[2]
        );
        if allow_triangle {
            return Ok(Some(format!(
                "link '{link}': {msg}: no rigid body has this inertia (accepted as tabulated data; \
                 M stays positive definite)"
            )));
        }
        return bad(msg);
    }
    Ok(None)
}

/// Builds a [`Model`] from links and joints (the URDF view), checking everything once.
///
/// ```
/// use armdyn::model::{ModelBuilder, JointSpec, JointKind, Inertial};
/// use armdyn::spatial::{Vec3, Mat3, Se3};
/// let mut b = ModelBuilder::new("pendulum");
/// b.add_link("base", None);
/// b.add_link("arm", Some(Inertial { mass: 1.0, com: Vec3::new(1.0, 0.0, 0.0), inertia: Mat3::zeros() }));
/// b.add_joint(JointSpec::new("hinge", JointKind::Continuous, "base", "arm", Vec3::y()));
/// let model = b.build().unwrap();
/// assert_eq!(model.nv(), 1);
/// ```
#[derive(Clone, Debug, Default)]
pub struct ModelBuilder {
    name: String,
    links: Vec<LinkSpec>,
    joints: Vec<JointSpec>,
    gravity: Option<Vec3>,
    warnings: Vec<String>,
    allow_triangle_violation: bool,
}

impl ModelBuilder {
    /// An empty description named `name`.
    pub fn new(name: &str) -> Self {
        Self { name: name.into(), ..Default::default() }
    }
    /// Adds a link (inertia `None`: massless).
    pub fn add_link(&mut self, name: &str, inertial: Option<Inertial>) -> &mut Self {
        self.links.push(LinkSpec { name: name.into(), inertial });
        self
    }
    /// Adds a joint.
    pub fn add_joint(&mut self, joint: JointSpec) -> &mut Self {
        self.joints.push(joint);
        self
    }
    /// Sets gravity (world frame, m/s²); default `(0, 0, −9.81)`.
    pub fn gravity(&mut self, g: Vec3) -> &mut Self {
        self.gravity = Some(g);
        self
    }
    /// Records a warning (e.g. from a loader: an element it ignored) that the built model carries
    /// in [`Model::warnings`], before the builder's own warnings.
    pub fn warn(&mut self, message: impl Into<String>) -> &mut Self {
        self.warnings.push(message.into());
        self
    }
    /// Accepts inertia tensors whose principal moments violate the triangle inequality
    /// `I₁ + I₂ ≥ I₃`, with a warning each instead of an error.
    ///
    /// No rigid body has such a tensor, but published parameter sets obtained by identification
    /// do (the classic Puma 560 link 3: 0.0125 + 0.066 < 0.086 kg·m²); as long as the tensor is
    /// positive semi-definite the dynamics stay well defined (M positive definite). Used by the DH
    /// loader for tabulated data; URDF and the native format keep the strict check.
    pub fn allow_triangle_violation(&mut self, allow: bool) -> &mut Self {
        self.allow_triangle_violation = allow;
        self
    }
    /// The links added so far.
    pub fn links(&self) -> &[LinkSpec] {
        &self.links
    }
    /// The joints added so far.
    pub fn joint_specs(&self) -> &[JointSpec] {
        &self.joints
    }

    /// Validates the description and builds the model.
    ///
    /// # Errors
    /// [`Error::Model`] naming the culprit: duplicate link or joint names, a joint whose parent or
    /// child link does not exist, a link with two parents, several roots, a kinematic loop, a zero
    /// or non-finite axis, a non-physical inertia, negative friction or armature, or no moving joint;
    /// a name with a control character; a value past its physical bound ([`MAX_LENGTH`],
    /// [`MAX_MASS`], [`MAX_INERTIA`], [`MAX_COEFFICIENT`], [`MAX_GRAVITY`], [`MAX_JOINTS`]) or a
    /// non-finite limit.
    pub fn build(&self) -> Result<Model> {
        use std::collections::HashMap;
        let err = |m: String| Err(Error::Model(m));
        if self.links.len() > MAX_JOINTS || self.joints.len() > MAX_JOINTS {
            return err(format!(
                "the description has {} links and {} joints: at most {MAX_JOINTS} are supported",
                self.links.len(),
                self.joints.len()
            ));
        }
        let mut link_of: HashMap<&str, usize> = HashMap::new();
        let mut inertia_warnings = Vec::new();
        check_name("model", &self.name)?;
        for l in &self.links {
            check_name("link", &l.name)?;
        }
        for j in &self.joints {
            check_name("joint", &j.name)?;
        }
        for (k, l) in self.links.iter().enumerate() {
            if link_of.insert(l.name.as_str(), k).is_some() {
                return err(format!("duplicate link name '{}'", l.name));
            }
            if let Some(i) = &l.inertial {
                if let Some(w) = check_inertial_allowing(&l.name, i, self.allow_triangle_violation)? {
                    inertia_warnings.push(w);
                }
            }
        }
        let mut seen_joint: HashMap<&str, ()> = HashMap::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; self.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); self.links.len()];
        for (k, j) in self.joints.iter().enumerate() {
            if seen_joint.insert(j.name.as_str(), ()).is_some() {
                return err(format!("duplicate joint name '{}'", j.name));
            }
            let p = *link_of.get(j.parent.as_str()).ok_or_else(|| {
                Error::Model(format!("joint '{}': parent link '{}' does not exist", j.name, j.parent))
            })?;
            let c = *link_of.get(j.child.as_str()).ok_or_else(|| {
                Error::Model(format!("joint '{}': child link '{}' does not exist", j.name, j.child))
            })?;
            if p == c {
                return err(format!("joint '{}' connects link '{}' to itself", j.name, j.parent));
            }
            if let Some(other) = parent_joint[c] {
                return err(format!(
                    "link '{}' has two parent joints, '{}' and '{}' (a kinematic loop or a link used twice)",
                    j.child, self.joints[other].name, j.name
                ));
            }
            parent_joint[c] = Some(k);
            children[p].push(k);
            let finite = j.origin.rot.iter().chain(j.origin.trans.iter()).all(|x| x.is_finite());
            if !finite {
                return err(format!("joint '{}': origin is not finite", j.name));
            }
            if j.origin.trans.amax() > MAX_LENGTH {
                return err(format!(
                    "joint '{}': origin {:?} is farther than {MAX_LENGTH:e} m from its parent",
                    j.name,
                    j.origin.trans.as_slice()
                ));
            }
            if (j.origin.rot.transpose() * j.origin.rot - Mat3::identity()).amax() > 1e-6 {
                return err(format!("joint '{}': origin rotation is not a rotation matrix", j.name));
            }
            if !j.axis.iter().all(|x| x.is_finite()) {
                return err(format!("joint '{}': axis {:?} is not finite", j.name, j.axis.as_slice()));
            }
            if j.kind != JointKind::Fixed {
                let n = j.axis.norm();
                if !n.is_finite() || n < 1e-12 {
                    return err(format!(
                        "joint '{}': axis {:?} is zero or not finite",
                        j.name,
                        j.axis.as_slice()
                    ));
                }
            }
            check_coefficient(&j.name, "damping", j.damping)?;
            check_coefficient(&j.name, "friction", j.friction)?;
            if let Some(negative) = j.friction_negative {
                check_coefficient(&j.name, "friction (q̇ < 0)", negative)?;
            }
            check_coefficient(&j.name, "armature", j.armature)?;
            check_limits(&j.name, &j.limits)?;
        }
        if self.links.is_empty() {
            return err("the description has no links".into());
        }
        let roots: Vec<usize> = (0..self.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
        if roots.is_empty() {
            return err(
                "no root link: every link has a parent joint, so the joints form a kinematic loop".into()
            );
        }
        if roots.len() > 1 {
            let names: Vec<&str> = roots.iter().map(|&l| self.links[l].name.as_str()).collect();
            return err(format!(
                "several root links ({}): a fixed-base model needs exactly one link without a parent joint",
                names.join(", ")
            ));
        }
        let root = roots[0];

        // Depth-first traversal, children in insertion order. A stack entry is the joint that
        // leads to a link (None for the root), the moving joint the parent link is attached to
        // and the parent link's pose in that joint's frame.
        let mut joints: Vec<Joint> = Vec::new();
        let mut frames: Vec<Frame> = Vec::new();
        let mut visited = vec![false; self.links.len()];
        let mut stack: Vec<(Option<usize>, Option<usize>, Se3)> = vec![(None, None, Se3::identity())];
        while let Some((via, parent_attach, parent_pose)) = stack.pop() {
            let (link, attach, pose) = match via {
                None => (root, None, Se3::identity()),
                Some(k) => {
                    let j = &self.joints[k];
                    let child = link_of[j.child.as_str()];
                    let pose = parent_pose * j.origin;
                    if j.kind == JointKind::Fixed {
                        frames.push(Frame { name: j.name.clone(), joint: parent_attach, placement: pose });
                        (child, parent_attach, pose)
                    } else {
                        let mut lim = j.limits;
                        let continuous = j.kind == JointKind::Continuous;
                        if let (false, Some(lo), Some(hi)) = (continuous, lim.lower, lim.upper) {
                            if hi <= lo {
                                // URDF files often carry lower = upper = 0 on joints meant to be
                                // free; an empty range cannot be a real limit.
                                inertia_warnings.push(format!(
                                    "joint '{}': position limits [{lo}, {hi}] are empty; the joint is treated as unlimited",
                                    j.name
                                ));
                                lim.lower = None;
                                lim.upper = None;
                            }
                        }
                        joints.push(Joint {
                            name: j.name.clone(),
                            kind: j.kind,
                            parent: parent_attach,
                            placement: pose,
                            axis: j.axis.normalize(),
                            limits: Limits {
                                lower: if continuous { None } else { lim.lower },
                                upper: if continuous { None } else { lim.upper },
                                ..lim
                            },
                            damping: j.damping,
                            friction: j.friction,
                            friction_negative: j.friction_negative.unwrap_or(j.friction),
                            armature: j.armature,
                            body: Inertia::zero(),
                            link: j.child.clone(),
                        });
                        (child, Some(joints.len() - 1), Se3::identity())
                    }
                }
            };
            visited[link] = true;
            let spec = &self.links[link];
            if let (Some(i), Some(a)) = (&spec.inertial, attach) {
                joints[a].body += Inertia::from_com(i.mass, i.com, i.inertia).transformed(&pose);
            }
            frames.push(Frame { name: spec.name.clone(), joint: attach, placement: pose });
            for &k in children[link].iter().rev() {
                stack.push((Some(k), attach, pose));
            }
        }
        let unreached: Vec<&str> =
            (0..self.links.len()).filter(|&l| !visited[l]).map(|l| self.links[l].name.as_str()).collect();
        if !unreached.is_empty() {
            return err(format!(
                "links {} are not connected to the root '{}' (they form a kinematic loop)",
                unreached.join(", "),
                self.links[root].name
            ));
        }
        if joints.is_empty() {
            return err("the description has no moving joints".into());
        }
        let mut model =
            finish(self.name.clone(), joints, frames, self.gravity, self.links[root].name.clone())?;
        let found = std::mem::take(&mut model.warnings);
        model.warnings = self.warnings.iter().cloned().chain(inertia_warnings).chain(found).collect();
        Ok(model)
    }
}

fn finish(
    name: String,
    joints: Vec<Joint>,
    frames: Vec<Frame>,
    gravity: Option<Vec3>,
    base_link: String,
) -> Result<Model> {
    let n = joints.len();
    let gravity = gravity.unwrap_or(Vec3::new(0.0, 0.0, -STANDARD_GRAVITY));
    if !gravity.iter().all(|x| x.is_finite()) {
        return Err(Error::Model(format!("gravity {:?} is not finite", gravity.as_slice())));
    }
    if gravity.amax() > MAX_GRAVITY {
        return Err(Error::Model(format!(
            "gravity {:?} exceeds the limit {MAX_GRAVITY:e} m/s² per component",
            gravity.as_slice()
        )));
    }
    let parent: Vec<Option<usize>> = joints.iter().map(|j| j.parent).collect();
    let axes: Vec<Vec3> = joints.iter().map(|j| j.axis).collect();
    let placements: Vec<Se3> = joints.iter().map(|j| j.placement).collect();
    let internal = internal_frames(&axes, &placements, &parent);
    let mut x_tree: Vec<Se3> = (0..n)
        .map(|i| {
            let c_p = parent[i].map(|p| internal[p]).unwrap_or_default();
            c_p.inverse() * joints[i].placement * internal[i]
        })
        .collect();
    // The root's parent frame is the world, which is not ours to choose: it keeps a general
    // placement. Every other DH-shaped placement is stored exactly in its DH form, so that the
    // general and the DH code paths see the same model.
    let dh: Vec<Option<Dh>> = (0..n).map(|i| parent[i].and_then(|_| Dh::from_se3(&x_tree[i]))).collect();
    for (x, d) in x_tree.iter_mut().zip(&dh) {
        if let Some(d) = d {
            *x = d.to_se3();
        }
    }
    let angle_offset: Vec<f64> = (0..n)
        .map(|i| match &dh[i] {
            Some(d) if joints[i].kind != JointKind::Prismatic => d.theta,
            _ => 0.0,
        })
        .collect();
    let inertia: Vec<Inertia> = (0..n).map(|i| joints[i].body.transformed(&internal[i].inverse())).collect();
    let prismatic = joints.iter().map(|j| j.kind == JointKind::Prismatic).collect();
    let armature = joints.iter().map(|j| j.armature).collect();
    let mut subtree_end: Vec<usize> = (0..n).map(|i| i + 1).collect();
    for i in (0..n).rev() {
        if let Some(p) = parent[i] {
            subtree_end[p] = subtree_end[p].max(subtree_end[i]);
        }
    }
    let chain = (0..n).all(|i| parent[i] == i.checked_sub(1));
    let dh_chain = chain && dh.iter().skip(1).all(Option::is_some);
    let revolute_only = joints.iter().all(|j| j.kind != JointKind::Prismatic);
    let mut model = Model {
        name,
        joints,
        frames,
        gravity,
        base_link,
        warnings: Vec::new(),
        parent,
        x_tree,
        dh,
        angle_offset,
        internal,
        prismatic,
        inertia,
        armature,
        subtree_end,
        chain,
        dh_chain,
        revolute_only,
    };
    model.warnings = singular_joint_warnings(&model);
    Ok(model)
}

/// Warns about joints whose subtree has no inertia along the joint's axis at q = 0 (the diagonal
/// entry of M vanishes there, so M is singular and forward dynamics will fail).
fn singular_joint_warnings(model: &Model) -> Vec<String> {
    let n = model.nv();
    let mut i_c = model.inertia.clone();
    for i in (0..n).rev() {
        if let Some(p) = model.parent[i] {
            let moved = i_c[i].transformed(&model.x_tree[i]);
            i_c[p] += moved;
        }
    }
    let scale = i_c.iter().map(|c| c.mass + c.i_o.abs().max()).fold(0.0, f64::max).max(1e-300);
    let mut out = Vec::new();
    for i in 0..n {
        let m_ii = if model.prismatic[i] { i_c[i].mass } else { i_c[i].i_o[(2, 2)] } + model.armature[i];
        if m_ii <= 1e-12 * scale {
            let j = &model.joints[i];
            out.push(format!(
                "joint '{}' moves no mass or inertia along its axis (link '{}' and its descendants): \
                 the mass matrix is singular, forward dynamics and simulation will fail",
                j.name, j.link
            ));
        }
    }
    out
}

impl Model {
    /// `jcalc`: the pose of joint i's internal frame in its parent's internal frame at `q_i`,
    /// `λ(i)_M_i = X_T(i) · X_J(q_i)`, with `X_J` a rotation about or translation along local z.
    #[inline]
    pub(crate) fn joint_transform(&self, i: usize, q_i: f64) -> Se3 {
        let (s, c) = crate::spatial::sin_cos(q_i + self.angle_offset[i]);
        self.joint_x(i, q_i, s, c).to_se3()
    }

    /// Fills `data.sin_q`, `data.cos_q` with the sine and cosine of every joint's rotation
    /// angle `q_i + angle_offset_i` (all joints at once, vectorised; unused for prismatic joints).
    #[inline(always)]
    pub(crate) fn joint_sin_cos(&self, data: &mut Data, q: &[f64]) {
        let n = self.nv();
        let angle = &mut data.angle[..n];
        for ((a, q), o) in angle.iter_mut().zip(&q[..n]).zip(&self.angle_offset[..n]) {
            *a = q + o;
        }
        crate::spatial::sin_cos_slice(angle, &mut data.sin_q[..n], &mut data.cos_q[..n]);
    }

    /// `jcalc` in the cheapest form the model allows: [`JointX::Dh`] for a DH-shaped placement,
    /// else the general `λ(i)_M_i = X_T(i) · X_J(q_i)`. `(s, c)` are the sine and cosine of
    /// `q_i + angle_offset_i` (see [`Model::joint_sin_cos`]).
    #[inline(always)]
    pub(crate) fn joint_x(&self, i: usize, q_i: f64, s: f64, c: f64) -> JointX {
        match &self.dh[i] {
            Some(dh) => JointX::Dh(dh.at(q_i, s, c, self.prismatic[i])),
            None => {
                let xt = &self.x_tree[i];
                JointX::General(if self.prismatic[i] {
                    Se3 { rot: xt.rot, trans: xt.trans + xt.rot.column(2) * q_i }
                } else {
                    let r = &xt.rot;
                    let c0 = r.column(0) * c + r.column(1) * s;
                    let c1 = r.column(1) * c - r.column(0) * s;
                    Se3 { rot: Mat3::from_columns(&[c0, c1, r.column(2).into()]), trans: xt.trans }
                })
            }
        }
    }

    /// The DH placement of joint i at `q_i` (`(s, c)` as for [`Model::joint_x`]); joint i must
    /// have one (`dh[i]` is `Some`), else the identity is returned.
    #[inline(always)]
    pub(crate) fn dh_at(&self, i: usize, q_i: f64, s: f64, c: f64) -> DhX {
        match &self.dh[i] {
            Some(dh) => dh.at(q_i, s, c, self.prismatic[i]),
            None => DhX::IDENTITY,
        }
    }

    /// The motion subspace S_i applied to a rate: `S_i q̇_i` in joint i's internal frame.
    #[inline(always)]
    pub(crate) fn joint_motion(&self, i: usize, rate: f64) -> crate::spatial::Motion {
        let z = Vec3::new(0.0, 0.0, rate);
        if self.prismatic[i] {
            crate::spatial::Motion { w: Vec3::zeros(), v: z }
        } else {
            crate::spatial::Motion { w: z, v: Vec3::zeros() }
        }
    }

    /// `v × S_i q̇_i`: the motion cross product with joint i's (sparse) joint velocity.
    #[inline(always)]
    pub(crate) fn cross_joint_motion(
        &self,
        i: usize,
        v: &crate::spatial::Motion,
        rate: f64,
    ) -> crate::spatial::Motion {
        // w × (0, 0, r) = (w_y r, −w_x r, 0)
        let zc = |a: &Vec3| Vec3::new(a.y * rate, -a.x * rate, 0.0);
        if self.prismatic[i] {
            crate::spatial::Motion { w: Vec3::zeros(), v: zc(&v.w) }
        } else {
            crate::spatial::Motion { w: zc(&v.w), v: zc(&v.v) }
        }
    }

    /// `I S_i` for joint i's unit motion subspace: the third column of the 6×6 inertia,
    /// `(Ī e_z; e_z × h)` for a revolute joint, `(h × e_z; m e_z)` for a prismatic one.
    #[inline(always)]
    pub(crate) fn inertia_times_axis(&self, i: usize, inertia: &Inertia) -> crate::spatial::Force {
        if self.prismatic[i] {
            inertia.times_z_translation()
        } else {
            inertia.times_z_rotation()
        }
    }

    /// `S_iᵀ f`: the component of a force along joint i's axis (internal frame).
    #[inline(always)]
    pub(crate) fn joint_project(&self, i: usize, f: &crate::spatial::Force) -> f64 {
        if self.prismatic[i] {
            f.f.z
        } else {
            f.n.z
        }
    }

    /// Checks an input vector once at entry: length nv and finite entries.
    pub(crate) fn check_input(&self, arg: &'static str, x: &[f64]) -> Result<()> {
        if x.len() != self.nv() {
            return Err(Error::Dimension { arg, expected: self.nv(), got: x.len() });
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite { arg, index: k, joint: self.joints[k].name.clone(), value: x[k] });
        }
        Ok(())
    }
}
