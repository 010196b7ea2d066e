//! `armdyn eval --frame NAME`: the task-space keys of one frame, 6-vectors and rows linear
//! first (`[v; ω]`, as Pinocchio and the interface; the library's are angular first and
//! are converted here through `armdyn::algorithms::frame_motion::LINEAR_FIRST`, the one
//! conversion). Keys, in this order, after the contract's:
//!
//! | key | value | present |
//! |---|---|---|
//! | `frame_placement` | `{"translation": [3], "rotation": 3 rows}`, world pose | always |
//! | `frame_jacobian` | J, 6 rows of nv | always |
//! | `frame_velocity` | J q̇ | always |
//! | `frame_acceleration` | spatial acceleration | with `qdd` |
//! | `frame_classical_acceleration` | J q̈ + J̇ q̇ (LWA: [p̈; ω̇]) | with `qdd` |
//! | `frame_jacobian_dot` | J̇, 6 rows | always |
//! | `frame_bias_acceleration` | the classical acceleration at q̈ = 0 | always |
//! | `osim_inertia` | Λ, 6 rows, or `null` when refused | always |
//! | `osim_sigma_min` | σ_min of J, when Λ is refused | refused |
//! | `osim_inertia_inverse` | Λ⁻¹ = J M⁻¹ Jᵀ, 6 rows | always |
//! | `kinematic_hessian` | `[i][j][k] = ∂J_ij/∂q_k` | `--hessian` |

use armdyn::algorithms::frame_motion::{linear_first, LINEAR_FIRST};
use armdyn::batch::State;
use armdyn::{
    AlgorithmError, Data, FrameJacobians, KinematicHessian, Model, OperationalSpace, ReferenceFrame, Task,
    TaskFrame,
};
use nalgebra::{DMatrix, Matrix6xX};
use serde::Serialize;

/// The `--reference` choices (Pinocchio's `ReferenceFrame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ReferenceArg {
    /// The frame's own axes, at the frame origin.
    Local,
    /// World axes, at the world origin (the spatial twist).
    World,
    /// World axes, at the frame origin.
    #[value(name = "local_world_aligned", alias = "local-world-aligned")]
    LocalWorldAligned,
}

impl From<ReferenceArg> for ReferenceFrame {
    fn from(r: ReferenceArg) -> Self {
        match r {
            ReferenceArg::Local => ReferenceFrame::Local,
            ReferenceArg::World => ReferenceFrame::World,
            ReferenceArg::LocalWorldAligned => ReferenceFrame::LocalWorldAligned,
        }
    }
}

/// What `--frame` asks for.
#[derive(Clone, Copy, Debug)]
pub struct FrameSettings {
    pub frame: TaskFrame,
    pub reference: ReferenceFrame,
    pub hessian: bool,
}

impl FrameSettings {
    /// Resolves `--frame NAME`: an error listing the model's frames and joints if there is none.
    pub fn new(model: &Model, name: &str, reference: ReferenceArg, hessian: bool) -> anyhow::Result<Self> {
        let frame = TaskFrame::by_name(model, name).map_err(|e| {
            let frames: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
            anyhow::anyhow!(
                "--frame: {e} (frames: {}; joints: {})",
                armdyn::error::one_line(&frames.join(", ")),
                armdyn::error::one_line(&model.joint_names().join(", "))
            )
        })?;
        Ok(Self { frame, reference: reference.into(), hessian })
    }
}

/// A pose as printed: translation and the rotation's rows.
#[derive(Serialize)]
pub struct Placement {
    translation: [f64; 3],
    rotation: [[f64; 3]; 3],
}

/// The task-space keys of one line.
#[derive(Serialize)]
pub struct FrameRecord {
    frame_placement: Placement,
    frame_jacobian: Vec<Vec<f64>>,
    frame_velocity: [f64; 6],
    #[serde(skip_serializing_if = "Option::is_none")]
    frame_acceleration: Option<[f64; 6]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    frame_classical_acceleration: Option<[f64; 6]>,
    frame_jacobian_dot: Vec<Vec<f64>>,
    frame_bias_acceleration: [f64; 6],
    /// `null` when refused.
    osim_inertia: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    osim_sigma_min: Option<f64>,
    osim_inertia_inverse: Vec<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    kinematic_hessian: Option<Vec<Vec<Vec<f64>>>>,
}

/// The rows of a 6 × nv Jacobian, linear first.
fn rows(j: &Matrix6xX<f64>) -> Vec<Vec<f64>> {
    LINEAR_FIRST.iter().map(|&r| j.row(r).iter().copied().collect()).collect()
}

/// A 6 × 6 task matrix (angular first) as rows, linear first.
fn task_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    LINEAR_FIRST.iter().map(|&r| LINEAR_FIRST.iter().map(|&c| m[(r, c)]).collect()).collect()
}

/// Computes the task-space keys of one state (Λ of the 6-D frame).
pub fn frame_record(
    model: &Model,
    data: &mut Data,
    state: &State,
    settings: &FrameSettings,
) -> armdyn::Result<FrameRecord> {
    let (frame, rf) = (&settings.frame, settings.reference);
    let (q, qd) = (&state.q[..], &state.qd[..]);
    let mut jac = FrameJacobians::new(model);
    armdyn::frame_jacobian_time_variation(model, data, &mut jac, q, qd, frame, rf)?;
    let pose = frame.placement(data);
    let frame_placement = Placement {
        translation: [pose.trans.x, pose.trans.y, pose.trans.z],
        rotation: std::array::from_fn(|i| std::array::from_fn(|j| pose.rot[(i, j)])),
    };
    let twist = armdyn::frame_velocity(model, data, q, qd, frame, rf)?;
    let (mut acceleration, mut classical) = (None, None);
    if let Some(qdd) = &state.qdd {
        acceleration = Some(linear_first(&armdyn::frame_acceleration(model, data, q, qd, qdd, frame, rf)?));
        classical =
            Some(linear_first(&armdyn::frame_classical_acceleration(model, data, q, qd, qdd, frame, rf)?));
    }
    let bias = armdyn::frame_bias_acceleration(model, data, q, qd, frame, rf)?;
    let mut osim = OperationalSpace::new(model, Task::Pose);
    let (osim_inertia, osim_sigma_min) = match armdyn::osim_inertia(model, data, &mut osim, q, frame, rf) {
        Ok(lambda) => (Some(task_rows(lambda)), None),
        Err(AlgorithmError::SingularTask { sigma_min, .. }) => (None, Some(sigma_min)),
        Err(e) => return Err(e.into()),
    };
    let kinematic_hessian = if settings.hessian {
        let mut h = KinematicHessian::new(model);
        let h = armdyn::kinematic_hessian(model, data, &mut h, q, frame, rf)?;
        let n = model.nv();
        Some(
            LINEAR_FIRST
                .iter()
                .map(|&r| (0..n).map(|j| (0..n).map(|k| h.get(r, j, k)).collect()).collect())
                .collect(),
        )
    } else {
        None
    };
    Ok(FrameRecord {
        frame_placement,
        frame_jacobian: rows(&jac.jacobian),
        frame_velocity: linear_first(&twist),
        frame_acceleration: acceleration,
        frame_classical_acceleration: classical,
        frame_jacobian_dot: rows(&jac.jacobian_dot),
        frame_bias_acceleration: linear_first(&bias),
        osim_inertia,
        osim_sigma_min,
        osim_inertia_inverse: task_rows(&osim.lambda_inv),
        kinematic_hessian,
    })
}

/// Every number of a frame record `$r`, in one order, by `$iter` (`iter` or `iter_mut`) of each
/// field: one list for reading and for rounding.
macro_rules! frame_numbers {
    ($r:expr, $iter:ident) => {{
        let r = $r;
        r.frame_placement
            .translation
            .$iter()
            .chain(r.frame_placement.rotation.$iter().flatten())
            .chain(r.frame_jacobian.$iter().flatten())
            .chain(r.frame_velocity.$iter())
            .chain(r.frame_acceleration.$iter().flatten())
            .chain(r.frame_classical_acceleration.$iter().flatten())
            .chain(r.frame_jacobian_dot.$iter().flatten())
            .chain(r.frame_bias_acceleration.$iter())
            .chain(r.osim_inertia.$iter().flatten().flatten())
            .chain(r.osim_sigma_min.$iter())
            .chain(r.osim_inertia_inverse.$iter().flatten())
            .chain(r.kinematic_hessian.$iter().flatten().flatten().flatten())
    }};
}

impl FrameRecord {
    /// Every number of the record, for rounding (`--digits`).
    pub fn numbers_mut(&mut self) -> impl Iterator<Item = &mut f64> {
        frame_numbers!(self, iter_mut)
    }

    /// Whether every number is finite (JSON carries no NaN or infinity).
    pub fn is_finite(&self) -> bool {
        frame_numbers!(self, iter).all(|x| x.is_finite())
    }
}
