//! Whole documents of closed forms: plain text and LaTeX, with the shorthands declared; JSON with
//! every expression in SymPy syntax.

use std::collections::BTreeSet;

use super::display::{angle_label, render, render_by_motion, render_terms, terms_of, Atom, Style, Term};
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
    // (selected, name, LaTeX): the matrices print by rows of n, τ by motion factors
    let matrices = [(what.m, "M", "M(q)", &cf.m), (what.c, "C", "C(q, \\dot{q})", &cf.c)];
    let vectors = [(what.g, "g", false, "g(q)", &cf.g), (what.tau, "tau", true, "\\tau", &cf.tau)];
    let matrices = matrices.into_iter().filter(|q| q.0).map(|(_, name, latex, m)| Quantity {
        name,
        by_motion: false,
        latex,
        entries: matrix(m),
        rows: Some(n),
    });
    let vectors = vectors.into_iter().filter(|q| q.0).map(|(_, name, by_motion, latex, v)| Quantity {
        name,
        by_motion,
        latex,
        entries: vector(v),
        rows: None,
    });
    matrices.chain(vectors).collect()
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

/// Each coupled joint: its name, its angle in the independent coordinates written in `style`
/// (`0.5 q1 + 0.1`), and the name of the joint it follows.
pub(super) fn couplings(model: &SymModel, style: Style) -> Vec<(&str, String, &str)> {
    (0..model.joints.len())
        .filter(|&i| model.is_coupled(i))
        .map(|i| {
            let j = &model.joints[i];
            let primary = &model.joints[model.dofs[j.coordinate]].name;
            let angle = super::display::linear_text(
                &std::collections::BTreeMap::from([(j.coordinate, j.multiplier)]),
                j.offset,
                style,
            );
            (j.name.as_str(), angle, primary.as_str())
        })
        .collect()
}

/// The coupled joints, `joint2 = 0.5 q1 + 0.1 (follows joint1)`, one per coupled joint, or `None`
/// without.
fn coupling_line(model: &SymModel, style: Style) -> Option<String> {
    let lines: Vec<String> = couplings(model, style)
        .into_iter()
        .map(|(name, angle, primary)| format!("{name} = {angle} (follows {primary})"))
        .collect();
    (!lines.is_empty()).then(|| lines.join(", "))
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
    let independent =
        if model.nv() < model.ring.n { format!(", {} independent", model.nv()) } else { String::new() };
    out.push_str(&format!(
        " ({} joints{independent}; variables q1..q{n}, qd1..qd{n}, qdd1..qdd{n})\n",
        model.ring.n,
        n = model.nv()
    ));
    if let Some(line) = coupling_line(model, Style::Text) {
        out.push_str(&format!("coupled: {line}\n"));
    }
    if let Some(line) = parameter_line(model) {
        out.push_str(&format!("parameters: {line}\n"));
    }
    let all: Vec<Term> = printed.iter().flatten().flatten().cloned().collect();
    let legend = shorthands(&all, model, Style::Text);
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
    let legend = shorthands(&all, model, Style::Latex);
    if !legend.is_empty() {
        let l: Vec<String> = legend.iter().map(|(a, b)| format!("{a} = {b}")).collect();
        out.push_str(&format!("where ${}$.\n", l.join(",\\ ")));
    }
    if let Some(line) = coupling_line(model, Style::Latex) {
        out.push_str(&format!("% coupled: {line}\n"));
    }
    if let Some(line) = parameter_line(model) {
        out.push_str(&format!("% parameters: {line}\n"));
    }
    out
}

/// The closed forms as a JSON document, `{"model", "nv", "variables", "parameters", "M", "C",
/// "g", "tau"}` (the selected quantities), every expression a string in SymPy syntax (τ by motion
/// factors: `(m_11)*qdd1 + ... + (gravity)`), the parameters with their values in the model.
/// What `armdyn symbolic --format json` prints and Python's `Model.symbolic` reads.
pub fn json(sym: &SymModel, cf: &ClosedForm, what: Selection) -> String {
    let n = sym.nv();
    let s = |x: &str| serde_json::to_string(x).unwrap_or_default();
    let names = |p: &str| (1..=n).map(|i| s(&format!("{p}{i}"))).collect::<Vec<_>>().join(", ");
    let expr = |p: &Poly| s(&render(p, sym, Style::Sympy));
    let mut out = format!("{{\n  \"model\": {},\n  \"nv\": {n},\n", s(&sym.name));
    out.push_str(&format!(
        "  \"variables\": {{\"q\": [{}], \"qd\": [{}], \"qdd\": [{}]}},\n",
        names("q"),
        names("qd"),
        names("qdd")
    ));
    let params: Vec<String> =
        sym.ring.params.iter().zip(&sym.values).map(|(p, v)| format!("{}: {v:?}", s(p))).collect();
    out.push_str(&format!("  \"parameters\": {{{}}}", params.join(", ")));
    let matrix = |m: &[Vec<Poly>]| {
        let rows: Vec<String> =
            m.iter().map(|r| format!("[{}]", r.iter().map(expr).collect::<Vec<_>>().join(", "))).collect();
        format!("[\n    {}\n  ]", rows.join(",\n    "))
    };
    let vector =
        |v: &[Poly]| format!("[\n    {}\n  ]", v.iter().map(expr).collect::<Vec<_>>().join(",\n    "));
    // τ by motion factors: (m_11) qdd1 + ... + (gravity)
    let tau_expr = |p: &Poly| s(&render_by_motion(&terms_of(p, sym), sym, Style::Sympy));
    let tau =
        |v: &[Poly]| format!("[\n    {}\n  ]", v.iter().map(tau_expr).collect::<Vec<_>>().join(",\n    "));
    if what.m {
        out.push_str(&format!(",\n  \"M\": {}", matrix(&cf.m)));
    }
    if what.c {
        out.push_str(&format!(",\n  \"C\": {}", matrix(&cf.c)));
    }
    if what.g {
        out.push_str(&format!(",\n  \"g\": {}", vector(&cf.g)));
    }
    if what.tau {
        out.push_str(&format!(",\n  \"tau\": {}", tau(&cf.tau)));
    }
    out.push_str("\n}\n");
    out
}

/// A model's name as an identifier, the default prefix of generated code (`planar2`, `puma560`,
/// `random_tree_5_3`): lower-case letters, digits and `_`, not starting with a digit.
///
/// ```
/// assert_eq!(armdyn::symbolic::default_prefix("random-tree:5:3"), "random_tree_5_3");
/// assert_eq!(armdyn::symbolic::default_prefix("2link"), "_2link");
/// ```
pub fn default_prefix(name: &str) -> String {
    let mut s: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    if !s.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_') {
        s.insert(0, '_');
    }
    s
}

/// The shorthands (`c12`, `s2`) used by `terms`, as `(shorthand, meaning)` pairs in `style` (a
/// sum that holds a coupled joint's angle is written out, not abbreviated).
pub fn shorthands(terms: &[Term], model: &SymModel, style: Style) -> Vec<(String, String)> {
    let mut seen = BTreeSet::new();
    for t in terms {
        for a in t.factors.keys() {
            if let Atom::Trig { angles, sin } = a {
                if !model.is_coupled_sum(angles) {
                    seen.insert((angles.len(), angles.clone(), *sin));
                }
            }
        }
    }
    let q = |i: &usize| model.joints[*i].coordinate + 1;
    seen.into_iter()
        .map(|(_, angles, sin)| {
            let label = angle_label(&angles, model);
            let f = if sin { "sin" } else { "cos" };
            match style {
                Style::Latex => {
                    let arg =
                        angles.iter().map(|i| format!("q_{{{}}}", q(i))).collect::<Vec<_>>().join(" + ");
                    let arg = if angles.len() > 1 { format!("({arg})") } else { format!(" {arg}") };
                    (format!("{}_{{{label}}}", &f[..1]), format!("\\{f}{arg}"))
                }
                _ => {
                    let arg = angles.iter().map(|i| format!("q{}", q(i))).collect::<Vec<_>>().join(" + ");
                    (format!("{}{label}", &f[..1]), format!("{f}({arg})"))
                }
            }
        })
        .collect()
}
