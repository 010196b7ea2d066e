//! Built-in real arms: URDF descriptions compiled into the library.
//!
//! The texts are the files of `crates/armdyn/robots/` (example-robot-data 6.0.0; sources and
//! licences in that folder's README), embedded with `include_str!`, and parsed by the same
//! [`crate::loaders::urdf::from_str`] as a file on disk: a built-in arm gives the same model, bit
//! for bit, as loading its file. The Pinocchio reference data (`tests/data/pinocchio/`) was
//! computed on these texts.
//!
//! | name | joints | description |
//! |---|---|---|
//! | `panda` | 7 | Franka Emika Panda, fingers fixed (as locking them at 0) |
//! | `panda_with_hand` | 7 + 1 | the Panda with its two fingers, `panda_finger_joint2` coupled to `panda_finger_joint1` (URDF `<mimic>`: nv = 8) |
//! | `ur5`, `ur10` | 6 | Universal Robots UR5 and UR10 |
//! | `kinova` | 6 | Kinova Jaco j2s6s200 (three continuous joints) |
//! | `xarm7` | 7 | UFactory xArm7 |
//! | `z1` | 7 | Unitree Z1 with its gripper joint |
//! | `talos_left_arm` | 7 | PAL Robotics TALOS left arm with its gripper joint (feature `talos`) |
//! | `finger_edu` | 3 | ODRI FingerEdu |
//! | `double_pendulum` | 2 | example-robot-data's double pendulum (boxes) |
//! | `solo12` | 12 + free-flyer | ODRI Solo-12 quadruped on a free-flyer root (nq = 19, nv = 18) |
//!
//! Every arm is fixed to the world except `solo12`, whose built-in root is a free-flyer
//! ([`Robot::root`]; Pinocchio's `buildModelFromUrdf(…, JointModelFreeFlyer())`, the floating
//! reference data of `tests/data/pinocchio-floating/` computed on the same text).

use crate::error::Result;
use crate::loaders::urdf;
use crate::model::{JointKind, Model};

/// One built-in arm: its name, the URDF file it came from, the embedded text and a tip frame.
#[derive(Clone, Copy, Debug)]
pub struct Robot {
    /// The model spec that loads it (`--model panda`, `load_model("panda")`).
    pub name: &'static str,
    /// The file in `crates/armdyn/robots/` whose bytes are embedded.
    pub file: &'static str,
    /// One line on what it is.
    pub description: &'static str,
    /// A frame at the tool or fingertip (the Pinocchio reference data's `tip_frame`).
    pub tip_frame: &'static str,
    /// The URDF text.
    pub urdf: &'static str,
    /// The joint between the world and the URDF's root link ([`JointKind::Fixed`]: none).
    pub root: JointKind,
}

macro_rules! robot {
    ($name:literal, $file:literal, $tip:literal, $description:literal) => {
        robot!($name, $file, $tip, $description, JointKind::Fixed)
    };
    ($name:literal, $file:literal, $tip:literal, $description:literal, $root:expr) => {
        Robot {
            name: $name,
            file: $file,
            description: $description,
            tip_frame: $tip,
            urdf: include_str!(concat!("../../robots/", $file)),
            root: $root,
        }
    };
}

/// Every built-in arm, in the order help texts list them.
pub const ROBOTS: &[Robot] = &[
    robot!(
        "panda",
        "panda_fixed_fingers.urdf",
        "panda_hand_tcp",
        "Franka Emika Panda, 7 joints, fingers fixed"
    ),
    robot!(
        "panda_with_hand",
        "panda.urdf",
        "panda_hand_tcp",
        "Franka Emika Panda with its hand, 7 joints and the fingers (finger 2 mimics finger 1)"
    ),
    robot!("ur5", "ur5_robot.urdf", "tool0", "Universal Robots UR5, 6 joints"),
    robot!("ur10", "ur10_robot.urdf", "tool0", "Universal Robots UR10, 6 joints"),
    robot!("kinova", "kinova.urdf", "j2s6s200_end_effector", "Kinova Jaco j2s6s200, 6 joints"),
    robot!("xarm7", "xarm7.urdf", "link_eef", "UFactory xArm7, 7 joints"),
    robot!("z1", "z1.urdf", "gripperStator", "Unitree Z1, 6 joints and the gripper joint"),
    #[cfg(feature = "talos")]
    robot!(
        "talos_left_arm",
        "talos_left_arm.urdf",
        "gripper_left_fingertip_3_link",
        "PAL Robotics TALOS left arm, 6 joints and the gripper joint"
    ),
    robot!("finger_edu", "finger_edu.urdf", "finger_tip_link", "ODRI FingerEdu, 3 joints"),
    robot!("double_pendulum", "double_pendulum_simple.urdf", "link3", "double pendulum, 2 joints"),
    robot!(
        "solo12",
        "solo12.urdf",
        "FL_FOOT",
        "ODRI Solo-12 quadruped, 12 joints on a free-flyer base",
        JointKind::FreeFlyer
    ),
];

/// The built-in arm named `name`, if there is one.
pub fn find(name: &str) -> Option<&'static Robot> {
    ROBOTS.iter().find(|r| r.name == name)
}

/// Loads the built-in arm `name`, or `None` when no built-in arm has that name.
///
/// Errors name the source as `builtin:NAME (FILE)` with the line, as for a file.
///
/// ```
/// let panda = armdyn::builtin::robots::load("panda").unwrap().unwrap();
/// assert_eq!(panda.nv(), 7);
/// assert!(armdyn::builtin::robots::load("panda2").is_none());
/// ```
pub fn load(name: &str) -> Option<Result<Model>> {
    load_with_root(name, JointKind::Fixed)
}

/// [`load`] with a root joint: `root`, or the arm's own [`Robot::root`] when `root` is
/// [`JointKind::Fixed`] (so `solo12` keeps its free-flyer).
///
/// ```
/// use armdyn::model::JointKind;
/// let ur5 = armdyn::builtin::robots::load_with_root("ur5", JointKind::FreeFlyer).unwrap().unwrap();
/// assert_eq!((ur5.nq(), ur5.nv()), (13, 12));
/// let solo = armdyn::builtin::robots::load_with_root("solo12", JointKind::Fixed).unwrap().unwrap();
/// assert_eq!((solo.nq(), solo.nv()), (19, 18));
/// ```
pub fn load_with_root(name: &str, root: JointKind) -> Option<Result<Model>> {
    load_with(name, &urdf::LoadOptions { root, ..Default::default() })
}

/// [`load`] with the URDF loader's options (the root as [`load_with_root`] takes it; what the
/// `<mimic>` joints become).
///
/// ```
/// use armdyn::loaders::urdf::{LoadOptions, Mimic};
/// let free = LoadOptions { mimic: Mimic::Ignore, ..Default::default() };
/// let hand = armdyn::builtin::robots::load_with("panda_with_hand", &free).unwrap().unwrap();
/// assert_eq!(hand.nv(), 9);
/// ```
pub fn load_with(name: &str, options: &urdf::LoadOptions) -> Option<Result<Model>> {
    let name = match lookup(name)? {
        Ok(name) => name,
        Err(e) => return Some(Err(e)),
    };
    let robot = find(name)?;
    let root = if options.root == JointKind::Fixed { robot.root } else { options.root };
    let options = urdf::LoadOptions { root, ..*options };
    Some(urdf::from_str_with(robot.urdf, &format!("builtin:{} ({})", robot.name, robot.file), &options))
}

/// The name of the built-in arm `name` as [`ROBOTS`] spells it, or `None` when no built-in arm
/// has that name.
///
/// # Errors
/// [`crate::error::ModelSpecError::NotBuiltIn`] for an arm this build leaves out.
pub fn lookup(name: &str) -> Option<Result<&'static str>> {
    #[cfg(not(feature = "talos"))]
    if name == "talos_left_arm" {
        let e = crate::error::ModelSpecError::NotBuiltIn { name: name.into(), feature: "talos" };
        return Some(Err(e.into()));
    }
    find(name).map(|r| Ok(r.name))
}

/// The names of the built-in arms, comma-separated, for help texts and errors.
pub fn names() -> String {
    ROBOTS.iter().map(|r| r.name).collect::<Vec<_>>().join(", ")
}
