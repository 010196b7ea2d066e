//! The `<visual>` elements of a URDF's links, as [`Visual`]s (see [`crate::model::visual`]).
//!
//! ```text
//! <link name="L"><visual>
//!   <origin xyz="x y z" rpy="r p y"/>                      (default identity)
//!   <geometry> one of
//!     <box size="x y z"/>  <cylinder radius="r" length="l"/>  <sphere radius="r"/>
//!     <capsule radius="r" length="l"/>  <mesh filename="F" scale="sx sy sz"/>
//!   </geometry>
//!   <material name="M"><color rgba="r g b a"/></material>   (or a robot-level material named M)
//! </visual></link>
//! ```
//!
//! Visuals do not change the dynamics, so a file that loaded before visuals were read still
//! loads: a `<visual>` that cannot be read (no or an unknown geometry, a number that does not
//! parse, a size ≤ 0) is skipped with a warning in [`crate::Model::warnings`] that names the link,
//! the line and the problem. A colour that cannot be read is dropped the same way.

use std::collections::HashMap;
use std::path::Path;

use roxmltree::Node;

use crate::error::{Error, ModelError};
use crate::model::{check_visual, Geometry, Visual};
use crate::spatial::{rpy, Se3, Vec3};

/// The colours of the robot-level `<material name><color rgba/></material>` elements, by name.
pub(super) fn materials(robot: Node) -> HashMap<String, [f64; 4]> {
    robot
        .children()
        .filter(|n| n.has_tag_name("material"))
        .filter_map(|m| Some((m.attribute("name")?.to_string(), color(m).ok()??)))
        .collect()
}

/// Reads every `<visual>` of `link_node`; returns the visuals and a warning per one skipped.
/// `line` gives a node's 1-based line.
pub(super) fn visuals(
    link_node: Node,
    link: &str,
    materials: &HashMap<String, [f64; 4]>,
    directory: Option<&Path>,
    line: &dyn Fn(Node) -> usize,
) -> (Vec<Visual>, Vec<String>) {
    let (mut out, mut warnings) = (Vec::new(), Vec::new());
    for node in link_node.children().filter(|n| n.has_tag_name("visual")) {
        let warn =
            |problem: String| format!("link '{link}' (line {}): <visual> skipped: {problem}", line(node));
        let visual = match read(node, link, directory) {
            Ok(v) => v,
            Err(problem) => {
                warnings.push(warn(problem));
                continue;
            }
        };
        if let Err(e) = check_visual(&visual) {
            let problem = match &e {
                Error::Model(cause) => match &**cause {
                    ModelError::Visual { geometry, problem, .. } => format!("{geometry}: {problem}"),
                    other => other.to_string(),
                },
                other => other.to_string(),
            };
            warnings.push(warn(problem));
            continue;
        }
        let color = match node.children().find(|n| n.has_tag_name("material")) {
            None => None,
            Some(m) => match color(m) {
                Ok(Some(c)) => Some(c),
                Ok(None) => m.attribute("name").and_then(|name| materials.get(name).copied()),
                Err(problem) => {
                    warnings.push(format!(
                        "link '{link}' (line {}): <material> colour ignored: {problem}",
                        line(m)
                    ));
                    None
                }
            },
        };
        out.push(Visual { color, ..visual });
    }
    let warnings = warnings.iter().map(|w| crate::error::one_line(w).into_owned()).collect();
    (out, warnings)
}

/// One `<visual>` without its colour; `Err` says why it cannot be read.
fn read(node: Node, link: &str, directory: Option<&Path>) -> Result<Visual, String> {
    let origin = match node.children().find(|n| n.has_tag_name("origin")) {
        Some(o) => {
            let r = numbers(o, "rpy", 3)?.unwrap_or_else(|| vec![0.0; 3]);
            let t = numbers(o, "xyz", 3)?.unwrap_or_else(|| vec![0.0; 3]);
            Se3::new(rpy(r[0], r[1], r[2]), Vec3::new(t[0], t[1], t[2]))
        }
        None => Se3::identity(),
    };
    let geometry_node =
        node.children().find(|n| n.has_tag_name("geometry")).ok_or("no <geometry>".to_string())?;
    let shape = geometry_node.children().find(|n| n.is_element()).ok_or("an empty <geometry>".to_string())?;
    let number = |attr: &str| -> Result<f64, String> {
        Ok(numbers(shape, attr, 1)?.ok_or(format!("<{}> has no {attr}", shape.tag_name().name()))?[0])
    };
    let geometry = match shape.tag_name().name() {
        "box" => {
            let s = numbers(shape, "size", 3)?.ok_or("<box> has no size".to_string())?;
            Geometry::Box { size: Vec3::new(s[0], s[1], s[2]) }
        }
        "cylinder" => Geometry::Cylinder { radius: number("radius")?, length: number("length")? },
        "capsule" => Geometry::Capsule { radius: number("radius")?, length: number("length")? },
        "sphere" => Geometry::Sphere { radius: number("radius")? },
        "mesh" => {
            let filename = shape.attribute("filename").ok_or("<mesh> has no filename".to_string())?;
            let scale = match numbers(shape, "scale", 3) {
                Ok(Some(s)) => Vec3::new(s[0], s[1], s[2]),
                Ok(None) => Vec3::repeat(1.0),
                // one number: the same scale on every axis
                Err(e) => match numbers(shape, "scale", 1) {
                    Ok(Some(s)) => Vec3::repeat(s[0]),
                    _ => return Err(e),
                },
            };
            Geometry::Mesh {
                filename: filename.trim().to_string(),
                directory: directory.map(Path::to_path_buf),
                scale,
            }
        }
        other => return Err(format!("unknown geometry <{other}>")),
    };
    Ok(Visual { link: link.into(), origin, geometry, color: None })
}

/// The `rgba` of a `<material>`'s `<color>` (`Ok(None)`: no colour given).
fn color(material: Node) -> Result<Option<[f64; 4]>, String> {
    let Some(c) = material.children().find(|n| n.has_tag_name("color")) else { return Ok(None) };
    let Some(v) = numbers(c, "rgba", 4)? else { return Ok(None) };
    if let Some(x) = v.iter().find(|x| !(0.0..=1.0).contains(*x)) {
        return Err(format!("rgba component {x} is not in [0, 1]"));
    }
    Ok(Some([v[0], v[1], v[2], v[3]]))
}

/// `count` finite numbers in attribute `attr` (`Ok(None)`: no such attribute).
fn numbers(node: Node, attr: &str, count: usize) -> Result<Option<Vec<f64>>, String> {
    let Some(text) = node.attribute(attr) else { return Ok(None) };
    let tag = node.tag_name().name();
    let parts: Vec<&str> = text.split_whitespace().collect();
    if parts.len() != count {
        let cut: String = text.chars().take(40).collect();
        return Err(format!("<{tag} {attr}=\"{cut}\">: {} numbers, expected {count}", parts.len()));
    }
    parts
        .iter()
        .map(|p| match p.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => {
                let cut: String = p.chars().take(40).collect();
                Err(format!("<{tag} {attr}>: '{cut}' is not a finite number"))
            }
        })
        .collect::<Result<Vec<f64>, String>>()
        .map(Some)
}
