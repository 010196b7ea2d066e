//! Model loaders: the file formats a [`Model`](crate::Model) is read from ([`crate::spec`] names
//! models and dispatches here).
//!
//! A model is named by a path ending in `.urdf`, `.toml` or `.xml` (MJCF), or by a built-in name: a real arm
//! (`panda`, `ur5`, `kinova`, …, see [`crate::builtin::robots`]), `puma560`, or a planar arm with
//! optional parameters (`planar2`, `planar2:m1=2,L2=0.5`, `planar7:b=0.1`).
//!
//! | source | module | what it reads |
//! |---|---|---|
//! | `*.urdf` | [`urdf`] | URDF links, joints, inertials, limits, dynamics |
//! | `*.toml` with a `[dh]` table | [`dh`] | a Denavit–Hartenberg table (standard or modified) |
//! | `*.toml` with `[[joint]]` tables | [`model_file`] | armdyn's native model file |
//! | `*.xml` | [`mjcf`] | MuJoCo's MJCF: bodies, joints, inertials, geoms, defaults, actuators, keyframes |
//! | `panda`, `ur5`, `ur10`, `kinova`, `xarm7`, `z1`, `talos_left_arm`, `finger_edu`, `double_pendulum` | [`crate::builtin::robots`] | embedded URDFs |
//! | `planar2`, `planarN`, `puma560` | [`crate::builtin`] | built-in arms |

pub mod dh;
pub mod mjcf;
pub mod model_file;
mod source;
mod text;
mod toml_util;
pub mod urdf;
pub mod urdf_payload;
mod urdf_visual;
pub mod urdf_write;

pub use text::MAX_XML_DEPTH;
