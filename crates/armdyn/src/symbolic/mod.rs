//! Closed-form equations of motion: M(q), C(q, q̇), g(q) and τ as polynomials in sin qᵢ,
//! cos qᵢ, q̇ᵢ, q̈ᵢ and the model's parameters; readable printing; generated code.
//!
//! The engine is the symbolic twin of [`crate::lagrange`] (Spong, Hutchinson & Vidyasagar,
//! *Robot Modeling and Control*, §7.2–7.4; Lynch & Park, *Modern Robotics*, §8.1):
//!
//! ```text
//! M = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ R_i I_i R_iᵀ J_ω,i,   c_ijk = ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k)
//! C_kj = Σ_i c_ijk q̇_i,   P = −Σ_i m_i gᵀ c_i,   g_k = ∂P/∂q_k,   τ = M q̈ + C q̇ + g
//! ```
//!
//! The public surface is this module's façade:
//!
//! - [`sym_model`] / [`Symbols`]: the model's constants as numbers or named parameters;
//! - [`closed_form`] → [`ClosedForm`]: M, ∂M/∂q, C, P, g, τ as [`Poly`]s (canonical form with
//!   sᵢ² + cᵢ² = 1, exact ∂/∂qᵢ, size limits), evaluated by [`Poly::eval`] at [`state_values`];
//! - [`render`] ([`Style`]: text, LaTeX, SymPy), [`text`], [`latex`], [`derivation`]: printing;
//! - [`generate`] ([`Language`]: Python, C, Rust): code from an expression graph with shared
//!   subexpressions and the Newton–Euler recursion unrolled on it;
//! - [`parse_expression`]: SymPy syntax read back.
//!
//! The engine's modules (the polynomial algebra, the parameter table, the expression graph,
//! the unrolled recursion, the printers) are crate-private.
//!
//! ```
//! use armdyn::{builtin, symbolic, Friction};
//! // planar2 with the lecture's symbols: m11 = m1 L1² + m2 (L1² + L2² + 2 L1 L2 c2) + I1 + I2.
//! let params = builtin::PlanarParams::default();
//! let model = builtin::planar2(&params).unwrap();
//! let sym = symbolic::sym_model(&model, &symbolic::Symbols::Planar(params), false);
//! let cf = symbolic::closed_form(&sym, Friction::None).unwrap();
//! let expected = symbolic::parse_expression(&sym, "m1*L1**2 + m2*(L1**2 + L2**2 + 2*L1*L2*cos(q2)) + I1 + I2").unwrap();
//! assert_eq!(cf.m[0][0], expected);
//! ```

pub(crate) mod codegen;
pub(crate) mod derivation;
pub(crate) mod display;
pub(crate) mod document;
pub(crate) mod expr;
pub(crate) mod lagrange;
pub(crate) mod params;
pub(crate) mod parse;
pub(crate) mod poly;
pub(crate) mod unrolled;

// The façade: what the command line, the tests and a user need. The engine's modules stay
// crate-private (their dozens of algebra helpers are implementation, not interface).
pub use codegen::{generate, Generated, Language, Route};
pub use derivation::derivation;
pub use display::{render, render_by_motion, terms_of, Style};
pub use document::{default_prefix, json, latex, text, Selection};
pub use expr::OpCount;
pub use lagrange::{closed_form, ClosedForm};
pub use params::{sym_model, SymJoint, SymModel, Symbols};
pub use parse::parse_expression;
pub use poly::{Poly, Ring, Var};

use crate::Friction;

impl Symbols {
    /// The symbols for a model given by its spec (`armdyn symbolic --symbols`, Python's
    /// `Model.symbolic(symbols=True)`): numbers unless `named`; with it the lecture's names for a
    /// planar spec (`planar2`, `planar3:m1=2`) and the per-joint names for every other model.
    pub fn for_spec(spec: &str, named: bool) -> Symbols {
        match (named, crate::builtin::parse_planar_params(spec)) {
            (false, _) => Symbols::Numeric,
            (true, Some(Ok(p))) => Symbols::Planar(p),
            (true, _) => Symbols::PerJoint,
        }
    }
}

/// A model's closed forms with what they were derived from (see [`derive()`]).
#[derive(Clone, Debug)]
pub struct Derived {
    /// The engine's model: its constants as numbers or parameters.
    pub sym: SymModel,
    /// M, ∂M/∂q, C, P, g, τ.
    pub cf: ClosedForm,
    /// The friction terms τ holds: the ones asked for, or none when the model has no friction.
    pub friction: Friction,
}

/// Derives the closed forms of `model` with its constants as `symbols` says and the friction
/// terms `friction` in τ (none when the model has no friction: then no friction parameters
/// either), as `armdyn symbolic` does before printing them.
///
/// # Errors
/// As [`closed_form`].
pub fn derive(model: &crate::Model, symbols: &Symbols, friction: Friction) -> crate::Result<Derived> {
    let friction = if model.has_friction() { friction } else { Friction::None };
    let sym = sym_model(model, symbols, friction != Friction::None);
    let cf = closed_form(&sym, friction)?;
    Ok(Derived { sym, cf, friction })
}

/// The value of every variable slot of `model.ring` at a state: sᵢ = sin qᵢ, cᵢ = cos qᵢ
/// (revolute), qᵢ (prismatic), q̇ᵢ, q̈ᵢ, sign(q̇ᵢ) (with sign(0) = 0) and the parameters' values
/// in the model. For [`Poly::eval`]. `q`, `qd`, `qdd` are in the independent coordinates (length
/// [`SymModel::nv`]); a coupled joint's slots hold its angle `θ = k q_r + c` (sin θ, cos θ, θ)
/// and its rates `k q̇_r`, `k q̈_r`.
pub fn state_values(model: &SymModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let ring = &model.ring;
    let mut v = vec![0.0; ring.len()];
    for (i, joint) in model.joints.iter().enumerate().take(ring.n) {
        let (r, k, c) = (joint.coordinate, joint.multiplier, joint.offset);
        let get = |x: &[f64]| x.get(r).copied().unwrap_or(0.0);
        let angle = if model.is_coupled(i) { k * get(q) + c } else { get(q) };
        let rate = if model.is_coupled(i) { k * get(qd) } else { get(qd) };
        v[ring.slot(Var::Sin(i))] = angle.sin();
        v[ring.slot(Var::Cos(i))] = angle.cos();
        v[ring.slot(Var::Q(i))] = angle;
        v[ring.slot(Var::Qd(i))] = rate;
        v[ring.slot(Var::Qdd(i))] = if model.is_coupled(i) { k * get(qdd) } else { get(qdd) };
        v[ring.slot(Var::Sign(i))] = if rate > 0.0 {
            1.0
        } else if rate < 0.0 {
            -1.0
        } else {
            0.0
        };
    }
    for (k, value) in model.values.iter().enumerate() {
        v[ring.slot(Var::Param(k))] = *value;
    }
    v
}
