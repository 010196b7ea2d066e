//! What a model with a ball or free joint may not carry: the one-axis features armdyn's modules
//! refuse (springs, gravity compensation) and MuJoCo's own refusals, checked before assembly;
//! the elements listed as warnings, not applied (actuators, keyframes).

use super::body::{self, BodyIr, JointType};
use super::compiler::Files;
use super::xml::El;
use crate::error::{Error, MjcfProblem, Result};

/// What a model with ball or free joints (`multi`, the first) cannot carry: a free joint off
/// the world or beside other joints (MuJoCo refuses both too), springs, frictionloss and gravity
/// compensation (armdyn's act on one-axis models only); a ball joint's cone limit is noted.
pub(super) fn check_multi_dof(
    bodies: &[BodyIr],
    multi: &body::JointIr,
    files: &Files,
    warnings: &mut Vec<(usize, usize, String)>,
) -> Result<()> {
    let fail = |j: &body::JointIr, body: &str, what: String, why: &'static str| {
        let element = crate::error::MjcfElement {
            tag: "joint".into(),
            name: Some(j.name.clone()),
            body: Some(body.into()),
        };
        let cause =
            crate::error::ParseCause::Mjcf { element, problem: MjcfProblem::Unsupported { what, why } };
        Error::parse(&files.0[j.file], Some(j.line), cause)
    };
    let of = format!("the model has the {} joint '{}'", multi.kind.as_str(), multi.name);
    for b in bodies {
        for j in &b.joints {
            let multi_dof = matches!(j.kind, JointType::Ball | JointType::Free);
            if j.kind == JointType::Free && b.parent != Some(0) {
                let why = "MuJoCo allows a free joint only in a body of <worldbody>";
                return Err(fail(j, &b.name, "a free joint in a nested body".into(), why));
            }
            if j.kind == JointType::Free && b.joints.len() > 1 {
                let why = "a free joint moves its body alone";
                return Err(fail(j, &b.name, "a free joint beside other joints".into(), why));
            }
            let after_ball =
                b.joints.iter().take_while(|k| !std::ptr::eq(*k, j)).any(|k| k.kind == JointType::Ball);
            if after_ball && matches!(j.kind, JointType::Hinge | JointType::Ball) {
                let why = "MuJoCo refuses it too (\"ball followed by rotation\")";
                return Err(fail(j, &b.name, "a rotation after a ball joint in one body".into(), why));
            }
            if j.stiffness != 0.0 {
                let why = "armdyn's joint springs take models of hinge and slide joints only";
                return Err(fail(j, &b.name, format!("stiffness ({of})"), why));
            }
            if multi_dof && j.frictionloss != 0.0 {
                let why =
                    "MuJoCo's is a dry-friction constraint on the whole joint; armdyn's Coulomb friction \
                           acts axis by axis";
                return Err(fail(j, &b.name, format!("frictionloss on the {} joint", j.kind.as_str()), why));
            }
            if j.kind == JointType::Free && j.armature != 0.0 {
                // M_mj = Tᵀ M T + a I but τ_mj = Tᵀ (M + a I)(T qacc + Ṫ qvel) + …: the extra a Tᵀ Ṫ qvel
                let why = "MuJoCo's acts on the world-axis linear velocity, which armdyn's body-frame \
                           free-flyer coordinates cannot carry";
                return Err(fail(j, &b.name, "armature on a free joint".into(), why));
            }
            if j.kind == JointType::Ball && j.range.is_some() {
                let text = format!(
                    "joint '{}': the ball joint's range (a cone of half-angle {}) is not modelled (MuJoCo \
                     applies it as a constraint)",
                    j.name,
                    j.range.map_or(0.0, |r| r[1])
                );
                warnings.push((j.file, j.line, text));
            }
            if j.actuator_gravcomp {
                let why = "armdyn's gravity compensation takes models of hinge and slide joints only";
                return Err(fail(j, &b.name, format!("actuatorgravcomp ({of})"), why));
            }
        }
        if b.gravcomp != 0.0 {
            let element =
                crate::error::MjcfElement { tag: "body".into(), name: Some(b.name.clone()), body: None };
            let why = "armdyn's gravity compensation takes models of hinge and slide joints only";
            let problem = MjcfProblem::Unsupported { what: format!("gravcomp ({of})"), why };
            let cause = crate::error::ParseCause::Mjcf { element, problem };
            return Err(Error::parse(&files.0[b.file], Some(b.line), cause));
        }
    }
    Ok(())
}

/// `<actuator>` and `<keyframe>` of a model with ball or free joints: listed in the warnings,
/// not applied (armdyn's actuators and keyframes take one-axis models only).
pub(super) fn not_applied(root: &El, multi: &body::JointIr, warnings: &mut Vec<(usize, usize, String)>) {
    let of = format!("the model has the {} joint '{}'", multi.kind.as_str(), multi.name);
    for (tag, what) in [("actuator", "actuators"), ("keyframe", "keyframes")] {
        for section in root.each(tag) {
            let n = section.children.len();
            if n > 0 {
                let text = format!(
                    "<{tag}>: {n} {what} not applied (armdyn's {what} take models of hinge and slide joints \
                     only; {of})"
                );
                warnings.push((section.file, section.line, text));
            }
        }
    }
}
