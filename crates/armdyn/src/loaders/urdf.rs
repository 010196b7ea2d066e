//! URDF (Unified Robot Description Format) loader: URDF text → [`ModelBuilder`] → [`Model`].
//!
//! What is read (<http://wiki.ros.org/urdf/XML>):
//!
//! - `<robot name>`: the model's name (default: the source's file name without extension).
//! - `<link name>` with an optional `<inertial>`: `<origin xyz rpy>` (the centre of mass is `xyz`,
//!   the inertia tensor is given in the inertial frame rotated by `rpy`, so in the link frame
//!   `I_link = R I Rᵀ`), `<mass value>` and `<inertia ixx ixy ixz iyy iyz izz>` (both required).
//!   A link without `<inertial>` is massless.
//! - `<joint name type>` with `type` one of `revolute`, `continuous`, `prismatic`, `fixed`;
//!   `<parent link>`, `<child link>` (required), `<origin xyz rpy>` (default identity),
//!   `<axis xyz>` (default `(1, 0, 0)` as the URDF spec says; normalised; a zero axis on a moving
//!   joint is an error), `<limit lower upper velocity effort>` (missing attributes: unlimited) and
//!   `<dynamics damping friction>` (viscous friction b and Coulomb friction τ_c, default 0).
//!
//! ```text
//! joint frame in parent link frame:  parent_M_joint = (Rz(yaw) Ry(pitch) Rx(roll), xyz)
//! link inertia:                       c = xyz_inertial,  I_link = R(rpy_inertial) I Rᵀ
//! ```
//!
//! - `<link><visual>`: the shapes a viewer draws ([`Model::visuals`]; boxes, cylinders, spheres,
//!   capsules, meshes, with their `<material>` colour or that of a robot-level `<material>`); a
//!   visual that cannot be read is skipped with a warning (see the crate-private
//!   `urdf_visual` module), since it does not change the dynamics.
//!
//! Elements may come in any order (joints before links). Only `<link>`, `<joint>` and
//! `<material>` children of `<robot>` are read: `<collision>`, `<gazebo>`, `<transmission>`
//! (whose `<joint>` children are not kinematic joints), `<safety_controller>`, `<calibration>`
//! and XML comments are ignored.
//!
//! `floating` joints are free-flyers ([`JointKind::FreeFlyer`]: q = position and quaternion x y
//! z w, q̇ = linear then angular velocity in the joint frame) and `planar` joints move in the
//! plane normal to their `<axis>` ([`JointKind::Planar`]: q = (x, y, cos θ, sin θ)), as
//! Pinocchio's parser builds them (Pinocchio's planar joint is always the xy plane: the same for
//! the usual `<axis xyz="0 0 1"/>`). [`from_file_with`] and [`LoadOptions::root`] put the whole
//! description on a free-flyer root, as Pinocchio's `buildModelFromUrdf(file,
//! JointModelFreeFlyer())`.
//!
//! **`<mimic joint multiplier offset>`:** the joint is coupled to the joint it names, q = multiplier
//! · q_joint + offset (defaults 1 and 0), exactly ([`ModelBuilder::couple`], [`Model::couplings`]):
//! the model's coordinates are the independent joints', as Pinocchio's `buildModelFromUrdf(file,
//! mimic=True)`. [`LoadOptions::mimic`] = [`Mimic::Ignore`] loads it as an independent joint with a
//! warning naming it ([`Model::warnings`]; Pinocchio's default). `<mimic>` on a fixed joint has no
//! effect and is reported in one warning.
//!
//! Fixed joints are merged by [`ModelBuilder`]: the root link and everything fixed to it form the
//! fixed base; joint order is depth-first from the root, children in document order.
//!
//! # Errors
//! Every error is an [`Error::Parse`] with the source name and the 1-based line of the element
//! at fault, and its message names the element: malformed XML, a missing or unknown attribute
//! value, a non-numeric or non-finite number, duplicate link or joint names, a missing parent or
//! child link, a link with two parents, a kinematic loop, several roots, a negative mass, a
//! non-physical inertia tensor, a zero axis, an unsupported joint type.
//!
//! ```
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <link name="arm">
//!     <inertial><origin xyz="0 0 -1"/><mass value="2"/>
//!       <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
//!   </link>
//!   <joint name="hinge" type="continuous">
//!     <parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
//!   </joint>
//! </robot>"#;
//! let model = armdyn::loaders::urdf::from_str(urdf, "pendulum.urdf").unwrap();
//! assert_eq!(model.joint_names(), ["hinge"]);
//! assert_eq!(model.total_mass(), 2.0);
//! ```

use std::path::Path;

use roxmltree::{Document, Node};

use super::source::{read_file, stem, SourceMap};
use super::text::{check_xml_depth, LineIndex, MAX_XML_DEPTH};
use crate::error::{Element, ElementProblem, Error, Format, ParseCause, Result};
use crate::model::{check_inertial_allowing, Inertial, JointKind, JointSpec, Limits, Model, ModelBuilder};
use crate::spatial::{rpy, Mat3, Se3, Vec3};

/// Parses URDF `text` into a model; `source` names the text in error messages (a file name).
///
/// # Errors
/// [`Error::Parse`] with the line and element at fault (see the module docs).
pub fn from_str(text: &str, source: &str) -> Result<Model> {
    parse(text, source, None, &LoadOptions::default())
}

/// How [`from_str_with`] and [`from_file_with`] build the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoadOptions {
    /// A root joint between the world and the description's root link: a
    /// [`JointKind::FreeFlyer`] (named `root_joint`, as Pinocchio's `JointModelFreeFlyer` root),
    /// or [`JointKind::Fixed`] (the default) for none.
    pub root: JointKind,
    /// Accept moving bodies whose inertia breaks the triangle inequality (as Pinocchio does),
    /// with a warning each ([`ModelBuilder::allow_triangle_violation`]); by default they are an
    /// error. (A link that breaks it alone but is merged into a physical body, or fixed to the
    /// world, is always a warning: the dynamics never sees its inertia alone.)
    pub allow_triangle_violation: bool,
    /// What a `<mimic>` joint becomes: coupled to the joint it names (the default, as the robot
    /// is built and as Pinocchio's `buildModelFromUrdf(file, mimic=True)`), or an independent
    /// joint with a warning.
    pub mimic: Mimic,
}

/// What [`LoadOptions::mimic`] makes of a URDF `<mimic>` joint.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mimic {
    /// q_j = multiplier · q_i + offset, exactly ([`ModelBuilder::couple`]): the model's
    /// coordinates are the independent joints'.
    #[default]
    Couple,
    /// An independent joint, with a warning naming it (Pinocchio's default `mimic=False`).
    Ignore,
}

impl std::str::FromStr for Mimic {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "couple" => Ok(Mimic::Couple),
            "ignore" => Ok(Mimic::Ignore),
            _ => Err(format!("unknown mimic mode '{s}': give couple or ignore")),
        }
    }
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self { root: JointKind::Fixed, allow_triangle_violation: false, mimic: Mimic::Couple }
    }
}

/// [`from_str`] with [`LoadOptions`].
///
/// # Errors
/// As [`from_str`].
pub fn from_str_with(text: &str, source: &str, options: &LoadOptions) -> Result<Model> {
    parse(text, source, None, options)
}

/// [`from_file`] with [`LoadOptions`].
///
/// # Errors
/// As [`from_file`].
pub fn from_file_with(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Model> {
    let path = path.as_ref();
    let directory = path.parent().map(|d| if d.as_os_str().is_empty() { Path::new(".") } else { d });
    parse(&read_file(path)?, &path.display().to_string(), directory, options)
}

/// [`from_str`], with the folder the description's mesh file names are relative to.
fn parse(text: &str, source: &str, directory: Option<&Path>, options: &LoadOptions) -> Result<Model> {
    check_xml_depth(text)
        .map_err(|line| Error::parse(source, Some(line), ParseCause::XmlTooDeep { limit: MAX_XML_DEPTH }))?;
    let doc = Document::parse(text).map_err(|e| {
        let cause = ParseCause::Syntax { format: Format::Xml, detail: e.to_string() };
        Error::parse(source, Some(e.pos().row as usize), cause)
    })?;
    let index = LineIndex::new(text);
    let mut p = Parser { file: source, doc: &doc, index, lines: SourceMap::default(), directory };
    let mut builder = p.read(options.mimic)?;
    builder.root_joint(options.root).allow_triangle_violation(options.allow_triangle_violation);
    let robot_line = p.line(doc.root_element());
    builder.build().map_err(|e| p.lines.locate(e, source, robot_line))
}

/// Reads and parses a URDF file (see [`from_str`]).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; otherwise as [`from_str`].
pub fn from_file(path: impl AsRef<Path>) -> Result<Model> {
    from_file_with(path, &LoadOptions::default())
}

struct Parser<'a, 'input> {
    file: &'a str,
    doc: &'a Document<'input>,
    /// Line starts of the text, for line numbers in O(log lines).
    index: LineIndex,
    /// Line of every link and joint element, by name.
    lines: SourceMap,
    /// The folder of the description file, for its mesh file names.
    directory: Option<&'a Path>,
}

impl<'a, 'input> Parser<'a, 'input> {
    fn line(&self, node: Node) -> usize {
        self.index.line(node.range().start)
    }

    fn err(&self, node: Node, cause: impl Into<ParseCause>) -> Error {
        Error::parse(self.file, Some(self.line(node)), cause)
    }

    /// An error inside the element `element`, at `node`'s line.
    fn bad(&self, node: Node, element: &Element, problem: ElementProblem) -> Error {
        self.err(node, ParseCause::Element { element: element.clone(), problem })
    }

    fn read(&mut self, mimic: Mimic) -> Result<ModelBuilder> {
        let robot = self.doc.root_element();
        if robot.tag_name().name() != "robot" {
            return Err(self.err(robot, ParseCause::RootElement { found: robot.tag_name().name().into() }));
        }
        let fallback = stem(self.file);
        let name = robot.attribute("name").filter(|n| !n.trim().is_empty()).unwrap_or(&fallback);
        let mut b = ModelBuilder::new(name);
        let materials = super::urdf_visual::materials(robot);
        for node in robot.children().filter(|n| n.is_element() && n.tag_name().name() == "link") {
            let link = self.required_name(node, "link")?;
            self.lines.define_link(link, self.line(node)).map_err(|cause| self.err(node, *cause))?;
            let inertial = match child(node, "inertial") {
                Some(i) => {
                    // the builder's inertia errors point at the <inertia> element
                    if let Some(tensor) = child(i, "inertia") {
                        self.lines.inertias.insert(link.to_string(), self.line(tensor));
                    }
                    Some(self.inertial(i, link)?)
                }
                None => None,
            };
            b.add_link(link, inertial);
            let line = |n: Node| self.line(n);
            let (visuals, warnings) =
                super::urdf_visual::visuals(node, link, &materials, self.directory, &line);
            for v in visuals {
                b.add_visual(v);
            }
            for w in warnings {
                b.warn(w);
            }
        }
        let mut fixed_mimic = Vec::new();
        for node in robot.children().filter(|n| n.is_element() && n.tag_name().name() == "joint") {
            let joint = self.joint(node)?;
            self.lines.define_joint(&joint.name, self.line(node)).map_err(|cause| self.err(node, *cause))?;
            if let Some(m) = child(node, "mimic") {
                if joint.kind == JointKind::Fixed {
                    fixed_mimic.push(joint.name.clone());
                } else if mimic == Mimic::Ignore {
                    b.warn(format!(
                        "joint '{}' (line {}): <mimic joint=\"{}\"> ignored (mimic joints ignored): \
                         it is loaded as an independent joint",
                        joint.name,
                        self.line(m),
                        m.attribute("joint").unwrap_or("?")
                    ));
                } else {
                    let ctx = Element::Joint(joint.name.clone());
                    let follows = m.attribute("joint").filter(|n| !n.trim().is_empty()).ok_or_else(|| {
                        let tag = "mimic".to_string();
                        self.bad(m, &ctx, ElementProblem::MissingAttribute { tag, attr: "joint" })
                    })?;
                    let multiplier = self.optional_number(m, "multiplier", &ctx)?.unwrap_or(1.0);
                    let offset = self.optional_number(m, "offset", &ctx)?.unwrap_or(0.0);
                    b.couple(&joint.name, follows, multiplier, offset);
                }
            }
            self.lines.joint_into.insert(joint.child.clone(), joint.name.clone());
            b.add_joint(joint);
        }
        if !fixed_mimic.is_empty() {
            b.warn(format!(
                "<mimic> on fixed joints ignored (it has no effect there): {}",
                fixed_mimic.join(", ")
            ));
        }
        Ok(b)
    }

    fn required_name<'n>(&self, node: Node<'n, 'input>, element: &'static str) -> Result<&'n str> {
        match node.attribute("name") {
            Some(n) if !n.trim().is_empty() => Ok(n),
            _ => Err(self.err(node, ParseCause::Unnamed { element })),
        }
    }

    fn inertial(&self, node: Node, link: &str) -> Result<Inertial> {
        let ctx = Element::Link(link.into());
        let (xyz, rot) = match child(node, "origin") {
            Some(o) => (self.vec3(o, "xyz", &ctx)?, rpy_rotation(self.vec3(o, "rpy", &ctx)?)),
            None => (Vec3::zeros(), Mat3::identity()),
        };
        let missing = |child| ElementProblem::MissingChild { parent: "inertial", child };
        let mass_node = child(node, "mass").ok_or_else(|| self.bad(node, &ctx, missing("mass")))?;
        let mass = self.required_number(mass_node, "value", &ctx)?;
        let inertia_node = child(node, "inertia").ok_or_else(|| self.bad(node, &ctx, missing("inertia")))?;
        let mut v = [0.0; 6];
        for (k, attr) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].into_iter().enumerate() {
            v[k] = self.required_number(inertia_node, attr, &ctx)?;
        }
        let i_frame = Mat3::new(v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5]);
        let inertial = Inertial { mass, com: xyz, inertia: rot * i_frame * rot.transpose() };
        // (the triangle inequality is judged on the merged bodies, by the builder)
        check_inertial_allowing(link, &inertial, true).map_err(|e| match e {
            Error::Model(cause) => self.err(if mass < 0.0 { mass_node } else { inertia_node }, *cause),
            other => other,
        })?;
        Ok(inertial)
    }

    fn joint(&self, node: Node) -> Result<JointSpec> {
        let name = self.required_name(node, "joint")?;
        let ctx = Element::Joint(name.into());
        let ty = node.attribute("type").ok_or_else(|| self.bad(node, &ctx, ElementProblem::NoType))?;
        let kind = match ty {
            "revolute" => JointKind::Revolute,
            "continuous" => JointKind::Continuous,
            "prismatic" => JointKind::Prismatic,
            "fixed" => JointKind::Fixed,
            "floating" => JointKind::FreeFlyer,
            "planar" => JointKind::Planar,
            other => {
                return Err(self.bad(node, &ctx, ElementProblem::UnknownJointType { found: other.into() }))
            }
        };
        let link_of = |tag: &'static str| -> Result<&str> {
            let c =
                child(node, tag).ok_or_else(|| self.bad(node, &ctx, ElementProblem::MissingElement(tag)))?;
            match c.attribute("link") {
                Some(l) if !l.trim().is_empty() => Ok(l),
                _ => Err(self.bad(c, &ctx, ElementProblem::NoLinkAttribute(tag))),
            }
        };
        let parent = link_of("parent")?;
        let child_link = link_of("child")?;
        let origin = match child(node, "origin") {
            Some(o) => Se3::new(rpy_rotation(self.vec3(o, "rpy", &ctx)?), self.vec3(o, "xyz", &ctx)?),
            None => Se3::identity(),
        };
        let mut axis = Vec3::x();
        if kind != JointKind::Fixed {
            if let Some(a) = child(node, "axis") {
                let v = match a.attribute("xyz") {
                    Some(_) => self.vec3(a, "xyz", &ctx)?,
                    None => Vec3::x(),
                };
                let n = v.norm();
                if n < 1e-12 {
                    return Err(self.bad(a, &ctx, ElementProblem::ZeroAxis { joint_type: ty.into() }));
                }
                axis = v / n;
            }
        }
        let mut limits = Limits::default();
        if let Some(l) = child(node, "limit") {
            limits.lower = self.optional_number(l, "lower", &ctx)?;
            limits.upper = self.optional_number(l, "upper", &ctx)?;
            limits.velocity = self.optional_number(l, "velocity", &ctx)?;
            limits.effort = self.optional_number(l, "effort", &ctx)?;
        }
        let mut spec = JointSpec::new(name, kind, parent, child_link, axis).origin(origin);
        spec.limits = limits;
        if let Some(d) = child(node, "dynamics") {
            spec.damping = self.optional_number(d, "damping", &ctx)?.unwrap_or(0.0);
            spec.friction = self.optional_number(d, "friction", &ctx)?.unwrap_or(0.0);
        }
        Ok(spec)
    }

    fn number(&self, node: Node, attr: &str, text: &str, ctx: &Element) -> Result<f64> {
        let (tag, attr, t) = (node.tag_name().name().to_string(), attr.to_string(), text.to_string());
        match text.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(self.bad(node, ctx, ElementProblem::NotFinite { tag, attr, text: t })),
            Err(_) => Err(self.bad(node, ctx, ElementProblem::NotANumber { tag, attr, text: t })),
        }
    }

    fn optional_number(&self, node: Node, attr: &str, ctx: &Element) -> Result<Option<f64>> {
        node.attribute(attr).map(|t| self.number(node, attr, t, ctx)).transpose()
    }

    fn required_number(&self, node: Node, attr: &'static str, ctx: &Element) -> Result<f64> {
        let tag = node.tag_name().name().to_string();
        let t = node
            .attribute(attr)
            .ok_or_else(|| self.bad(node, ctx, ElementProblem::MissingAttribute { tag, attr }))?;
        self.number(node, attr, t, ctx)
    }

    /// A three-number attribute (`xyz`, `rpy`); absent means zero.
    fn vec3(&self, node: Node, attr: &str, ctx: &Element) -> Result<Vec3> {
        let Some(text) = node.attribute(attr) else { return Ok(Vec3::zeros()) };
        let (tag, attr) = (node.tag_name().name().to_string(), attr.to_string());
        let parts: Vec<&str> = text.split_whitespace().collect();
        if parts.len() != 3 {
            let problem = ElementProblem::WrongCount { tag, attr, text: text.into(), found: parts.len() };
            return Err(self.bad(node, ctx, problem));
        }
        let mut v = Vec3::zeros();
        for k in 0..3 {
            v[k] = match parts[k].parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => {
                    let part = parts[k].to_string();
                    return Err(self.bad(
                        node,
                        ctx,
                        ElementProblem::NotAFiniteNumber { tag, attr, text: text.into(), part },
                    ));
                }
            };
        }
        Ok(v)
    }
}

fn child<'a, 'input>(node: Node<'a, 'input>, tag: &str) -> Option<Node<'a, 'input>> {
    node.children().find(|n| n.is_element() && n.tag_name().name() == tag)
}

fn rpy_rotation(v: Vec3) -> Mat3 {
    rpy(v.x, v.y, v.z)
}
