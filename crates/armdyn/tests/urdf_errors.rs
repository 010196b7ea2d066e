//! Every class of bad URDF gives an error that names the element and its line.

use armdyn::loaders::urdf;
use armdyn::Friction;

/// The error message for `text`, loaded as `bad.urdf`.
fn error(text: &str) -> String {
    match urdf::from_str(text, "bad.urdf") {
        Ok(m) => panic!("expected an error, loaded a model with nv = {}", m.nv()),
        Err(e) => e.to_string(),
    }
}

/// The 1-based line on which `marker` first appears in `text`.
fn line_of(text: &str, marker: &str) -> usize {
    let at = text.find(marker).unwrap_or_else(|| panic!("marker {marker} not in the text"));
    text[..at].matches('\n').count() + 1
}

fn assert_has(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "error message {message:?} does not contain {p:?}");
    }
}

const LINK: &str =
    r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;

/// A URDF of one element a line: `<robot name="r">`, `elements`, `</robot>` (so element k is on
/// line k + 2).
fn robot(elements: &[String]) -> String {
    format!("<robot name=\"r\">\n{}\n</robot>", elements.join("\n"))
}

/// A link with the unit inertial [`LINK`].
fn link(name: &str) -> String {
    format!("<link name=\"{name}\">{LINK}</link>")
}

/// A link without an inertial.
fn massless(name: &str) -> String {
    format!("<link name=\"{name}\"/>")
}

/// A joint of type `ty` from `parent` to `child`.
fn joint_of_type(ty: &str, name: &str, parent: &str, child: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"{ty}\"><parent link=\"{parent}\"/><child link=\"{child}\"/></joint>"
    )
}

/// A revolute joint from `parent` to `child`.
fn joint(name: &str, parent: &str, child: &str) -> String {
    joint_of_type("revolute", name, parent, child)
}

fn two_links(joint_body: &str) -> String {
    format!(
        "<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"arm\">{LINK}</link>\n  \
         <joint name=\"j1\" type=\"revolute\">\n    {joint_body}\n  </joint>\n</robot>\n"
    )
}

#[test]
fn malformed_xml_gives_the_parser_line() {
    let text = "<robot name=\"r\">\n  <link name=\"base\">\n  </linc>\n</robot>\n";
    let e = error(text);
    assert_has(&e, &["bad.urdf:3:", "malformed XML"]);
}

#[test]
fn root_element_must_be_robot() {
    let e = error("<?xml version=\"1.0\"?>\n<model name=\"r\"/>\n");
    assert_has(&e, &["bad.urdf:2:", "<model>", "<robot>"]);
}

#[test]
fn missing_parent_link_names_joint_and_link() {
    let text = two_links(r#"<parent link="nowhere"/><child link="arm"/>"#);
    let e = error(&text);
    let line = line_of(&text, "<joint name=\"j1\"");
    assert_has(&e, &[&format!("bad.urdf:{line}:"), "joint 'j1'", "parent link 'nowhere' does not exist"]);
}

#[test]
fn missing_child_link_names_joint_and_link() {
    let text = two_links(r#"<parent link="base"/><child link="elbow"/>"#);
    let e = error(&text);
    let line = line_of(&text, "<joint name=\"j1\"");
    assert_has(&e, &[&format!("bad.urdf:{line}:"), "joint 'j1'", "child link 'elbow' does not exist"]);
}

#[test]
fn missing_parent_element_is_an_error() {
    let text = two_links(r#"<child link="arm"/>"#);
    let e = error(&text);
    let line = line_of(&text, "<joint name=\"j1\"");
    assert_has(&e, &[&format!("bad.urdf:{line}:"), "joint 'j1'", "no <parent> element"]);
}

#[test]
fn duplicate_link_name_gives_both_lines() {
    let text = robot(&[massless("base"), link("arm"), massless("arm"), joint("j1", "base", "arm")]);
    let e = error(&text);
    assert_has(&e, &["bad.urdf:4:", "duplicate link name 'arm'", "first defined on line 3"]);
}

#[test]
fn duplicate_joint_name_gives_both_lines() {
    let text =
        robot(&[massless("base"), link("a"), link("b"), joint("j", "base", "a"), joint("j", "a", "b")]);
    let e = error(&text);
    assert_has(&e, &["bad.urdf:6:", "duplicate joint name 'j'", "first defined on line 5"]);
}

#[test]
fn link_with_two_parents_points_at_the_second_joint() {
    let text = robot(&[
        massless("base"),
        link("a"),
        link("b"),
        joint("ja", "base", "a"),
        joint("jb", "base", "b"),
        joint("again", "b", "a"),
    ]);
    let e = error(&text);
    assert_has(&e, &["bad.urdf:7:", "link 'a' has two parent joints", "'ja'", "'again'"]);
}

#[test]
fn kinematic_loop_names_a_joint_of_the_loop() {
    // base -> a is fine; b -> c -> b is a loop cut off from the root.
    let text = robot(&[
        massless("base"),
        link("a"),
        link("b"),
        link("c"),
        joint("ja", "base", "a"),
        joint("jbc", "b", "c"),
        joint("jcb", "c", "b"),
    ]);
    let e = error(&text);
    assert_has(&e, &["bad.urdf:8:", "kinematic loop", "links b, c", "joint 'jcb' leads into link 'b'"]);
}

#[test]
fn loop_through_every_link_has_no_root() {
    let text = robot(&[link("a"), link("b"), joint("jab", "a", "b"), joint("jba", "b", "a")]);
    let e = error(&text);
    assert_has(&e, &["bad.urdf:1:", "no root link", "kinematic loop"]);
}

#[test]
fn several_roots_point_at_the_stray_link() {
    let text = robot(&[massless("base"), link("arm"), massless("stray"), joint("j1", "base", "arm")]);
    let e = error(&text);
    assert_has(&e, &["bad.urdf:4:", "several root links (base, stray)"]);
}

#[test]
fn negative_mass_points_at_the_mass_element() {
    let text = "<robot name=\"r\">\n<link name=\"base\"/>\n<link name=\"arm\">\n<inertial>\n\
                <mass value=\"-2\"/>\n<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>\n\
                </inertial>\n</link>\n\
                <joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/></joint>\n</robot>";
    let e = error(text);
    assert_has(&e, &["bad.urdf:5:", "link 'arm'", "negative mass -2"]);
}

fn with_inertia(inertia: &str) -> String {
    format!(
        "<robot name=\"r\">\n<link name=\"base\"/>\n<link name=\"arm\">\n<inertial>\n<mass value=\"1\"/>\n\
         <inertia {inertia}/>\n</inertial>\n</link>\n\
         <joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/></joint>\n</robot>"
    )
}

#[test]
fn inertia_that_is_not_positive_semi_definite_is_rejected() {
    let e = error(&with_inertia(r#"ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1""#));
    assert_has(&e, &["bad.urdf:6:", "link 'arm'", "not positive semi-definite"]);
}

#[test]
fn inertia_violating_the_triangle_inequality_is_rejected() {
    let e = error(&with_inertia(r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3""#));
    assert_has(&e, &["bad.urdf:6:", "link 'arm'", "triangle inequality"]);
}

/// The triangle inequality is judged on the bodies the dynamics sees: a link that breaks it
/// alone (example-robot-data's 1 µg placeholder links, whose tensor is 1e-6 in every entry) but
/// is merged by a fixed joint into a physical body, or fixed to the world, loads with a warning
/// naming where it went (b1-z1.urdf as published, on a fixed base and on a free-flyer); a moving
/// body that breaks it is refused, as above.
#[test]
fn a_placeholder_link_merged_into_a_physical_body_loads_with_a_warning() {
    let placeholder = r#"<inertial><mass value="1e-6"/><inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/></inertial>"#;
    let text = format!(
        r#"<robot name="r">
  <link name="base"/>
  <link name="arm"><inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="pad">{placeholder}</link>
  <link name="stand">{placeholder}</link>
  <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
  <joint name="glue" type="fixed"><parent link="arm"/><child link="pad"/></joint>
  <joint name="bolt" type="fixed"><parent link="base"/><child link="stand"/></joint>
</robot>"#
    );
    let m = urdf::from_str(&text, "ok.urdf").unwrap();
    let w = m.warnings();
    assert!(
        w.iter().any(|w| w.contains("link 'pad'") && w.contains("merged into the body of joint 'j'")),
        "{w:?}"
    );
    assert!(w.iter().any(|w| w.contains("link 'stand'") && w.contains("fixed to the world")), "{w:?}");
    // the placeholder alone on a moving joint is a body of its own: refused, at its tensor's line
    let alone =
        text.replace(r#"<joint name="glue" type="fixed">"#, r#"<joint name="glue" type="continuous">"#);
    let e = error(&alone);
    let line = line_of(&alone, r#"<link name="pad">"#);
    assert_has(&e, &[&format!("bad.urdf:{line}:"), "link 'pad'", "triangle inequality"]);
    // b1-z1 as example-robot-data publishes it
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/pinocchio-floating/urdf");
    for root in [armdyn::model::JointKind::Fixed, armdyn::model::JointKind::FreeFlyer] {
        let options = urdf::LoadOptions { root, ..Default::default() };
        let m = urdf::from_file_with(dir.join("b1-z1.urdf"), &options).unwrap();
        assert!(m.warnings().iter().any(|w| w.contains("link 'base'")), "{:?}", m.warnings());
    }
}

#[test]
fn non_numeric_values_name_attribute_and_element() {
    let e = error(&with_inertia(r#"ixx="1" ixy="0" ixz="0" iyy="heavy" iyz="0" izz="1""#));
    assert_has(&e, &["bad.urdf:6:", "link 'arm'", "iyy=\"heavy\"", "'heavy' is not a number"]);

    let text = two_links("<parent link=\"base\"/><child link=\"arm\"/>\n    <origin xyz=\"0 a 0\"/>");
    let e = error(&text);
    let line = line_of(&text, "<origin");
    assert_has(
        &e,
        &[&format!("bad.urdf:{line}:"), "joint 'j1'", "<origin xyz=\"0 a 0\">", "'a' is not a finite number"],
    );

    let text = two_links("<parent link=\"base\"/><child link=\"arm\"/>\n    <origin xyz=\"0 0\"/>");
    assert_has(&error(&text), &["needs 3 numbers, found 2"]);

    let text =
        two_links("<parent link=\"base\"/><child link=\"arm\"/>\n    <limit lower=\"-1\" upper=\"nan\"/>");
    let e = error(&text);
    let line = line_of(&text, "<limit");
    assert_has(&e, &[&format!("bad.urdf:{line}:"), "joint 'j1'", "upper=\"nan\"", "not finite"]);
}

#[test]
fn missing_mass_or_inertia_element_is_an_error() {
    let text = "<robot name=\"r\">\n<link name=\"base\"/>\n<link name=\"arm\">\n<inertial><mass value=\"1\"/></inertial>\n</link>\n\
                <joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/></joint>\n</robot>";
    assert_has(&error(text), &["bad.urdf:4:", "link 'arm'", "without an <inertia> element"]);
}

/// `floating` and `planar` joints load (they were refused before issue #28) as a free-flyer
/// (nq 7, nv 6) and a planar joint (nq 4, nv 3); an unknown type is still an error.
#[test]
fn floating_and_planar_joints_load_and_unknown_types_are_errors() {
    for (ty, nq, nv) in [("floating", 7, 6), ("planar", 4, 3)] {
        let text = robot(&[massless("base"), link("arm"), joint_of_type(ty, "free", "base", "arm")]);
        let model = armdyn::loaders::urdf::from_str(&text, "ok.urdf").unwrap_or_else(|e| panic!("{ty}: {e}"));
        assert_eq!((model.nq(), model.nv()), (nq, nv), "{ty}");
    }
    let text = robot(&[massless("base"), link("arm"), joint_of_type("hinge", "hinge", "base", "arm")]);
    assert_has(&error(&text), &["bad.urdf:4:", "joint 'hinge'", "unknown joint type 'hinge'"]);
}

#[test]
fn zero_axis_on_a_moving_joint_is_an_error() {
    let text = two_links("<parent link=\"base\"/><child link=\"arm\"/>\n    <axis xyz=\"0 0 0\"/>");
    let e = error(&text);
    let line = line_of(&text, "<axis");
    assert_has(&e, &[&format!("bad.urdf:{line}:"), "joint 'j1'", "<axis xyz> is zero"]);
}

#[test]
fn negative_damping_names_the_joint() {
    let text = two_links("<parent link=\"base\"/><child link=\"arm\"/>\n    <dynamics damping=\"-0.5\"/>");
    let e = error(&text);
    let line = line_of(&text, "<joint name=\"j1\"");
    assert_has(&e, &[&format!("bad.urdf:{line}:"), "joint 'j1'", "damping = -0.5"]);
}

#[test]
fn unreadable_file_names_the_path() {
    let e = urdf::from_file("/nonexistent/robot.urdf").unwrap_err().to_string();
    assert_has(&e, &["/nonexistent/robot.urdf"]);
}

#[test]
fn massless_end_warns_at_load_and_fails_forward_dynamics() {
    // The second joint moves only a massless link: M is singular.
    let text = robot(&[
        massless("base"),
        link("arm"),
        massless("hand"),
        joint("j1", "base", "arm"),
        joint("wrist", "arm", "hand"),
    ]);
    let model = urdf::from_str(&text, "end.urdf").unwrap();
    assert!(
        model.warnings().iter().any(|w| w.contains("joint 'wrist'") && w.contains("singular")),
        "warnings: {:?}",
        model.warnings()
    );
    let mut data = armdyn::Data::new(&model);
    let e =
        armdyn::aba(&model, &mut data, &[0.1, 0.2], &[0.0, 0.0], &[1.0, 1.0], Friction::None).unwrap_err();
    assert!(
        matches!(e, armdyn::AlgorithmError::SingularMassMatrix { ref joint, .. } if joint == "wrist"),
        "{e}"
    );
}
