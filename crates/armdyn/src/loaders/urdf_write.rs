//! Writing a model's dynamic parameters back into its URDF text (for identified models).
//!
//! The output is the input text with three kinds of edits and nothing else changed (comments,
//! visuals, collisions, limits, meshes stay as they were):
//!
//! - the child link of every moving joint gets an `<inertial>` holding the whole body of that
//!   joint ([`crate::model::Joint::body`]: mass, centre of mass and inertia about it, in the link
//!   frame, which is the joint frame);
//! - the `<inertial>` of every link fixed to such a child link is removed, since the body
//!   already contains it (armdyn and Pinocchio merge fixed links the same way, so the dynamics
//!   are those of `model`);
//! - every moving joint gets `<dynamics damping friction>` with the joint's viscous and Coulomb
//!   friction (URDF's friction is symmetric: a direction-dependent pair is written as its mean).

use roxmltree::{Document, Node};

use crate::error::{Error, Format, NameKind, ParseCause, Result};
use crate::model::Model;

fn element<'a, 'i>(parent: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    parent.children().find(|c| c.has_tag_name(name))
}

/// The `<inertial>` element of a body (mass m, centre of mass c, inertia I_c about c).
fn inertial_xml(model: &Model, k: usize, indent: &str) -> String {
    let body = &model.joints()[k].body;
    inertial_element(body.mass, &body.com(), &body.inertia_com(), indent)
}

/// An `<inertial>` element: mass `mass`, centre of mass `c`, inertia `i` about c in the link's
/// axes; its inner lines indented by `indent` and two spaces, the closing tag by `indent`.
pub(crate) fn inertial_element(
    mass: f64,
    c: &crate::spatial::Vec3,
    i: &crate::spatial::Mat3,
    indent: &str,
) -> String {
    format!(
        "<inertial>\n{indent}  <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n{indent}  <mass value=\"{}\"/>\n{indent}  \
         <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n{indent}</inertial>",
        c.x,
        c.y,
        c.z,
        mass,
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)]
    )
}

/// The indentation of the line `pos` is on.
fn indent_at(text: &str, pos: usize) -> String {
    let start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
    text[start..pos].chars().take_while(|c| c.is_whitespace()).collect()
}

/// Returns `text` (a URDF that loads as a model with `model`'s joints) with `model`'s bodies and
/// friction written in (see the module docs). `source` names the text in errors.
///
/// # Errors
/// [`Error::Parse`] for malformed XML, or when a moving joint of `model` or its child link is not
/// in the text.
pub fn with_dynamics(text: &str, source: &str, model: &Model) -> Result<String> {
    let err =
        |kind, name: &str| Error::parse(source, None, ParseCause::NotInUrdf { kind, name: name.into() });
    let doc = Document::parse(text).map_err(|e| {
        let cause = ParseCause::Syntax { format: Format::Xml, detail: e.to_string() };
        Error::parse(source, Some(e.pos().row as usize), cause)
    })?;
    let robot = doc.root_element();
    let links: Vec<Node> = robot.children().filter(|c| c.has_tag_name("link")).collect();
    let joints: Vec<Node> = robot.children().filter(|c| c.has_tag_name("joint")).collect();
    let link_named = |name: &str| links.iter().copied().find(|l| l.attribute("name") == Some(name));
    let link_of =
        |j: Node, which: &str| element(j, which).and_then(|e| e.attribute("link")).map(str::to_string);
    // (byte range to replace, replacement), applied from the end
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for (k, joint) in model.joints().iter().enumerate() {
        let node = joints
            .iter()
            .copied()
            .find(|j| j.attribute("name") == Some(joint.name.as_str()))
            .ok_or_else(|| err(NameKind::Joint, &joint.name))?;
        // the body: on the child link, taken off every link fixed to it
        let child = link_named(&joint.link).ok_or_else(|| err(NameKind::Link, &joint.link))?;
        let mut merged = vec![joint.link.clone()];
        let mut next = 0;
        while next < merged.len() {
            let parent = merged[next].clone();
            next += 1;
            for j in &joints {
                if j.attribute("type") == Some("fixed")
                    && link_of(*j, "parent").as_deref() == Some(parent.as_str())
                {
                    if let Some(c) = link_of(*j, "child") {
                        merged.push(c);
                    }
                }
            }
        }
        for name in &merged[1..] {
            if let Some(inertial) = link_named(name).and_then(|l| element(l, "inertial")) {
                edits.push((inertial.range(), String::new()));
            }
        }
        let range = child.range();
        let indent = indent_at(text, range.start) + "  ";
        let new = inertial_xml(model, k, &indent);
        match element(child, "inertial") {
            Some(inertial) => edits.push((inertial.range(), new)),
            None if text[range.clone()].ends_with("/>") => {
                let open = text[range.clone()].trim_end_matches("/>").trim_end().to_string();
                let outer = indent_at(text, range.start);
                edits.push((range, format!("{open}>\n{indent}{new}\n{outer}</link>")));
            }
            None => {
                let close = range.start + text[range.clone()].rfind("</link>").unwrap_or(range.len());
                edits.push((close..close, format!("  {new}\n{}", indent_at(text, range.start))));
            }
        }
        // the friction
        let friction = 0.5 * (joint.friction + joint.friction_negative);
        let dynamics = format!("<dynamics damping=\"{}\" friction=\"{}\"/>", joint.damping, friction);
        match element(node, "dynamics") {
            Some(d) => edits.push((d.range(), dynamics)),
            None => {
                let range = node.range();
                let close = range.start + text[range.clone()].rfind("</joint>").unwrap_or(range.len());
                let indent = indent_at(text, range.start);
                edits.push((close..close, format!("  {dynamics}\n{indent}")));
            }
        }
    }
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut out = text.to_string();
    for (range, replacement) in edits {
        out.replace_range(range, &replacement);
    }
    Ok(out)
}
