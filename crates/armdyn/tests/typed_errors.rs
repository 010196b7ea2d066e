//! The errors carry their culprits as typed fields: a caller (and the loaders' line lookup) acts
//! on the variant, never on the words. The words themselves are checked by the other tests.

use armdyn::error::{
    Divergence, ElementProblem, InertiaProblem, LinkRole, ModelError, ModelSpecError, ParseCause,
    Requirement, SimulationError, TableProblem,
};
use armdyn::model::{JointKind, JointSpec, ModelBuilder};
use armdyn::simulate::{Controller, Gains, Input, Integrator, Settings, Simulator, TorqueSeries};
use armdyn::spatial::Vec3;
use armdyn::{builtin, load_model, AlgorithmError, Data, Error};

/// The file, line and cause of an [`Error::Parse`].
fn parse_parts(e: &Error) -> (&str, Option<usize>, &ParseCause) {
    match e {
        Error::Parse { file, line, cause } => (file, *line, cause),
        other => panic!("not a parse error: {other:?}"),
    }
}

/// The model error a parse error carries.
fn model_cause(e: &Error) -> &ModelError {
    match parse_parts(e).2 {
        ParseCause::Model(m) => m,
        other => panic!("not a model error: {other:?}"),
    }
}

fn line_of(text: &str, marker: &str) -> usize {
    text.lines().position(|l| l.contains(marker)).expect("marker") + 1
}

#[test]
fn a_builder_error_names_joint_role_and_link() {
    let mut b = ModelBuilder::new("m");
    b.add_link("base", None);
    b.add_joint(JointSpec::new("j1", JointKind::Revolute, "base", "elbow", Vec3::z()));
    let e = b.build().unwrap_err();
    let Error::Model(cause) = &e else { panic!("{e:?}") };
    assert_eq!(
        **cause,
        ModelError::MissingLink { joint: "j1".into(), role: LinkRole::Child, link: "elbow".into() }
    );
    assert_eq!((cause.joint(), cause.link()), (Some("j1"), Some("elbow")));
    assert_eq!(e.to_string(), "invalid model: joint 'j1': child link 'elbow' does not exist");
}

#[test]
fn a_file_error_carries_the_model_error_at_the_culprits_line() {
    // a joint name with quotes and a comma: the old lookup split the message at quotes
    let text = "[[link]]\nname = \"base\"\n\n[[joint]]\nname = \"it's, odd\"\ntype = \"revolute\"\n\
                parent = \"base\"\nchild = \"nowhere\"\naxis = [0, 0, 1]\n";
    let e = armdyn::loaders::model_file::from_str(text, "m.toml").unwrap_err();
    let (file, line, _) = parse_parts(&e);
    let ModelError::MissingLink { joint, .. } = model_cause(&e) else { panic!("{e:?}") };
    assert_eq!((file, line, joint.as_str()), ("m.toml", Some(line_of(text, "it's")), "it's, odd"));
}

#[test]
fn a_link_is_located_as_a_link_even_when_a_joint_has_its_name() {
    let text = "[[link]]\nname = \"base\"\n[[link]]\nname = \"j1\"\nmass = 1.0\ninertia = [1, 1, 5, 0, 0, 0]\n\
                [[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"j1\"\naxis = [0, 0, 1]\n";
    let e = armdyn::loaders::model_file::from_str(text, "m.toml").unwrap_err();
    let ModelError::Inertia { link, problem } = model_cause(&e) else { panic!("{e:?}") };
    assert!(matches!(problem, InertiaProblem::Triangle(_)), "{problem:?}");
    assert_eq!((link.as_str(), parse_parts(&e).1), ("j1", Some(line_of(text, "name = \"j1\""))), "{e}");
}

#[test]
fn a_loop_names_the_joint_leading_into_it() {
    let text = "<robot name=\"r\">\n<link name=\"base\"/>\n<link name=\"a\"/>\n<link name=\"b\"/>\n\
                <joint name=\"base_a\" type=\"fixed\"><parent link=\"base\"/><child link=\"base\"/></joint>\n\
                <joint name=\"ab\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n\
                <joint name=\"ba\" type=\"revolute\"><parent link=\"b\"/><child link=\"a\"/></joint>\n</robot>\n";
    let e = armdyn::loaders::urdf::from_str(text, "loop.urdf").unwrap_err();
    let ModelError::SelfLoop { joint, .. } = model_cause(&e) else { panic!("{e:?}") };
    assert_eq!(joint, "base_a");
    let text = text
        .replace("<child link=\"base\"/>", "<child link=\"c\"/>")
        .replace("<link name=\"b\"/>", "<link name=\"b\"/>\n<link name=\"c\"/>");
    let e = armdyn::loaders::urdf::from_str(&text, "loop.urdf").unwrap_err();
    let ModelError::Disconnected { links, via, .. } = model_cause(&e) else { panic!("{e:?}") };
    assert_eq!(links, &["a", "b"]);
    assert_eq!(via.as_deref(), Some("ba"));
    assert_eq!(parse_parts(&e).1, Some(line_of(&text, "\"ba\"")));
    assert!(e.to_string().ends_with("; joint 'ba' leads into link 'a'"), "{e}");
}

#[test]
fn a_urdf_element_error_names_element_and_attribute() {
    let text = "<robot name=\"r\">\n<link name=\"base\"/>\n<link name=\"arm\">\n<inertial><mass value=\"x\"/>\
                <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\n</link>\n</robot>\n";
    let e = armdyn::loaders::urdf::from_str(text, "r.urdf").unwrap_err();
    let (_, line, cause) = parse_parts(&e);
    let ParseCause::Element { element, problem } = cause else { panic!("{e:?}") };
    assert_eq!(line, Some(4));
    assert_eq!(element, &armdyn::error::Element::Link("arm".into()));
    assert!(
        matches!(problem, ElementProblem::NotANumber { tag, attr, .. } if tag == "mass" && attr == "value")
    );
}

#[test]
fn a_csv_error_names_the_table_problem() {
    let model = builtin::planar2(&Default::default()).unwrap();
    let e = TorqueSeries::from_csv("t,tau_joint1,tau_joint2\n0,1,2\n0,3,4\n", "tau.csv", &model).unwrap_err();
    let (_, line, cause) = parse_parts(&e);
    assert_eq!(line, Some(3));
    assert_eq!(cause, &ParseCause::Table(TableProblem::TimeNotAfter { t: 0.0, previous: 0.0 }));
}

#[test]
fn model_specs_name_what_is_wrong() {
    let e = load_model("puma561").unwrap_err();
    let spec_error = |e: Error| match e {
        Error::UnknownModel(m) => *m,
        other => panic!("{other:?}"),
    };
    let e = spec_error(e);
    assert!(
        matches!(&e, ModelSpecError::Unknown { spec, known } if spec == "puma561" && known.contains("puma560"))
    );
    let e = spec_error(load_model("random:0").unwrap_err());
    assert!(matches!(&e, ModelSpecError::RandomCount { text, .. } if text == "0"), "{e:?}");
    let e = spec_error(load_model("planar3:m9=1").unwrap_err());
    assert!(matches!(&e, ModelSpecError::PlanarLinkOutOfRange { links: 3, link: 9, .. }), "{e:?}");
}

#[test]
fn an_unknown_frame_carries_its_name() {
    let model = builtin::planar2(&Default::default()).unwrap();
    let mut data = Data::new(&model);
    armdyn::forward_kinematics(&model, &mut data, &[0.0, 0.0]).unwrap();
    let e = armdyn::placement_by_name(&model, &data, "elbow").unwrap_err();
    assert_eq!(e, AlgorithmError::UnknownFrame { name: "elbow".into() });
}

#[test]
fn simulation_errors_carry_setting_and_divergence() {
    let model = builtin::planar2(&Default::default()).unwrap();
    let settings = Settings { dt: -1.0, ..Settings::default() };
    let e = Simulator::new(&model, settings, Input::Zero, &[0.0, 0.0], &[0.0, 0.0]).err().unwrap();
    assert_eq!(
        e,
        Error::from(SimulationError::Setting { name: "dt", value: -1.0, requirement: Requirement::Positive })
    );
    let input =
        Input::Controller(Controller::Pd { gains: Gains::uniform(2, 1e6, 0.0), setpoint: vec![0.0, 0.0] });
    let settings = Settings { integrator: Integrator::Euler, dt: 0.01, ..Settings::default() };
    let mut sim = Simulator::new(&model, settings, input, &[0.3, -0.2], &[0.0, 0.0]).unwrap();
    let (_, r) = sim.run_collect(10.0);
    let e = r.unwrap_err();
    let Error::Simulation(s) = &e else { panic!("{e:?}") };
    let SimulationError::Diverged { step, joint, cause, .. } = &**s else { panic!("{e:?}") };
    assert!(*step > 1 && joint.starts_with("joint"), "{e}");
    assert!(matches!(cause, Divergence::ExceedsBound(_) | Divergence::NotFinite), "{e}");
    assert_eq!(s.joint(), Some(joint.as_str()));
}

#[test]
fn the_error_stays_small_for_the_hot_paths() {
    // the typed causes are boxed: `Result<&T>` of rnea/aba stays as small as with text errors
    assert!(std::mem::size_of::<Error>() <= 64, "{}", std::mem::size_of::<Error>());
}

#[test]
fn with_gravity_rejects_non_finite_and_too_large_gravity() {
    use armdyn::error::VectorProblem;
    let model = builtin::planar2(&Default::default()).unwrap();
    let g = Vec3::new(0.0, 0.0, -3.71);
    assert_eq!(model.clone().with_gravity(g).unwrap().gravity(), g);
    let limit = armdyn::model::MAX_GRAVITY;
    for (bad, problem) in [
        (Vec3::new(0.0, f64::NAN, 0.0), VectorProblem::NotFinite),
        (Vec3::new(f64::INFINITY, 0.0, 0.0), VectorProblem::NotFinite),
        (Vec3::new(0.0, 0.0, -2.0 * limit), VectorProblem::TooLarge { limit }),
    ] {
        let e = model.clone().with_gravity(bad).unwrap_err();
        let Error::Model(cause) = &e else { panic!("{e:?}") };
        assert!(matches!(**cause, ModelError::Gravity { problem: p, .. } if p == problem), "{e:?}");
    }
    // the bound itself is allowed
    assert!(model.with_gravity(Vec3::new(limit, -limit, 0.0)).is_ok());
}
