//! Why a file could not be read as what it should be: [`ParseCause`], the cause carried by
//! [`Error::Parse`](super::Error::Parse) beside the file and line. A description that parses
//! but fails a model check carries the [`ModelError`] itself.

use thiserror::Error;

use super::echo;
use super::model::{ModelError, NameKind};

/// The text format whose parser rejected the text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Format {
    /// XML (URDF, MJCF), parsed by roxmltree.
    Xml,
    /// TOML (model files, DH tables), parsed by toml.
    Toml,
}

/// Why a file was rejected.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ParseCause {
    /// The description parsed but is not a valid model.
    #[error("{0}")]
    Model(ModelError),
    /// The text is not well-formed: the parser's own words, on one line.
    #[error("{}{detail}", if *format == Format::Xml { "malformed XML: " } else { "" })]
    Syntax {
        /// The format.
        format: Format,
        /// The parser's message.
        detail: String,
    },
    /// XML nesting deeper than [`crate::loaders::MAX_XML_DEPTH`].
    #[error("malformed XML: elements nest deeper than {limit} levels (a URDF nests about 5 deep)")]
    XmlTooDeep {
        /// The bound.
        limit: usize,
    },
    /// A URDF whose top element is not `<robot>`.
    #[error("the root element is <{found}>, expected <robot>")]
    RootElement {
        /// The tag found.
        found: String,
    },
    /// A link or joint defined twice.
    #[error("duplicate {kind} name '{name}' (first defined on line {first_line})")]
    DuplicateName {
        /// Link or joint.
        kind: NameKind,
        /// The name.
        name: String,
        /// The line of the first definition.
        first_line: usize,
    },
    /// A `<link>` or `<joint>` without a name.
    #[error("<{element}> without a name attribute")]
    Unnamed {
        /// The element's tag.
        element: &'static str,
    },
    /// Something wrong inside a named element.
    #[error("{element}: {problem}")]
    Element {
        /// The element.
        element: Element,
        /// What is wrong.
        problem: ElementProblem,
    },
    /// A joint or link of the model that the URDF being rewritten does not have.
    #[error("{kind} '{name}' of the model is not in the URDF")]
    NotInUrdf {
        /// Link or joint.
        kind: NameKind,
        /// The name.
        name: String,
    },
    /// A DH table whose convention is neither `standard` nor `modified`.
    #[error("[dh] convention = '{found}': expected \"standard\" or \"modified\"")]
    DhConvention {
        /// The convention given.
        found: String,
    },
    /// A CSV table (torques, reference, log) that does not fit the model.
    #[error("{0}")]
    Table(TableProblem),
    /// Something wrong in an MJCF (MuJoCo XML) file, at an element.
    #[error("{element}: {problem}")]
    Mjcf {
        /// The element at fault.
        element: super::MjcfElement,
        /// What is wrong.
        problem: super::MjcfProblem,
    },
}

impl From<ModelError> for ParseCause {
    fn from(e: ModelError) -> Self {
        ParseCause::Model(e)
    }
}

impl From<TableProblem> for ParseCause {
    fn from(p: TableProblem) -> Self {
        ParseCause::Table(p)
    }
}

/// A named element of a description, as messages name it.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Element {
    /// A link (`link 'NAME'`).
    Link(String),
    /// A joint (`joint 'NAME'`).
    Joint(String),
    /// A row of a DH table (`[[dh.link]] ROW (joint 'NAME')`, ROW 1-based).
    DhRow {
        /// The row, 1-based.
        row: usize,
        /// Its joint's name.
        joint: String,
    },
}

impl std::fmt::Display for Element {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Element::Link(name) => write!(f, "link '{}'", echo(name)),
            Element::Joint(name) => write!(f, "joint '{}'", echo(name)),
            Element::DhRow { row, joint } => write!(f, "[[dh.link]] {row} (joint '{joint}')"),
        }
    }
}

/// What is wrong inside an element of a URDF, a model file or a DH table.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ElementProblem {
    /// A URDF joint without a `type`.
    #[error("no type attribute")]
    NoType,
    /// A URDF joint type armdyn does not model (`floating`, `planar`).
    #[error(
        "unsupported joint type '{found}' (armdyn models fixed-base arms with revolute, continuous, \
         prismatic and fixed joints)"
    )]
    UnsupportedJointType {
        /// The type given.
        found: String,
    },
    /// A URDF joint type that URDF does not define.
    #[error("unknown joint type '{}' (expected revolute, continuous, prismatic or fixed)", echo(found))]
    UnknownJointType {
        /// The type given.
        found: String,
    },
    /// A joint type of a TOML file that is not one of `expected`.
    #[error("unknown type '{}' (expected {expected})", echo(found))]
    UnknownType {
        /// The type given.
        found: String,
        /// The types allowed, in words.
        expected: &'static str,
    },
    /// A URDF element without a required child element.
    #[error("<{parent}> without {} <{child}> element", if child.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" })]
    MissingChild {
        /// The element's tag.
        parent: &'static str,
        /// The missing child's tag.
        child: &'static str,
    },
    /// A URDF joint without `<parent>` or `<child>`.
    #[error("no <{0}> element")]
    MissingElement(&'static str),
    /// A URDF `<parent>` or `<child>` without a `link`.
    #[error("<{0}> without a link attribute")]
    NoLinkAttribute(&'static str),
    /// A URDF element without a required attribute.
    #[error("<{tag}> has no {attr} attribute")]
    MissingAttribute {
        /// The element's tag.
        tag: String,
        /// The attribute.
        attr: &'static str,
    },
    /// A number attribute that parses to infinity or NaN.
    #[error("<{tag} {attr}=\"{}\">: the value is not finite", echo(text))]
    NotFinite {
        /// The element's tag.
        tag: String,
        /// The attribute.
        attr: String,
        /// Its text.
        text: String,
    },
    /// A number attribute that does not parse.
    #[error("<{tag} {attr}=\"{}\">: '{}' is not a number", echo(text), echo(text.trim()))]
    NotANumber {
        /// The element's tag.
        tag: String,
        /// The attribute.
        attr: String,
        /// Its text.
        text: String,
    },
    /// A three-number attribute with another count.
    #[error("<{tag} {attr}=\"{}\"> needs 3 numbers, found {found}", echo(text))]
    WrongCount {
        /// The element's tag.
        tag: String,
        /// The attribute.
        attr: String,
        /// Its text.
        text: String,
        /// How many numbers it has.
        found: usize,
    },
    /// A three-number attribute with a part that is not a finite number.
    #[error("<{tag} {attr}=\"{}\">: '{}' is not a finite number", echo(text), echo(part))]
    NotAFiniteNumber {
        /// The element's tag.
        tag: String,
        /// The attribute.
        attr: String,
        /// Its text.
        text: String,
        /// The offending part.
        part: String,
    },
    /// A zero axis on a moving URDF joint.
    #[error("<axis xyz> is zero: a {joint_type} joint needs a direction")]
    ZeroAxis {
        /// The joint's type.
        joint_type: String,
    },
    /// A model-file link with a centre of mass or inertia but no mass.
    #[error("com or inertia given without a mass")]
    InertiaWithoutMass,
    /// A moving model-file joint without an axis.
    #[error("a {joint_type} joint needs an axis")]
    NoAxis {
        /// The joint's type.
        joint_type: String,
    },
    /// Model-file Coulomb friction with the wrong signs.
    #[error(
        "friction = [{positive}, {negative}] must have τ_c+ ≥ 0 and τ_c- ≤ 0 \
         (the torque while q̇ > 0 and while q̇ < 0: friction opposes the motion)"
    )]
    FrictionSigns {
        /// τ_c+ (N·m).
        positive: f64,
        /// τ_c- (N·m).
        negative: f64,
    },
    /// A `d` on a prismatic DH row.
    #[error("d is the joint variable of a prismatic joint: give theta and offset, not d")]
    PrismaticWithD,
    /// A `theta` on a revolute DH row.
    #[error("theta is the joint variable of a revolute joint: give d and offset, not theta")]
    RevoluteWithTheta,
    /// A DH joint name used twice.
    #[error("duplicate joint name '{name}'")]
    DuplicateJoint {
        /// The name.
        name: String,
    },
}

/// What is wrong with a CSV table of joint values (torque series, reference, identification log).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TableProblem {
    /// No header.
    #[error("the file is empty")]
    Empty,
    /// A header whose first column is not `t`.
    #[error("the first column must be 't' (time in s), found '{}'", echo(found))]
    FirstColumn {
        /// The first column's name.
        found: String,
    },
    /// A header column naming no joint.
    #[error("column {column} is '{}', which names no joint; expected the header t,{}", echo(name), expected.join(","))]
    UnknownColumn {
        /// The column, 1-based.
        column: usize,
        /// Its name.
        name: String,
        /// The joint columns expected.
        expected: Vec<String>,
    },
    /// A header column given twice.
    #[error("column '{}' appears twice", echo(name))]
    DuplicateColumn {
        /// The column's name.
        name: String,
    },
    /// A joint without its column.
    #[error("no column {column} for joint '{joint}'; expected the header t,{}", expected.join(","))]
    MissingJointColumn {
        /// The column expected.
        column: String,
        /// The joint.
        joint: String,
        /// The joint columns expected.
        expected: Vec<String>,
    },
    /// A row of another width than the header (torque series, reference).
    #[error("{got} fields, but the header has {header}")]
    FieldCount {
        /// The row's width.
        got: usize,
        /// The header's width.
        header: usize,
    },
    /// A row of another width than the header (identification log).
    #[error("{got} values, but the header has {header} columns")]
    ValueCount {
        /// The row's width.
        got: usize,
        /// The header's width.
        header: usize,
    },
    /// A cell that is not a finite number.
    #[error("column '{}': '{}' is not a finite number", echo(column), echo(text))]
    NotAFiniteNumber {
        /// The column's name.
        column: String,
        /// The cell's text.
        text: String,
    },
    /// A time not after the previous row's (torque series, reference).
    #[error("time {t} is not after the previous time {previous}")]
    TimeNotAfter {
        /// The time (s).
        t: f64,
        /// The previous row's time (s).
        previous: f64,
    },
    /// A time not after the previous row's (identification log).
    #[error("time {0} does not increase")]
    TimeNotIncreasing(f64),
    /// A header but no rows.
    #[error("the file has a header but no data rows")]
    NoRows,
    /// A reference trajectory of one row.
    #[error("a reference trajectory needs at least two rows")]
    ReferenceTooShort,
    /// Too few rows for the identification.
    #[error("{rows} data rows: at least {needed} are needed")]
    TooFewRows {
        /// Rows given.
        rows: usize,
        /// Rows needed.
        needed: usize,
    },
    /// A log without a `t` column.
    #[error("no column 't' (time in s)")]
    NoTimeColumn,
    /// A log without every `q_`/`tau_` column.
    #[error("missing columns: expected {}", expected.join(","))]
    MissingColumns {
        /// The columns expected.
        expected: Vec<String>,
    },
    /// A pose table (the task-space controller's targets) whose header is not
    /// `t,x,y,z,qw,qx,qy,qz`.
    #[error("the header must be t,x,y,z,qw,qx,qy,qz (time in s, position in m, unit quaternion w first), found '{}'", echo(found))]
    PoseHeader {
        /// The header found.
        found: String,
    },
    /// A pose whose quaternion is not of unit length (to 1e-3).
    #[error("the quaternion (qw, qx, qy, qz) has length {norm}, not 1 (to 1e-3)")]
    NotAUnitQuaternion {
        /// Its length.
        norm: f64,
    },
    /// Non-uniform sampling where a derivative must be taken.
    #[error("q̇ or q̈ must be differentiated, which needs uniform sampling; the time step varies by {0:e} s")]
    NonUniform(f64),
}
