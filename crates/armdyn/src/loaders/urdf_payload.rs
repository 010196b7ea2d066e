//! Writing a payload into a URDF as a link of its own: the text unchanged but for a new link
//! carrying the payload's `<inertial>` and a fixed joint that holds it on the frame's link, just
//! before `</robot>`. Loaded back, the fixed joint is merged into the body of the joint that
//! moves the frame, which gives the dynamics of [`crate::Model::with_payload`].

use roxmltree::{Document, Node};

use crate::error::{Error, Format, NameKind, ParseCause, Result};
use crate::spatial::{Mat3, Vec3};

/// Returns `text` (a URDF) with a link named `name` (or `name_2`, `name_3`, … if taken)
/// carrying `mass` (kg) with its centre of mass `com` and inertia `inertia_com` about it (frame
/// axes), fixed by the joint `<name>_joint` at the origin of `frame`: a link, or a joint whose
/// child link is meant. `source` names the text in errors.
///
/// # Errors
/// [`Error::Parse`] for malformed XML or a `frame` that is neither a link nor a joint of the text.
pub fn with_payload_link(
    text: &str,
    source: &str,
    frame: &str,
    name: &str,
    mass: f64,
    com: Vec3,
    inertia_com: Mat3,
) -> Result<String> {
    let doc = Document::parse(text).map_err(|e| {
        let cause = ParseCause::Syntax { format: Format::Xml, detail: e.to_string() };
        Error::parse(source, Some(e.pos().row as usize), cause)
    })?;
    let robot = doc.root_element();
    let named = |tag: &str, n: &str| -> Option<Node> {
        robot.children().find(|c| c.has_tag_name(tag) && c.attribute("name") == Some(n))
    };
    let parent = match (named("link", frame), named("joint", frame)) {
        (Some(_), _) => frame.to_string(),
        (None, Some(joint)) => joint
            .children()
            .find(|c| c.has_tag_name("child"))
            .and_then(|c| c.attribute("link"))
            .map(str::to_string)
            .ok_or_else(|| {
                Error::parse(source, None, ParseCause::NotInUrdf { kind: NameKind::Link, name: frame.into() })
            })?,
        (None, None) => {
            return Err(Error::parse(
                source,
                None,
                ParseCause::NotInUrdf { kind: NameKind::Link, name: frame.into() },
            ))
        }
    };
    let taken = |n: &str| named("link", n).is_some() || named("joint", &format!("{n}_joint")).is_some();
    let mut link = name.to_string();
    let mut k = 2;
    while taken(&link) {
        link = format!("{name}_{k}");
        k += 1;
    }
    let inertial = super::urdf_write::inertial_element(mass, &com, &inertia_com, "    ");
    let xml = format!(
        "  <link name=\"{link}\">\n    {inertial}\n  </link>\n  <joint name=\"{link}_joint\" type=\"fixed\">\n    \
         <parent link=\"{parent}\"/>\n    <child link=\"{link}\"/>\n    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n  </joint>\n"
    );
    let close = robot.range().end - "</robot>".len();
    if !text[..robot.range().end].ends_with("</robot>") {
        return Err(Error::parse(
            source,
            None,
            ParseCause::Syntax {
                format: Format::Xml,
                detail: "the <robot> element has no closing tag".into(),
            },
        ));
    }
    let mut out = text.to_string();
    out.insert_str(close, &xml);
    Ok(out)
}
