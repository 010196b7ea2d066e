//! armdyn for Python: the native module `armdyn._armdyn`, re-exported by the package `armdyn`
//! (python/python/armdyn/__init__.py). Types and shapes: python/python/armdyn/_armdyn.pyi.
//!
//! | module | contents |
//! |---|---|
//! | `model.rs` | `armdyn.load`, `armdyn.Model`: the model's data, copies, and the methods that are not state functions |
//! | `dynamics.rs` | `armdyn.Model`'s state functions, generated from one table (each row one library call) |
//! | `call.rs` | the table's calling convention: arguments parsed without decoding keywords, one state's vectors read in place |
//! | `lagrange.rs` | `armdyn.Lagrange` (`model.lagrange`): the Euler–Lagrange route |
//! | `payload.rs` | `Model.with_payload`, `Model.estimate_payload` (the library's payload functions) |
//! | `identify.rs` | `armdyn.identify`, `armdyn.Identification` (the library's `identify`, its report and validation) |
//! | `linearize.rs` | `Model.linearize`, `armdyn.Linearization` (the library's `linearize`) |
//! | `symbolic.rs` | `Model.symbolic`, `armdyn.ClosedForm` (the library's `symbolic`: text, LaTeX, JSON, code, SymPy) |
//! | `log.rs` | a recorded trajectory (CSV path or arrays) as the library's `identify::Log` |
//! | `simulate.rs` | `Model.simulate`, `armdyn.Trajectory` |
//! | `task_space.rs` | the task-space methods: arguments, workspaces, results linear first |
//! | `view.rs` | the 3-D page: `Trajectory.to_html`, `Trajectory._repr_html_`, `Model.view`, `armdyn.View` |
//! | `args.rs` | arguments that are not states: friction names (the library's `FromStr`), joint vectors, paths |
//! | `arrays.rs` | numpy in and out; batches through `armdyn::batch::par_fill` with the GIL released |
//! | `errors.rs` | library errors → `ValueError`, `armdyn.ModelError`, `FileNotFoundError`, `armdyn.SimulationError` |

mod args;
mod arrays;
mod call;
mod dynamics;
mod errors;
mod identify;
mod lagrange;
mod linearize;
mod log;
mod model;
mod payload;
mod simulate;
mod symbolic;
mod task_space;
mod view;

use pyo3::prelude::*;

#[pymodule]
fn _armdyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(model::load, m)?)?;
    m.add_function(wrap_pyfunction!(identify::identify, m)?)?;
    m.add_class::<model::PyModel>()?;
    call::register(&py.get_type::<model::PyModel>(), dynamics::MODEL)?;
    m.add_class::<lagrange::PyLagrange>()?;
    call::register(&py.get_type::<lagrange::PyLagrange>(), lagrange::LAGRANGE)?;
    m.add_class::<simulate::PyTrajectory>()?;
    m.add_class::<view::PyView>()?;
    m.add_class::<identify::PyIdentification>()?;
    m.add_class::<linearize::PyLinearization>()?;
    m.add_class::<symbolic::PyClosedForm>()?;
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
