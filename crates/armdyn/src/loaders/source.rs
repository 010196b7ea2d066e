//! Where a description comes from: reading its file, its default name, and the line of each of
//! its elements, to attach to the errors of [`crate::ModelBuilder::build`].

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Error, ModelError, NameKind, ParseCause, Result};
use crate::model::Model;

/// Reads a model file into a string, or [`Error::Io`] naming the path.
pub(crate) fn read_file(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::io(&path.display().to_string(), &e))
}

/// Reads the model file at `path` and parses its text with `parse(text, source)`, the path
/// naming the source in errors.
pub(crate) fn parse_file(path: &Path, parse: impl FnOnce(&str, &str) -> Result<Model>) -> Result<Model> {
    parse(&read_file(path)?, &path.display().to_string())
}

/// The file name without folders and extension, for a default model name.
pub(crate) fn stem(source: &str) -> String {
    Path::new(source).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| source.into())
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
    /// Line of each link's inertia tensor element, by link name (where the format has one).
    pub inertias: HashMap<String, usize>,
}

impl SourceMap {
    /// Records that the link `name` is defined at `line` (see [`define`]).
    pub fn define_link(&mut self, name: &str, line: usize) -> std::result::Result<(), Box<ParseCause>> {
        define(&mut self.links, NameKind::Link, name, line)
    }

    /// Records that the joint `name` is defined at `line` (see [`define`]).
    pub fn define_joint(&mut self, name: &str, line: usize) -> std::result::Result<(), Box<ParseCause>> {
        define(&mut self.joints, NameKind::Joint, name, line)
    }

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
            ModelError::Inertia { link, .. } => self.inertias.get(link).or_else(|| self.links.get(link)),
            _ => cause
                .joint()
                .and_then(|j| self.joints.get(j))
                .or_else(|| cause.link().and_then(|l| self.links.get(l))),
        }
        .copied();
        Error::parse(file, Some(line.unwrap_or(default_line)), *cause)
    }
}

/// Records in `lines` that the `kind` named `name` is defined at `line`, or, when it was
/// defined before, [`ParseCause::DuplicateName`] with the first line (then `line` is kept;
/// boxed, as [`Error::Parse`] holds it).
fn define(
    lines: &mut HashMap<String, usize>,
    kind: NameKind,
    name: &str,
    line: usize,
) -> std::result::Result<(), Box<ParseCause>> {
    match lines.insert(name.to_string(), line) {
        Some(first_line) => Err(Box::new(ParseCause::DuplicateName { kind, name: name.into(), first_line })),
        None => Ok(()),
    }
}
