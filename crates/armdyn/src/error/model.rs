//! Why a robot description or a model spec is invalid: [`ModelError`] (the checks of
//! [`crate::ModelBuilder::build`] and the DH table) and [`ModelSpecError`] (a model name that
//! names no model, or bad built-in parameters). Each variant carries its culprit.

use thiserror::Error;

use super::echo;
use super::VisualProblem;

/// A 3-vector as the messages print it (`[x, y, z]`).
pub type Triple = [f64; 3];

/// The kind of a named element of a description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum NameKind {
    /// The model itself.
    Model,
    /// A link (a rigid body).
    Link,
    /// A joint.
    Joint,
}

impl NameKind {
    /// The word for the kind (`model`, `link`, `joint`).
    pub fn word(self) -> &'static str {
        match self {
            NameKind::Model => "model",
            NameKind::Link => "link",
            NameKind::Joint => "joint",
        }
    }
}

impl std::fmt::Display for NameKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.word())
    }
}

/// Which link of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LinkRole {
    /// The link the joint hangs from.
    Parent,
    /// The link the joint moves.
    Child,
}

impl std::fmt::Display for LinkRole {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LinkRole::Parent => "parent",
            LinkRole::Child => "child",
        })
    }
}

/// What is wrong with a link's mass properties (see [`crate::model::check_inertial`]).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum InertiaProblem {
    /// The mass is NaN or infinite.
    #[error("mass {0} is not finite")]
    MassNotFinite(f64),
    /// The mass is negative.
    #[error("negative mass {0}")]
    NegativeMass(f64),
    /// The centre of mass or the inertia tensor has a NaN or infinite entry.
    #[error("centre of mass or inertia tensor is not finite")]
    NotFinite,
    /// The mass is past [`crate::model::MAX_MASS`].
    #[error("mass {mass:e} kg exceeds the limit {limit:e} kg")]
    MassTooLarge {
        /// The mass (kg).
        mass: f64,
        /// The bound (kg).
        limit: f64,
    },
    /// The centre of mass is farther than [`crate::model::MAX_LENGTH`] from the link frame.
    #[error("centre of mass {com:?} is farther than {limit:e} m from the link frame")]
    ComTooFar {
        /// The centre of mass (m).
        com: Triple,
        /// The bound (m).
        limit: f64,
    },
    /// An inertia entry is past [`crate::model::MAX_INERTIA`].
    #[error("inertia tensor entry {entry:e} exceeds the limit {limit:e} kg·m²")]
    EntryTooLarge {
        /// The largest entry, in magnitude (kg·m²).
        entry: f64,
        /// The bound (kg·m²).
        limit: f64,
    },
    /// The inertia tensor is not symmetric.
    #[error("inertia tensor is not symmetric: {0:?}")]
    NotSymmetric(nalgebra::Matrix3<f64>),
    /// A principal moment is negative.
    #[error(
        "inertia tensor is not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e})",
        .0[0], .0[1], .0[2]
    )]
    NotPositiveSemiDefinite(Triple),
    /// A massless link with rotational inertia.
    #[error("zero mass with a non-zero inertia tensor")]
    ZeroMassWithInertia,
    /// The principal moments (ascending) violate `I₁ + I₂ ≥ I₃`.
    #[error(
        "principal moments {:.6e}, {:.6e}, {:.6e} violate the triangle inequality I1 + I2 >= I3",
        .0[0], .0[1], .0[2]
    )]
    Triangle(Triple),
}

/// What is wrong with a vector of the description (an axis, gravity).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum VectorProblem {
    /// An entry is NaN or infinite.
    NotFinite,
    /// The vector has (nearly) zero length, or its length overflows.
    Zero,
    /// An entry is past the bound.
    TooLarge {
        /// The bound.
        limit: f64,
    },
}

/// What is wrong with a joint's origin.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum OriginProblem {
    /// An entry of the rotation or the translation is NaN or infinite.
    NotFinite,
    /// The translation is farther than the bound from the parent.
    TooFar {
        /// The translation (m).
        translation: Triple,
        /// The bound (m).
        limit: f64,
    },
    /// The rotation part is not orthonormal.
    NotRotation,
}

/// A description that is not a valid model; each variant names its culprit. Displayed after
/// `invalid model: ` by [`Error::Model`](super::Error::Model), and as the message of a file's
/// [`Error::Parse`](super::Error::Parse) at the culprit's line.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    /// More links or joints than [`crate::model::MAX_JOINTS`].
    #[error("the description has {links} links and {joints} joints: at most {limit} are supported")]
    TooLarge {
        /// Number of links.
        links: usize,
        /// Number of joints.
        joints: usize,
        /// The bound.
        limit: usize,
    },
    /// A name with a control character.
    #[error(
        "{kind} name '{}' contains the control character U+{:04X}: names must be printable",
        echo(name),
        *character as u32
    )]
    ControlCharacter {
        /// What the name names.
        kind: NameKind,
        /// The name.
        name: String,
        /// The first control character in it.
        character: char,
    },
    /// Two links or two joints with the same name.
    #[error("duplicate {kind} name '{name}'")]
    DuplicateName {
        /// Link or joint.
        kind: NameKind,
        /// The name.
        name: String,
    },
    /// A link's mass properties are not those of a rigid body.
    #[error("link '{link}': {problem}")]
    Inertia {
        /// The link.
        link: String,
        /// What is wrong.
        problem: InertiaProblem,
    },
    /// A joint names a link that does not exist.
    #[error("joint '{joint}': {role} link '{link}' does not exist")]
    MissingLink {
        /// The joint.
        joint: String,
        /// Which of its links.
        role: LinkRole,
        /// The name it gives.
        link: String,
    },
    /// A joint whose parent is its child.
    #[error("joint '{joint}' connects link '{link}' to itself")]
    SelfLoop {
        /// The joint.
        joint: String,
        /// The link.
        link: String,
    },
    /// A link that is the child of two joints.
    #[error(
        "link '{link}' has two parent joints, '{first}' and '{second}' (a kinematic loop or a link used twice)"
    )]
    TwoParents {
        /// The link.
        link: String,
        /// The first joint into it.
        first: String,
        /// The second joint into it (the culprit).
        second: String,
    },
    /// A joint's origin is not a finite rigid transform within bounds.
    #[error("joint '{joint}': {}", origin_words(problem))]
    Origin {
        /// The joint.
        joint: String,
        /// What is wrong.
        problem: OriginProblem,
    },
    /// A joint's axis is not finite, or zero on a moving joint.
    #[error("joint '{joint}': axis {axis:?} is {}", if *problem == VectorProblem::NotFinite { "not finite" } else { "zero or not finite" })]
    Axis {
        /// The joint.
        joint: String,
        /// The axis given.
        axis: Triple,
        /// [`VectorProblem::NotFinite`] or [`VectorProblem::Zero`].
        problem: VectorProblem,
    },
    /// A friction coefficient or armature that is negative or not finite.
    #[error("joint '{joint}': {what} = {value} must be finite and ≥ 0")]
    Coefficient {
        /// The joint.
        joint: String,
        /// Which coefficient (`damping`, `friction`, `armature`, ...).
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A friction coefficient or armature past [`crate::model::MAX_COEFFICIENT`].
    #[error("joint '{joint}': {what} = {value:e} exceeds the limit {limit:e}")]
    CoefficientTooLarge {
        /// The joint.
        joint: String,
        /// Which coefficient.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The bound.
        limit: f64,
    },
    /// A position, velocity or effort limit that is not finite.
    #[error("joint '{joint}': {which} limit {value} is not finite (omit it for no limit)")]
    LimitNotFinite {
        /// The joint.
        joint: String,
        /// `lower`, `upper`, `velocity` or `effort`.
        which: &'static str,
        /// The value given.
        value: f64,
    },
    /// A position limit past ±[`crate::model::MAX_LENGTH`].
    #[error("joint '{joint}': {which} limit {value:e} exceeds the limit ±{limit:e} (omit it for no limit)")]
    LimitTooLarge {
        /// The joint.
        joint: String,
        /// `lower` or `upper`.
        which: &'static str,
        /// The value given.
        value: f64,
        /// The bound.
        limit: f64,
    },
    /// No links at all.
    #[error("the description has no links")]
    NoLinks,
    /// Every link has a parent joint.
    #[error("no root link: every link has a parent joint, so the joints form a kinematic loop")]
    NoRoot,
    /// More than one link without a parent joint.
    #[error(
        "several root links ({}): a fixed-base model needs exactly one link without a parent joint",
        roots.join(", ")
    )]
    SeveralRoots {
        /// The roots, in description order (the first is taken as the root).
        roots: Vec<String>,
    },
    /// Links the traversal from the root never reached: they form a loop among themselves.
    #[error(
        "links {} are not connected to the root '{root}' (they form a kinematic loop){}",
        links.join(", "),
        via.as_ref().map(|j| format!("; joint '{j}' leads into link '{}'", links[0])).unwrap_or_default()
    )]
    Disconnected {
        /// The links not reached, in description order.
        links: Vec<String>,
        /// The root link.
        root: String,
        /// The joint leading into the first of them, where a loader knows it.
        via: Option<String>,
    },
    /// Only fixed joints.
    #[error("the description has no moving joints")]
    NoMovingJoints,
    /// A coupled joint (URDF `<mimic>`, MJCF joint equality) that cannot be one: it follows a
    /// joint that does not exist or does not move, or a joint of several degrees of freedom, is
    /// coupled twice, closes a cycle of couplings, or has a multiplier or offset that is not finite.
    #[error("joint '{}' coupled to joint '{}': {problem}", echo(joint), echo(follows))]
    Coupling {
        /// The coupled (mimic) joint.
        joint: String,
        /// The joint it follows.
        follows: String,
        /// What is wrong.
        problem: String,
    },
    /// Gravity not finite or past [`crate::model::MAX_GRAVITY`].
    #[error("gravity {gravity:?} {}", match problem {
        VectorProblem::TooLarge { limit } => format!("exceeds the limit {limit:e} m/s² per component"),
        _ => "is not finite".to_string(),
    })]
    Gravity {
        /// The gravity given (m/s²).
        gravity: Triple,
        /// [`VectorProblem::NotFinite`] or [`VectorProblem::TooLarge`].
        problem: VectorProblem,
    },
    /// A DH table without rows.
    #[error("DH table '{table}' has no rows")]
    EmptyDhTable {
        /// The table's name.
        table: String,
    },
    /// A DH parameter that is not finite.
    #[error("joint '{joint}': {what} = {value} is not finite")]
    DhNotFinite {
        /// The row's joint.
        joint: String,
        /// The parameter (`a`, `alpha`, `d`, `theta`, `offset`, `G`, `Jm`, `B`, `Tc+`, `Tc-`).
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A DH motor parameter that is negative.
    #[error("joint '{joint}': {what} = {value} must be ≥ 0")]
    DhNegative {
        /// The row's joint.
        joint: String,
        /// `Jm` or `B`.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// Coulomb friction of a DH row with the wrong signs.
    #[error(
        "joint '{joint}': Coulomb friction Tc = [{positive}, {negative}] must have Tc+ ≥ 0 and Tc- ≤ 0 \
         (the torque while q̇ > 0 and while q̇ < 0: friction opposes the motion)"
    )]
    DhCoulombSigns {
        /// The row's joint.
        joint: String,
        /// Tc+ (N·m).
        positive: f64,
        /// Tc- (N·m).
        negative: f64,
    },
    /// A link's visual shape that cannot be drawn (see [`crate::model::check_visual`]).
    #[error("link '{link}': <visual> {geometry}: {problem}")]
    Visual {
        /// The link.
        link: String,
        /// The shape's kind (`box`, `cylinder`, `sphere`, `capsule`, `mesh`).
        geometry: &'static str,
        /// What is wrong.
        problem: VisualProblem,
    },
}

fn origin_words(p: &OriginProblem) -> String {
    match p {
        OriginProblem::NotFinite => "origin is not finite".into(),
        OriginProblem::TooFar { translation, limit } => {
            format!("origin {translation:?} is farther than {limit:e} m from its parent")
        }
        OriginProblem::NotRotation => "origin rotation is not a rotation matrix".into(),
    }
}

impl ModelError {
    /// The joint at fault, where the error names one: for a link with two parents, the second
    /// joint into it; for an unconnected loop, the joint a loader found leading into it.
    pub fn joint(&self) -> Option<&str> {
        use ModelError::*;
        match self {
            MissingLink { joint, .. }
            | SelfLoop { joint, .. }
            | Origin { joint, .. }
            | Axis { joint, .. }
            | Coefficient { joint, .. }
            | CoefficientTooLarge { joint, .. }
            | LimitNotFinite { joint, .. }
            | LimitTooLarge { joint, .. }
            | DhNotFinite { joint, .. }
            | DhNegative { joint, .. }
            | DhCoulombSigns { joint, .. }
            | Coupling { joint, .. } => Some(joint),
            TwoParents { second, .. } => Some(second),
            Disconnected { via, .. } => via.as_deref(),
            ControlCharacter { kind: NameKind::Joint, name, .. }
            | DuplicateName { kind: NameKind::Joint, name } => Some(name),
            _ => None,
        }
    }

    /// The link at fault, where the error names one: for several roots, the second (the first
    /// is taken as the root); for an unconnected loop, the first link not reached.
    pub fn link(&self) -> Option<&str> {
        use ModelError::*;
        match self {
            Inertia { link, .. }
            | Visual { link, .. }
            | TwoParents { link, .. }
            | MissingLink { link, .. }
            | SelfLoop { link, .. } => Some(link),
            SeveralRoots { roots } => roots.get(1).map(String::as_str),
            Disconnected { links, .. } => links.first().map(String::as_str),
            ControlCharacter { kind: NameKind::Link, name, .. }
            | DuplicateName { kind: NameKind::Link, name } => Some(name),
            _ => None,
        }
    }
}
