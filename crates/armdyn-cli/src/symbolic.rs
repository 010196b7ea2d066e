//! `armdyn symbolic`: the closed forms M(q), C(q, q̇), g(q) and τ of an arm, as text, LaTeX,
//! JSON (SymPy syntax), a textbook derivation, or generated Python / C / Rust code.
//!
//! The engine is [`armdyn::symbolic`]; this module parses the options, picks the parameter
//! names (`--symbols`) and writes the chosen format.

use std::path::PathBuf;

use anyhow::Context;
use armdyn::symbolic::Symbols;
use armdyn::symbolic::{self as codegen, Language};
use armdyn::symbolic::{self as document, Selection};

/// Arguments of `armdyn symbolic`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: crate::args::ModelArg,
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
    #[arg(long, value_parser = crate::args::FrictionParser, default_value = "full")]
    pub friction: armdyn::Friction,
    #[command(flatten)]
    pub gravity: crate::args::GravityArg,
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

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut model = args.model.load()?;
    model.require_one_axis("the symbolic closed forms")?;
    model = args.gravity.apply(model)?;
    let symbols = Symbols::for_spec(&args.model.spec, args.symbols);
    let armdyn::symbolic::Derived { sym, cf, friction } =
        armdyn::symbolic::derive(&model, &symbols, args.friction)?;
    let what = args.what;
    let prefix = args.name.clone().unwrap_or_else(|| armdyn::symbolic::default_prefix(&model.name));
    let text = match args.format {
        Format::Text => document::text(&sym, &cf, what),
        Format::Latex => document::latex(&sym, &cf, what),
        Format::Json => document::json(&sym, &cf, what),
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
