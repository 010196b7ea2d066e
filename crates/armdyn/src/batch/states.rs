//! [`State`] records evaluated in SIMD lane groups: [`evaluate`](super::evaluate) and
//! [`evaluate_sequential`](super::evaluate_sequential) take [`LANES`] consecutive states at a
//! time through [`evaluate_state`]'s computation on [`F64x`], whenever the group's states have the
//! same fields (all with q̈ or all without, all with τ or all without) and the right lengths;
//! any other group, and a group of which any lane fails, is evaluated state by state on the f64
//! path. Each lane performs its state's f64 operations, so the results are the bits of
//! [`evaluate_state`] either way.

use nalgebra::{DMatrix, DVector};

use super::{evaluate_state, Evaluation, State};
use crate::algorithms::aba::forward_dynamics;
use crate::algorithms::all_terms::all_terms;
use crate::algorithms::rnea::{inverse_dynamics, Friction};
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::scalar::{F64x, Lanes, LANES};

/// One worker's workspaces: the lane `Data`, the f64 `Data`, the transposed inputs.
pub(super) struct Workspace {
    lanes: Data<F64x>,
    scalar: Data,
    x: [Vec<F64x>; 4],
}

impl Workspace {
    pub(super) fn new(model: &Model) -> Self {
        let v = vec![F64x::default(); model.nv()];
        Self {
            lanes: Data::with_scalar(model),
            scalar: Data::new(model),
            x: [v.clone(), v.clone(), v.clone(), v],
        }
    }
}

/// Evaluates a group of states (at most [`LANES`]) into their results, in order.
pub(super) fn evaluate_group(
    model: &Model,
    ws: &mut Workspace,
    group: &[State],
    friction: Friction,
) -> Vec<Result<Evaluation>> {
    if let Some(all) = evaluate_lanes(model, ws, group, friction) {
        return all.into_iter().map(Ok).collect();
    }
    group.iter().map(|s| evaluate_state(model, &mut ws.scalar, s, friction)).collect()
}

/// The lane form of [`evaluate_state`] on exactly [`LANES`] states of the same shape, or `None`
/// (not a full group, states of different shapes, or a lane that fails).
fn evaluate_lanes(
    model: &Model,
    ws: &mut Workspace,
    group: &[State],
    friction: Friction,
) -> Option<Vec<Evaluation>> {
    let nv = model.nv();
    let first = group.first()?;
    let (with_qdd, with_tau) = (first.qdd.is_some(), first.tau.is_some());
    let fits = |v: &[f64]| v.len() == nv;
    let same = group.iter().all(|s| {
        fits(&s.q)
            && fits(&s.qd)
            && s.qdd.as_deref().map_or(!with_qdd, |v| with_qdd && fits(v))
            && s.tau.as_deref().map_or(!with_tau, |v| with_tau && fits(v))
    });
    if group.len() != LANES || !same {
        return None;
    }
    fn field(s: &State, a: usize) -> &[f64] {
        match a {
            0 => &s.q,
            1 => &s.qd,
            2 => s.qdd.as_deref().unwrap_or_default(),
            _ => s.tau.as_deref().unwrap_or_default(),
        }
    }
    let used = [true, true, with_qdd, with_tau];
    for (a, x) in ws.x.iter_mut().enumerate().filter(|(a, _)| used[*a]) {
        for (j, lane) in x.iter_mut().enumerate() {
            *lane = Lanes::from_fn(|l| field(&group[l], a)[j]);
        }
    }
    let [q, qd, qdd, tau] = &ws.x;
    let d = &mut ws.lanes;
    all_terms(model, d, q, qd).ok()?;
    let matrix = |m: &DMatrix<F64x>, l: usize| DMatrix::from_fn(nv, nv, |i, j| m[(i, j)].0[l]);
    let vector = |v: &DVector<F64x>, l: usize| DVector::from_fn(nv, |i, _| v[i].0[l]);
    let mut out: Vec<Evaluation> = (0..LANES)
        .map(|l| Evaluation {
            mass_matrix: matrix(&d.mass_matrix, l),
            coriolis: matrix(&d.coriolis, l),
            gravity_torque: vector(&d.gravity_torque, l),
            bias: vector(&d.bias, l),
            tau: None,
            qdd: None,
            kinetic_energy: d.kinetic_energy.0[l],
            potential_energy: d.potential_energy.0[l],
        })
        .collect();
    if with_qdd {
        let t = inverse_dynamics(model, d, q, qd, qdd, friction).ok()?;
        for (l, e) in out.iter_mut().enumerate() {
            e.tau = Some(vector(t, l));
        }
    }
    if with_tau {
        let a = forward_dynamics(model, d, q, qd, tau, friction).ok()?;
        for (l, e) in out.iter_mut().enumerate() {
            e.qdd = Some(vector(a, l));
        }
    }
    Some(out)
}
