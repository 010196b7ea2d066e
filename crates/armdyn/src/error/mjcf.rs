//! Why an MJCF (MuJoCo XML) file could not be read: [`MjcfProblem`], carried by
//! [`ParseCause::Mjcf`](super::ParseCause::Mjcf) beside the file and line, with the element at
//! fault ([`MjcfElement`]).

use thiserror::Error;

use super::echo;

/// An element of an MJCF file, as messages name it: `<joint 'j1'>`, `<geom> of body 'b'`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MjcfElement {
    /// The tag (`joint`, `body`, `geom`, `include`, …).
    pub tag: String,
    /// The element's own name, where it has one.
    pub name: Option<String>,
    /// The body it belongs to, for an unnamed element inside a body.
    pub body: Option<String>,
}

impl std::fmt::Display for MjcfElement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "<{}>", echo(&self.tag))?;
        match (&self.name, &self.body) {
            (Some(n), _) => write!(f, " '{}'", echo(n)),
            (None, Some(b)) => write!(f, " of body '{}'", echo(b)),
            (None, None) => Ok(()),
        }
    }
}

/// What is wrong in an MJCF file.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MjcfProblem {
    /// The top element is not `<mujoco>`.
    #[error("the root element is <{}>, expected <mujoco>", echo(found))]
    RootElement {
        /// The tag found.
        found: String,
    },
    /// An attribute whose text is not a finite number (or a list of them).
    #[error("{attr}=\"{}\": '{}' is not a finite number", echo(text), echo(part))]
    NotANumber {
        /// The attribute.
        attr: String,
        /// Its text.
        text: String,
        /// The part that is not a finite number.
        part: String,
    },
    /// An attribute with the wrong count of numbers.
    #[error("{attr}=\"{}\" needs {expected} numbers, found {found}", echo(text))]
    WrongCount {
        /// The attribute.
        attr: String,
        /// Its text.
        text: String,
        /// The counts allowed, in words (`3`, `1 to 3`).
        expected: &'static str,
        /// The count found.
        found: usize,
    },
    /// A keyword attribute with a value MJCF does not define.
    #[error("{attr}=\"{}\": expected {expected}", echo(value))]
    BadKeyword {
        /// The attribute.
        attr: String,
        /// Its value.
        value: String,
        /// The values allowed, in words.
        expected: &'static str,
    },
    /// A joint type MJCF does not define.
    #[error("unknown joint type '{}' (expected hinge, slide, ball or free)", echo(found))]
    UnknownJointType {
        /// The type given.
        found: String,
    },
    /// `class="…"` naming no `<default>` class.
    #[error("class '{}' is not defined by any <default>", echo(class))]
    UnknownClass {
        /// The class named.
        class: String,
    },
    /// A `<default>` class defined twice.
    #[error("default class '{}' is defined twice", echo(class))]
    DuplicateClass {
        /// The class.
        class: String,
    },
    /// Two orientation attributes on one element.
    #[error("more than one orientation given ({first} and {second}): give one of quat, axisangle, euler, xyaxes, zaxis")]
    TwoOrientations {
        /// The first one.
        first: &'static str,
        /// The second one.
        second: &'static str,
    },
    /// An orientation that is no rotation (a zero quaternion or axis, parallel xyaxes).
    #[error("{attr}=\"{}\" is no rotation ({why})", echo(text))]
    BadOrientation {
        /// The attribute.
        attr: &'static str,
        /// Its text.
        text: String,
        /// Why.
        why: &'static str,
    },
    /// A joint axis of zero length.
    #[error("axis=\"{}\" has zero length: a {kind} joint needs a direction", echo(text))]
    ZeroAxis {
        /// The axis text.
        text: String,
        /// The joint's type.
        kind: &'static str,
    },
    /// A mass that is zero or negative where one is needed.
    #[error("mass {mass} must be positive")]
    NonPositiveMass {
        /// The mass (kg).
        mass: f64,
    },
    /// An inertia that no rigid body has.
    #[error("{0}")]
    Inertia(super::InertiaProblem),
    /// `<include>` without a file.
    #[error("<include> without a file attribute")]
    IncludeWithoutFile,
    /// An `<include>` chain that comes back to a file it is in.
    #[error("include cycle: {}", chain.iter().map(|f| echo(f).into_owned()).collect::<Vec<_>>().join(" → "))]
    IncludeCycle {
        /// The files of the cycle, the first one last again.
        chain: Vec<String>,
    },
    /// A file included twice (MuJoCo includes each file once).
    #[error("'{}' is included a second time (each file may be included once)", echo(file))]
    IncludedTwice {
        /// The file.
        file: String,
    },
    /// An `<include>` in a text that was not read from a file, with no folder to look in.
    #[error("'{}' cannot be included: the model was not read from a file", echo(file))]
    IncludeWithoutFolder {
        /// The file named.
        file: String,
    },
    /// An included file that cannot be read.
    #[error("cannot read the included file '{}': {}", echo(path), echo(message))]
    IncludeUnreadable {
        /// The path.
        path: String,
        /// The OS error's words.
        message: String,
    },
    /// Elements nest too deep or are too many, counting included files.
    #[error("the model has more than {limit} {what} (counting included files)")]
    TooLarge {
        /// What is counted.
        what: &'static str,
        /// The bound.
        limit: usize,
    },
    /// A body whose mass would come from a mesh geom, whose volume armdyn does not compute.
    #[error(
        "body '{}' has no <inertial> and its mass would come from mesh geom{}: armdyn does not \
         compute mesh volumes; give the body an <inertial>",
        echo(body), geom.as_ref().map(|g| format!(" '{}'", echo(g))).unwrap_or_default()
    )]
    MeshInertia {
        /// The body.
        body: String,
        /// The geom's name, if it has one.
        geom: Option<String>,
    },
    /// A geom type whose volume armdyn does not compute (`plane`, `hfield`, `sdf`).
    #[error("geom type '{}' has no volume armdyn computes: give the body an <inertial>", echo(kind))]
    GeomWithoutVolume {
        /// The type.
        kind: String,
    },
    /// A geom size that makes no solid.
    #[error("size=\"{}\" is not a solid {kind} (every dimension must be positive)", echo(text))]
    BadGeomSize {
        /// The size text (or the size implied by `fromto`).
        text: String,
        /// The geom type.
        kind: &'static str,
    },
    /// A moving body without mass or inertia below it.
    #[error("body '{}' moves no mass: every moving body needs mass (MuJoCo refuses it too)", echo(body))]
    MasslessBody {
        /// The body.
        body: String,
    },
    /// An element that refers to a joint, body or actuator the file does not define.
    #[error("{attr}=\"{}\" names no {what} of the model", echo(name))]
    UnknownReference {
        /// The attribute.
        attr: &'static str,
        /// The name given.
        name: String,
        /// `joint`, `body`, `actuator`.
        what: &'static str,
    },
    /// An actuator that armdyn cannot apply.
    #[error("{what}: armdyn applies actuators with a joint transmission, no activation dynamics (dyntype none) and fixed or affine gain and bias")]
    UnsupportedActuator {
        /// What it has, in words.
        what: String,
    },
    /// Two elements of one kind with the same name.
    #[error("a second {what} named '{}'", echo(name))]
    DuplicateName {
        /// `body`, `joint`, `actuator`, `key`.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A keyframe vector of the wrong length.
    #[error("{attr} has {found} numbers, but the model has {expected}")]
    KeyframeLength {
        /// `qpos`, `qvel`, `ctrl`.
        attr: &'static str,
        /// Numbers given.
        found: usize,
        /// Numbers expected.
        expected: usize,
    },
    /// A range whose lower end is above the upper end.
    #[error("{attr}=\"{lower} {upper}\": the lower end is above the upper end")]
    BadRange {
        /// The attribute.
        attr: &'static str,
        /// Lower end.
        lower: f64,
        /// Upper end.
        upper: f64,
    },
    /// A negative coefficient (damping, armature, stiffness, …).
    #[error("{attr}=\"{value}\" must not be negative")]
    Negative {
        /// The attribute.
        attr: &'static str,
        /// The value.
        value: f64,
    },
    /// An attribute or element that changes the dynamics in a way armdyn does not model.
    #[error("{what} is not supported: {why}")]
    Unsupported {
        /// The attribute or element, in words.
        what: String,
        /// Why, and what to do instead.
        why: &'static str,
    },
    /// An attribute pair MuJoCo refuses together.
    #[error("{first} and {second} cannot both be given")]
    Conflict {
        /// One attribute.
        first: &'static str,
        /// The other.
        second: &'static str,
    },
}
