//! Model loaders: every way to name a model resolves to a [`Model`] here.
//!
//! A model is named by a path ending in `.urdf` or `.toml`, or by a built-in name: a real arm
//! (`panda`, `ur5`, `kinova`, …, see [`crate::builtin::robots`]), `puma560`, or a planar arm with
//! optional parameters (`planar2`, `planar2:m1=2,L2=0.5`, `planar7:b=0.1`).
//!
//! | source | module | what it reads |
//! |---|---|---|
//! | `*.urdf` | [`urdf`] | URDF links, joints, inertials, limits, dynamics |
//! | `*.toml` with a `[dh]` table | [`dh`] | a Denavit–Hartenberg table (standard or modified) |
//! | `*.toml` with `[[joint]]` tables | [`model_file`] | armdyn's native model file |
//! | `panda`, `ur5`, `ur10`, `kinova`, `xarm7`, `z1`, `talos_left_arm`, `finger_edu`, `double_pendulum` | [`crate::builtin::robots`] | embedded URDFs |
//! | `planar2`, `planarN`, `puma560` | [`crate::builtin`], [`dh::puma560`] | built-in arms |

pub mod dh;
pub mod model_file;
mod text;
pub mod urdf;
pub mod urdf_write;

pub use text::MAX_XML_DEPTH;

use std::collections::HashMap;

use crate::error::{Error, ModelError, ModelSpecError, Result};
use crate::model::Model;

/// Reads a model file into a string, or [`Error::Io`] naming the path.
pub(crate) fn read_file(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::io(&path.display().to_string(), &e))
}

/// Loads a model from a spec: a `.urdf` or `.toml` path, or a built-in name.
///
/// ```text
/// *.urdf                     → urdf::from_file
/// *.toml                     → model_file::from_file (a [dh] table: dh::from_str)
/// panda, ur5, kinova, …       → builtin::robots::load (embedded URDFs)
/// puma560                    → dh::puma560()
/// planar2, planarN[:k=v,..]  → builtin::parse_planar
/// random:N[:SEED], random-tree:N[:SEED] → builtin::RandomSpec (seed 1 by default)
/// ```
///
/// # Errors
/// An unreadable or invalid file, or an unknown built-in name (the message lists the available
/// ones).
///
/// ```
/// let model = armdyn::load_model("puma560").unwrap();
/// assert_eq!(model.nv(), 6);
/// assert_eq!(armdyn::load_model("panda").unwrap().nv(), 7);
/// let err = armdyn::load_model("puma561").unwrap_err().to_string();
/// assert!(err.contains("puma560") && err.contains("planar2") && err.contains("ur5"));
/// ```
pub fn load_model(spec: &str) -> Result<Model> {
    let lower = spec.to_ascii_lowercase();
    if lower.ends_with(".urdf") {
        return urdf::from_file(spec);
    }
    if lower.ends_with(".toml") {
        return model_file::from_file(spec);
    }
    if let Some(m) = crate::builtin::robots::load(spec) {
        return m;
    }
    if spec == "puma560" {
        return dh::puma560();
    }
    if let Some(random) = crate::builtin::RandomSpec::parse(spec) {
        return random?.build(1);
    }
    if let Some(m) = crate::builtin::parse_planar(spec) {
        return m;
    }
    Err(ModelSpecError::Unknown { spec: spec.into(), known: crate::builtin::help() }.into())
}

/// Where each link and joint of a description is defined (1-based lines), to attach a line to
/// the errors of [`crate::ModelBuilder::build`], which name the culprit but know no lines.
#[derive(Default, Debug)]
pub(crate) struct SourceMap {
    /// Line of each link, by name.
    pub links: HashMap<String, usize>,
    /// Line of each joint, by name.
    pub joints: HashMap<String, usize>,
    /// The joint whose child is the link, by link name.
    pub joint_into: HashMap<String, String>,
}

impl SourceMap {
    /// Turns a builder error into an [`Error::Parse`] of `file` at the line of the element it
    /// names ([`ModelError::joint`], else [`ModelError::link`]); for a loop cut off from the
    /// root, the joint leading into its first link, which the error then names. Falls back to
    /// `default_line` (the document's top element). Other errors pass unchanged.
    pub fn locate(&self, e: Error, file: &str, default_line: usize) -> Error {
        let Error::Model(mut cause) = e else { return e };
        if let ModelError::Disconnected { links, via, .. } = &mut *cause {
            *via = links.first().and_then(|l| self.joint_into.get(l)).cloned();
        }
        let line = match &*cause {
            ModelError::Disconnected { via, .. } => via.as_ref().and_then(|j| self.joints.get(j)),
            _ => cause
                .joint()
                .and_then(|j| self.joints.get(j))
                .or_else(|| cause.link().and_then(|l| self.links.get(l))),
        }
        .copied();
        Error::parse(file, Some(line.unwrap_or(default_line)), *cause)
    }
}
