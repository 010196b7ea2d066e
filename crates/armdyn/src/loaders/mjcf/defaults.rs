//! `<default>` classes: each class holds, per element tag, the attributes it sets (its parent's
//! overridden by its own), and the actuator defaults in the order they were written.
//!
//! The top-level `<default>` is the class `main`; a nested `<default class="x">` inherits from
//! the one it is in. An element takes the class of its `class` attribute, else the `childclass`
//! of the nearest body or frame around it that has one, else `main`. MuJoCo keeps one default
//! actuator per class, which `<general>`, `<motor>`, `<position>` and `<velocity>` defaults all
//! write into in turn: armdyn keeps those elements in order and replays them
//! ([`Class::actuators`]).

use std::collections::HashMap;

use super::compiler::Files;
use super::xml::El;
use crate::error::{MjcfProblem, Result};

/// The actuator tags whose defaults share one record.
pub(crate) const ACTUATOR_TAGS: [&str; 4] = ["general", "motor", "position", "velocity"];

/// One default class.
#[derive(Clone, Debug, Default)]
pub(crate) struct Class {
    /// Per tag, the attributes (the class's own after its parent's, each name once).
    attrs: HashMap<String, Vec<(String, String)>>,
    /// The actuator-default elements of this class and its ancestors, root first.
    pub actuators: Vec<El>,
}

impl Class {
    /// The attributes this class sets on elements of `tag`.
    pub fn attrs(&self, tag: &str) -> &[(String, String)] {
        self.attrs.get(tag).map(Vec::as_slice).unwrap_or(&[])
    }
}

/// Every class of the model, by name.
#[derive(Debug, Default)]
pub(crate) struct Defaults {
    classes: HashMap<String, Class>,
}

/// The name of the top-level class.
pub(crate) const MAIN: &str = "main";

impl Defaults {
    /// Reads every top-level `<default>` of the model (the first is `main`; a later one without
    /// a class extends `main`).
    pub fn read(root: &El, files: &Files) -> Result<Self> {
        let mut d = Defaults::default();
        d.classes.insert(MAIN.into(), Class::default());
        for el in root.each("default") {
            let name = el.attr("class").unwrap_or(MAIN);
            if name == MAIN {
                d.fill(el, MAIN.into(), files)?;
            } else {
                d.define(el, name, MAIN, files)?;
            }
        }
        Ok(d)
    }

    fn define(&mut self, el: &El, name: &str, parent: &str, files: &Files) -> Result<()> {
        if self.classes.contains_key(name) {
            return Err(files.fail(el, None, MjcfProblem::DuplicateClass { class: name.into() }));
        }
        let inherited = self.classes[parent].clone();
        self.classes.insert(name.into(), inherited);
        self.fill(el, name.into(), files)
    }

    /// Adds the attributes of `el`'s children to class `name`, then defines its nested classes.
    fn fill(&mut self, el: &El, name: String, files: &Files) -> Result<()> {
        for c in &el.children {
            if c.tag == "default" {
                continue;
            }
            let class = self.classes.get_mut(&name).expect("the class was just defined");
            if ACTUATOR_TAGS.contains(&c.tag.as_str()) {
                class.actuators.push(c.clone());
                continue;
            }
            let set = class.attrs.entry(c.tag.clone()).or_default();
            for (k, v) in &c.attrs {
                match set.iter_mut().find(|(name, _)| name == k) {
                    Some(slot) => slot.1 = v.clone(),
                    None => set.push((k.clone(), v.clone())),
                }
            }
        }
        for c in el.each("default") {
            let Some(child) = c.attr("class") else {
                return Err(files.fail(c, None, MjcfProblem::UnknownClass { class: String::new() }));
            };
            self.define(c, child, &name, files)?;
        }
        Ok(())
    }

    /// The class of an element: its `class` attribute, else `inherited` (a childclass), else main.
    pub fn class_of<'a>(&'a self, el: &El, inherited: &'a str, files: &Files) -> Result<&'a Class> {
        let name = el.attr("class").unwrap_or(inherited);
        self.classes
            .get(name)
            .ok_or_else(|| files.fail(el, None, MjcfProblem::UnknownClass { class: name.into() }))
    }

    /// The class named by a body's or frame's `childclass`, checked; `inherited` when absent.
    pub fn childclass<'a>(&self, el: &'a El, inherited: &'a str, files: &Files) -> Result<&'a str> {
        match el.attr("childclass") {
            Some(name) if !self.classes.contains_key(name) => {
                Err(files.fail(el, None, MjcfProblem::UnknownClass { class: name.into() }))
            }
            Some(name) => Ok(name),
            None => Ok(inherited),
        }
    }
}
