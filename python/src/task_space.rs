//! The task-space methods of `armdyn.Model` (frame_jacobian, frame_velocity, ...,
//! osim_inertia, operational_space): their arguments, the operational-space workspaces (one per
//! thread, kept between calls), and their results in Pinocchio's order, 6-vectors and rows
//! linear part first (`[v; ω]`), through the library's one conversion `LINEAR_FIRST`.

use crate::errors::invalid;
use armdyn::algorithms::frame_motion::LINEAR_FIRST;
use armdyn::{Model, OperationalSpace, ReferenceFrame, Task, TaskFrame};
use nalgebra::{DMatrix, DVector};
use pyo3::prelude::*;
use std::cell::RefCell;

/// Reads `reference`: `"local_world_aligned"` (default), `"world"` or `"local"`.
pub fn reference_arg(reference: &str) -> PyResult<ReferenceFrame> {
    match reference {
        "local_world_aligned" => Ok(ReferenceFrame::LocalWorldAligned),
        "world" => Ok(ReferenceFrame::World),
        "local" => Ok(ReferenceFrame::Local),
        _ => Err(invalid(format!(
            "unknown reference '{reference}' (known: local_world_aligned, world, local)"
        ))),
    }
}

/// Reads `task`: `"pose"` (6-D, default) or `"position"` (3-D).
pub fn task_arg(task: &str) -> PyResult<Task> {
    match task {
        "pose" => Ok(Task::Pose),
        "position" => Ok(Task::Position),
        _ => Err(invalid(format!("unknown task '{task}' (known: pose, position)"))),
    }
}

/// The frame named `name` (a link, fixed joint or joint), or a `ValueError` listing them.
pub fn frame_arg(model: &Model, name: &str) -> PyResult<TaskFrame> {
    TaskFrame::by_name(model, name).map_err(|e| {
        let frames: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
        invalid(format!("{e} (frames: {}; joints: {})", frames.join(", "), model.joint_names().join(", ")))
    })
}

thread_local! {
    /// Operational-space workspaces of earlier calls on this thread, by (nv, task).
    static OSIM: RefCell<Vec<(usize, Task, OperationalSpace)>> = const { RefCell::new(Vec::new()) };
}

/// The most workspaces a thread keeps.
const MAX_KEPT: usize = 4;

/// Runs `f` with this thread's workspace for `model` and `task` (made on first use), its
/// damping set to `damping`.
pub fn with_osim<R>(
    model: &Model,
    task: Task,
    damping: f64,
    f: impl FnOnce(&mut OperationalSpace) -> armdyn::Result<R>,
) -> armdyn::Result<R> {
    let nv = model.nv();
    let kept = OSIM
        .with_borrow_mut(|v| v.iter().position(|(n, t, _)| *n == nv && *t == task).map(|k| v.swap_remove(k)));
    let mut osim = kept.map_or_else(|| OperationalSpace::new(model, task), |(_, _, o)| o);
    let result = osim.set_damping(damping).map_err(armdyn::Error::from).and_then(|()| f(&mut osim));
    OSIM.with_borrow_mut(|v| {
        if v.len() >= MAX_KEPT {
            v.remove(0);
        }
        v.push((nv, task, osim));
    });
    result
}

/// The task row (library order) that is row r in Pinocchio's order: Pinocchio's row r is the
/// frame row `LINEAR_FIRST[r]` (linear first; a position task has only the three linear rows),
/// and the task row is the one `Task::row` maps onto that frame row.
fn row(task: Task, r: usize) -> usize {
    let frame_row = LINEAR_FIRST[r];
    (0..task.dim()).find(|&t| task.row(t) == frame_row).unwrap_or(r)
}

/// Writes an m × m task matrix (rows and columns in the library's order) in C order, Pinocchio's.
pub fn write_task_matrix(task: Task, m: &DMatrix<f64>, out: &mut [f64]) {
    let d = task.dim();
    for r in 0..d {
        for c in 0..d {
            out[r * d + c] = m[(row(task, r), row(task, c))];
        }
    }
}

/// Writes the parts of [`OperationalSpace`] after one another: Λ, Λ⁻¹ (m²), μ, p (m), J̄
/// (nv × m), N (nv × nv), each in C order, task rows (and J̄'s columns) in Pinocchio's order.
pub fn write_operational_space(task: Task, nv: usize, os: &OperationalSpace, out: &mut [f64]) {
    let d = task.dim();
    let (lambda, rest) = out.split_at_mut(d * d);
    let (lambda_inv, rest) = rest.split_at_mut(d * d);
    let (mu, rest) = rest.split_at_mut(d);
    let (p, rest) = rest.split_at_mut(d);
    let (jbar, null) = rest.split_at_mut(nv * d);
    write_task_matrix(task, &os.lambda, lambda);
    write_task_matrix(task, &os.lambda_inv, lambda_inv);
    let vector = |v: &DVector<f64>, out: &mut [f64]| (0..d).for_each(|r| out[r] = v[row(task, r)]);
    vector(&os.mu, mu);
    vector(&os.p, p);
    for k in 0..nv {
        for c in 0..d {
            jbar[k * d + c] = os.jbar[(k, row(task, c))];
        }
        for l in 0..nv {
            null[k * nv + l] = os.null_space[(k, l)];
        }
    }
}

/// The parts of [`write_operational_space`]'s buffer: (key, offset, shape of one state).
pub fn operational_space_parts(task: Task, nv: usize) -> Vec<(&'static str, usize, Vec<usize>)> {
    let d = task.dim();
    let shapes: [(&str, Vec<usize>); 6] = [
        ("osim_inertia", vec![d, d]),
        ("osim_inertia_inverse", vec![d, d]),
        ("mu", vec![d]),
        ("p", vec![d]),
        ("jbar", vec![nv, d]),
        ("null_space", vec![nv, nv]),
    ];
    let mut offset = 0;
    shapes
        .into_iter()
        .map(|(key, shape)| {
            let at = offset;
            offset += shape.iter().product::<usize>();
            (key, at, shape)
        })
        .collect()
}
