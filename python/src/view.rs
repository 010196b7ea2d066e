//! The 3-D viewer from Python (`armdyn_view`, the page of `armdyn view`): `Trajectory.to_html`,
//! `Trajectory._repr_html_` (Jupyter), `Model.view(q)` and its result, `armdyn.View`.
//!
//! | viewer error | Python |
//! |---|---|
//! | a mesh file found beside the description but not readable as a mesh | `armdyn.ModelError` |
//! | the page cannot be written | `OSError` |
//! | a q of the wrong length or not finite, arrays that do not fit | `ValueError` |
//!
//! What the page cannot draw as the description asks (a mesh not found, a DAE file) is a
//! `UserWarning` per note (of `to_html` and `Model.view`; a notebook's display only shows them in
//! the page), and `View.notes`.

use std::path::PathBuf;
use std::sync::Arc;

use armdyn::Model;
use armdyn_view::{Columns, Motion, Page, PageOptions, ViewError};
use pyo3::exceptions::{PyOSError, PyUserWarning};
use pyo3::prelude::*;

use crate::arrays::{entries, extract};
use crate::errors::{invalid, value_error, ModelError};

/// The height of the notebook frame (pixels).
const NOTEBOOK_HEIGHT: u32 = 620;

fn view_error(e: ViewError) -> PyErr {
    match e {
        ViewError::Armdyn(e) => value_error(e),
        e @ ViewError::Mesh { .. } => ModelError::new_err(e.to_string()),
        e @ ViewError::Write { .. } => PyOSError::new_err(e.to_string()),
        e => invalid(e.to_string()),
    }
}

fn options(title: Option<String>, max_frames: usize) -> PyResult<PageOptions> {
    if max_frames == 0 {
        return Err(invalid("max_frames must be ≥ 1"));
    }
    Ok(PageOptions { title, max_frames, package_path: armdyn_view::package_path_from_env() })
}

/// Issues a `UserWarning` per note of the page.
fn warn_notes(py: Python<'_>, page: &Page) -> PyResult<()> {
    for note in page.notes() {
        let message = std::ffi::CString::new(note.replace('\0', " ")).expect("no NUL left");
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &message, 1)?;
    }
    Ok(())
}

/// A path argument (str or os.PathLike).
fn path_of(obj: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    let py = obj.py();
    let path = py.import("os")?.getattr("fsdecode")?.call1((obj,))?;
    let path: String = path.extract().map_err(|_| invalid("the path must be a str or an os.PathLike"))?;
    Ok(PathBuf::from(path))
}

/// The page of a trajectory's arrays (numpy, as `armdyn.Trajectory` holds them).
pub struct TrajectoryArrays<'a, 'py> {
    pub t: &'a Bound<'py, PyAny>,
    pub q: &'a Bound<'py, PyAny>,
    pub qd: &'a Bound<'py, PyAny>,
    pub tau: &'a Bound<'py, PyAny>,
    pub kinetic_energy: &'a Bound<'py, PyAny>,
    pub potential_energy: &'a Bound<'py, PyAny>,
}

/// The page draws one coordinate per joint: a model with multi-dof joints is a ValueError
/// naming the joint (before any array is read).
fn one_axis(model: &Model) -> PyResult<()> {
    model.require_one_axis("the 3-D page").map_err(|e| value_error(armdyn::Error::from(e)))
}

/// Makes the page of a trajectory: the shown rows are copied with the GIL held, the page is made
/// without it.
pub fn trajectory_page(
    py: Python<'_>,
    model: &Arc<Model>,
    a: &TrajectoryArrays<'_, '_>,
    title: Option<String>,
    max_frames: usize,
    warn: bool,
) -> PyResult<Page> {
    one_axis(model)?;
    let options = options(title, max_frames)?;
    let read = |name, obj| extract(name, obj);
    let (t, q, qd, tau, k, p) = (
        read("t", a.t)?,
        read("q", a.q)?,
        read("qd", a.qd)?,
        read("tau", a.tau)?,
        read("kinetic_energy", a.kinetic_energy)?,
        read("potential_energy", a.potential_energy)?,
    );
    let (t, q, qd, tau, k, p) =
        (entries(&t), entries(&q), entries(&qd), entries(&tau), entries(&k), entries(&p));
    let columns = Columns {
        t: &t,
        q: &q,
        qd: Some(&qd),
        tau: Some(&tau),
        kinetic_energy: Some(&k),
        potential_energy: Some(&p),
    };
    let motion = Motion::from_columns(model.nv(), &columns, max_frames).map_err(view_error)?;
    let model = Arc::clone(model);
    let page = py.detach(move || Page::of_motion(&model, &motion, &options)).map_err(view_error)?;
    if warn {
        warn_notes(py, &page)?;
    }
    Ok(page)
}

/// Writes a page to `path`.
pub fn write(py: Python<'_>, page: &Page, path: &Bound<'_, PyAny>) -> PyResult<()> {
    let path = path_of(path)?;
    py.detach(|| page.write(&path)).map_err(view_error)
}

/// The page for a notebook: the page in an `<iframe srcdoc>`.
pub fn notebook_html(page: &Page) -> String {
    page.iframe(NOTEBOOK_HEIGHT)
}

/// `Model.view`: the page of the model at `q` (default q = 0, or each independent joint's
/// nearest limit).
pub fn model_view(
    py: Python<'_>,
    model: &Arc<Model>,
    q: Option<&Bound<'_, PyAny>>,
    path: Option<&Bound<'_, PyAny>>,
    title: Option<String>,
) -> PyResult<PyView> {
    one_axis(model)?;
    let q = match q {
        Some(obj) => crate::args::joint_vector("q", obj, model)?,
        // one entry per independent joint (a coupled joint follows its own)
        None => model
            .joints()
            .iter()
            .filter(|j| model.is_independent(j))
            .map(|j| {
                let q = j.limits.lower.map_or(0.0, |lo| lo.max(0.0));
                j.limits.upper.map_or(q, |hi| hi.min(q))
            })
            .collect(),
    };
    let options = options(title, 1)?;
    let m = Arc::clone(model);
    let page = py.detach(move || Page::of_pose(&m, &q, &options)).map_err(view_error)?;
    warn_notes(py, &page)?;
    if let Some(path) = path {
        write(py, &page, path)?;
    }
    Ok(PyView { page })
}

/// A 3-D page of a model at one configuration (`Model.view(q)`): shows itself in a Jupyter
/// notebook, or `save(path)` writes it as one HTML file that opens in a browser.
#[pyclass(name = "View", module = "armdyn", frozen)]
pub struct PyView {
    page: Page,
}

#[pymethods]
impl PyView {
    /// The page: one self-contained HTML document.
    #[getter]
    fn html(&self) -> &str {
        self.page.html()
    }

    /// What the page could not draw as the description asks (meshes not found, formats not read).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.page.notes().to_vec()
    }

    /// Writes the page to `path` (whole or not at all).
    fn save(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        write(py, &self.page, path)
    }

    /// The page for a notebook (in an `<iframe srcdoc>`).
    fn _repr_html_(&self) -> String {
        notebook_html(&self.page)
    }

    fn __repr__(&self) -> String {
        format!("armdyn.View({} bytes of HTML, {} notes)", self.page.html().len(), self.page.notes().len())
    }
}
