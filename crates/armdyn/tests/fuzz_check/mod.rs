//! The checks of the fuzz targets (`fuzz/fuzz_targets/*.rs`), shared with the stable replay of
//! their findings (`tests/fuzz_regressions.rs`, `crates/armdyn-cli/tests/fuzz_regressions.rs`),
//! so that a regression file fails `cargo test` exactly as it failed the fuzzer.
//!
//! Every check asserts: no panic; an `Ok` model has finite parameters and finite M, C, g at a
//! finite state; an `Err` prints as one line without control characters.

#![allow(dead_code)]

use std::fmt::Display;

use arbitrary::Arbitrary;
use armdyn::loaders::{dh, model_file, urdf};
use armdyn::model::{Inertial, JointKind, JointSpec, Limits, ModelBuilder};
use armdyn::simulate::{SplineReference, TorqueSeries};
use armdyn::spatial::{Mat3, Se3, Vec3};
use armdyn::{Data, Model};

/// The fuzz targets, by name (the folders of the corpus and of the regression files).
pub const TARGETS: [&str; 8] =
    ["urdf", "toml_native", "toml_dh", "eval_line", "torque_csv", "reference_csv", "builder", "mjcf"];

/// An error must print as one line without control characters.
pub fn check_error(e: &impl Display) {
    let s = e.to_string();
    assert!(!s.chars().any(char::is_control), "an error with a control character: {s:?}");
    assert!(s.len() <= 4096, "an error of {} bytes", s.len());
}

/// A model must have finite parameters and finite M, C, g at a finite state.
pub fn check_model(m: &Model) {
    let finite = |x: f64| x.is_finite();
    assert!(m.gravity().iter().all(|x| finite(*x)));
    for j in m.joints() {
        let p = &j.placement;
        assert!(p.rot.iter().chain(p.trans.iter()).chain(j.axis.iter()).all(|x| finite(*x)), "{}", j.name);
        assert!(finite(j.body.mass) && j.body.mass >= 0.0, "{}", j.name);
        assert!(j.body.i_o.iter().chain(j.body.h.iter()).all(|x| finite(*x)), "{}", j.name);
        let l = &j.limits;
        assert!([l.lower, l.upper, l.velocity, l.effort].iter().flatten().all(|x| finite(*x)), "{}", j.name);
        assert!(finite(j.damping) && finite(j.friction) && finite(j.armature), "{}", j.name);
    }
    for f in m.frames() {
        assert!(f.placement.rot.iter().chain(f.placement.trans.iter()).all(|x| finite(*x)), "{}", f.name);
    }
    let n = m.nv();
    let q: Vec<f64> = (0..n).map(|k| 0.3 - 0.1 * (k % 7) as f64).collect();
    let qd: Vec<f64> = (0..n).map(|k| 0.2 + 0.05 * (k % 5) as f64).collect();
    let mut data = Data::new(m);
    let all_finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    assert!(all_finite(armdyn::crba(m, &mut data, &q).unwrap().as_slice()), "M is not finite");
    assert!(all_finite(armdyn::coriolis(m, &mut data, &q, &qd).unwrap().as_slice()), "C is not finite");
    assert!(all_finite(armdyn::gravity(m, &mut data, &q).unwrap().as_slice()), "g is not finite");
}

fn check_result(r: armdyn::Result<Model>) {
    match r {
        Ok(m) => check_model(&m),
        Err(e) => check_error(&e),
    }
}

/// Target `urdf`: the URDF reader.
pub fn urdf(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        check_result(urdf::from_str(text, "fuzz.urdf"));
    }
}

/// The files an MJCF input may `<include>` (in memory: the fuzzer touches no file), one of
/// which includes the other (a cycle when the input includes both ways).
pub const MJCF_INCLUDES: [(&str, &str); 2] = [
    ("a.xml", "<mujoco><default><joint damping=\"1\"/></default><include file=\"b.xml\"/></mujoco>"),
    (
        "b.xml",
        "<mujoco><worldbody><body name=\"inc\"><joint/><geom size=\"0.1\"/></body></worldbody></mujoco>",
    ),
];

/// Target `mjcf`: the MJCF reader, then the model's actuators, springs and keyframes.
pub fn mjcf(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let includes = armdyn::loaders::mjcf::Includes::Memory(&MJCF_INCLUDES);
    match armdyn::loaders::mjcf::from_str_with(text, "fuzz.xml", &includes) {
        Ok(m) => {
            check_model(&m);
            let n = m.nv();
            let q: Vec<f64> = (0..n).map(|k| 0.1 * k as f64).collect();
            let ctrl: Vec<f64> = (0..m.actuators().len()).map(|k| 0.5 - 0.2 * k as f64).collect();
            let mut tau = vec![0.0; n];
            m.actuator_torque(&ctrl, &q, &q, &mut tau);
            assert!(tau.iter().all(|x| x.is_finite()), "actuator torque is not finite");
            m.spring_torque(&q, &mut tau);
            assert!(tau.iter().all(|x| x.is_finite()) && m.spring_energy(&q).is_finite());
            for k in m.keyframes() {
                assert_eq!((k.q.len(), k.ctrl.len()), (n, m.actuators().len()));
            }
        }
        Err(e) => check_error(&e),
    }
}

/// Target `toml_native`: the `.toml` reader (native format, and DH tables it hands on).
pub fn toml_native(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        check_result(model_file::from_str(text, "fuzz.toml"));
    }
}

/// Target `toml_dh`: the DH table reader.
pub fn toml_dh(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        check_result(dh::from_str(text, "fuzz.toml"));
    }
}

/// The model the CSV and eval targets read their columns for: the built-in planar3.
pub fn csv_model() -> Model {
    armdyn::load_model("planar3").unwrap()
}

/// Target `torque_csv`: the torque series reader; a series evaluates to finite torques.
pub fn torque_csv(model: &Model, data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match TorqueSeries::from_csv(text, "fuzz.csv", model) {
        Ok(s) => {
            let mut tau = vec![0.0; model.nv()];
            for t in [-1.0, 0.0, 0.37, 1.0, 1e9] {
                s.eval(t, &mut tau);
                assert!(tau.iter().all(|x| x.is_finite()), "tau({t}) = {tau:?}");
            }
        }
        Err(e) => check_error(&e),
    }
}

/// Target `reference_csv`: the reference trajectory reader; no panic when evaluated.
pub fn reference_csv(model: &Model, data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match SplineReference::from_csv(text, "fuzz.csv", model) {
        Ok(s) => {
            let n = model.nv();
            let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let (t0, t1) = s.span();
            for t in [t0 - 1.0, t0, 0.5 * (t0 + t1), t1, t1 + 1.0] {
                s.eval(t, &mut q, &mut qd, &mut qdd);
            }
        }
        Err(e) => check_error(&e),
    }
}

/// Target `eval_line`: one `armdyn eval` input line through `parse` (the binary's parser,
/// `crates/armdyn-cli/src/eval_input.rs`) and the evaluation; errors one line.
pub fn eval_line(
    model: &Model,
    data: &[u8],
    parse: impl Fn(&Model, &[u8]) -> Result<armdyn::batch::State, String>,
) {
    match parse(model, data) {
        Ok(state) => {
            let mut d = Data::new(model);
            match armdyn::batch::evaluate_state(model, &mut d, &state, armdyn::Friction::Full) {
                Ok(_) => {}
                Err(e) => check_error(&e),
            }
        }
        Err(message) => check_error(&armdyn::error::one_line(&message)),
    }
}

/// A name: mostly one of a few (so that joints connect links), sometimes anything.
#[derive(Arbitrary, Debug)]
pub enum Name {
    /// `n0` … `n7`.
    Index(u8),
    /// Any string.
    Raw(String),
}

impl Name {
    fn get(&self) -> String {
        match self {
            Name::Index(k) => format!("n{}", k % 8),
            Name::Raw(s) => s.clone(),
        }
    }
}

/// A link of [`BuilderInput`].
#[derive(Arbitrary, Debug)]
pub struct LinkInput {
    name: Name,
    inertial: Option<(f64, [f64; 3], [f64; 6])>,
}

/// A joint of [`BuilderInput`].
#[derive(Arbitrary, Debug)]
pub struct JointInput {
    name: Name,
    kind: u8,
    parent: Name,
    child: Name,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    limits: [Option<f64>; 4],
    coefficients: [f64; 3],
}

/// Target `builder`: a description from arbitrary structured input.
#[derive(Arbitrary, Debug)]
pub struct BuilderInput {
    name: String,
    links: Vec<LinkInput>,
    joints: Vec<JointInput>,
    gravity: Option<[f64; 3]>,
    allow_triangle: bool,
}

/// Builds the description of `input` and checks the model or the error.
pub fn builder(input: &BuilderInput) {
    let mut b = ModelBuilder::new(&input.name);
    for l in &input.links {
        let inertial = l.inertial.map(|(mass, c, i)| Inertial {
            mass,
            com: Vec3::from(c),
            inertia: Mat3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2]),
        });
        b.add_link(&l.name.get(), inertial);
    }
    for j in &input.joints {
        let kind = [JointKind::Revolute, JointKind::Continuous, JointKind::Prismatic, JointKind::Fixed]
            [usize::from(j.kind % 4)];
        let mut spec =
            JointSpec::new(&j.name.get(), kind, &j.parent.get(), &j.child.get(), Vec3::from(j.axis))
                .origin(Se3::from_xyz_rpy(j.xyz, j.rpy))
                .damping(j.coefficients[0])
                .friction(j.coefficients[1])
                .armature(j.coefficients[2]);
        let [lower, upper, velocity, effort] = j.limits;
        spec.limits = Limits { lower, upper, velocity, effort };
        b.add_joint(spec);
    }
    if let Some(g) = input.gravity {
        b.gravity(Vec3::from(g));
    }
    b.allow_triangle_violation(input.allow_triangle);
    check_result(b.build());
}

/// The binary's eval line parser, `eval_input::parse_state`.
pub type EvalParse = dyn Fn(&Model, &[u8]) -> Result<armdyn::batch::State, String>;

/// Runs the check of `target` on the raw bytes of one input (a corpus or regression file).
pub fn run(target: &str, data: &[u8], eval_parse: Option<&EvalParse>) {
    match target {
        "urdf" => urdf(data),
        "mjcf" => mjcf(data),
        "toml_native" => toml_native(data),
        "toml_dh" => toml_dh(data),
        "torque_csv" => torque_csv(&csv_model(), data),
        "reference_csv" => reference_csv(&csv_model(), data),
        "eval_line" => {
            if let Some(parse) = eval_parse {
                eval_line(&csv_model(), data, parse);
            }
        }
        "builder" => {
            // as libfuzzer-sys decodes a typed input
            if let Ok(input) = BuilderInput::arbitrary_take_rest(arbitrary::Unstructured::new(data)) {
                builder(&input);
            }
        }
        other => panic!("unknown fuzz target '{other}'"),
    }
}
