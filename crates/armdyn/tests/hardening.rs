//! Regression tests of issue #18 (hostile input): each test is named for what used to fail and
//! asserts the clean one-line error or the correct answer. The fuzz findings replay in
//! `fuzz_regressions.rs`.

use armdyn::loaders::{model_file, urdf, MAX_XML_DEPTH};
use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder, MAX_JOINTS};
use armdyn::simulate::{Input, Settings, Simulator, TorqueSeries};
use armdyn::spatial::{Mat3, Se3, Vec3};
use armdyn::testing::{random_model, RandomModelOptions};
use armdyn::Error;

/// The error as printed: one line, no control characters.
fn one_line(e: &Error) -> String {
    let s = e.to_string();
    assert!(!s.chars().any(char::is_control), "control character in {s:?}");
    s
}

fn pendulum_urdf(com: &str, mass: &str, origin: &str) -> String {
    format!(
        r#"<robot name="r">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="{com}"/><mass value="{mass}"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="base"/><child link="arm"/><origin xyz="{origin}"/><axis xyz="0 1 0"/>
  </joint>
</robot>"#
    )
}

fn native_toml(joint_extra: &str) -> String {
    format!(
        "[[link]]\nname = \"base\"\n[[link]]\nname = \"arm\"\nmass = 1.0\ncom = [0.0, 0.0, -1.0]\n\
         [[joint]]\nname = \"hinge\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"arm\"\n\
         axis = [0.0, 1.0, 0.0]\n{joint_extra}\n"
    )
}

// ---- 1. crash by signal ----

#[test]
fn deeply_nested_urdf_no_longer_overflows_the_stack() {
    let n = 12_000;
    let text = format!("<robot name=\"r\">\n{}{}</robot>", "<a>".repeat(n), "</a>".repeat(n));
    let e = urdf::from_str(&text, "deep.urdf").unwrap_err();
    let msg = one_line(&e);
    assert!(msg.starts_with("deep.urdf:2: "), "{msg}");
    assert!(msg.contains(&format!("deeper than {MAX_XML_DEPTH} levels")), "{msg}");
}

#[test]
fn nesting_check_skips_comments_cdata_instructions_and_quoted_brackets() {
    let flat = "<a x=\"&gt;\"/><!-- <a><a><a> --><![CDATA[<a><a>]]><?pi <a> ?><b y='>a>'/>\n".repeat(400);
    let text = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"r\"><link name=\"base\"/><link name=\"arm\">{flat}</link>\
         <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/></joint></robot>"
    );
    // Parses (the joint moves no mass: a warning, not an error).
    urdf::from_str(&text, "flat.urdf").unwrap();
}

// ---- 2. panics ----

#[test]
fn one_non_finite_limit_in_native_toml_is_rejected_at_load() {
    for (extra, word) in [
        ("lower = nan", "lower limit NaN"),
        ("upper = inf", "upper limit inf"),
        ("lower = -inf", "lower limit -inf"),
        ("velocity = nan", "velocity limit NaN"),
        ("lower = 1e300", "lower limit 1e300"),
    ] {
        let e = model_file::from_str(&native_toml(extra), "m.toml").unwrap_err();
        let msg = one_line(&e);
        assert!(msg.starts_with("m.toml:8: joint 'hinge': ") && msg.contains(word), "{extra}: {msg}");
    }
}

#[test]
fn huge_random_models_and_planar_counts_are_refused_before_allocating() {
    let e = random_model(&RandomModelOptions::chain(MAX_JOINTS + 1, 1)).unwrap_err();
    assert!(one_line(&e).contains("at most 1000000"), "{e}");
    let e = armdyn::load_model("planar18446744073709551615").unwrap_err();
    assert!(one_line(&e).contains("1..=1000"), "{e}");
}

// ---- 3. quadratic loading: lines from one pass (the timing is in the report, not a test) ----

#[test]
fn line_numbers_of_a_long_one_line_chain_are_right() {
    let n = 20_000;
    let mut text = String::from("<robot name=\"c\"><link name=\"l0\"/>");
    for i in 1..=n {
        text += &format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" \
             iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link><joint name=\"j{i}\" type=\"continuous\">\
             <parent link=\"l{}\"/><child link=\"l{i}\"/><axis xyz=\"0 1 0\"/></joint>",
            i - 1
        );
    }
    text += "\n<joint name=\"bad\" type=\"screw\"><parent link=\"l0\"/><child link=\"l1\"/></joint></robot>";
    let e = urdf::from_str(&text, "c.urdf").unwrap_err();
    assert!(one_line(&e).starts_with("c.urdf:2: joint 'bad': unknown joint type"), "{e}");
}

// ---- 4. NaN passed on in silence ----

#[test]
fn huge_centre_of_mass_mass_and_origin_are_rejected_naming_element_and_line() {
    let cases = [
        (pendulum_urdf("1e308 0 0", "1", "0 0 0"), "r.urdf:5: link 'arm': centre of mass"),
        (pendulum_urdf("0 0 0", "1e308", "0 0 0"), "r.urdf:5: link 'arm': mass 1e308 kg exceeds"),
        (pendulum_urdf("0 0 0", "1", "0 1e308 0"), "r.urdf:7: joint 'hinge': origin"),
    ];
    for (text, start) in cases {
        let e = urdf::from_str(&text, "r.urdf").unwrap_err();
        assert!(one_line(&e).starts_with(start), "{e}");
    }
}

#[test]
fn fixed_joint_at_infinity_is_rejected() {
    let text = native_toml("")
        + "[[link]]\nname = \"tool\"\n[[joint]]\nname = \"mount\"\ntype = \"fixed\"\nparent = \"arm\"\n\
           child = \"tool\"\norigin = { xyz = [inf, 0.0, 0.0] }\n";
    let e = model_file::from_str(&text, "m.toml").unwrap_err();
    assert!(one_line(&e).contains("joint 'mount': origin is not finite"), "{e}");
    let text = text.replace("inf", "1e300");
    let e = model_file::from_str(&text, "m.toml").unwrap_err();
    assert!(one_line(&e).contains("joint 'mount': origin"), "{e}");
}

#[test]
fn builder_rejects_values_past_the_physical_bounds() {
    let build = |inertial: Inertial, origin: Se3| {
        let mut b = ModelBuilder::new("m");
        b.add_link("base", None).add_link("arm", Some(inertial));
        b.add_joint(JointSpec::new("j", JointKind::Continuous, "base", "arm", Vec3::z()).origin(origin));
        b.build()
    };
    let ok = Inertial { mass: 1.0, com: Vec3::zeros(), inertia: Mat3::identity() };
    assert!(build(ok, Se3::identity()).is_ok());
    let huge_inertia = Inertial { inertia: Mat3::identity() * 1e300, ..ok };
    assert!(one_line(&build(huge_inertia, Se3::identity()).unwrap_err()).contains("inertia tensor entry"));
    let not_rotation = Se3::new(Mat3::identity() * 2.0, Vec3::zeros());
    assert!(one_line(&build(ok, not_rotation).unwrap_err()).contains("not a rotation matrix"));
}

#[test]
fn simulator_never_returns_a_sample_with_a_non_finite_energy() {
    let model = armdyn::load_model("planar2").unwrap();
    let settings = Settings { max_state: 1e300, ..Settings::default() };
    let mut sim = Simulator::new(&model, settings, Input::Zero, &[0.0, 0.0], &[1e200, 0.0]).unwrap();
    let mut rows = 0;
    let e = sim
        .run(0.01, |s| -> armdyn::Result<()> {
            assert!(s.kinetic_energy.is_finite() && s.potential_energy.is_finite());
            rows += 1;
            Ok(())
        })
        .unwrap_err();
    assert_eq!(rows, 0);
    assert!(one_line(&e).contains("the kinetic energy is inf, which is not finite"), "{e}");
}

// ---- 5. cubic work: impacts by the articulated-body factorisation ----

#[test]
fn impact_on_a_10000_joint_chain_finishes() {
    let n = 10_000;
    let mut b = ModelBuilder::new("long");
    b.add_link("l0", None);
    let body = Inertial { mass: 1.0, com: Vec3::new(0.1, 0.0, 0.0), inertia: Mat3::identity() * 1e-3 };
    for i in 1..=n {
        b.add_link(&format!("l{i}"), Some(body));
        let j = JointSpec::new(
            &format!("j{i}"),
            JointKind::Revolute,
            &format!("l{}", i - 1),
            &format!("l{i}"),
            Vec3::z(),
        )
        .origin(Se3::new(Mat3::identity(), Vec3::new(0.2, 0.0, 0.0)))
        .position_limits(-1.0, 1.0);
        b.add_joint(j);
    }
    let model = b.build().unwrap();
    let mut q0 = vec![0.0; n];
    q0[n - 1] = 1.0; // the tip on its upper limit, moving into it
    let mut qd0 = vec![0.0; n];
    qd0[n - 1] = 1.0;
    let settings = Settings { dt: 1e-4, ..Settings::default() };
    let mut sim = Simulator::new(&model, settings, Input::Zero, &q0, &qd0).unwrap();
    sim.advance_to(1e-4).unwrap();
    assert!(sim.stats().limit_stops >= 1 || sim.qd()[n - 1] <= 1e-12);
    assert!(sim.qd()[n - 1] <= 1e-12, "tip still moves into its limit: {}", sim.qd()[n - 1]);
}

// ---- 7. one-line error contract ----

#[test]
fn names_with_newlines_or_escape_bytes_are_rejected_escaped() {
    let text = r#"<robot name="r"><link name="b&#10;ase"/><link name="x"/>
<joint name="j" type="continuous"><parent link="b&#10;ase"/><child link="x"/></joint></robot>"#;
    let msg = one_line(&urdf::from_str(text, "r.urdf").unwrap_err());
    assert!(msg.contains(r"link name 'b\nase' contains the control character U+000A"), "{msg}");
    let toml = native_toml("").replace("\"arm\"", "\"arm\\u001b[2J\"");
    let msg = one_line(&model_file::from_str(&toml, "m.toml").unwrap_err());
    assert!(msg.contains(r"arm\u{1b}[2J"), "{msg}");
}

#[test]
fn toml_syntax_error_is_one_line() {
    let e = model_file::from_str("[[link]\nname = 3\n", "s.toml").unwrap_err();
    // toml 1.x words it "unclosed array table, expected `]`" (0.8: "invalid table header").
    let msg = one_line(&e);
    assert!(msg.starts_with("s.toml:1: ") && msg.contains("expected"), "{msg}");
}

#[test]
fn a_10_mb_unknown_key_is_not_echoed_whole() {
    let text = "x".repeat(10_000_000) + " = 1\n";
    let msg = one_line(&model_file::from_str(&text, "k.toml").unwrap_err());
    assert!(msg.len() < 2000, "{} bytes", msg.len());
    let text = pendulum_urdf("0 0 0", &"9".repeat(1_000_000), "0 0 0");
    let msg = one_line(&urdf::from_str(&text, "r.urdf").unwrap_err());
    assert!(msg.len() < 2000, "{} bytes", msg.len());
}

#[test]
fn torque_file_with_a_byte_order_mark_is_accepted() {
    let model = armdyn::load_model("planar2").unwrap();
    let names = model.joint_names();
    let text = format!("\u{feff}t,tau_{},tau_{}\n0,1,2\n1,3,4\n", names[0], names[1]);
    TorqueSeries::from_csv(&text, "tau.csv", &model).unwrap();
}

// ---- 8. simulation edge cases ----

#[test]
fn dt_longer_than_the_duration_is_refused() {
    let model = armdyn::load_model("planar2").unwrap();
    let settings = Settings { dt: 2e9, ..Settings::default() };
    let mut sim = Simulator::new(&model, settings, Input::Zero, &[0.5, 0.5], &[0.0, 0.0]).unwrap();
    let e = sim.run(1.0, |_| -> armdyn::Result<()> { Ok(()) }).unwrap_err();
    assert!(one_line(&e).contains("dt = 2000000000 s is longer than the duration 1 s"), "{e}");
}

#[test]
fn large_native_toml_parsed_by_sections_keeps_order_and_lines() {
    // > 64 KiB: parsed section by section; an error in a late section keeps its line.
    let n = 1500;
    let mut text = String::from("name = \"long\"\n[[link]]\nname = \"l0\"\n");
    for i in 1..=n {
        text += &format!("[[link]]\nname = \"l{i}\"\nmass = 1.0\ncom = [0.1, 0.0, 0.0]\n");
    }
    for i in 1..=n {
        text += &format!(
            "[[joint]]\nname = \"j{i}\"\ntype = \"continuous\"\nparent = \"l{}\"\nchild = \"l{i}\"\n\
             origin = {{ xyz = [0.2, 0.0, 0.0] }}\naxis = [0.0, 0.0, 1.0]\n",
            i - 1
        );
    }
    assert!(text.len() > 1 << 16);
    let m = model_file::from_str(&text, "long.toml").unwrap();
    assert_eq!(m.name, "long");
    assert_eq!(m.nv(), n);
    assert_eq!(m.joint_names()[n - 1], format!("j{n}"));
    let lines = text.lines().count();
    let bad = text.clone() + "[[joint]]\nname = \"j7\"\ntype = \"fixed\"\nparent = \"l1\"\nchild = \"l2\"\n";
    let msg = one_line(&model_file::from_str(&bad, "long.toml").unwrap_err());
    assert!(msg.starts_with(&format!("long.toml:{}: duplicate joint name 'j7'", lines + 2)), "{msg}");
    // a header line inside a multi-line string is no section: the whole-document parse decides
    let tricky =
        text.clone() + &"# a long comment\n".repeat(5000) + "[[link]]\nname = \"\"\"x\n[[joint]]\n\"\"\"\n";
    let msg = one_line(&model_file::from_str(&tricky, "long.toml").unwrap_err());
    assert!(msg.contains(r"link name 'x\n[[joint]]\n' contains the control character"), "{msg}");
    let syntax = text.clone() + "[[joint]\n";
    let msg = one_line(&model_file::from_str(&syntax, "long.toml").unwrap_err());
    assert!(msg.starts_with(&format!("long.toml:{}: ", lines + 1)), "{msg}");
}
