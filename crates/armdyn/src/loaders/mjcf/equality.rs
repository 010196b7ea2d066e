//! `<equality><joint>`: a joint that follows another through a polynomial, read whole and kept for
//! the coupled joints of issue #30 (until then the model lists it in its warnings, not applied).
//!
//! ```text
//! q_joint1 = c₀ + c₁ q_joint2 + c₂ q_joint2² + c₃ q_joint2³ + c₄ q_joint2⁴   (polycoef, default 0 1 0 0 0;
//! without joint2: q_joint1 = c₀)
//! ```

use super::compiler::{Attrs, Files};
use super::xml::El;
use crate::error::{MjcfProblem, Result};

/// A joint equality as MJCF states it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct JointEquality {
    /// Its name, if it has one.
    pub name: Option<String>,
    /// The joint that follows.
    pub joint1: String,
    /// The joint it follows (`None`: held at `polycoef[0]`).
    pub joint2: Option<String>,
    /// `c₀ … c₄`.
    pub polycoef: [f64; 5],
    /// Whether the polynomial is linear (c₂ = c₃ = c₄ = 0): a coupling q₁ = c₁ q₂ + c₀.
    pub linear: bool,
    pub file: usize,
    pub line: usize,
}

/// Every `<equality><joint>`, with both joints checked against `joints` (the model's names).
pub(crate) fn joint_equalities(root: &El, files: &Files, joints: &[&str]) -> Result<Vec<JointEquality>> {
    let mut out = Vec::new();
    for section in root.each("equality") {
        for el in section.each("joint") {
            let a = Attrs { el, class: &[], body: None, files };
            let known = |attr: &'static str, name: &str| {
                if joints.contains(&name) {
                    Ok(())
                } else {
                    Err(a.fail(MjcfProblem::UnknownReference { attr, name: name.into(), what: "joint" }))
                }
            };
            let Some(joint1) = el.attr("joint1") else {
                return Err(a.fail(MjcfProblem::UnknownReference {
                    attr: "joint1",
                    name: String::new(),
                    what: "joint",
                }));
            };
            known("joint1", joint1)?;
            let joint2 = el.attr("joint2").map(String::from);
            if let Some(j) = &joint2 {
                known("joint2", j)?;
            }
            let mut polycoef = [0.0, 1.0, 0.0, 0.0, 0.0];
            if let Some(c) = a.numbers("polycoef", &[1, 2, 3, 4, 5], "1 to 5")? {
                polycoef[..c.len()].copy_from_slice(&c);
            }
            out.push(JointEquality {
                name: el.attr("name").map(String::from),
                joint1: joint1.into(),
                joint2,
                linear: polycoef[2..].iter().all(|c| *c == 0.0),
                polycoef,
                file: el.file,
                line: el.line,
            });
        }
    }
    Ok(out)
}
