//! `armdyn symbolic`: the closed forms M(q), C(q, q̇), g(q) and τ of an arm, as text, LaTeX,
//! JSON (SymPy syntax), a textbook derivation, or generated Python / C / Rust code.
//!
//! The engine is [`armdyn::symbolic`]; this module parses the options, picks the parameter
//! names (`--symbols`) and writes the chosen format.

use std::path::PathBuf;

use anyhow::Context;
use armdyn::symbolic::{self as codegen, Language};
use armdyn::symbolic::{self as document, Selection};
use armdyn::symbolic::{closed_form, sym_model, Symbols};
use armdyn::symbolic::{render, render_by_motion, terms_of, Style};
use armdyn::{builtin, Friction};

use crate::args::FrictionArg;

/// Arguments of `armdyn symbolic`.
#[derive(clap::Args)]
pub struct Args {
    /// The model: a .urdf, .toml or .xml (MJCF) path or a built-in name (e.g. planar2, planar3, puma560, ur5).
    #[arg(long, default_value = "planar2")]
    pub model: String,
    /// Keep the model's parameters as symbols instead of numbers. Planar arms: m1.. (masses at
    /// the link ends), L1.. (lengths), I1.. (inertias about z) and g; for planar2 exactly
    /// m1 m2 L1 L2 I1 I2 g. Every other model (DH tables, URDFs, built-in arms), per joint i:
    /// mi (mass), cxi cyi czi (centre of mass in the joint frame), Ixxi Iyyi Izzi Ixyi Ixzi Iyzi
    /// (inertia about the centre of mass), pxi pyi pzi (the joint's offset in its parent frame:
    /// for a DH table its lengths a and d) and g (gravity magnitude); with friction bi, fci
    /// (fcni when direction-dependent). Entries that are zero in the model stay 0; rotations
    /// (DH twists α, URDF rpy), axes and armature stay numeric.
    #[arg(long)]
    pub symbols: bool,
    /// Output format: text, latex, json (expressions in SymPy syntax), derivation (Markdown +
    /// LaTeX, the Euler–Lagrange steps), or code: python, c, rust.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// The quantities to print, comma-separated, of M, C, g, tau (text, latex, json,
    /// derivation; the code formats always write all four functions).
    #[arg(long, value_name = "LIST", default_value = "M,C,g,tau", value_parser = parse_what)]
    pub what: Selection,
    /// Prefix of the generated functions (C: PREFIX_mass_matrix, ...; Rust: module PREFIX)
    /// [default: the model's name as an identifier].
    #[arg(long, value_name = "PREFIX", value_parser = parse_name)]
    pub name: Option<String>,
    /// Write to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Friction terms in tau: none, viscous (B q̇) or full (B q̇ + τ_c sign(q̇)), when the
    /// model has them.
    #[arg(long, value_enum, default_value_t = FrictionArg::Full)]
    pub friction: FrictionArg,
    /// Gravity acceleration in the world frame, m/s², as X,Y,Z (replaces the model's).
    #[arg(long, value_name = "X,Y,Z", value_parser = crate::args::parse_gravity, allow_hyphen_values = true)]
    pub gravity: Option<[f64; 3]>,
}

/// The `--format` choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Plain text, one entry a line, shorthands c12 = cos(q1 + q2) declared.
    Text,
    /// LaTeX bmatrix displays, shorthands c_{12} declared.
    Latex,
    /// JSON: model, nv, variables, parameters, M, C, g, tau as SymPy expressions.
    Json,
    /// Python module (math only).
    Python,
    /// C99 source (math.h only, no allocation).
    C,
    /// Rust source (std only, no allocation).
    Rust,
    /// Markdown + LaTeX walk through the Euler–Lagrange derivation.
    Derivation,
}

fn parse_what(s: &str) -> Result<Selection, String> {
    let mut sel = Selection { m: false, c: false, g: false, tau: false };
    for item in s.split(',').map(str::trim) {
        match item {
            "M" => sel.m = true,
            "C" => sel.c = true,
            "g" => sel.g = true,
            "tau" => sel.tau = true,
            other => {
                return Err(format!(
                    "unknown quantity '{}': expected a comma-separated list of M, C, g, tau",
                    armdyn::error::one_line(other)
                ))
            }
        }
    }
    Ok(sel)
}

fn parse_name(s: &str) -> Result<String, String> {
    let ok = s.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(s.to_string())
    } else {
        Err(format!(
            "'{}' is not an identifier: letters, digits and '_', not starting with a digit",
            armdyn::error::one_line(s)
        ))
    }
}

/// The model's name as an identifier (`planar2`, `puma560`, `random_tree_5_3`).
fn default_prefix(name: &str) -> String {
    let mut s: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    if !s.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_') {
        s.insert(0, '_');
    }
    s
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut model = armdyn::load_model(&args.model)?;
    if let Some([x, y, z]) = args.gravity {
        model = model.with_gravity(armdyn::spatial::Vec3::new(x, y, z))?;
    }
    let symbols = match (args.symbols, builtin::parse_planar_params(&args.model)) {
        (false, _) => Symbols::Numeric,
        (true, Some(Ok(p))) => Symbols::Planar(p),
        (true, _) => Symbols::PerJoint,
    };
    let friction: Friction = args.friction.into();
    let friction = if model.has_friction() { friction } else { Friction::None };
    let sym = sym_model(&model, &symbols, friction != Friction::None);
    let cf = closed_form(&sym, friction)?;
    let what = args.what;
    let prefix = args.name.clone().unwrap_or_else(|| default_prefix(&model.name));
    let text = match args.format {
        Format::Text => document::text(&sym, &cf, what),
        Format::Latex => document::latex(&sym, &cf, what),
        Format::Json => json(&sym, &cf, what),
        Format::Derivation => armdyn::symbolic::derivation(&sym, &cf, what),
        Format::Python => codegen::generate(&sym, &cf, friction, Language::Python, &prefix)?.source,
        Format::C => codegen::generate(&sym, &cf, friction, Language::C, &prefix)?.source,
        Format::Rust => codegen::generate(&sym, &cf, friction, Language::Rust, &prefix)?.source,
    };
    match &args.output {
        Some(path) if path.as_os_str() != "-" => {
            std::fs::write(path, text).with_context(|| format!("cannot write '{}'", path.display()))?
        }
        _ => crate::out!("{text}"),
    }
    Ok(())
}

/// The JSON document: `{"model", "nv", "variables", "parameters", "M", "C", "g", "tau"}`, every
/// expression a string in SymPy syntax.
fn json(sym: &armdyn::symbolic::SymModel, cf: &armdyn::symbolic::ClosedForm, what: Selection) -> String {
    let n = sym.ring.n;
    let s = |x: &str| serde_json::to_string(x).unwrap_or_default();
    let names = |p: &str| (1..=n).map(|i| s(&format!("{p}{i}"))).collect::<Vec<_>>().join(", ");
    let expr = |p: &armdyn::symbolic::Poly| s(&render(p, sym, Style::Sympy));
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
    let matrix = |m: &[Vec<armdyn::symbolic::Poly>]| {
        let rows: Vec<String> =
            m.iter().map(|r| format!("[{}]", r.iter().map(expr).collect::<Vec<_>>().join(", "))).collect();
        format!("[\n    {}\n  ]", rows.join(",\n    "))
    };
    let vector = |v: &[armdyn::symbolic::Poly]| {
        format!("[\n    {}\n  ]", v.iter().map(expr).collect::<Vec<_>>().join(",\n    "))
    };
    // τ by motion factors: (m_11) qdd1 + ... + (gravity)
    let tau_expr = |p: &armdyn::symbolic::Poly| s(&render_by_motion(&terms_of(p, sym), sym, Style::Sympy));
    let tau = |v: &[armdyn::symbolic::Poly]| {
        format!("[\n    {}\n  ]", v.iter().map(tau_expr).collect::<Vec<_>>().join(",\n    "))
    };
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
