//! Every term of the equation of motion in one pass (Pinocchio's `computeAllTerms`).

use crate::data::Data;
use crate::error::{AlgorithmError, Result};
use crate::model::Model;
use crate::scalar::{lift3, Real};

use super::coriolis::coriolis_unchecked;
use super::coupled::{self, Out};

/// Computes M(q), C(q, q̇), g(q), the bias `C q̇ + g`, and the kinetic and potential energies
/// in one world-frame pass, for callers that want them all (the batch API, `armdyn eval`).
///
/// ```text
/// forward, backward:  M, C and the world composite inertias I^c_i = (m^c_i, h^c_i, Ī^c_i)
///                     (the passes of coriolis)
/// g_i  = −S_i · (h^c_i × g ; m^c_i g)            (world S_i; = ∂P/∂q_i)
/// bias = C q̇ + g,   T = ½ q̇ᵀ M q̇
/// P    = −g · Σ_{roots r} h^c_r                   (= −Σ_k m_k gᵀ c_k)
/// ```
/// Stored in `data.mass_matrix`, `data.coriolis`, `data.gravity_torque`, `data.bias`,
/// `data.kinetic_energy` and `data.potential_energy`; allocates nothing after the first call. Agrees with the separate
/// functions to rounding (tested).
///
/// # Errors
/// `q`, `qd` of the wrong length or not finite.
pub fn all_terms<S: Real>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
) -> Result<(), AlgorithmError> {
    model.check_state(q, &[("qd", qd)])?;
    let outs = [Out::Mass, Out::Coriolis, Out::Gravity, Out::Bias];
    coupled::run(model, data, q, [qd], &outs, |data, q, [qd]| {
        data.reserve_mass_matrix()?;
        data.reserve_coriolis()?;
        all_terms_unchecked(model, data, q, qd);
        Ok(())
    })?
}

/// [`all_terms`]'s pass, inputs checked and M, C reserved.
fn all_terms_unchecked<S: Real>(model: &Model, data: &mut Data<S>, q: &[S], qd: &[S]) {
    let n = model.nv_full();
    coriolis_unchecked(model, data, q, qd);
    let g = lift3::<S>(&model.gravity());
    let mut potential = S::zero();
    for i in 0..n {
        let ic = &data.o_i_c[i];
        let s = &data.o_s[i];
        // the gravity wrench on the subtree, (h^c × g ; m^c g), against the world S_i
        data.gravity_torque[i] = -(s.w.dot(&ic.h.cross(&g)) + s.v.dot(&(g * ic.mass)));
        if model.parent[i].is_none() {
            potential -= g.dot(&ic.h);
        }
    }
    let mut twice_kinetic = S::zero();
    for i in 0..n {
        // bias_i = Σ_j C_ij q̇_j + g_i,  2T = Σ_i q̇_i Σ_j M_ij q̇_j
        let (mut b, mut mqd) = (data.gravity_torque[i], S::zero());
        for j in 0..n {
            b += data.coriolis[(i, j)] * qd[j];
            mqd += data.mass_matrix[(i, j)] * qd[j];
        }
        data.bias[i] = b;
        twice_kinetic += qd[i] * mqd;
    }
    data.kinetic_energy = S::from_f64(0.5) * twice_kinetic;
    data.potential_energy = potential;
}

#[cfg(test)]
mod tests {
    use crate::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
    use crate::*;

    #[test]
    fn all_terms_agree_with_the_separate_algorithms() {
        for seed in 0..8 {
            let model = random_model(&RandomModelOptions::everything(10, seed)).unwrap();
            let (q, qd, ..) = random_state(&model, &mut SplitMix64::new(seed));
            let mut a = Data::new(&model);
            super::all_terms(&model, &mut a, &q, &qd).unwrap();
            let mut b = Data::new(&model);
            let close = |x: &nalgebra::DMatrix<f64>, y: &nalgebra::DMatrix<f64>, what: &str| {
                let err = (x - y).abs().max();
                assert!(err <= 1e-12 * (1.0 + y.abs().max()), "seed {seed}: {what} off by {err:e}");
            };
            let m = crba(&model, &mut b, &q).unwrap().clone();
            close(&a.mass_matrix, &m, "M");
            let c = coriolis(&model, &mut b, &q, &qd).unwrap().clone();
            close(&a.coriolis, &c, "C");
            let g = gravity(&model, &mut b, &q).unwrap().clone();
            let col =
                |v: &nalgebra::DVector<f64>| nalgebra::DMatrix::from_column_slice(v.len(), 1, v.as_slice());
            close(&col(&a.gravity_torque), &col(&g), "g");
            let bias = bias(&model, &mut b, &q, &qd).unwrap().clone();
            close(&col(&a.bias), &col(&bias), "bias");
            let t = kinetic_energy(&model, &mut b, &q, &qd).unwrap();
            let p = potential_energy(&model, &mut b, &q).unwrap();
            assert!((a.kinetic_energy - t).abs() <= 1e-12 * (1.0 + t.abs()), "seed {seed}: T");
            assert!((a.potential_energy - p).abs() <= 1e-12 * (1.0 + p.abs()), "seed {seed}: P");
        }
    }
}
