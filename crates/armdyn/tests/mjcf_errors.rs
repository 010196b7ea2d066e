//! Bad MJCF: every class of error is one line naming the file, the line and the element.

use armdyn::loaders::mjcf::{from_str, from_str_with, Includes};

fn err(xml: &str) -> String {
    from_str(xml, "bad.xml").expect_err("the model must be refused").to_string()
}

fn body(inner: &str) -> String {
    format!("<mujoco>\n<worldbody>\n<body name=\"b\">\n{inner}\n</body>\n</worldbody>\n</mujoco>\n")
}

fn one_line(e: &str) {
    assert!(!e.contains('\n'), "{e}");
}

#[test]
fn every_bad_input_is_one_line_naming_file_line_and_element() {
    let cases: Vec<(String, &str)> = vec![
        ("<mujoco><worldbody><body></worldbody></mujoco>".into(), "bad.xml:1: malformed XML"),
        ("<robot name=\"x\"/>".into(), "bad.xml:1: <robot>: the root element is <robot>, expected <mujoco>"),
        (body("<joint name=\"j\" type=\"screw\"/>\n<geom size=\"0.1\"/>"), "bad.xml:4: <joint> 'j': unknown joint type 'screw'"),
        (body("<joint name=\"j\" class=\"nope\"/>\n<geom size=\"0.1\"/>"), "bad.xml:4: <joint> 'j': class 'nope' is not defined"),
        (body("<joint name=\"j\" axis=\"0 0 0\"/>\n<geom size=\"0.1\"/>"), "bad.xml:4: <joint> 'j': axis=\"0 0 0\" has zero length"),
        (body("<joint name=\"j\"/>\n<inertial mass=\"0\" diaginertia=\"1 1 1\"/>"), "bad.xml:5: <inertial> 'b': mass 0 must be positive"),
        (body("<joint name=\"j\"/>\n<inertial mass=\"-1\" diaginertia=\"1 1 1\"/>"), "bad.xml:5: <inertial> 'b': mass -1 must be positive"),
        (body("<joint name=\"j\"/>\n<inertial mass=\"1\" diaginertia=\"1 1 3\"/>"), "bad.xml:5: <inertial> 'b': principal moments"),
        (body("<joint name=\"j\"/>\n<inertial mass=\"1\" fullinertia=\"1 1 1 2 0 0\"/>"), "bad.xml:5: <inertial> 'b': inertia tensor is not positive semi-definite"),
        (body("<joint name=\"j\"/>\n<geom type=\"mesh\" mesh=\"m\"/>"), "bad.xml:5: <geom> 'b': body 'b' has no <inertial> and its mass would come from mesh geom"),
        (body("<joint name=\"j\" type=\"ball\"/>\n<joint name=\"h\"/>\n<geom size=\"0.1\"/>"), "bad.xml:5: <joint> 'h': a rotation after a ball joint in one body is not supported"),
        (body("<freejoint name=\"f\"/>\n<joint name=\"h\"/>\n<geom size=\"0.1\"/>"), "bad.xml:4: <joint> 'f': a free joint beside other joints is not supported"),
        (body("<geom size=\"0.1\"/>\n<body name=\"c\"><freejoint name=\"f\"/><geom size=\"0.1\"/></body>"), "bad.xml:5: <joint> 'f': a free joint in a nested body is not supported"),
        (body("<joint name=\"f\" type=\"free\" armature=\"0.1\"/>\n<geom size=\"0.1\"/>"), "bad.xml:4: <joint> 'f': armature on a free joint is not supported"),
        (body("<joint name=\"j\" type=\"ball\" frictionloss=\"0.1\"/>\n<geom size=\"0.1\"/>"), "bad.xml:4: <joint> 'j': frictionloss on the ball joint is not supported"),
        (body("<joint name=\"j\" type=\"ball\" stiffness=\"2\"/>\n<geom size=\"0.1\"/>"), "bad.xml:4: <joint> 'j': stiffness on the ball joint is not supported"),
        ("<mujoco>\n<worldbody>\n<body name=\"b\"><freejoint name=\"f\"/><geom size=\"1\"/></body>\n</worldbody>\n<actuator>\n<motor name=\"m\" joint=\"f\"/>\n</actuator>\n</mujoco>".into(), "bad.xml:6: <motor> 'm': an actuator on the free joint 'f' is not supported"),
        ("<mujoco>\n<worldbody>\n<body name=\"b\"><freejoint name=\"f\"/><geom size=\"1\"/></body>\n</worldbody>\n<keyframe>\n<key name=\"k\" qpos=\"0 0 0 0 0 0 0\"/>\n</keyframe>\n</mujoco>".into(), "bad.xml:6: <key> 'k': qpos=\"0 0 0 0 0 0 0\" is no rotation (a zero quaternion)"),
        ("<mujoco>\n<worldbody>\n<body name=\"b\"><freejoint name=\"f\"/><geom size=\"1\"/></body>\n</worldbody>\n<keyframe>\n<key name=\"k\" qpos=\"0 0 0 1 0 0\"/>\n</keyframe>\n</mujoco>".into(), "bad.xml:6: <key> 'k': qpos has 6 numbers, but the model has 7"),
        (body("<joint name=\"j\" damping=\"x\"/>\n<geom size=\"0.1\"/>"), "bad.xml:4: <joint> 'j': damping=\"x\": 'x' is not a finite number"),
        (body("<joint name=\"j\" damping=\"-1\"/>\n<geom size=\"0.1\"/>"), "bad.xml:4: <joint> 'j': damping=\"-1\" must not be negative"),
        (body("<joint name=\"j\"/>\n<geom size=\"0.1\" quat=\"0 0 0 0\"/>"), "bad.xml:5: <geom> of body 'b': quat=\"0 0 0 0\" is no rotation"),
        (body("<joint name=\"j\"/>"), "bad.xml:3: <body> 'b': body 'b' moves no mass"),
        (body("<include file=\"a.xml\"/>"), "bad.xml:4: <include> 'a.xml': cannot read the included file"),
        ("<mujoco>\n<worldbody>\n<body name=\"b\"><joint name=\"j\"/><geom size=\"1\"/></body>\n</worldbody>\n<actuator>\n<motor joint=\"k\"/>\n</actuator>\n</mujoco>".into(), "bad.xml:6: <motor>: joint=\"k\" names no joint of the model"),
        ("<mujoco>\n<worldbody>\n<body name=\"b\"><joint name=\"j\"/><geom size=\"1\"/></body>\n</worldbody>\n<keyframe>\n<key name=\"k\" qpos=\"1 2\"/>\n</keyframe>\n</mujoco>".into(), "bad.xml:6: <key> 'k': qpos has 2 numbers, but the model has 1"),
    ];
    for (xml, expected) in cases {
        let e = err(&xml);
        one_line(&e);
        assert!(e.starts_with(expected), "expected '{expected}…', got '{e}'");
    }
}

#[test]
fn include_cycles_and_missing_files_name_the_include() {
    let files = [
        ("a.xml", "<mujoco>\n<include file=\"b.xml\"/>\n</mujoco>"),
        ("b.xml", "<mujoco>\n\n<include file=\"a.xml\"/>\n</mujoco>"),
    ];
    let main = "<mujoco>\n<include file=\"a.xml\"/>\n</mujoco>";
    let e = from_str_with(main, "main.xml", &Includes::Memory(&files)).unwrap_err().to_string();
    one_line(&e);
    assert!(e.starts_with("b.xml:3: <include> 'a.xml': include cycle: a.xml → b.xml → a.xml"), "{e}");
    let e = from_str_with(
        "<mujoco>\n<include file=\"c.xml\"/>\n</mujoco>",
        "main.xml",
        &Includes::Memory(&files),
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("main.xml:2: <include> 'c.xml': cannot read the included file 'c.xml'"), "{e}");
    let e = from_str_with(main, "main.xml", &Includes::None).unwrap_err().to_string();
    assert!(e.contains("the model was not read from a file"), "{e}");
}

#[test]
fn an_included_file_and_default_classes_build_the_model() {
    let files = [(
        "arm.xml",
        "<mujoco>\n<default><default class=\"j\"><joint axis=\"0 1 0\" range=\"-90 90\" damping=\"2\"/></default></default>\n\
         <worldbody><body name=\"b\" childclass=\"j\"><joint name=\"hinge\"/><geom size=\"0.1\" mass=\"3\"/></body></worldbody>\n</mujoco>",
    )];
    let main = "<mujoco model=\"m\">\n<include file=\"arm.xml\"/>\n</mujoco>";
    let model = from_str_with(main, "main.xml", &Includes::Memory(&files)).unwrap();
    let j = &model.joints()[0];
    assert_eq!((j.name.as_str(), j.damping), ("hinge", 2.0));
    assert_eq!(j.axis, armdyn::spatial::Vec3::y());
    assert!((j.limits.upper.unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert_eq!(model.total_mass(), 3.0);
}
