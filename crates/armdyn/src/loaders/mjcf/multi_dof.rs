//! What a model with a ball or free joint may not carry: what armdyn's modules refuse on such a
//! joint (a spring, frictionloss, a free joint's armature) and MuJoCo's own refusals, checked
//! before assembly; its keyframes, whose `qpos` and `qvel` are in MuJoCo's coordinates.

use super::body::{self, BodyIr, JointType};
use super::compiler::{Attrs, Files};
use super::xml::El;
use super::MujocoCoordinates;
use crate::error::{Error, MjcfProblem, Result};
use crate::model::{Keyframe, Model};

/// What a model with ball or free joints cannot carry: a free joint off
/// the world or beside other joints (MuJoCo refuses both too), a spring, frictionloss or
/// (`actuatorgravcomp` is refused on every model, with the actuators); a ball joint's cone limit
/// is noted.
pub(super) fn check_multi_dof(
    bodies: &[BodyIr],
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
            if multi_dof && j.stiffness != 0.0 {
                let why = "armdyn's joint springs act on hinge and slide joints (MuJoCo's on a ball or free \
                           joint pulls its quaternion towards qpos_spring)";
                return Err(fail(j, &b.name, format!("stiffness on the {} joint", j.kind.as_str()), why));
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
        }
    }
    Ok(())
}

/// `<keyframe>` of a model with ball or free joints and coupled joints: listed in the warnings,
/// not applied (MuJoCo's qpos has every joint's coordinates, the model's q the independent ones').
pub(super) fn keys_not_applied(root: &El, multi: &body::JointIr, warnings: &mut Vec<(usize, usize, String)>) {
    let of = format!("the {} joint '{}'", multi.kind.as_str(), multi.name);
    for section in root.each("keyframe") {
        let n = section.children.len();
        if n > 0 {
            let text = format!(
                "<keyframe>: {n} keyframes not applied (armdyn's keyframes do not take a model with both coupled \
                 joints and {of})"
            );
            warnings.push((section.file, section.line, text));
        }
    }
}

/// `<keyframe><key>` of a model with ball or free joints (and no coupled ones): `qpos` (default
/// MuJoCo's qpos0: each hinge and slide at its `ref`, a ball joint at the identity, a free joint
/// at its body's pose) and `qvel` (default zeros) in MuJoCo's coordinates, converted
/// ([`super::coordinates_from_mujoco`]: quaternions reordered, a free joint's linear velocity
/// into its body frame); `ctrl` (default zeros).
pub(super) fn keyframes_multi_dof(
    root: &El,
    files: &Files,
    model: Model,
    bodies: &[BodyIr],
    joints: &[&body::JointIr],
) -> Result<Model> {
    let (nq, nv, nu) = (model.nq(), model.nv(), model.actuators().len());
    let mut qpos0 = Vec::with_capacity(nq);
    for b in bodies {
        for j in &b.joints {
            match j.kind {
                JointType::Hinge | JointType::Slide => qpos0.push(j.reference),
                JointType::Ball => qpos0.extend([1.0, 0.0, 0.0, 0.0]),
                JointType::Free => {
                    let [x, y, z, w] = crate::joint::kind::quaternion_of(&b.pose.rot);
                    qpos0.extend(b.pose.trans.iter().copied().chain([w, x, y, z]));
                }
            }
        }
    }
    debug_assert_eq!(qpos0.len(), nq, "{} joints", joints.len());
    let mut keys: Vec<Keyframe> = Vec::new();
    for section in root.each("keyframe") {
        for el in section.each("key") {
            let a = Attrs { el, class: &[], body: None, files };
            let read = |attr: &'static str, n: usize, default: &[f64]| -> Result<Vec<f64>> {
                match a.list(attr)? {
                    None => Ok(default.to_vec()),
                    Some(v) if v.len() == n => Ok(v),
                    Some(v) => Err(a.fail(MjcfProblem::KeyframeLength { attr, found: v.len(), expected: n })),
                }
            };
            let mut qpos = read("qpos", nq, &qpos0)?;
            // each quaternion divided by its norm, as MuJoCo's kinematics takes it
            for j in model.joints() {
                let at = match j.kind {
                    crate::model::JointKind::Spherical => j.idx_q,
                    crate::model::JointKind::FreeFlyer => j.idx_q + 3,
                    _ => continue,
                };
                let quat = &mut qpos[at..at + 4];
                let norm = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
                if norm == 0.0 {
                    let text = el.attr("qpos").unwrap_or_default().into();
                    let why = "a zero quaternion";
                    return Err(a.fail(MjcfProblem::BadOrientation { attr: "qpos", text, why }));
                }
                quat.iter_mut().for_each(|x| *x /= norm);
            }
            let qvel = read("qvel", nv, &vec![0.0; nv])?;
            let ctrl = read("ctrl", nu, &vec![0.0; nu])?;
            let name = el.attr("name").map_or_else(|| format!("key{}", keys.len()), String::from);
            if keys.iter().any(|k| k.name == name) {
                return Err(a.fail(MjcfProblem::DuplicateName { what: "key", name }));
            }
            let mj = MujocoCoordinates { qpos, qvel, qacc: vec![0.0; nv], qfrc: vec![0.0; nv] };
            let ad = super::coordinates_from_mujoco(&model, &mj)?;
            keys.push(Keyframe { name, q: ad.q, qd: ad.qd, ctrl });
        }
    }
    model.with_keyframes(keys)
}
