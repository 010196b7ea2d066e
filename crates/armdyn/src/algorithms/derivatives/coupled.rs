//! The derivatives with coupled joints (see `algorithms::coupled`): with q_full = G q + c (G
//! constant, every coupled joint one-axis, so the tangent spaces map by G too),
//!
//! ```text
//! ∂τ/∂q = Gᵀ (∂τ_full/∂q_full) G      ∂τ/∂q̇ = Gᵀ (∂τ_full/∂q̇_full) G      ∂g/∂q = Gᵀ (∂g_full/∂q_full) G
//! q̈ = M⁻¹ (τ − bias − τ_f)           ∂q̈/∂x = −M⁻¹ ∂τ/∂x at (q, q̇, q̈)     ∂q̈/∂τ = M⁻¹
//! ```
//!
//! (M the reduced mass matrix, ∂τ/∂x the reduced inverse-dynamics derivatives). The full
//! tree's derivatives are computed by the same passes as without couplings.

use super::{neg_product, Derivatives, ForwardDynamicsDerivatives, InverseDynamicsDerivatives};
use crate::algorithms::coupled::{self, project_square, Out};
use crate::data::{reserve_square, Data};
use crate::error::AlgorithmError;
use crate::model::{Friction, Model, Reduction};
use crate::spatial::Force;

/// The reduced results `Gᵀ D G` of the full-tree results `full` (∂τ/∂q, ∂τ/∂q̇ or ∂g/∂q).
fn project_results(r: &Reduction, d: &mut Derivatives, inverse: bool) -> Result<(), AlgorithmError> {
    let full = d.full.as_deref().expect("a coupled model's Derivatives has the full results");
    if inverse {
        reserve_square(&mut d.dtau_dq, r.nv, "∂τ/∂q")?;
        reserve_square(&mut d.dtau_dqd, r.nv, "∂τ/∂q̇")?;
        project_square(r, &full.dtau_dq, &mut d.dtau_dq);
        project_square(r, &full.dtau_dqd, &mut d.dtau_dqd);
    } else {
        reserve_square(&mut d.dg_dq, r.nv, "∂g/∂q")?;
        project_square(r, &full.dg_dq, &mut d.dg_dq);
    }
    Ok(())
}

/// Runs `body` (a derivative algorithm of the full tree, writing `derivatives`' results) on the
/// full tree of a coupled model, then projects its results; `data.tau` and `data.mass_matrix`
/// are projected too (the τ and M the passes leave).
#[allow(clippy::too_many_arguments)]
fn on_full_tree(
    model: &Model,
    r: &Reduction,
    data: &mut Data,
    derivatives: &mut Derivatives,
    q: &[f64],
    vectors: [&[f64]; 2],
    inverse: bool,
    body: impl FnOnce(&mut Data, &mut Derivatives, &[f64], [&[f64]; 2]) -> Result<(), AlgorithmError>,
) -> Result<(), AlgorithmError> {
    let outs: &[Out] = if inverse { &[Out::Tau, Out::Mass] } else { &[] };
    derivatives.swap_full();
    let result = coupled::run(model, data, q, vectors, outs, |data, q, v| body(data, derivatives, q, v));
    derivatives.swap_full();
    result??;
    project_results(r, derivatives, inverse)
}

/// `rnea_derivatives[_with_forces]` and `coriolis_derivatives` on a coupled model: `body` (the
/// caller's full-tree passes, writing ∂τ/∂q, ∂τ/∂q̇, τ and M) at q_full and `G x` of `vectors`
/// (q̇, q̈; an empty q̈ for the Coriolis derivatives), then the projections.
pub(super) fn inverse_dynamics<'w>(
    model: &Model,
    r: &Reduction,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    q: &[f64],
    vectors: [&[f64]; 2],
    body: impl FnOnce(&mut Data, &mut Derivatives, &[f64], [&[f64]; 2]),
) -> Result<InverseDynamicsDerivatives<'w>, AlgorithmError> {
    on_full_tree(model, r, data, derivatives, q, vectors, true, |data, d, q, v| {
        data.reserve_mass_matrix()?;
        d.reserve_inverse(model.nv_full())?;
        body(data, d, q, v);
        Ok(())
    })?;
    Ok(InverseDynamicsDerivatives { dtau_dq: &derivatives.dtau_dq, dtau_dqd: &derivatives.dtau_dqd })
}

/// `gravity_derivatives` on a coupled model: `body` (the full tree's ∂g/∂q) and its projection.
pub(super) fn gravity<'w>(
    model: &Model,
    r: &Reduction,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    q: &[f64],
    body: impl FnOnce(&mut Data, &mut Derivatives, &[f64]),
) -> Result<&'w nalgebra::DMatrix<f64>, AlgorithmError> {
    on_full_tree(model, r, data, derivatives, q, [&[], &[]], false, |data, d, q, _| {
        reserve_square(&mut d.dg_dq, model.nv_full(), "∂g/∂q")?;
        body(data, d, q);
        Ok(())
    })?;
    Ok(&derivatives.dg_dq)
}

/// The full tree's inverse-dynamics derivatives at (q, q̇, q̈) with external forces and friction
/// (the caller's passes, for [`forward_dynamics`]).
pub(super) type FullTreeDerivatives =
    fn(&Model, &mut Data, &mut Derivatives, (&[f64], &[f64], &[f64]), Option<&[Force]>, Friction);

/// `aba_derivatives[_with_forces]` on a coupled model: q̈ by the reduced forward dynamics, the
/// reduced inverse-dynamics derivatives at (q, q̇, q̈) (`full_tree`'s, projected), then
/// `∂q̈/∂x = −M⁻¹ ∂τ/∂x`, `∂q̈/∂τ = M⁻¹`.
#[allow(clippy::too_many_arguments)]
pub(super) fn forward_dynamics<'w>(
    model: &Model,
    r: &Reduction,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    (q, qd, tau): (&[f64], &[f64], &[f64]),
    fext: Option<&[Force]>,
    friction: Friction,
    full_tree: FullTreeDerivatives,
) -> Result<ForwardDynamicsDerivatives<'w>, AlgorithmError> {
    match fext {
        None => crate::aba(model, data, q, qd, tau, friction)?,
        Some(f) => crate::aba_with_forces(model, data, q, qd, tau, f, friction)?,
    };
    let qdd = std::mem::take(&mut data.qdd);
    let body = |data: &mut Data, d: &mut Derivatives, q: &[f64], [qd, qdd]: [&[f64]; 2]| {
        full_tree(model, data, d, (q, qd, qdd), fext, friction)
    };
    let derivs = inverse_dynamics(model, r, data, derivatives, q, [qd, qdd.as_slice()], body);
    data.qdd = qdd;
    derivs?;
    let d = derivatives;
    d.reserve_forward(r.nv)?;
    coupled::reduced_mass_inverse(model, data, &mut d.minv)?;
    neg_product(&d.minv, &d.dtau_dq, &mut d.dqdd_dq);
    neg_product(&d.minv, &d.dtau_dqd, &mut d.dqdd_dqd);
    Ok(ForwardDynamicsDerivatives { dqdd_dq: &d.dqdd_dq, dqdd_dqd: &d.dqdd_dqd, minv: &d.minv })
}
