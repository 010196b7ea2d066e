//! The textbook derivation written out (Markdown + LaTeX; centres of mass written r_i and Coriolis
//! entries C_kj so as not to clash with the shorthands c_i = cos q_i): K and M from the Jacobians, every
//! Coriolis entry from its Christoffel terms with the reason each vanishing term vanishes, P
//! and g = ∂P/∂q, and the final matrices. Spong, Hutchinson & Vidyasagar, *Robot Modeling and
//! Control*, §7.2–7.4 (the two-link arm in §7.4 is the lecture's example).

use std::fmt::Write;

use super::display::{render_terms, terms_of, Style, Term};
use super::document::{couplings, latex, printable, shorthands, Selection};
use super::lagrange::com_positions;
use super::poly::{Poly, Var};
use super::{ClosedForm, SymModel};

fn tex(p: &Poly, model: &SymModel) -> String {
    render_terms(&printable(terms_of(p, model)), model, Style::Latex)
}

/// `\frac{\partial m_{kj}}{\partial q_{i}}` (1-based).
fn partial(a: usize, b: usize, by: usize) -> String {
    format!("\\frac{{\\partial m_{{{}{}}}}}{{\\partial q_{{{}}}}}", a + 1, b + 1, by + 1)
}

/// Writes the derivation of `cf` for `model` (the `what` selection picks the final matrices).
pub fn derivation(model: &SymModel, cf: &ClosedForm, what: Selection) -> String {
    // the independent coordinates: every joint without coupled joints
    let n = model.nv();
    let mut out = String::new();
    let mut legend_terms: Vec<Term> = Vec::new();
    let _ = writeln!(out, "# Equations of motion of `{}` by the Euler–Lagrange method\n", model.name);
    let _ = writeln!(
        out,
        "Joint variables $q_1, \\dots, q_{n}$; the equations are\n$$\\tau = M(q)\\,\\ddot q + C(q, \\dot q)\\,\\dot q + g(q).$$"
    );
    if !model.ring.params.is_empty() {
        let list: Vec<String> = model
            .ring
            .params
            .iter()
            .zip(&model.values)
            .map(|(p, v)| format!("${}$ = {v}", super::display::latex_param(p)))
            .collect();
        let _ = writeln!(out, "Parameters (values in the model): {}.", list.join(", "));
    }
    let coupled: Vec<String> = couplings(model, Style::Latex)
        .into_iter()
        .map(|(name, angle, primary)| format!("`{name}` moves as ${angle}$ (it follows `{primary}`)"))
        .collect();
    if !coupled.is_empty() {
        let _ = writeln!(
            out,
            "\nCoupled joints: {}. Its angle is substituted, so $q$ holds the independent joints only \
             and every Jacobian below is in them: with $\\theta = G q + c$ the joint angles, \
             $J_{{v,i}} = \\partial r_i/\\partial q$ is the tree's Jacobian times $G$ (a column collects \
             $k$ times the column of every joint that follows it).",
            coupled.join("; ")
        );
    }
    out.push_str("\n## 1. Kinetic energy and the mass matrix\n\n");
    out.push_str(
        "The kinetic energy is $K = \\tfrac12 \\dot q^T M(q) \\dot q$ with\n\
         $$M(q) = \\sum_i m_i J_{v,i}^T J_{v,i} + J_{\\omega,i}^T R_i I_i R_i^T J_{\\omega,i},$$\n\
         where $J_{v,i} = \\partial r_i / \\partial q$ is the Jacobian of the world position $r_i$ of the centre of mass of body $i$ \
         and column $j$ of $J_{\\omega,i}$ is the axis of joint $j$ for a revolute joint $j$ that moves body $i$ (zero otherwise).\n\n",
    );
    match com_positions(model) {
        Ok(coms) => {
            for (i, c) in coms.iter().enumerate() {
                let comps: Vec<String> = c.iter().map(|x| tex(x, model)).collect();
                let _ = writeln!(
                    out,
                    "$$r_{{{}}} = \\begin{{bmatrix}} {} \\end{{bmatrix}}$$",
                    i + 1,
                    comps.join(" \\\\ ")
                );
                if n <= 4 {
                    let mut rows = Vec::new();
                    for comp in c {
                        let row: Vec<String> = (0..n)
                            .map(|j| model.diff(comp, j).map(|d| tex(&d, model)).unwrap_or_default())
                            .collect();
                        rows.push(row.join(" & "));
                    }
                    let _ = writeln!(
                        out,
                        "$$J_{{v,{}}} = \\begin{{bmatrix}} {} \\end{{bmatrix}}$$",
                        i + 1,
                        rows.join(" \\\\ ")
                    );
                }
                for comp in c {
                    legend_terms.extend(terms_of(comp, model));
                }
            }
        }
        Err(e) => {
            let _ = writeln!(out, "(The centres of mass are too large to print: {e}.)");
        }
    }
    out.push_str("\nMultiplying out and using $s_i^2 + c_i^2 = 1$:\n\n");
    for k in 0..n {
        for j in k..n {
            let t = printable(terms_of(&cf.m[k][j], model));
            let _ = writeln!(out, "$$m_{{{}{}}} = {}$$", k + 1, j + 1, render_terms(&t, model, Style::Latex));
            legend_terms.extend(t);
        }
    }
    out.push_str("and $m_{jk} = m_{kj}$ (M is symmetric).\n");
    let independent: Vec<String> = (0..n)
        .filter(|&i| cf.m.iter().flatten().all(|p| !depends(p, model, i)))
        .map(|i| format!("$q_{}$", i + 1))
        .collect();
    if !independent.is_empty() {
        let _ = writeln!(out, "\nM does not depend on {}.", independent.join(", "));
    }

    out.push_str("\n## 2. Christoffel symbols and the Coriolis matrix\n\n");
    out.push_str(
        "Entry $C_{kj}$ of the Coriolis matrix (the lecture's $c_{kj}$; written $C$ here so as not to clash with the shorthands $c_{12} = \\cos(q_1 + q_2)$) is\n$$C_{kj} = \\sum_{i} c_{ijk}\\,\\dot q_i,\\qquad c_{ijk} = \\tfrac12\\left(\\frac{\\partial m_{kj}}{\\partial q_i} + \\frac{\\partial m_{ki}}{\\partial q_j} - \\frac{\\partial m_{ij}}{\\partial q_k}\\right)$$\n\n",
    );
    for k in 0..n {
        for j in 0..n {
            let _ = writeln!(out, "**$C_{{{}{}}}$**\n", k + 1, j + 1);
            for i in 0..n {
                christoffel_line(&mut out, model, cf, i, j, k);
            }
            let t = printable(terms_of(&cf.c[k][j], model));
            let _ =
                writeln!(out, "$$C_{{{}{}}} = {}$$\n", k + 1, j + 1, render_terms(&t, model, Style::Latex));
            legend_terms.extend(t);
        }
    }

    out.push_str("## 3. Potential energy and gravity\n\n");
    let p = printable(terms_of(&cf.potential, model));
    let _ = writeln!(out, "$$P = -\\sum_i m_i\\, g^T r_i = {}$$\n", render_terms(&p, model, Style::Latex));
    legend_terms.extend(p);
    for k in 0..n {
        let t = printable(terms_of(&cf.g[k], model));
        let _ = writeln!(
            out,
            "$$g_{{{}}} = \\frac{{\\partial P}}{{\\partial q_{{{}}}}} = {}$$",
            k + 1,
            k + 1,
            render_terms(&t, model, Style::Latex)
        );
        legend_terms.extend(t);
    }
    out.push_str("\n## 4. The equations of motion\n\n");
    out.push_str(
        &latex(model, cf, what)
            .lines()
            .filter(|l| !l.starts_with('%') && !l.starts_with("where"))
            .collect::<Vec<_>>()
            .join("\n"),
    );
    out.push('\n');
    let legend = shorthands(&legend_terms, model, Style::Latex);
    if !legend.is_empty() {
        let l: Vec<String> = legend.iter().map(|(a, b)| format!("{a} = {b}")).collect();
        let _ = writeln!(out, "\nShorthands: ${}$.", l.join(",\\ "));
    }
    out
}

/// Whether `p` depends on coordinate `i`: on the angle of a joint that moves with it.
fn depends(p: &Poly, model: &SymModel, i: usize) -> bool {
    let r = &model.ring;
    model.group(i).any(|(j, k)| {
        k != 0.0
            && (p.depends_on_slot(r.slot(Var::Sin(j)))
                || p.depends_on_slot(r.slot(Var::Cos(j)))
                || p.depends_on_slot(r.slot(Var::Q(j))))
    })
}

/// One Christoffel symbol c_ijk with its three terms and why the vanishing ones vanish.
fn christoffel_line(out: &mut String, model: &SymModel, cf: &ClosedForm, i: usize, j: usize, k: usize) {
    // ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k)
    let parts = [((k, j), i), ((k, i), j), ((i, j), k)];
    let vals = [&cf.dm[i][k][j], &cf.dm[j][k][i], &cf.dm[k][i][j]];
    let symbol = format!("c_{{{}{}{}}}", i + 1, j + 1, k + 1);
    let written = format!(
        "\\tfrac12\\left({} + {} - {}\\right)",
        partial(parts[0].0 .0, parts[0].0 .1, parts[0].1),
        partial(parts[1].0 .0, parts[1].0 .1, parts[1].1),
        partial(parts[2].0 .0, parts[2].0 .1, parts[2].1)
    );
    let mut reasons = Vec::new();
    let mut cancelled = [false; 3];
    if i == k {
        cancelled[0] = true;
        cancelled[2] = true;
        reasons.push(format!(
            "the first and last terms cancel: both are $\\partial m_{{{}{}}}/\\partial q_{{{}}}$",
            k + 1,
            j + 1,
            k + 1
        ));
    } else if j == k {
        cancelled[1] = true;
        cancelled[2] = true;
        reasons.push(format!(
            "the last two terms cancel because $m_{{{}{}}} = m_{{{}{}}}$",
            i + 1,
            k + 1,
            k + 1,
            i + 1
        ));
    }
    for (t, (((a, b), by), v)) in parts.iter().zip(vals).enumerate() {
        let why = format!("$m_{{{}{}}}$ does not depend on $q_{{{}}}$", a + 1, b + 1, by + 1);
        if !cancelled[t] && v.is_zero() && !reasons.contains(&why) {
            reasons.push(why);
        }
    }
    let value = super::lagrange::christoffel(&cf.dm, i, j, k).map(|p| tex(&p, model)).unwrap_or_default();
    let why = if reasons.is_empty() { String::new() } else { format!(" ({})", reasons.join("; ")) };
    let _ = writeln!(out, "- $i = {}$: ${symbol} = {written} = {value}${why}", i + 1);
}
