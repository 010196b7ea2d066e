//! Whole documents of closed forms: plain text and LaTeX, with the shorthands declared.

use super::display::{render_by_motion, render_terms, shorthands, terms_of, Style, Term};
use super::poly::Poly;
use super::{ClosedForm, SymModel};

/// Which quantities to print (`--what M,C,g,tau`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Selection {
    /// M(q).
    pub m: bool,
    /// C(q, q̇).
    pub c: bool,
    /// g(q).
    pub g: bool,
    /// τ.
    pub tau: bool,
}

impl Selection {
    /// Every quantity.
    pub const ALL: Selection = Selection { m: true, c: true, g: true, tau: true };
}

/// One printed quantity: its name and its entries with their 1-based indices.
struct Quantity<'a> {
    name: &'static str,
    /// Whether entries print by motion factors (τ).
    by_motion: bool,
    latex: &'static str,
    entries: Vec<(Vec<usize>, &'a Poly)>,
    rows: Option<usize>,
}

fn quantities<'a>(cf: &'a ClosedForm, what: Selection) -> Vec<Quantity<'a>> {
    let n = cf.g.len();
    let matrix = |m: &'a [Vec<Poly>]| {
        (0..n).flat_map(|i| (0..n).map(move |j| (vec![i + 1, j + 1], &m[i][j]))).collect::<Vec<_>>()
    };
    let vector = |v: &'a [Poly]| v.iter().enumerate().map(|(i, p)| (vec![i + 1], p)).collect::<Vec<_>>();
    let mut out = Vec::new();
    if what.m {
        out.push(Quantity {
            name: "M",
            by_motion: false,
            latex: "M(q)",
            entries: matrix(&cf.m),
            rows: Some(n),
        });
    }
    if what.c {
        out.push(Quantity {
            name: "C",
            by_motion: false,
            latex: "C(q, \\dot{q})",
            entries: matrix(&cf.c),
            rows: Some(n),
        });
    }
    if what.g {
        out.push(Quantity { name: "g", by_motion: false, latex: "g(q)", entries: vector(&cf.g), rows: None });
    }
    if what.tau {
        out.push(Quantity {
            name: "tau",
            by_motion: true,
            latex: "\\tau",
            entries: vector(&cf.tau),
            rows: None,
        });
    }
    out
}

fn parameter_line(model: &SymModel) -> Option<String> {
    (!model.ring.params.is_empty()).then(|| {
        model
            .ring
            .params
            .iter()
            .zip(&model.values)
            .map(|(p, v)| format!("{p} = {}", signed(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    })
}

/// Below this fraction of an entry's largest coefficient, text and LaTeX leave a term out (a
/// model's own rounding, such as I_xx and I_yy that differ in the 12th digit, leaves terms of
/// 1e-13 in numeric closed forms); JSON and generated code keep every term.
pub const PRINT_RELATIVE: f64 = 1e-10;

/// The terms worth printing (see [`PRINT_RELATIVE`]).
pub fn printable(terms: Vec<Term>) -> Vec<Term> {
    let largest = terms.iter().fold(0.0f64, |a, t| a.max(t.coef.abs()));
    terms.into_iter().filter(|t| t.coef.abs() >= PRINT_RELATIVE * largest).collect()
}

/// A value to 6 significant digits, with its sign.
fn signed(v: f64) -> String {
    let s = super::display::number(v.abs(), Style::Text);
    if v < 0.0 {
        format!("-{s}")
    } else {
        s
    }
}

/// Prints the selected closed forms as plain text, one entry a line (`M[1,2] = ...`), with the
/// shorthands (`c12 = cos(q1 + q2)`) and the parameters' values declared first.
pub fn text(model: &SymModel, cf: &ClosedForm, what: Selection) -> String {
    let qs = quantities(cf, what);
    let printed: Vec<Vec<Vec<Term>>> =
        qs.iter().map(|q| q.entries.iter().map(|(_, p)| printable(terms_of(p, model))).collect()).collect();
    let mut out = format!("{}: tau = M(q) qdd + C(q, qd) qd + g(q)", model.name);
    out.push_str(&format!(
        " ({} joints; variables q1..q{n}, qd1..qd{n}, qdd1..qdd{n})\n",
        model.ring.n,
        n = model.ring.n
    ));
    if let Some(line) = parameter_line(model) {
        out.push_str(&format!("parameters: {line}\n"));
    }
    let all: Vec<Term> = printed.iter().flatten().flatten().cloned().collect();
    let legend = shorthands(&all, Style::Text);
    if !legend.is_empty() {
        let l: Vec<String> = legend.iter().map(|(a, b)| format!("{a} = {b}")).collect();
        out.push_str(&format!("where {}\n", l.join(", ")));
    }
    for (q, terms) in qs.iter().zip(&printed) {
        out.push('\n');
        for ((idx, _), t) in q.entries.iter().zip(terms) {
            let idx: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
            let text = if q.by_motion {
                render_by_motion(t, model, Style::Text)
            } else {
                render_terms(t, model, Style::Text)
            };
            out.push_str(&format!("{}[{}] = {}\n", q.name, idx.join(","), text));
        }
    }
    out
}

/// Prints the selected closed forms as LaTeX: one `\begin{bmatrix}` per quantity in a display,
/// the shorthands declared below.
pub fn latex(model: &SymModel, cf: &ClosedForm, what: Selection) -> String {
    let qs = quantities(cf, what);
    let mut all = Vec::new();
    let mut out = format!("% {}: \\tau = M(q)\\ddot{{q}} + C(q, \\dot{{q}})\\dot{{q}} + g(q)\n", model.name);
    for q in &qs {
        let cells: Vec<String> = q
            .entries
            .iter()
            .map(|(_, p)| {
                let t = printable(terms_of(p, model));
                let s = if q.by_motion {
                    render_by_motion(&t, model, Style::Latex)
                } else {
                    render_terms(&t, model, Style::Latex)
                };
                all.extend(t);
                s
            })
            .collect();
        let body = match q.rows {
            Some(n) => cells.chunks(n).map(|r| r.join(" & ")).collect::<Vec<_>>().join(" \\\\\n  "),
            None => cells.join(" \\\\\n  "),
        };
        out.push_str(&format!("\\[\n{} = \\begin{{bmatrix}}\n  {body}\n\\end{{bmatrix}}\n\\]\n", q.latex));
    }
    let legend = shorthands(&all, Style::Latex);
    if !legend.is_empty() {
        let l: Vec<String> = legend.iter().map(|(a, b)| format!("{a} = {b}")).collect();
        out.push_str(&format!("where ${}$.\n", l.join(",\\ ")));
    }
    if let Some(line) = parameter_line(model) {
        out.push_str(&format!("% parameters: {line}\n"));
    }
    out
}
