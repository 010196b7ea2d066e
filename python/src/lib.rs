//! armdyn for Python: the native module `armdyn._armdyn`, re-exported by the package `armdyn`
//! (python/armdyn/__init__.py). Types and shapes: python/armdyn/_armdyn.pyi.
//!
//! | module | contents |
//! |---|---|
//! | `model.rs` | `armdyn.load`, `armdyn.Model`: every dynamics function, one state or a batch |
//! | `lagrange.rs` | `armdyn.Lagrange` (`model.lagrange`): the Euler–Lagrange route |
//! | `payload.rs` | `Model.with_payload`, `Model.estimate_payload` (the library's payload functions) |
//! | `simulate.rs` | `Model.simulate`, `armdyn.Trajectory` |
//! | `task_space.rs` | the task-space methods: arguments, workspaces, results linear first |
//! | `view.rs` | the 3-D page: `Trajectory.to_html`, `Trajectory._repr_html_`, `Model.view`, `armdyn.View` |
//! | `arrays.rs` | numpy in and out; batches through `armdyn::batch::par_fill` with the GIL released |
//! | `errors.rs` | library errors → `ValueError`, `armdyn.ModelError`, `FileNotFoundError`, `armdyn.SimulationError` |

mod arrays;
mod errors;
mod lagrange;
mod model;
mod payload;
mod simulate;
mod task_space;
mod view;

use pyo3::prelude::*;

#[pymodule]
fn _armdyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(model::load, m)?)?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<lagrange::PyLagrange>()?;
    m.add_class::<simulate::PyTrajectory>()?;
    m.add_class::<view::PyView>()?;
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
