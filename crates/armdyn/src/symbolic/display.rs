//! Printing closed forms as a person writes them: angle sums recognised, terms grouped by mass.
//!
//! ```text
//! cA cB − sA sB = c(A+B),   sA cB + cA sB = s(A+B)      (A, B disjoint sums of joint angles)
//! ```
//! Terms are then grouped by the mass parameter they carry (`m2 (L1² + L2² + 2 L1 L2 c2)`), or,
//! when there are no mass parameters, by their velocity factors (`(3 + 2 c2) qdd1`), and each
//! group's common factors are pulled out: the mass, the trigonometric and velocity factors, and
//! the other parameters too when what is left has none (`−m2 L1 L2 s2 (qd1 + qd2)`).
//!
//! Three styles: plain text (`c12`, `L1²`), LaTeX (`c_{12}`, `L_{1}^{2}`, `\dot{q}_{1}`) and
//! Python/SymPy (`cos(q1 + q2)`, `L1**2`), which [`super::parse_expression`] reads back.
//! Text and LaTeX print coefficients to 6 significant digits; SymPy prints them exactly (the
//! shortest decimal that reads back to the same f64).

use std::collections::{BTreeMap, BTreeSet, HashMap};

use super::poly::{Poly, Var};
use super::SymModel;

/// How to print.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Style {
    /// Plain text with the shorthands c12, s2 and superscript powers.
    Text,
    /// LaTeX math with the shorthands c_{12}, s_{2}.
    Latex,
    /// Python / SymPy syntax, readable by `sympy.sympify` and [`super::parse_expression`].
    Sympy,
}

/// A factor of a printed term.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[non_exhaustive]
pub enum Atom {
    /// A parameter (index into the ring's names).
    Param(usize),
    /// sin or cos of a sum of joint angles (sorted 0-based indices).
    Trig {
        /// The joints whose angles are summed.
        angles: Vec<usize>,
        /// sin (true) or cos.
        sin: bool,
    },
    /// qᵢ (prismatic).
    Q(usize),
    /// q̇ᵢ.
    Qd(usize),
    /// q̈ᵢ.
    Qdd(usize),
    /// sign(q̇ᵢ).
    Sign(usize),
}

impl Atom {
    fn is_param(&self) -> bool {
        matches!(self, Atom::Param(_))
    }
    fn is_motion(&self) -> bool {
        matches!(self, Atom::Q(_) | Atom::Qd(_) | Atom::Qdd(_) | Atom::Sign(_))
    }
}

/// A product of atoms with their powers.
pub type Factors = BTreeMap<Atom, u8>;

/// A printed term: coefficient times factors.
#[derive(Clone, Debug)]
pub struct Term {
    /// The coefficient.
    pub coef: f64,
    /// The factors.
    pub factors: Factors,
}

/// The terms of `p`, with sums of angles recognised.
pub fn terms_of(p: &Poly, model: &SymModel) -> Vec<Term> {
    let ring = &model.ring;
    let mut out: Vec<Term> = p
        .terms
        .iter()
        .map(|(m, &coef)| {
            let factors = m
                .iter()
                .enumerate()
                .filter(|(_, &e)| e > 0)
                .map(|(k, &e)| {
                    let atom = match ring.var(k) {
                        Var::Sin(i) => Atom::Trig { angles: vec![i], sin: true },
                        Var::Cos(i) => Atom::Trig { angles: vec![i], sin: false },
                        Var::Q(i) => Atom::Q(i),
                        Var::Qd(i) => Atom::Qd(i),
                        Var::Qdd(i) => Atom::Qdd(i),
                        Var::Sign(i) => Atom::Sign(i),
                        Var::Param(k) => Atom::Param(k),
                    };
                    (atom, e)
                })
                .collect();
            Term { coef, factors }
        })
        .collect();
    out.sort_by(|a, b| a.factors.cmp(&b.factors));
    recognise_angle_sums(out)
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// Merges pairs `k X cA cB − k X sA sB → k X c(A+B)` and `k X sA cB + k X cA sB → k X s(A+B)`
/// until none is left (most terms considered: 20 000; larger sums print expanded).
fn recognise_angle_sums(terms: Vec<Term>) -> Vec<Term> {
    if terms.len() > 20_000 {
        return terms;
    }
    let mut slots: Vec<Option<Term>> = terms.into_iter().map(Some).collect();
    let mut index: HashMap<Factors, usize> = slots
        .iter()
        .enumerate()
        .map(|(k, t)| (t.as_ref().map(|t| t.factors.clone()).unwrap_or_default(), k))
        .collect();
    let mut changed = true;
    while changed {
        changed = false;
        for k in 0..slots.len() {
            let Some(t) = slots[k].clone() else { continue };
            let trig: Vec<(Vec<usize>, bool)> = t
                .factors
                .iter()
                .filter_map(|(a, &e)| match a {
                    Atom::Trig { angles, sin } if e == 1 => Some((angles.clone(), *sin)),
                    _ => None,
                })
                .collect();
            'pairs: for x in 0..trig.len() {
                for y in 0..trig.len() {
                    let ((a, sa), (b, sb)) = (&trig[x], &trig[y]);
                    if x == y || a.iter().any(|i| b.contains(i)) {
                        continue;
                    }
                    // cos A cos B (partner −sin A sin B) or sin A cos B (partner +cos A sin B)
                    let (partner_a, partner_b, sign, result_sin) = match (sa, sb) {
                        (false, false) if x < y => (true, true, -1.0, false),
                        (true, false) => (false, true, 1.0, true),
                        _ => continue,
                    };
                    let mut rest = t.factors.clone();
                    take(&mut rest, &Atom::Trig { angles: a.clone(), sin: *sa });
                    take(&mut rest, &Atom::Trig { angles: b.clone(), sin: *sb });
                    let mut partner = rest.clone();
                    *partner.entry(Atom::Trig { angles: a.clone(), sin: partner_a }).or_insert(0) += 1;
                    *partner.entry(Atom::Trig { angles: b.clone(), sin: partner_b }).or_insert(0) += 1;
                    let Some(&pk) = index.get(&partner) else { continue };
                    let Some(p) = slots[pk].as_ref() else { continue };
                    if pk == k || !same(p.coef, sign * t.coef) {
                        continue;
                    }
                    let mut angles: Vec<usize> = a.iter().chain(b).copied().collect();
                    angles.sort_unstable();
                    let mut merged = rest;
                    *merged.entry(Atom::Trig { angles, sin: result_sin }).or_insert(0) += 1;
                    index.remove(&partner);
                    index.remove(&t.factors);
                    slots[pk] = None;
                    slots[k] = None;
                    match index.get(&merged).copied() {
                        Some(existing) => {
                            if let Some(e) = slots[existing].as_mut() {
                                e.coef += t.coef;
                            }
                        }
                        None => {
                            index.insert(merged.clone(), slots.len());
                            slots.push(Some(Term { coef: t.coef, factors: merged }));
                        }
                    }
                    changed = true;
                    break 'pairs;
                }
            }
        }
    }
    let mut out: Vec<Term> = slots.into_iter().flatten().filter(|t| t.coef != 0.0).collect();
    out.sort_by(|a, b| a.factors.cmp(&b.factors));
    out
}

fn take(f: &mut Factors, a: &Atom) {
    if let Some(e) = f.get_mut(a) {
        *e -= 1;
        if *e == 0 {
            f.remove(a);
        }
    }
}

/// Prints `p` in `style`.
///
/// ```
/// use armdyn::{builtin, symbolic};
/// use armdyn::symbolic::{render, Style};
/// let params = builtin::PlanarParams::default();
/// let model = builtin::planar2(&params).unwrap();
/// let sym = symbolic::sym_model(&model, &symbolic::Symbols::Planar(params), false);
/// let cf = symbolic::closed_form(&sym, armdyn::Friction::None).unwrap();
/// assert_eq!(render(&cf.m[0][0], &sym, Style::Text), "m1 L1² + m2 (L1² + L2² + 2 L1 L2 c2) + I1 + I2");
/// assert_eq!(render(&cf.c[0][1], &sym, Style::Sympy), "-m2*L1*L2*sin(q2)*(qd1 + qd2)");
/// ```
pub fn render(p: &Poly, model: &SymModel, style: Style) -> String {
    render_terms(&terms_of(p, model), model, style)
}

/// Prints terms (already through [`terms_of`]) in `style`, grouped (see the module docs).
pub fn render_terms(terms: &[Term], model: &SymModel, style: Style) -> String {
    let masses: BTreeSet<usize> =
        model.ring.params.iter().enumerate().filter(|(_, n)| is_mass(n)).map(|(k, _)| k).collect();
    // group key: the mass parameter, or else the velocity factors
    let mut groups: BTreeMap<(u8, Factors), Vec<Term>> = BTreeMap::new();
    let mut singles = Vec::new();
    for t in terms {
        let mass = t.factors.keys().find_map(|a| match a {
            Atom::Param(k) if masses.contains(k) => Some(a.clone()),
            _ => None,
        });
        let key = match mass {
            Some(m) => Some((0, Factors::from([(m, 1)]))),
            None if masses.is_empty() => {
                let vel: Factors =
                    t.factors.iter().filter(|(a, _)| a.is_motion()).map(|(a, e)| (a.clone(), *e)).collect();
                (!vel.is_empty()).then_some((1, vel))
            }
            None => None,
        };
        match key {
            Some(k) => groups.entry(k).or_default().push(t.clone()),
            None => singles.push(t.clone()),
        }
    }
    let mut items: Vec<(SortKey, bool, String)> = Vec::new();
    for t in singles {
        items.push((sort_key(&t.factors), t.coef < 0.0, term_body(t.coef.abs(), &t.factors, model, style)));
    }
    for ((_, key), group) in groups {
        if group.len() == 1 {
            let t = &group[0];
            items.push((
                sort_key(&t.factors),
                t.coef < 0.0,
                term_body(t.coef.abs(), &t.factors, model, style),
            ));
            continue;
        }
        let (coef, common, inner) = factor_group(&group, &key);
        let inner_text = flat_sum(&inner, model, style);
        let before: Factors =
            common.iter().filter(|(a, _)| !a.is_motion()).map(|(a, e)| (a.clone(), *e)).collect();
        let after: Factors =
            common.iter().filter(|(a, _)| a.is_motion()).map(|(a, e)| (a.clone(), *e)).collect();
        let mut parts = Vec::new();
        if !same(coef.abs(), 1.0) {
            parts.push(number(coef.abs(), style));
        }
        parts.extend(before.iter().map(|(a, e)| atom_text(a, *e, model, style)));
        parts.push(paren(&inner_text, style));
        parts.extend(after.iter().map(|(a, e)| atom_text(a, *e, model, style)));
        items.push((sort_key(&key), coef < 0.0, parts.join(sep(style))));
    }
    // the outer sum by parameters first (masses lead), inner sums pure-parameter terms first
    items.sort_by(|a, b| (&a.0 .1, a.0 .0, &a.0 .2).cmp(&(&b.0 .1, b.0 .0, &b.0 .2)));
    join(items.into_iter().map(|(_, neg, body)| (neg, body)), style)
}

/// Prints τ as a person writes it: each acceleration and velocity product with its coefficient,
/// `(m1 L1² + m2 (…) + I1 + I2) qdd1 + … − m2 L1 L2 s2 qd2² + …`, then the terms without
/// motion (gravity), each coefficient printed as [`render`] prints a sum of terms.
///
/// ```
/// use armdyn::{builtin, symbolic};
/// use armdyn::symbolic::{render_by_motion, terms_of, Style};
/// let params = builtin::PlanarParams::default();
/// let model = builtin::planar2(&params).unwrap();
/// let sym = symbolic::sym_model(&model, &symbolic::Symbols::Planar(params), false);
/// let cf = symbolic::closed_form(&sym, armdyn::Friction::None).unwrap();
/// assert_eq!(
///     render_by_motion(&terms_of(&cf.tau[1], &sym), &sym, Style::Text),
///     "(m2 (L2² + L1 L2 c2) + I2) qdd1 + (m2 L2² + I2) qdd2 + m2 L1 L2 s2 qd1² + m2 L2 g c12"
/// );
/// ```
pub fn render_by_motion(terms: &[Term], model: &SymModel, style: Style) -> String {
    let mut groups: BTreeMap<(u8, Factors), Vec<Term>> = BTreeMap::new();
    for t in terms {
        let motion: Factors =
            t.factors.iter().filter(|(a, _)| a.is_motion()).map(|(a, e)| (a.clone(), *e)).collect();
        let rest: Factors =
            t.factors.iter().filter(|(a, _)| !a.is_motion()).map(|(a, e)| (a.clone(), *e)).collect();
        // accelerations first, then velocity products, then friction, then no motion
        let rank = if motion.is_empty() {
            3
        } else if motion.keys().any(|a| matches!(a, Atom::Qdd(_))) {
            0
        } else if motion.keys().any(|a| matches!(a, Atom::Sign(_))) {
            2
        } else {
            1
        };
        groups.entry((rank, motion)).or_default().push(Term { coef: t.coef, factors: rest });
    }
    let mut items: Vec<(bool, String)> = Vec::new();
    for ((_, motion), inner) in groups {
        let coefficient = render_terms(&inner, model, style);
        let motion_text: Vec<String> = motion.iter().map(|(a, e)| atom_text(a, *e, model, style)).collect();
        if motion.is_empty() {
            // the terms without motion, as one block: split its leading sign off
            items.push(split_sign(&coefficient));
            continue;
        }
        let (neg, body) = split_sign(&coefficient);
        let single = !is_sum(&body);
        let mut parts = Vec::new();
        if single {
            if body != "1" {
                parts.push(body);
            }
            parts.extend(motion_text);
            items.push((neg, parts.join(sep(style))));
        } else {
            parts.push(paren(&coefficient, style));
            parts.extend(motion_text);
            items.push((false, parts.join(sep(style))));
        }
    }
    join(items.into_iter(), style)
}

/// Whether a printed expression is a sum at its top level: ` + ` or ` − ` outside parentheses
/// (`sin(0.5 q1 + 0.1)` is one term).
fn is_sum(s: &str) -> bool {
    let mut depth = 0i32;
    s.split(' ').any(|w| {
        let top = depth == 0 && matches!(w, "+" | "-" | "−");
        depth += w.matches(['(', '{']).count() as i32 - w.matches([')', '}']).count() as i32;
        top
    })
}

/// `(negative, magnitude)` of a printed sum's leading sign; the rest of the sum is kept.
fn split_sign(s: &str) -> (bool, String) {
    for minus in ["−", "-"] {
        if let Some(rest) = s.strip_prefix(minus) {
            return (true, rest.to_string());
        }
    }
    (false, s.to_string())
}

type SortKey = (usize, Vec<(usize, i16)>, Factors);

/// Pure-parameter terms first, then by parameters (higher powers first), then the variables.
fn sort_key(f: &Factors) -> SortKey {
    let params = f
        .iter()
        .filter_map(|(a, e)| if let Atom::Param(k) = a { Some((*k, -i16::from(*e))) } else { None })
        .collect();
    let vars: Factors = f.iter().filter(|(a, _)| !a.is_param()).map(|(a, e)| (a.clone(), *e)).collect();
    (vars.len(), params, vars)
}

fn is_mass(name: &str) -> bool {
    name.strip_prefix('m').is_some_and(|r| !r.is_empty() && r.chars().all(|c| c.is_ascii_digit()))
}

/// The common coefficient, the common factors and the quotient terms of a group.
fn factor_group(group: &[Term], key: &Factors) -> (f64, Factors, Vec<Term>) {
    let mut common: Factors = group[0].factors.clone();
    for t in &group[1..] {
        common = common.into_iter().filter_map(|(a, e)| t.factors.get(&a).map(|&f| (a, e.min(f)))).collect();
    }
    let divide = |common: &Factors| -> Vec<Term> {
        group
            .iter()
            .map(|t| {
                let mut f = t.factors.clone();
                for (a, e) in common {
                    if let Some(x) = f.get_mut(a) {
                        *x -= e;
                        if *x == 0 {
                            f.remove(a);
                        }
                    }
                }
                Term { coef: t.coef, factors: f }
            })
            .collect()
    };
    let mut inner = divide(&common);
    if inner.iter().any(|t| t.factors.keys().any(Atom::is_param)) {
        common.retain(|a, _| !a.is_param() || key.contains_key(a));
        inner = divide(&common);
    }
    let all_negative = inner.iter().all(|t| t.coef < 0.0);
    let first = inner[0].coef.abs();
    let mut coef = if inner.iter().all(|t| same(t.coef.abs(), first)) { first } else { 1.0 };
    if all_negative {
        coef = -coef;
    }
    for t in &mut inner {
        t.coef /= coef;
    }
    inner.sort_by_key(|a| sort_key(&a.factors));
    (coef, common, inner)
}

fn flat_sum(terms: &[Term], model: &SymModel, style: Style) -> String {
    join(terms.iter().map(|t| (t.coef < 0.0, term_body(t.coef.abs(), &t.factors, model, style))), style)
}

fn join(items: impl Iterator<Item = (bool, String)>, style: Style) -> String {
    let mut out = String::new();
    for (k, (neg, body)) in items.enumerate() {
        match (k, neg) {
            (0, true) => out.push_str(if style == Style::Text { "−" } else { "-" }),
            (0, false) => {}
            (_, true) => out.push_str(if style == Style::Text { " − " } else { " - " }),
            (_, false) => out.push_str(" + "),
        }
        out.push_str(&body);
    }
    if out.is_empty() {
        out.push('0');
    }
    out
}

fn sep(style: Style) -> &'static str {
    if style == Style::Sympy {
        "*"
    } else {
        " "
    }
}

fn paren(s: &str, style: Style) -> String {
    match style {
        Style::Latex => format!("\\left({s}\\right)"),
        _ => format!("({s})"),
    }
}

/// `|coef| · factors` (the sign is printed by the sum).
fn term_body(coef: f64, factors: &Factors, model: &SymModel, style: Style) -> String {
    let mut parts = Vec::new();
    if factors.is_empty() || !same(coef, 1.0) {
        parts.push(number(coef, style));
    }
    // masses first, as a person writes m3 px3², then the rest in order
    let mass = |a: &Atom| matches!(a, Atom::Param(k) if is_mass(&model.ring.params[*k]));
    parts.extend(factors.iter().filter(|(a, _)| mass(a)).map(|(a, e)| atom_text(a, *e, model, style)));
    parts.extend(factors.iter().filter(|(a, _)| !mass(a)).map(|(a, e)| atom_text(a, *e, model, style)));
    parts.join(sep(style))
}

/// A nonnegative number: integers as integers, else 6 significant digits (text, LaTeX) or the
/// shortest exact decimal (SymPy).
pub fn number(x: f64, style: Style) -> String {
    if x.fract() == 0.0 && x.abs() < 1e15 {
        return format!("{}", x as i64);
    }
    match style {
        Style::Sympy => format!("{x:?}"),
        _ => {
            let s = format!("{:.5e}", x);
            let v: f64 = s.parse().unwrap_or(x);
            format!("{v}")
        }
    }
}

fn superscript(e: u8) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    e.to_string().chars().map(|c| DIGITS[c.to_digit(10).unwrap_or(0) as usize]).collect()
}

/// The 1-based indices of a sum of angles of independent joints, as their coordinates: `12` (all
/// below 10) or `1,10`.
pub(crate) fn angle_label(angles: &[usize], model: &SymModel) -> String {
    let idx: Vec<usize> = angles.iter().map(|&i| model.joints[i].coordinate + 1).collect();
    let sep = if idx.iter().any(|&i| i >= 10) { "," } else { "" };
    idx.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(sep)
}

/// The argument of sin/cos of a sum of joint angles that holds a coupled joint's, written out in
/// the independent coordinates: `Σ_j θ_j = Σ_r (Σ_j k_j) q_r + Σ_j c_j` (`1.5*q1 + 0.1`); `None`
/// when every angle is an independent joint's (printed by shorthands).
fn coupled_argument(angles: &[usize], model: &SymModel, style: Style) -> Option<String> {
    if !angles.iter().any(|&i| model.is_coupled(i)) {
        return None;
    }
    let mut coefs: BTreeMap<usize, f64> = BTreeMap::new();
    let mut offset = 0.0;
    for &i in angles {
        let j = &model.joints[i];
        *coefs.entry(j.coordinate).or_insert(0.0) += j.multiplier;
        offset += j.offset;
    }
    Some(linear_text(&coefs, offset, style))
}

/// `Σ_r k_r q_r + c` in `style` (`0.5*q1 + 0.1`, `0.5 q1 + 0.1`, `0.5 q_{1} + 0.1`).
pub(crate) fn linear_text(coefs: &BTreeMap<usize, f64>, offset: f64, style: Style) -> String {
    let q = |r: usize| match style {
        Style::Latex => format!("q_{{{}}}", r + 1),
        _ => format!("q{}", r + 1),
    };
    let mut items: Vec<(bool, String)> = coefs
        .iter()
        .filter(|(_, k)| **k != 0.0)
        .map(|(&r, &k)| {
            let body = if same(k.abs(), 1.0) {
                q(r)
            } else {
                format!("{}{}{}", number(k.abs(), style), sep(style), q(r))
            };
            (k < 0.0, body)
        })
        .collect();
    if offset != 0.0 || items.is_empty() {
        items.push((offset < 0.0, number(offset.abs(), style)));
    }
    join(items.into_iter(), style)
}

/// A parameter name in LaTeX: the first letter, the rest as a subscript (`L_{1}`, `I_{xx3}`).
pub fn latex_param(name: &str) -> String {
    let mut chars = name.chars();
    match chars.next() {
        Some(first) if name.len() > 1 => format!("{first}_{{{}}}", chars.as_str()),
        _ => name.to_string(),
    }
}

/// One factor with its power.
pub fn atom_text(a: &Atom, e: u8, model: &SymModel, style: Style) -> String {
    // the 1-based independent coordinate of joint i's variable
    let label = |i: usize| model.joints[i].coordinate + 1;
    let base = match (a, style) {
        (Atom::Param(k), Style::Latex) => latex_param(&model.ring.params[*k]),
        (Atom::Param(k), _) => model.ring.params[*k].clone(),
        (Atom::Trig { angles, sin }, _) if model.is_coupled_sum(angles) => {
            let arg = coupled_argument(angles, model, style).unwrap_or_default();
            let f = if *sin { "sin" } else { "cos" };
            if style == Style::Latex {
                format!("\\{f}\\left({arg}\\right)")
            } else {
                format!("{f}({arg})")
            }
        }
        (Atom::Trig { angles, sin }, Style::Sympy) => {
            let arg = angles
                .iter()
                .map(|&i| format!("q{}", model.joints[i].coordinate + 1))
                .collect::<Vec<_>>()
                .join(" + ");
            format!("{}({arg})", if *sin { "sin" } else { "cos" })
        }
        (Atom::Trig { angles, sin }, Style::Latex) => {
            format!("{}_{{{}}}", if *sin { "s" } else { "c" }, angle_label(angles, model))
        }
        (Atom::Trig { angles, sin }, Style::Text) => {
            format!("{}{}", if *sin { "s" } else { "c" }, angle_label(angles, model))
        }
        // a coupled prismatic joint's displacement k q_r + c
        (Atom::Q(i), _) if model.is_coupled(*i) => {
            let j = &model.joints[*i];
            let arg = linear_text(&BTreeMap::from([(j.coordinate, j.multiplier)]), j.offset, style);
            paren(&arg, style)
        }
        (Atom::Q(i), Style::Latex) => format!("q_{{{}}}", label(*i)),
        (Atom::Qd(i), Style::Latex) => format!("\\dot{{q}}_{{{}}}", label(*i)),
        (Atom::Qdd(i), Style::Latex) => format!("\\ddot{{q}}_{{{}}}", label(*i)),
        (Atom::Sign(i), Style::Latex) => format!("\\operatorname{{sgn}}(\\dot{{q}}_{{{}}})", label(*i)),
        (Atom::Q(i), _) => format!("q{}", label(*i)),
        (Atom::Qd(i), _) => format!("qd{}", label(*i)),
        (Atom::Qdd(i), _) => format!("qdd{}", label(*i)),
        (Atom::Sign(i), _) => format!("sign(qd{})", label(*i)),
    };
    match (e, style) {
        (1, _) => base,
        (_, Style::Sympy) => format!("{base}**{e}"),
        (_, Style::Latex) => format!("{base}^{{{e}}}"),
        (_, Style::Text) => format!("{base}{}", superscript(e)),
    }
}
