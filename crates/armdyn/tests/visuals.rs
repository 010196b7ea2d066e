//! The visual geometry a model keeps for viewers (`Model::visuals`): what the URDF loader reads
//! (every shape, colours, mesh names and their folder), where each shape sits (its link's frame,
//! through merged fixed joints), the visuals it skips with a warning, and the builder's checks.

use armdyn::model::{Geometry, JointKind, JointSpec, ModelBuilder, Visual};
use armdyn::spatial::{Se3, Vec3};
use armdyn::{forward_kinematics, frame_placement, Data};

const ARM: &str = r#"<robot name="shapes">
  <material name="steel"><color rgba="0.5 0.5 0.6 1"/></material>
  <link name="base">
    <visual><geometry><box size="0.2 0.3 0.05"/></geometry><material name="steel"/></visual>
  </link>
  <link name="upper">
    <inertial><origin xyz="0 0 0.25"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/></inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 1.5707963267948966"/>
      <geometry><cylinder radius="0.04" length="0.5"/></geometry>
      <material name="red"><color rgba="1 0 0 0.5"/></material>
    </visual>
    <visual><geometry><sphere radius="0.06"/></geometry></visual>
  </link>
  <link name="flange">
    <visual><geometry><capsule radius="0.03" length="0.1"/></geometry></visual>
    <visual><geometry><mesh filename="package://shapes/meshes/hand.stl" scale="0.001 0.001 0.001"/></geometry></visual>
    <visual><geometry><mesh filename="meshes/finger.obj"/></geometry></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="wrist_mount" type="fixed">
    <parent link="upper"/><child link="flange"/><origin xyz="0 0 0.5" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>"#;

#[test]
fn urdf_shapes_colours_and_meshes_are_kept() {
    let model = armdyn::loaders::urdf::from_str(ARM, "shapes.urdf").unwrap();
    assert!(model.warnings().is_empty(), "{:?}", model.warnings());
    let v = model.visuals();
    assert_eq!(v.len(), 6);
    assert_eq!(v[0].link, "base");
    assert_eq!(v[0].geometry, Geometry::Box { size: Vec3::new(0.2, 0.3, 0.05) });
    assert_eq!(v[0].color, Some([0.5, 0.5, 0.6, 1.0]), "the robot-level material by name");
    assert_eq!(v[1].geometry, Geometry::Cylinder { radius: 0.04, length: 0.5 });
    assert_eq!(v[1].color, Some([1.0, 0.0, 0.0, 0.5]), "an inline colour");
    assert_eq!(v[1].origin.trans, Vec3::new(0.0, 0.0, 0.25));
    assert!((v[1].origin.rot * Vec3::x() - Vec3::y()).norm() < 1e-15, "rpy yaw π/2 turns x onto y");
    assert_eq!(v[2].geometry, Geometry::Sphere { radius: 0.06 });
    assert_eq!(v[2].color, None);
    assert_eq!(v[3].geometry, Geometry::Capsule { radius: 0.03, length: 0.1 });
    assert_eq!(
        v[4].geometry,
        Geometry::Mesh {
            filename: "package://shapes/meshes/hand.stl".into(),
            directory: None,
            scale: Vec3::repeat(0.001)
        }
    );
    assert_eq!(
        v[5].geometry,
        Geometry::Mesh { filename: "meshes/finger.obj".into(), directory: None, scale: Vec3::repeat(1.0) }
    );
}

#[test]
fn a_mesh_of_a_urdf_file_remembers_the_files_folder() {
    let dir = std::env::temp_dir().join(format!("armdyn-visuals-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("shapes.urdf");
    std::fs::write(&path, ARM).unwrap();
    let model = armdyn::load_model(path.to_str().unwrap()).unwrap();
    let Geometry::Mesh { directory, .. } = &model.visuals()[5].geometry else { panic!("not a mesh") };
    assert_eq!(directory.as_deref(), Some(dir.as_path()));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A visual on a link merged into its parent body by a fixed joint moves with that body: its
/// frame is the link's, whose pose composes the fixed joint's origin.
#[test]
fn each_visual_sits_in_its_links_frame() {
    let model = armdyn::loaders::urdf::from_str(ARM, "shapes.urdf").unwrap();
    let names: Vec<&str> =
        (0..model.visuals().len()).map(|k| model.frames()[model.visual_frame(k)].name.as_str()).collect();
    assert_eq!(names, ["base", "upper", "upper", "flange", "flange", "flange"]);
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &[0.7]).unwrap();
    let flange = frame_placement(&model, &data, model.visual_frame(3)).unwrap();
    // shoulder at (0, 0, 0.1) turning about y by 0.7 rad, the flange 0.5 m up the arm
    let (s, c) = 0.7f64.sin_cos();
    let expected = Vec3::new(0.5 * s, 0.0, 0.1 + 0.5 * c);
    assert!((flange.trans - expected).norm() < 1e-15, "{} vs {expected}", flange.trans);
    assert_eq!(model.frames()[model.visual_frame(3)].joint, Some(0));
    assert_eq!(model.frames()[model.visual_frame(0)].joint, None, "the base's shapes stay in the world");
}

/// The visuals do not change the dynamics, so one that cannot be read leaves the file loadable:
/// it is skipped with a warning naming the link, the line and the problem.
#[test]
fn an_unreadable_visual_is_skipped_with_a_warning() {
    let cases = [
        (
            r#"<visual><geometry><box size="1 2"/></geometry></visual>"#,
            "<box size=\"1 2\">: 2 numbers, expected 3",
        ),
        (
            r#"<visual><geometry><sphere radius="-1"/></geometry></visual>"#,
            "sphere: radius -1 must be finite and > 0",
        ),
        (
            r#"<visual><geometry><cylinder radius="x" length="1"/></geometry></visual>"#,
            "<cylinder radius>: 'x' is not a finite number",
        ),
        (r#"<visual><geometry><cone radius="1"/></geometry></visual>"#, "unknown geometry <cone>"),
        (r#"<visual><origin xyz="0 0 0"/></visual>"#, "no <geometry>"),
        (r#"<visual><geometry><mesh/></geometry></visual>"#, "<mesh> has no filename"),
        (
            r#"<visual><geometry><mesh filename="a.stl" scale="0 1 1"/></geometry></visual>"#,
            "mesh: scale 0 must be finite and non-zero",
        ),
    ];
    for (visual, problem) in cases {
        let urdf = format!(
            "<robot name=\"r\">\n<link name=\"base\"/>\n<link name=\"arm\">\n<inertial><mass value=\"1\"/>\
             <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\n{visual}\n</link>\n\
             <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/></joint>\n</robot>"
        );
        let model = armdyn::loaders::urdf::from_str(&urdf, "r.urdf").unwrap();
        assert!(model.visuals().is_empty(), "{visual}");
        assert_eq!(
            model.warnings(),
            [format!("link 'arm' (line 5): <visual> skipped: {problem}")],
            "{visual}"
        );
    }
}

#[test]
fn a_colour_out_of_range_is_dropped_with_a_warning() {
    let urdf = ARM.replace("rgba=\"1 0 0 0.5\"", "rgba=\"1 0 0 2\"");
    let model = armdyn::loaders::urdf::from_str(&urdf, "shapes.urdf").unwrap();
    assert_eq!(model.visuals().len(), 6);
    assert_eq!(model.visuals()[1].color, None);
    assert_eq!(
        model.warnings(),
        ["link 'upper' (line 12): <material> colour ignored: rgba component 2 is not in [0, 1]"]
    );
}

/// Every built-in arm keeps each `<visual>` of its URDF, all of them readable.
#[test]
fn the_built_in_arms_keep_every_visual_of_their_files() {
    for robot in armdyn::builtin::robots::ROBOTS {
        let model = armdyn::load_model(robot.name).unwrap();
        let in_file = robot.urdf.matches("<visual").count();
        assert_eq!(model.visuals().len(), in_file, "{}", robot.name);
        assert!(
            !model.warnings().iter().any(|w| w.contains("<visual>") || w.contains("<material>")),
            "{}: {:?}",
            robot.name,
            model.warnings()
        );
        for v in model.visuals() {
            assert!(
                matches!(
                    v.geometry,
                    Geometry::Mesh { directory: None, .. }
                        | Geometry::Box { .. }
                        | Geometry::Cylinder { .. }
                        | Geometry::Sphere { .. }
                ),
                "{}: {v:?}",
                robot.name
            );
        }
    }
}

fn builder() -> ModelBuilder {
    let mut b = ModelBuilder::new("one");
    b.add_link("base", None);
    b.add_link(
        "arm",
        Some(armdyn::model::Inertial { mass: 1.0, com: Vec3::x(), inertia: armdyn::spatial::Mat3::zeros() }),
    );
    b.add_joint(JointSpec::new("j", JointKind::Continuous, "base", "arm", Vec3::z()));
    b
}

fn ball(link: &str, radius: f64) -> Visual {
    Visual { link: link.into(), origin: Se3::identity(), geometry: Geometry::Sphere { radius }, color: None }
}

#[test]
fn the_builder_checks_each_visual() {
    let mut b = builder();
    b.add_visual(ball("arm", 0.1));
    let model = b.build().unwrap();
    assert_eq!(model.visuals(), [ball("arm", 0.1)]);
    assert_eq!(model.frames()[model.visual_frame(0)].name, "arm");

    let mut b = builder();
    b.add_visual(ball("hand", 0.1));
    assert_eq!(
        b.build().unwrap_err().to_string(),
        "invalid model: link 'hand': <visual> sphere: no such link"
    );
    let mut b = builder();
    b.add_visual(ball("arm", f64::NAN));
    assert_eq!(
        b.build().unwrap_err().to_string(),
        "invalid model: link 'arm': <visual> sphere: radius NaN must be finite and > 0"
    );
    let mut b = builder();
    b.add_visual(Visual { color: Some([0.0, 0.0, 1.5, 1.0]), ..ball("arm", 0.1) });
    assert_eq!(
        b.build().unwrap_err().to_string(),
        "invalid model: link 'arm': <visual> sphere: colour component 1.5 must be in [0, 1]"
    );
    let mut b = builder();
    b.add_visual(Visual { geometry: Geometry::Box { size: Vec3::new(1.0, 2e6, 1.0) }, ..ball("arm", 0.1) });
    assert_eq!(
        b.build().unwrap_err().to_string(),
        "invalid model: link 'arm': <visual> box: size y 2e6 exceeds the limit 1e6 m"
    );
}
