//! The intermediate form into a [`Model`]: mass properties settled, links and joints for the
//! builder, then springs, gravity compensation, actuators, keyframes and the warnings.

use super::actuator::Record;
use super::body::{self, BodyIr, JointType};
use super::compiler::{Attrs, Compiler, Files};
use super::defaults::{Defaults, MAIN};
use super::equality;
use super::inertia::{bound, from_geoms, MassIr};
use super::multi_dof::{check_multi_dof, keyframes_multi_dof, keys_not_applied};
use super::xml::{El, Tree};
use crate::error::{Error, MjcfProblem, Result};
use crate::model::{
    check_inertial, Actuator, GravityCompensation, Inertial, JointKind, JointSpec, JointSpring, Keyframe,
    Limits, Model, ModelBuilder,
};
use crate::spatial::{Se3, Vec3};

use super::super::source::{stem, SourceMap};

/// `couple`: a degree-one `<equality><joint>` couples its joints (else it is a warning).
pub(super) fn model(tree: &Tree, source: &str, couple: bool) -> Result<Model> {
    let files = Files(&tree.files);
    let root = &tree.root;
    let compiler = Compiler::read(root, &files)?;
    let defaults = Defaults::read(root, &files)?;
    let mut parsed = body::read(root, &files, &compiler, &defaults)?;
    let mut warnings: Vec<(usize, usize, String)> = std::mem::take(&mut parsed.notes);
    let bodies = parsed.bodies;
    let moving: Vec<bool> = moving_bodies(&bodies);
    let masses = masses(&bodies, &moving, &compiler, &files, &mut warnings)?;
    // the first ball or free joint, which decides what a one-axis module refuses
    let multi =
        bodies.iter().flat_map(|b| &b.joints).find(|j| matches!(j.kind, JointType::Ball | JointType::Free));
    if multi.is_some() {
        check_multi_dof(&bodies, &files, &mut warnings)?;
    }
    let fallback = stem(source);
    let name = root.attr("model").filter(|n| !n.trim().is_empty()).unwrap_or(&fallback);
    let mut b = ModelBuilder::new(name);
    let mut lines = SourceMap::default();
    b.add_link("world", None);
    lines.links.insert("world".into(), root.line);
    for k in 1..bodies.len() {
        add_body(&mut b, &mut lines, &bodies, k, masses[k]);
    }
    b.gravity(gravity(root, &files, &mut warnings)?);
    // the builder numbers joints depth-first in insertion order, as MuJoCo does (tested)
    let joints: Vec<&body::JointIr> = bodies.iter().flat_map(|b| &b.joints).collect();
    let equalities = equality::joint_equalities(root, &files, &defaults, &joints)?;
    let couplings = equality::couplings(&equalities, &joints, couple, &mut warnings);
    // the full tree, for what MuJoCo computes on it at qpos0 (dampratio)
    let uncoupled = if couplings.is_empty() { None } else { Some(b.clone()) };
    for (joint, follows, k, c) in &couplings {
        b.couple(joint, follows, *k, *c);
    }
    let model = b
        .build()
        .map_err(|e| equality::locate(e, &equalities, &files, |e| lines.locate(e, source, root.line)))?;
    let full = match uncoupled {
        Some(b) => Some(b.build()?),
        None => None,
    };
    let springs: Vec<JointSpring> =
        joints.iter().map(|j| JointSpring { stiffness: j.stiffness, reference: j.springref }).collect();
    // (check_multi_dof refused a spring on a ball or free joint)
    let model = model.with_springs(&springs)?;
    let compensation = gravcomp(&model, &bodies, &masses, &moving);
    let model = model.with_gravity_compensation(&compensation)?;
    let model = actuators(root, &files, &defaults, &compiler, model, full.as_ref(), &joints)?;
    let model = match multi {
        Some(m) if model.is_coupled() => {
            keys_not_applied(root, m, &mut warnings);
            model
        }
        Some(_) => keyframes_multi_dof(root, &files, model, &bodies, &joints)?,
        None => keyframes(root, &files, model, &joints, &mut warnings)?,
    };
    notes(root, &joints, &mut warnings)?;
    warnings.sort_by_key(|w| (w.0, w.1));
    let mut out = Vec::new();
    for (file, line, text) in warnings {
        out.push(format!("{}:{line}: {text}", files.0[file]));
    }
    out.extend(model.warnings().iter().cloned());
    Ok(model.with_warnings(out))
}

/// Whether each body moves: it or an ancestor has a joint.
fn moving_bodies(bodies: &[BodyIr]) -> Vec<bool> {
    let mut moving = vec![false; bodies.len()];
    for (k, b) in bodies.iter().enumerate() {
        moving[k] = !b.joints.is_empty() || b.parent.is_some_and(|p| moving[p]);
    }
    moving
}

/// Every body's mass properties in its frame, as the compiler settles them.
fn masses(
    bodies: &[BodyIr],
    moving: &[bool],
    compiler: &Compiler,
    files: &Files,
    warnings: &mut Vec<(usize, usize, String)>,
) -> Result<Vec<Option<MassIr>>> {
    let at = |file: usize, line: usize, tag: &str, name: &str, problem| {
        let element = crate::error::MjcfElement { tag: tag.into(), name: Some(name.into()), body: None };
        Error::parse(&files.0[file], Some(line), crate::error::ParseCause::Mjcf { element, problem })
    };
    let mut out = vec![None; bodies.len()];
    for (k, b) in bodies.iter().enumerate().skip(1) {
        let from_geom = match compiler.inertia_from_geom {
            Some(v) => v,
            None => b.inertial.is_none(),
        };
        let mut m = if from_geom {
            if let Some((geom, file, line)) = &b.mesh {
                if moving[k] {
                    let problem = MjcfProblem::MeshInertia { body: b.name.clone(), geom: geom.clone() };
                    return Err(at(*file, *line, "geom", geom.as_deref().unwrap_or(&b.name), problem));
                }
                warnings.push((
                    *file,
                    *line,
                    format!(
                        "body '{}' (welded to the world) takes its mass from mesh geoms, which armdyn does not \
                         read: its mass is left out, which changes no joint's dynamics",
                        b.name
                    ),
                ));
            }
            from_geoms(&b.geoms)
        } else {
            match &b.inertial {
                Some((m, file, line)) => {
                    if m.mass <= 0.0 {
                        return Err(at(
                            *file,
                            *line,
                            "inertial",
                            &b.name,
                            MjcfProblem::NonPositiveMass { mass: m.mass },
                        ));
                    }
                    Some(*m)
                }
                None => None,
            }
        };
        if let Some(m) = &mut m {
            bound(m, compiler);
            let inertial = Inertial { mass: m.mass, com: m.com, inertia: m.inertia };
            if let Err(Error::Model(e)) = check_inertial(&b.name, &inertial) {
                let (file, line, tag) =
                    b.inertial.as_ref().map_or((b.file, b.line, "body"), |i| (i.1, i.2, "inertial"));
                let problem = match *e {
                    crate::error::ModelError::Inertia { problem, .. } => MjcfProblem::Inertia(problem),
                    other => return Err(Error::parse(&files.0[file], Some(line), other)),
                };
                return Err(at(file, line, tag, &b.name, problem));
            }
        }
        out[k] = m;
    }
    if let Some(total) = compiler.total_mass {
        let sum: f64 = out.iter().flatten().map(|m| m.mass).sum();
        if sum > 0.0 {
            let s = total / sum;
            for m in out.iter_mut().flatten() {
                m.mass *= s;
                m.inertia *= s;
            }
        }
    }
    for (k, b) in bodies.iter().enumerate().skip(1) {
        if !b.joints.is_empty() && subtree_mass(bodies, &out, k) <= 0.0 {
            let problem = MjcfProblem::MasslessBody { body: b.name.clone() };
            return Err(at(b.file, b.line, "body", &b.name, problem));
        }
    }
    Ok(out)
}

fn subtree_mass(bodies: &[BodyIr], masses: &[Option<MassIr>], k: usize) -> f64 {
    // bodies are numbered depth-first: a subtree is a run of later bodies
    let mut sum = masses[k].map_or(0.0, |m| m.mass);
    let mut inside = vec![k];
    for (j, b) in bodies.iter().enumerate().skip(k + 1) {
        match b.parent {
            Some(p) if inside.contains(&p) => {
                inside.push(j);
                sum += masses[j].map_or(0.0, |m| m.mass);
            }
            _ => break,
        }
    }
    sum
}

/// The placement that puts a joint's zero at its `ref`: `R(axis, −ref)` or `T(−ref axis)`
/// (MuJoCo reads no `ref` of a ball or free joint).
fn reference(j: &body::JointIr) -> Se3 {
    match j.kind {
        JointType::Slide => Se3::new(crate::spatial::Mat3::identity(), -j.reference * j.axis),
        JointType::Hinge => Se3::new(super::compiler::axis_angle(&j.axis, -j.reference), Vec3::zeros()),
        JointType::Ball | JointType::Free => Se3::identity(),
    }
}

/// Adds body `k`'s links and joints (see the module docs for the names).
fn add_body(b: &mut ModelBuilder, lines: &mut SourceMap, bodies: &[BodyIr], k: usize, mass: Option<MassIr>) {
    let body = &bodies[k];
    let parent = body.parent.map_or("world", |p| bodies[p].name.as_str()).to_string();
    let inertial = mass.map(|m| Inertial { mass: m.mass, com: m.com, inertia: m.inertia });
    lines.links.insert(body.name.clone(), body.line);
    if body.joints.is_empty() {
        let weld = format!("{}/weld", body.name);
        b.add_link(&body.name, inertial);
        b.add_joint(
            JointSpec::new(&weld, JointKind::Fixed, &parent, &body.name, Vec3::z()).origin(body.pose),
        );
        lines.joints.insert(weld.clone(), body.line);
        lines.joint_into.insert(body.name.clone(), weld);
        return;
    }
    let mut from = parent;
    // a free joint's qpos is its body's pose in the world: the joint sits at the world origin
    // (its body's pos and quat are only MuJoCo's qpos0, its anchor counts for nothing)
    let free = body.joints.iter().any(|j| j.kind == JointType::Free);
    let mut origin = if free { Se3::identity() } else { body.pose };
    let last = body.joints.len() - 1;
    for (i, j) in body.joints.iter().enumerate() {
        let pos = if j.kind == JointType::Free { Vec3::zeros() } else { j.pos };
        let at_origin = pos == Vec3::zeros();
        let child =
            if i == last && at_origin { body.name.clone() } else { format!("{}/{}", body.name, j.name) };
        let kind = match (j.kind, j.range) {
            (JointType::Slide, _) => JointKind::Prismatic,
            (JointType::Ball, _) => JointKind::Spherical,
            (JointType::Free, _) => JointKind::FreeFlyer,
            (_, Some(_)) => JointKind::Revolute,
            _ => JointKind::Continuous,
        };
        let mut spec = JointSpec::new(&j.name, kind, &from, &child, j.axis)
            .origin(origin * Se3::new(crate::spatial::Mat3::identity(), pos) * reference(j))
            .damping(j.damping)
            .friction(j.frictionloss)
            .armature(j.armature);
        if matches!(kind, JointKind::Revolute | JointKind::Prismatic) {
            spec.limits =
                Limits { lower: j.range.map(|r| r[0]), upper: j.range.map(|r| r[1]), ..Limits::default() };
        }
        if child != body.name {
            b.add_link(&child, None);
            lines.links.insert(child.clone(), j.line);
        }
        lines.joints.insert(j.name.clone(), j.line);
        lines.joint_into.insert(child.clone(), j.name.clone());
        b.add_joint(spec);
        origin = Se3::new(crate::spatial::Mat3::identity(), -pos);
        from = child;
    }
    if from != body.name {
        let offset = format!("{}/offset", body.name);
        b.add_link(&body.name, inertial);
        b.add_joint(JointSpec::new(&offset, JointKind::Fixed, &from, &body.name, Vec3::z()).origin(origin));
        lines.joints.insert(offset.clone(), body.line);
        lines.joint_into.insert(body.name.clone(), offset);
    } else {
        b.add_link(&body.name, inertial);
    }
}

/// `<option gravity>` (default `0 0 −9.81`), zero with `<flag gravity="disable"/>`; the other
/// settings of `<option>` are noted.
fn gravity(root: &El, files: &Files, warnings: &mut Vec<(usize, usize, String)>) -> Result<Vec3> {
    let mut g = Vec3::new(0.0, 0.0, -9.81);
    for el in root.each("option") {
        let a = Attrs { el, class: &[], body: None, files };
        if let Some(v) = a.vec3("gravity")? {
            g = v;
        }
        let others: Vec<&str> = el
            .attrs
            .iter()
            .map(|(k, _)| k.as_str())
            .filter(|k| !matches!(*k, "gravity" | "timestep"))
            .collect();
        if !others.is_empty() {
            let text = format!(
                "<option {}> not applied (armdyn's simulator has its own settings)",
                others.join(", ")
            );
            warnings.push((el.file, el.line, text));
        }
        for flag in el.each("flag") {
            let a = Attrs { el: flag, class: &[], body: None, files };
            if a.keyword("gravity", &["enable", "disable"], "enable or disable")? == Some("disable") {
                g = Vec3::zeros();
            }
            let others: Vec<&str> =
                flag.attrs.iter().map(|(k, _)| k.as_str()).filter(|k| *k != "gravity").collect();
            if !others.is_empty() {
                warnings.push((flag.file, flag.line, format!("<flag {}> not applied", others.join(", "))));
            }
        }
    }
    Ok(g)
}

/// Per joint, the gravity compensation of the bodies it carries (γ m and the weighted centre).
fn gravcomp(
    model: &Model,
    bodies: &[BodyIr],
    masses: &[Option<MassIr>],
    moving: &[bool],
) -> Vec<GravityCompensation> {
    let mut sums = vec![(0.0, Vec3::zeros()); model.joints().len()];
    for (k, b) in bodies.iter().enumerate().skip(1) {
        let Some(m) = masses[k].filter(|_| moving[k] && b.gravcomp != 0.0) else { continue };
        let Some(frame) = model.frame_index(&b.name).map(|f| &model.frames()[f]) else { continue };
        let Some(joint) = frame.joint else { continue };
        let w = b.gravcomp * m.mass;
        sums[joint].0 += w;
        sums[joint].1 += frame.placement.act_point(&m.com) * w;
    }
    sums.into_iter()
        .map(|(mass, moment)| GravityCompensation {
            mass,
            com: if mass > 0.0 { moment / mass } else { Vec3::zeros() },
        })
        .collect()
}

/// `<actuator>`: every actuator tied to its joint, with its gain and bias settled (`full`: the
/// model without its couplings, where it has some).
fn actuators(
    root: &El,
    files: &Files,
    defaults: &Defaults,
    compiler: &Compiler,
    model: Model,
    full: Option<&Model>,
    joints: &[&body::JointIr],
) -> Result<Model> {
    let mut list: Vec<Actuator> = Vec::new();
    let mut m0: Option<Vec<f64>> = None;
    for section in root.each("actuator") {
        for el in &section.children {
            let k = list.len();
            let fail = |problem| files.fail(el, None, problem);
            if !matches!(el.tag.as_str(), "general" | "motor" | "position" | "velocity") {
                let what = format!("<{}>", el.tag);
                return Err(fail(MjcfProblem::Unsupported {
                    what,
                    why: "armdyn applies general, motor, position and velocity actuators",
                }));
            }
            let class = defaults.class_of(el, MAIN, files)?;
            let r = Record::of(el, class, files, None)?;
            if let Some(what) = r.unsupported() {
                return Err(fail(MjcfProblem::UnsupportedActuator { what }));
            }
            let Some(joint_name) = &r.joint else {
                return Err(fail(MjcfProblem::UnsupportedActuator { what: "no joint".into() }));
            };
            let Some(j) = joints.iter().position(|j| &j.name == joint_name) else {
                return Err(fail(MjcfProblem::UnknownReference {
                    attr: "joint",
                    name: joint_name.clone(),
                    what: "joint",
                }));
            };
            if matches!(joints[j].kind, JointType::Ball | JointType::Free) {
                return Err(fail(MjcfProblem::Unsupported {
                    what: format!("an actuator on the {} joint '{joint_name}'", joints[j].kind.as_str()),
                    why: "armdyn's actuators drive hinge and slide joints (use a torque input for a ball or \
                          free joint)",
                }));
            }
            let name = el.attr("name").map_or_else(|| format!("actuator{k}"), String::from);
            if list.iter().any(|a| a.name == name) {
                return Err(fail(MjcfProblem::DuplicateName { what: "actuator", name }));
            }
            let limited = |flag: Option<bool>, range: Option<[f64; 2]>| {
                let on = flag.unwrap_or(compiler.autolimits && range.is_some_and(|[lo, hi]| lo < hi));
                range.filter(|_| on)
            };
            let mut ctrl_range = limited(r.ctrllimited, r.ctrlrange);
            if r.inheritrange > 0.0 {
                if r.ctrlrange.is_some() {
                    return Err(fail(MjcfProblem::Conflict { first: "ctrlrange", second: "inheritrange" }));
                }
                let Some([lo, hi]) = joints[j].range else {
                    let why = "inheritrange needs a joint with a range";
                    return Err(fail(MjcfProblem::Unsupported { what: "inheritrange".into(), why }));
                };
                let (mean, radius) = ((lo + hi) / 2.0, (hi - lo) / 2.0 * r.inheritrange);
                ctrl_range = Some([mean - radius, mean + radius]);
            }
            let (gain, mut bias) = r.gain_bias();
            if r.biastype == "affine" && gain[0] == -bias[1] && bias[2] > 0.0 {
                // dampratio: kv = 2 ζ √(kp m), m = 1 / (G² (M⁻¹)_jj) at qpos0 (the inertia the
                // actuator sees with every other joint free: MuJoCo's, of the full tree)
                let m0 = m0.get_or_insert_with(|| reflected_inertia(full.unwrap_or(&model), joints));
                let mass = if r.gear != 0.0 { m0[j] / (r.gear * r.gear) } else { 0.0 };
                bias[2] = -bias[2] * 2.0 * (gain[0] * mass).sqrt();
            }
            list.push(Actuator {
                name,
                joint: j,
                gear: r.gear,
                gain,
                bias,
                ctrl_range,
                force_range: limited(r.forcelimited, r.forcerange),
            });
        }
    }
    let ranges: Vec<Option<[f64; 2]>> = joints.iter().map(|j| j.actuator_force_range).collect();
    let ranges = if ranges.iter().all(Option::is_none) { Vec::new() } else { ranges };
    if let Some(j) = joints.iter().find(|j| j.actuator_gravcomp) {
        let element =
            crate::error::MjcfElement { tag: "joint".into(), name: Some(j.name.clone()), body: None };
        let problem = MjcfProblem::Unsupported {
            what: "actuatorgravcomp".into(),
            why: "armdyn applies gravity compensation as a passive force only",
        };
        return Err(Error::parse(
            &files.0[j.file],
            Some(j.line),
            crate::error::ParseCause::Mjcf { element, problem },
        ));
    }
    model.with_actuators(list, ranges)
}

/// `1 / (M⁻¹)_jj` per one-axis joint (armature included; 0 for a multi-dof joint) at MuJoCo's
/// qpos0 (every one-axis joint at its `ref`; a ball or free joint's pose does not change the
/// one-axis joints' entries of M⁻¹: armdyn's velocities of the bodies are in their own frames,
/// and MuJoCo's differ from them by a rotation of the free joint's linear part only).
fn reflected_inertia(model: &Model, joints: &[&body::JointIr]) -> Vec<f64> {
    let mut q0 = model.neutral();
    for (mj, j) in joints.iter().zip(model.joints()) {
        if j.kind.is_one_axis() {
            q0[j.idx_q] = mj.reference;
        }
    }
    let mut data = crate::data::Data::new(model);
    let inverse =
        crate::algorithms::crba::crba(model, &mut data, &q0).ok().and_then(|m| m.clone().cholesky());
    let diagonal = |m_inv: &nalgebra::DMatrix<f64>, j: &crate::model::Joint| {
        if j.kind.is_one_axis() {
            1.0 / m_inv[(j.idx_v, j.idx_v)]
        } else {
            0.0
        }
    };
    match inverse.map(|c| c.inverse()) {
        Some(m_inv) => model.joints().iter().map(|j| diagonal(&m_inv, j)).collect(),
        None => vec![0.0; model.joints().len()],
    }
}

/// `<keyframe><key>`: q from `qpos` (default: every joint at its `ref`), q̇ from `qvel`, the
/// controls from `ctrl` (default zeros); with coupled joints the independent joints' values,
/// and a warning where a coupled joint's are not those its coupling gives.
fn keyframes(
    root: &El,
    files: &Files,
    model: Model,
    joints: &[&body::JointIr],
    warnings: &mut Vec<(usize, usize, String)>,
) -> Result<Model> {
    let (nv, nu) = (model.nv_full(), model.actuators().len());
    let mut keys: Vec<Keyframe> = Vec::new();
    for section in root.each("keyframe") {
        for el in section.each("key") {
            let a = Attrs { el, class: &[], body: None, files };
            let read = |attr: &'static str, n: usize, default: Vec<f64>| -> Result<Vec<f64>> {
                match a.list(attr)? {
                    None => Ok(default),
                    Some(v) if v.len() == n => Ok(v),
                    Some(v) => Err(a.fail(MjcfProblem::KeyframeLength { attr, found: v.len(), expected: n })),
                }
            };
            let q = read("qpos", nv, joints.iter().map(|j| j.reference).collect())?;
            let qd = read("qvel", nv, vec![0.0; nv])?;
            let ctrl = read("ctrl", nu, vec![0.0; nu])?;
            let name = el.attr("name").map_or_else(|| format!("key{}", keys.len()), String::from);
            if keys.iter().any(|k| k.name == name) {
                return Err(a.fail(MjcfProblem::DuplicateName { what: "key", name }));
            }
            let (q, qd) = equality::reduce_key(&model, &name, &q, &qd, &mut |text| {
                warnings.push((el.file, el.line, text));
            });
            keys.push(Keyframe { name, q, qd, ctrl });
        }
    }
    model.with_keyframes(keys)
}

/// The elements read but not modelled, one warning each.
fn notes(root: &El, joints: &[&body::JointIr], warnings: &mut Vec<(usize, usize, String)>) -> Result<()> {
    let name = |el: &El| el.attr("name").map(|n| format!(" '{n}'")).unwrap_or_default();
    if let Some(j) = joints.iter().find(|j| j.frictionloss > 0.0) {
        let text = format!(
            "joint '{}' and others with frictionloss: read as Coulomb friction τ_c sign(q̇) (MuJoCo's is a soft \
             dry-friction constraint)",
            j.name
        );
        warnings.push((j.file, j.line, text));
    }
    for section in root.each("equality") {
        for el in section.children.iter().filter(|el| el.tag != "joint") {
            let text =
                format!("<equality><{}>{}: not modelled (armdyn has no closed loops)", el.tag, name(el));
            warnings.push((el.file, el.line, text));
        }
    }
    for (tag, why) in [
        ("tendon", "armdyn has no tendons"),
        ("contact", "armdyn models no contacts"),
        ("sensor", "armdyn has no sensors"),
    ] {
        for section in root.each(tag) {
            for el in &section.children {
                warnings.push((
                    el.file,
                    el.line,
                    format!("<{tag}><{}>{}: not modelled ({why})", el.tag, name(el)),
                ));
            }
        }
    }
    Ok(())
}
