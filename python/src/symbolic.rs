//! `Model.symbolic(...)` and its result, `armdyn.ClosedForm`: the library's `armdyn::symbolic`
//! (what `armdyn symbolic` prints): M(q), C(q, q̇), g(q) and τ as closed forms, in text, LaTeX,
//! JSON (SymPy syntax), a derivation, generated Python / C / Rust code, and SymPy matrices when
//! SymPy is installed (`pip install "./python[symbolic]"`; read by `armdyn/_sympy.py`).

use crate::errors::{invalid, value_error};
use armdyn::symbolic::{self, Derived, Language, Selection, Symbols};
use armdyn::Friction;
use pyo3::prelude::*;

/// Reads `what`: a comma-separated string or a sequence of names of M, C, g, tau.
pub fn selection(what: &Bound<'_, PyAny>) -> PyResult<Selection> {
    let names: Vec<String> = match what.extract::<String>() {
        Ok(s) => s.split(',').map(|x| x.trim().to_string()).collect(),
        Err(_) => what
            .extract()
            .map_err(|_| invalid("what must be a str such as 'M,C,g,tau' or a list of names"))?,
    };
    let mut sel = Selection { m: false, c: false, g: false, tau: false };
    for name in &names {
        match name.as_str() {
            "M" => sel.m = true,
            "C" => sel.c = true,
            "g" => sel.g = true,
            "tau" => sel.tau = true,
            other => {
                return Err(invalid(format!(
                    "unknown quantity '{}' in what: expected names of M, C, g, tau",
                    armdyn::error::one_line(other)
                )))
            }
        }
    }
    if sel == (Selection { m: false, c: false, g: false, tau: false }) {
        return Err(invalid("what names no quantity: give some of M, C, g, tau"));
    }
    Ok(sel)
}

/// The closed forms of a model (`Model.symbolic`).
#[pyclass(name = "ClosedForm", module = "armdyn", frozen)]
pub struct PyClosedForm {
    derived: Derived,
    what: Selection,
    name: String,
}

/// Runs `Model.symbolic`: derives the closed forms without the GIL.
pub fn derive(
    py: Python<'_>,
    model: &armdyn::Model,
    spec: Option<&str>,
    what: Selection,
    symbols: bool,
    friction: Friction,
) -> PyResult<PyClosedForm> {
    // the lecture's names for a planar arm loaded by its spec; per-joint names otherwise
    let symbols = match spec {
        Some(spec) => Symbols::for_spec(spec, symbols),
        None if symbols => Symbols::PerJoint,
        None => Symbols::Numeric,
    };
    let derived = py.detach(|| symbolic::derive(model, &symbols, friction)).map_err(value_error)?;
    Ok(PyClosedForm { derived, what, name: model.name.clone() })
}

impl PyClosedForm {
    /// One quantity through `armdyn._sympy.quantity` (SymPy, or the strings without it).
    fn quantity<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        py.import("armdyn._sympy")?.getattr("quantity")?.call1((self.document(py)?, key))
    }

    /// The JSON document parsed by Python's `json`.
    fn document<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = symbolic::json(&self.derived.sym, &self.derived.cf, self.what);
        py.import("json")?.getattr("loads")?.call1((text,))
    }
}

#[pymethods]
impl PyClosedForm {
    /// The closed forms as plain text (`armdyn symbolic --format text`), shorthands declared.
    #[getter]
    fn text(&self) -> String {
        symbolic::text(&self.derived.sym, &self.derived.cf, self.what)
    }

    /// The closed forms as LaTeX bmatrix displays (`--format latex`).
    #[getter]
    fn latex(&self) -> String {
        symbolic::latex(&self.derived.sym, &self.derived.cf, self.what)
    }

    /// The JSON document of `--format json`: model, nv, variables, parameters and the selected
    /// quantities as strings in SymPy syntax.
    #[getter]
    fn json(&self) -> String {
        symbolic::json(&self.derived.sym, &self.derived.cf, self.what)
    }

    /// The Euler–Lagrange derivation as Markdown + LaTeX (`--format derivation`).
    #[getter]
    fn derivation(&self) -> String {
        symbolic::derivation(&self.derived.sym, &self.derived.cf, self.what)
    }

    /// The parameters (symbol name → its value in the model); empty without `symbols=True`.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.document(py)?.get_item("parameters")
    }

    /// The selected quantities as expression strings in SymPy syntax: {"M": [[str]], "C":
    /// [[str]], "g": [str], "tau": [str]} (the ones asked for).
    #[getter]
    fn expressions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let doc = self.document(py)?;
        let out = pyo3::types::PyDict::new(py);
        for key in ["M", "C", "g", "tau"] {
            if doc.contains(key)? {
                out.set_item(key, doc.get_item(key)?)?;
            }
        }
        Ok(out.into_any())
    }

    /// M(q) as a SymPy matrix (n × n) when SymPy is installed, else as strings in SymPy syntax
    /// ([[str]]); None when `what` left it out.
    #[getter(M)]
    fn m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.quantity(py, "M")
    }

    /// C(q, q̇) as `M`.
    #[getter(C)]
    fn c<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.quantity(py, "C")
    }

    /// g(q) as a SymPy column (n × 1), else [str]; None when left out.
    #[getter]
    fn g<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.quantity(py, "g")
    }

    /// τ = M q̈ + C q̇ + g (+ friction) as `g`.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.quantity(py, "tau")
    }

    /// The selected quantities as SymPy matrices {"M", "C": n × n, "g", "tau": n × 1} with the
    /// symbols {"q", "qd", "qdd": lists, "parameters": dict}; ImportError without SymPy.
    fn sympy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("armdyn._sympy")?.getattr("matrices")?.call1((self.document(py)?,))
    }

    /// Generated code of the four functions mass_matrix, coriolis, gravity and
    /// inverse_dynamics: `language` "python" (math only), "c" (C99, math.h) or "rust" (std
    /// only); `name` the prefix (C) or module (Rust), default the model's name as an identifier.
    #[pyo3(signature = (language, name = None))]
    fn code(&self, py: Python<'_>, language: &str, name: Option<String>) -> PyResult<String> {
        let lang = match language {
            "python" => Language::Python,
            "c" => Language::C,
            "rust" => Language::Rust,
            other => return Err(invalid(format!("unknown language '{other}' (known: python, c, rust)"))),
        };
        let prefix = match name {
            Some(n) => {
                let ok = n.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                    && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
                if !ok {
                    return Err(invalid(format!(
                        "name '{}' is not an identifier: letters, digits and '_', not starting with a digit",
                        armdyn::error::one_line(&n)
                    )));
                }
                n
            }
            None => symbolic::default_prefix(&self.name),
        };
        let d = &self.derived;
        let generated = py
            .detach(|| symbolic::generate(&d.sym, &d.cf, d.friction, lang, &prefix))
            .map_err(value_error)?;
        Ok(generated.source)
    }

    /// The friction terms τ holds ("none" when the model has no friction).
    #[getter]
    fn friction(&self) -> &'static str {
        self.derived.friction.name()
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> =
            [(self.what.m, "M"), (self.what.c, "C"), (self.what.g, "g"), (self.what.tau, "tau")]
                .into_iter()
                .filter_map(|(on, n)| on.then_some(n))
                .collect();
        format!(
            "armdyn.ClosedForm(model='{}', nv={}, {}, {} parameters)",
            self.name,
            self.derived.sym.nv(),
            names.join(", "),
            self.derived.sym.ring.params.len()
        )
    }
}
