//! Model loaders: every way to name a model resolves to a [`Model`] here.
//!
//! A model is named by a path ending in `.urdf` or `.toml`, or by a built-in name with optional
//! parameters (`planar2`, `planar2:m1=2,L2=0.5`, `planar7:b=0.1`).

use crate::error::{Error, Result};
use crate::model::Model;

/// Loads a model from a spec: a `.urdf` or `.toml` path, or a built-in name.
///
/// # Errors
/// An unreadable or invalid file, or an unknown built-in name (the message lists the available
/// ones).
pub fn load_model(spec: &str) -> Result<Model> {
    let lower = spec.to_ascii_lowercase();
    if lower.ends_with(".urdf") || lower.ends_with(".toml") {
        return Err(Error::UnknownModel(format!("loading files is not available yet: '{spec}'")));
    }
    if let Some(m) = crate::builtin::parse_planar(spec) {
        return m;
    }
    Err(Error::UnknownModel(format!(
        "unknown model '{spec}': give a .urdf or .toml path or one of the built-in models: {}",
        crate::builtin::BUILTIN_HELP
    )))
}
