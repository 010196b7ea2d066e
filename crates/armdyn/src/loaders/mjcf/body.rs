//! `<worldbody>` into armdyn's intermediate form: bodies with their pose in the parent body
//! (`<frame>`s folded in), joints, `<inertial>`, primitive geoms and `gravcomp`.

use super::compiler::{Attrs, Compiler, Files};
use super::defaults::{Defaults, MAIN};
use super::inertia::{geom, Geom, MassIr};
use super::xml::El;
use crate::error::{MjcfProblem, Result};
use crate::spatial::{Mat3, Se3, Vec3};

/// An MJCF joint type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about an axis.
    Hinge,
    /// Translation along an axis.
    Slide,
    /// Rotation about a point: armdyn's spherical joint (qpos a quaternion w x y z).
    Ball,
    /// Six degrees of freedom: armdyn's free-flyer (qpos position and quaternion w x y z).
    Free,
}

impl JointType {
    pub fn as_str(self) -> &'static str {
        match self {
            JointType::Hinge => "hinge",
            JointType::Slide => "slide",
            JointType::Ball => "ball",
            JointType::Free => "free",
        }
    }
}

/// A joint as MJCF states it, every attribute that decides the dynamics read.
#[derive(Clone, Debug)]
pub struct JointIr {
    pub name: String,
    pub kind: JointType,
    /// Anchor in the body frame (m).
    pub pos: Vec3,
    /// Unit axis in the body frame (hinge, slide).
    pub axis: Vec3,
    /// Position limits when limited (rad or m; a ball joint's `[0, max angle]`).
    pub range: Option<[f64; 2]>,
    /// `ref`: the joint value at which the body has the pose the file gives (qpos0).
    pub reference: f64,
    /// `springref`: the spring's rest value.
    pub springref: f64,
    pub stiffness: f64,
    pub damping: f64,
    pub armature: f64,
    pub frictionloss: f64,
    /// `actuatorfrcrange` when limited: the bound on the total actuator force at this joint.
    pub actuator_force_range: Option<[f64; 2]>,
    /// `actuatorgravcomp`: gravity compensation applied through the actuators.
    pub actuator_gravcomp: bool,
    pub file: usize,
    pub line: usize,
}

/// A body: its pose in its parent body, joints, mass and where it was written.
#[derive(Clone, Debug)]
pub struct BodyIr {
    pub name: String,
    /// Index of the parent body (`None`: the world itself, index 0).
    pub parent: Option<usize>,
    pub pose: Se3,
    pub joints: Vec<JointIr>,
    /// `<inertial>`, if given, with its file and line.
    pub inertial: Option<(MassIr, usize, usize)>,
    /// Primitive geoms (in the inertia group range), in the body frame.
    pub geoms: Vec<Geom>,
    /// A mesh geom that would count for inertia (its name and line), if any.
    pub mesh: Option<(Option<String>, usize, usize)>,
    pub gravcomp: f64,
    pub file: usize,
    pub line: usize,
}

/// The bodies (world first) and what was read but not modelled (one line each).
pub(crate) struct Bodies {
    pub bodies: Vec<BodyIr>,
    pub notes: Vec<(usize, usize, String)>,
}

struct Walk<'a> {
    names: std::collections::HashSet<String>,
    files: &'a Files<'a>,
    compiler: &'a Compiler,
    defaults: &'a Defaults,
    out: Bodies,
}

/// Reads every `<worldbody>` (MuJoCo merges them) into bodies, world first.
pub(crate) fn read(root: &El, files: &Files, compiler: &Compiler, defaults: &Defaults) -> Result<Bodies> {
    let world = BodyIr {
        name: "world".into(),
        parent: None,
        pose: Se3::identity(),
        joints: Vec::new(),
        inertial: None,
        geoms: Vec::new(),
        mesh: None,
        gravcomp: 0.0,
        file: root.file,
        line: root.line,
    };
    let mut w = Walk {
        names: ["world".to_string()].into(),
        files,
        compiler,
        defaults,
        out: Bodies { bodies: vec![world], notes: Vec::new() },
    };
    for wb in root.each("worldbody") {
        w.children(wb, 0, Se3::identity(), MAIN)?;
    }
    Ok(w.out)
}

impl Walk<'_> {
    /// The children of body `body` (or of a frame in it at `frame`), with childclass `class`.
    fn children(&mut self, el: &El, body: usize, frame: Se3, class: &str) -> Result<()> {
        let body_name = self.out.bodies[body].name.clone();
        for c in &el.children {
            match c.tag.as_str() {
                "body" => self.body(c, body, frame, class)?,
                "frame" => {
                    let cls = self.defaults.childclass(c, class, self.files)?;
                    let a = Attrs { el: c, class: &[], body: Some(&body_name), files: self.files };
                    let pose = frame * self.pose(&a)?;
                    self.children(c, body, pose, cls)?;
                }
                "joint" | "freejoint" if body == 0 => {
                    let problem = MjcfProblem::Unsupported {
                        what: "a joint in <worldbody>".into(),
                        why: "the world does not move; put the joint in a body",
                    };
                    return Err(self.files.fail(c, None, problem));
                }
                "joint" | "freejoint" => {
                    if frame != Se3::identity() {
                        let problem = MjcfProblem::Unsupported {
                            what: "a joint inside <frame>".into(),
                            why: "MuJoCo refuses it too; put the joint in the body",
                        };
                        return Err(self.files.fail(c, Some(&body_name), problem));
                    }
                    let mut j = self.joint(c, &body_name, class)?;
                    let count = self.out.bodies[body].joints.len();
                    if c.attr("name").is_none() && count > 0 {
                        j.name = format!("{}{}", j.name, count + 1);
                    }
                    self.out.bodies[body].joints.push(j);
                }
                "inertial" if body > 0 => {
                    let m = self.inertial(c, &body_name)?;
                    self.out.bodies[body].inertial = Some((m, c.file, c.line));
                }
                "geom" => {
                    let cls = self.defaults.class_of(c, class, self.files)?;
                    let a =
                        Attrs { el: c, class: cls.attrs("geom"), body: Some(&body_name), files: self.files };
                    let group = a.number("group")?.unwrap_or(0.0) as i64;
                    let [lo, hi] = self.compiler.inertia_groups;
                    if group < lo || group > hi {
                        continue;
                    }
                    match geom(&a, self.compiler, frame)? {
                        Some(g) => self.out.bodies[body].geoms.push(g),
                        None => {
                            let b = &mut self.out.bodies[body];
                            b.mesh.get_or_insert((c.attr("name").map(Into::into), c.file, c.line));
                        }
                    }
                }
                "site" | "camera" => {
                    let name = c.attr("name").map(|n| format!(" '{n}'")).unwrap_or_default();
                    let what = if c.tag == "site" { "armdyn has no sites" } else { "armdyn renders nothing" };
                    self.out.notes.push((
                        c.file,
                        c.line,
                        format!("<{}>{name} of body '{body_name}' not modelled ({what})", c.tag),
                    ));
                }
                "light" | "plugin" => {}
                "replicate" | "attach" | "composite" | "flexcomp" => {
                    let problem = MjcfProblem::Unsupported {
                        what: format!("<{}>", c.tag),
                        why:
                            "it builds bodies armdyn does not expand; compile the model in MuJoCo and save it",
                    };
                    return Err(self.files.fail(c, Some(&body_name), problem));
                }
                _ => {}
            }
        }
        Ok(())
    }

    fn pose(&self, a: &Attrs) -> Result<Se3> {
        let pos = a.vec3("pos")?.unwrap_or_default();
        Ok(Se3::new(self.compiler.orientation(a)?, pos))
    }

    fn body(&mut self, el: &El, parent: usize, frame: Se3, class: &str) -> Result<()> {
        let k = self.out.bodies.len();
        let name = el.attr("name").map(String::from).unwrap_or_else(|| format!("body{k}"));
        if !self.names.insert(name.clone()) {
            return Err(self.files.fail(el, None, MjcfProblem::DuplicateName { what: "body", name }));
        }
        let cls = self.defaults.childclass(el, class, self.files)?;
        let a = Attrs { el, class: &[], body: None, files: self.files };
        let pose = frame * self.pose(&a)?;
        let gravcomp = a.number("gravcomp")?.unwrap_or(0.0);
        self.out.bodies.push(BodyIr {
            name,
            parent: Some(parent),
            pose,
            joints: Vec::new(),
            inertial: None,
            geoms: Vec::new(),
            mesh: None,
            gravcomp,
            file: el.file,
            line: el.line,
        });
        self.children(el, k, Se3::identity(), cls)
    }

    fn joint(&self, el: &El, body: &str, class: &str) -> Result<JointIr> {
        let cls = self.defaults.class_of(el, class, self.files)?;
        // `<freejoint>` takes no defaults (MuJoCo 4.2: no damping, armature, … from any class)
        let defaults = if el.tag == "freejoint" { &[][..] } else { cls.attrs("joint") };
        let a = Attrs { el, class: defaults, body: Some(body), files: self.files };
        let kind = if el.tag == "freejoint" {
            JointType::Free
        } else {
            match a.get("type").map(str::trim).unwrap_or("hinge") {
                "hinge" => JointType::Hinge,
                "slide" => JointType::Slide,
                "ball" => JointType::Ball,
                "free" => JointType::Free,
                other => return Err(a.fail(MjcfProblem::UnknownJointType { found: other.into() })),
            }
        };
        let rotational = matches!(kind, JointType::Hinge | JointType::Ball);
        let angle = |x: f64| if rotational { self.compiler.angle(x) } else { x };
        let axis = a.vec3("axis")?.unwrap_or(Vec3::z());
        let n = axis.norm();
        if matches!(kind, JointType::Hinge | JointType::Slide) && n < 1e-12 {
            let text = a.get("axis").unwrap_or_default().into();
            return Err(a.fail(MjcfProblem::ZeroAxis { text, kind: kind.as_str() }));
        }
        let limited = |flag: &str, range: &'static str| -> Result<Option<[f64; 2]>> {
            let r = a.range(range)?;
            let on = match a.tristate(flag)? {
                Some(v) => v,
                None => self.compiler.autolimits && r.is_some_and(|[lo, hi]| lo < hi),
            };
            Ok(r.filter(|_| on))
        };
        let range = limited("limited", "range")?.map(|r| r.map(angle));
        if el.attr("springdamper").is_some() {
            let problem = MjcfProblem::Unsupported {
                what: "springdamper".into(),
                why: "give stiffness and damping instead",
            };
            return Err(a.fail(problem));
        }
        let name = match el.attr("name") {
            Some(n) => n.to_string(),
            None => format!("{body}_joint"),
        };
        Ok(JointIr {
            name,
            kind,
            pos: a.vec3("pos")?.unwrap_or_default(),
            axis: if n > 0.0 { axis / n } else { Vec3::z() },
            range,
            reference: angle(a.number("ref")?.unwrap_or(0.0)),
            springref: angle(a.number("springref")?.unwrap_or(0.0)),
            stiffness: a.coefficient("stiffness")?,
            damping: a.coefficient("damping")?,
            armature: a.coefficient("armature")?,
            frictionloss: a.coefficient("frictionloss")?,
            actuator_force_range: limited("actuatorfrclimited", "actuatorfrcrange")?,
            actuator_gravcomp: a.flag("actuatorgravcomp")?.unwrap_or(false),
            file: el.file,
            line: el.line,
        })
    }

    /// `<inertial pos quat… mass diaginertia|fullinertia>`, in the body frame.
    fn inertial(&self, el: &El, body: &str) -> Result<MassIr> {
        let a = Attrs { el, class: &[], body: Some(body), files: self.files };
        let com = a.vec3("pos")?.unwrap_or_default();
        let mass = a.number("mass")?.unwrap_or(0.0);
        let diag = a.vec3("diaginertia")?;
        let full = a.numbers("fullinertia", &[6], "6")?;
        let inertia = match (diag, full) {
            (Some(_), Some(_)) => {
                return Err(a.fail(MjcfProblem::Conflict { first: "diaginertia", second: "fullinertia" }))
            }
            (Some(d), None) => {
                let r = self.compiler.orientation(&a)?;
                r * Mat3::from_diagonal(&d) * r.transpose()
            }
            (None, Some(f)) => {
                if ["quat", "axisangle", "euler", "xyaxes", "zaxis"].iter().any(|o| el.attr(o).is_some()) {
                    return Err(
                        a.fail(MjcfProblem::Conflict { first: "fullinertia", second: "an orientation" })
                    );
                }
                Mat3::new(f[0], f[3], f[4], f[3], f[1], f[5], f[4], f[5], f[2])
            }
            (None, None) => Mat3::zeros(),
        };
        Ok(MassIr { mass, com, inertia })
    }
}
