//! The task-space algorithms of `armdyn bench`, on the frame of the last moving joint in
//! LOCAL_WORLD_ALIGNED, as the Pinocchio harness's opt-ins of the same names
//! (`../shared/peer/bench_pin.cpp`):
//!
//! | name | armdyn | Pinocchio |
//! |---|---|---|
//! | `osim_inverse` | `osim_inertia_inverse`: CRBA, `M = Lᵀ L`, `Lᵀ Y = Jᵀ`, `Λ⁻¹ = Yᵀ Y` (6 × 6) | `computeMinverse`, `computeJointJacobian`, `J M⁻¹ Jᵀ` |
//! | `classical_acceleration` | `frame_classical_acceleration` at (q, q̇, q̈) | `forwardKinematics(q, v, a)`, `getClassicalAcceleration` |
//! | `jacobian_time_variation` | `frame_jacobian_time_variation` (J̇, and J with it) | `computeJointJacobiansTimeVariation`, `getJointJacobianTimeVariation` |

use armdyn::testing::Sample;
use armdyn::{Data, FrameJacobians, Model, OperationalSpace, ReferenceFrame, Task, TaskFrame};
use std::hint::black_box;

/// What the frame algorithms of a bench act on, with their workspaces.
#[derive(Clone)]
pub struct Tip {
    /// The last named frame (for `frame_jacobian`).
    pub frame: usize,
    /// The frame of the last moving joint (the task-space algorithms).
    joint: TaskFrame,
    jacobians: FrameJacobians,
    osim: OperationalSpace,
}

impl Tip {
    /// The tip of `model` and the workspaces of the task-space algorithms.
    pub fn new(model: &Model) -> Self {
        // every model has a moving joint (the builder refuses one without)
        let joint = TaskFrame::of_joint(model, model.joints().len() - 1).expect("a moving joint");
        Self {
            frame: model.frames().len().saturating_sub(1),
            joint,
            jacobians: FrameJacobians::new(model),
            osim: OperationalSpace::new(model, Task::Pose),
        }
    }
}

const LWA: ReferenceFrame = ReferenceFrame::LocalWorldAligned;

/// `osim_inverse`: Λ⁻¹ of the tip's 6-D frame; returns one entry.
#[inline(always)]
pub fn osim_inverse(model: &Model, data: &mut Data, s: &Sample, tip: &mut Tip) -> armdyn::Result<f64> {
    let q = black_box(s.q.as_slice());
    Ok(black_box(armdyn::osim_inertia_inverse(model, data, &mut tip.osim, q, &tip.joint, LWA)?)[(0, 0)])
}

/// `classical_acceleration`: the tip's classical acceleration `J q̈ + J̇ q̇`; returns one entry.
#[inline(always)]
pub fn classical_acceleration(
    model: &Model,
    data: &mut Data,
    s: &Sample,
    tip: &mut Tip,
) -> armdyn::Result<f64> {
    let (q, qd, qdd) = (black_box(s.q.as_slice()), black_box(s.qd.as_slice()), black_box(s.qdd.as_slice()));
    Ok(black_box(armdyn::frame_classical_acceleration(model, data, q, qd, qdd, &tip.joint, LWA)?).v.x)
}

/// `jacobian_time_variation`: J̇ of the tip; returns one entry.
#[inline(always)]
pub fn jacobian_time_variation(
    model: &Model,
    data: &mut Data,
    s: &Sample,
    tip: &mut Tip,
) -> armdyn::Result<f64> {
    let (q, qd) = (black_box(s.q.as_slice()), black_box(s.qd.as_slice()));
    let jd = armdyn::frame_jacobian_time_variation(model, data, &mut tip.jacobians, q, qd, &tip.joint, LWA)?;
    Ok(black_box(jd)[(3, 0)])
}
