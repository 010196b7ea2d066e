//! MJCF (MuJoCo XML) loader: MJCF text → [`ModelBuilder`](crate::ModelBuilder) → [`Model`], read
//! as MuJoCo's compiler reads it (MuJoCo 4.2, checked against it on MuJoCo Menagerie's arms).
//!
//! What is read (<https://mujoco.readthedocs.io/en/stable/XMLreference.html>):
//!
//! - `<compiler>`: `angle` (**degree is MJCF's default**), `eulerseq`, `autolimits`,
//!   `inertiafromgeom`, `inertiagrouprange`, `boundmass`, `boundinertia`, `balanceinertia`,
//!   `settotalmass`; `meshdir`/`assetdir`/`texturedir` are paths only (no mesh is read).
//!   `<include file>` (relative to the main file's folder; each file once, cycles refused);
//!   `<default>` classes with inheritance, `class` and `childclass`; `<frame>`;
//!   `<option gravity>` and `<option><flag gravity="disable"/>`.
//! - Bodies: `pos` and every orientation (`quat` normalised, `axisangle`, `euler`, `xyaxes`,
//!   `zaxis`); `<inertial pos quat… mass diaginertia|fullinertia>`; without `<inertial>` (or with
//!   `inertiafromgeom="true"`) mass and inertia from the primitive geoms by MuJoCo's formulas (box, sphere, capsule,
//!   cylinder, ellipsoid; `size` or `fromto`, `density` or `mass`); a mesh
//!   geom needed for that is an error naming the body, except on a body welded to the world,
//!   whose mass does not enter the dynamics (a warning says so). `gravcomp`.
//! - Joints: `hinge`, `slide` with `pos` (a joint away from the body's origin), `axis`,
//!   `range`/`limited`, `ref`, `armature`, `damping`, `frictionloss` (as Coulomb friction
//!   `τ_c sign(q̇)`; MuJoCo's is a soft dry-friction constraint, a warning says so),
//!   `stiffness`/`springref` (a [`JointSpring`](crate::model::JointSpring)), `actuatorfrcrange`;
//!   several joints in one body (composed in order, as MuJoCo does). `ball` joints are
//!   [`JointKind::Spherical`](crate::model::JointKind::Spherical) joints at their anchor (`pos`, `damping`,
//!   `armature`; the cone `range` is a warning, MuJoCo applies it as a constraint); `free` joints
//!   and `<freejoint>` (which takes no class defaults, as in MuJoCo) are
//!   [`JointKind::FreeFlyer`](crate::model::JointKind::FreeFlyer) joints at the world origin (MuJoCo's
//!   qpos of a free joint is its body's pose in the world; the body's `pos`/`quat` are only its
//!   qpos0). Refused as MuJoCo refuses them: a free joint in a nested body or beside other joints, a
//!   rotation after a ball joint in one body; refused because armdyn's versions act on one-axis
//!   joints only: `frictionloss` or `stiffness` on a ball or free joint, an actuator on one,
//!   `armature` on a free joint (MuJoCo's acts on its world-axis velocity). Beside ball and free
//!   joints the hinges' and slides' springs and actuators apply, and `gravcomp` on every body (a
//!   free body's compensated weight on its free joint, as MuJoCo's `qfrc_gravcomp`). Bodies
//!   without joints are welded to their parent; the world and everything welded to it form the
//!   fixed base.
//!
//! **MuJoCo's coordinates are not armdyn's** on ball and free joints: `qpos` quaternions are
//! w x y z (armdyn's q: x y z w), and a free joint's `qvel` is the body origin's linear velocity
//! in **world** axes then ω in the body frame (armdyn's q̇: both in the body frame). A ball
//! joint's `qvel` is ω in the body frame on both sides. [`coordinates_from_mujoco`] and
//! [`coordinates_to_mujoco`] convert (qpos, qvel, qacc, qfrc) ↔ (q, q̇, q̈, τ), with the formulas;
//! `tests/mjcf_floating.rs` checks M, the bias, the inverse and the forward dynamics against
//! MuJoCo through them.
//! - `<actuator>`: `general`, `motor`, `position`, `velocity` on a joint, with `gear`, `gainprm`,
//!   `biasprm`, `ctrlrange`, `forcerange`, `kp`, `kv`, `dampratio`, `inheritrange`
//!   ([`Actuator`](crate::model::Actuator)); `<keyframe><key qpos qvel ctrl>`
//!   ([`Keyframe`](crate::model::Keyframe)); with ball or free joints the key's `qpos` and `qvel`
//!   are MuJoCo's (quaternions w x y z, normalised; a free joint's linear velocity in world axes;
//!   default: qpos0, a free joint at its body's pose), converted to armdyn's q and q̇ as
//!   [`coordinates_from_mujoco`] does (not applied, a warning, on a model with coupled joints too).
//! - `<equality><joint joint1 joint2 polycoef>` of degree one between hinge or slide joints: an
//!   exact coupling ([`Model::couplings`]) with MuJoCo's meaning `y − y₀ = a₀ + a₁ (x − x₀)`
//!   (y = joint1, x = joint2, y₀ and x₀ their `ref`s, in radians or metres; polycoef as written),
//!   `q_joint1 = a₁ q_joint2 + (y₀ + a₀ − a₁ x₀)`; MuJoCo's is a soft constraint, armdyn's exact, so
//!   q, q̇ and τ are the independent joints'. The coupled joint keeps its armature, damping,
//!   `frictionloss`, range, spring, gravity compensation and actuators in the full tree (τ = Gᵀ
//!   τ_full; `dampratio` from the full tree's M at qpos0, as MuJoCo's); a `<key>`'s `qpos`/`qvel`
//!   have every joint's entry, the model's keyframe the independent joints', and a key off the law
//!   is a warning naming the key and the joint. `active="false"`, a higher degree, no `joint2` or
//!   [`Mimic::Ignore`](crate::loaders::urdf::Mimic) (through
//!   [`ModelSpec::load_with`](crate::spec::ModelSpec::load_with)): a warning, not applied; a ball
//!   or free joint in one: an error, as MuJoCo's.
//! - Listed in [`Model::warnings`], each once with its file and line, never dropped in silence:
//!   the joint equalities not applied (above), the other `<equality>` elements (no closed loops),
//!   `<tendon>`, `<contact>`, sites, cameras, sensors, and `<option>` settings other than gravity
//!   and the time step.
//!
//! ```text
//! body frame in parent:  B = (pos, R(orientation)), composed with the <frame>s around it
//! joints j1..jk of a body: X(q) = B · J₁(q₁) ⋯ J_k(q_k),  J(q) = T(p) R(axis, q − ref) T(−p)
//! armdyn joint i frame:  at the anchor p_i, origin T(−p_{i−1}) T(p_i) R(axis, −ref_i) (B for i = 1)
//! ```
//! so q is MuJoCo's `qpos` on hinge and slide joints and the model's joint order is MuJoCo's
//! (depth-first, document order).
//! A body whose (last) joint is away from its origin is reached through a fixed joint
//! `BODY/offset`; the links between several joints of one body are named `BODY/JOINT`; a welded
//! body hangs from a fixed joint `BODY/weld`. Unnamed bodies are `bodyK`, unnamed joints
//! `BODY_joint`, `BODY_joint2`, …
//!
//! # Errors
//! An [`Error::Parse`](crate::Error::Parse) naming the file, the line and the element: malformed
//! XML, a missing file or an include cycle, an unknown joint type or class, a zero axis, a zero or
//! negative mass, a non-physical inertia, a mesh geom whose volume would be needed, a ball or free
//! joint MuJoCo or armdyn cannot take (above), an actuator armdyn cannot apply, a keyframe of the
//! wrong length, a joint equality on a ball or free joint or coupling a joint twice, …
//!
//! ```
//! let xml = r#"<mujoco model="pendulum">
//!   <worldbody>
//!     <body name="arm" pos="0 0 1">
//!       <joint name="hinge" axis="0 1 0" damping="0.1" range="-90 90"/>
//!       <geom type="capsule" fromto="0 0 0 0 0 -1" size="0.05" mass="2"/>
//!     </body>
//!   </worldbody>
//! </mujoco>"#;
//! let model = armdyn::loaders::mjcf::from_str(xml, "pendulum.xml").unwrap();
//! assert_eq!(model.joint_names(), ["hinge"]);
//! assert_eq!(model.total_mass(), 2.0);
//! let upper = model.joints()[0].limits.upper.unwrap();
//! assert!((upper - std::f64::consts::FRAC_PI_2).abs() < 1e-15); // degrees by default
//! ```

mod actuator;
mod assemble;
mod body;
mod compiler;
mod coordinates;
mod defaults;
mod equality;
mod inertia;
mod multi_dof;
mod xml;

use std::path::Path;

pub use coordinates::{coordinates_from_mujoco, coordinates_to_mujoco, ArmdynCoordinates, MujocoCoordinates};
pub use xml::Includes;

use super::source::parse_file;
use super::urdf::Mimic;
use crate::error::Result;
use crate::model::Model;

/// Parses MJCF `text` into a model; `source` names it in messages, and `<include>`s are read
/// relative to `source`'s folder.
///
/// # Errors
/// [`crate::Error::Parse`] with the file, line and element at fault (see the module docs).
pub fn from_str(text: &str, source: &str) -> Result<Model> {
    let folder = Path::new(source).parent().map(Path::to_path_buf).unwrap_or_default();
    from_str_with(text, source, &Includes::Folder(folder))
}

/// As [`from_str`], with included files read as `includes` says (in memory, or none).
///
/// # Errors
/// As [`from_str`].
pub fn from_str_with(text: &str, source: &str, includes: &Includes) -> Result<Model> {
    let tree = xml::read(text, source, includes)?;
    assemble::model(&tree, source, true)
}

/// As [`from_file`], with what a joint equality becomes ([`Mimic::Ignore`]: a warning, the joints
/// independent).
pub(crate) fn from_file_with_mimic(path: &Path, mimic: Mimic) -> Result<Model> {
    parse_file(path, |text, source| {
        let folder = Path::new(source).parent().map(Path::to_path_buf).unwrap_or_default();
        let tree = xml::read(text, source, &Includes::Folder(folder))?;
        assemble::model(&tree, source, mimic == Mimic::Couple)
    })
}

/// Reads and parses an MJCF file (see [`from_str`]).
///
/// # Errors
/// [`crate::Error::Io`] when the file cannot be read; otherwise as [`from_str`].
pub fn from_file(path: impl AsRef<Path>) -> Result<Model> {
    parse_file(path.as_ref(), from_str)
}
