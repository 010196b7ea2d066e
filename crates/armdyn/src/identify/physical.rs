//! Physical consistency: the pseudo-inertia test and the log-Cholesky fit (Wensing, Kim &
//! Slotine 2018; Rucker & Wensing 2022).

use crate::algorithms::regressor::{body_from_parameters, body_parameters, BODY_PARAMETERS};
use crate::model::Model;
use crate::spatial::{Inertia, Mat3};
use nalgebra::{DMatrix, DVector, Matrix4};

/// Whether a body is physically consistent: m > 0 and the pseudo-inertia
/// `J = [[½ tr(Ī) 1 − Ī, h], [hᵀ, m]]` positive definite (positive-definite inertia about the
/// centre of mass with the strict triangle inequality).
pub fn physical_check(body: &Inertia) -> std::result::Result<(), String> {
    if body.mass.is_nan() || body.mass <= 0.0 {
        return Err(format!("mass {} is not positive", body.mass));
    }
    match pseudo_inertia(body).cholesky() {
        Some(_) => Ok(()),
        None => Err(
            "its inertia is not positive definite about the centre of mass or breaks the triangle inequality"
                .into(),
        ),
    }
}

fn pseudo_inertia(body: &Inertia) -> Matrix4<f64> {
    let sigma = Mat3::identity() * (0.5 * body.i_o.trace()) - body.i_o;
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
    for a in 0..3 {
        j[(a, 3)] = body.h[a];
        j[(3, a)] = body.h[a];
    }
    j[(3, 3)] = body.mass;
    j
}

fn body_of_pseudo_inertia(j: &Matrix4<f64>) -> Inertia {
    let sigma: Mat3 = j.fixed_view::<3, 3>(0, 0).into_owned();
    let i_o = Mat3::identity() * sigma.trace() - sigma;
    Inertia { mass: j[(3, 3)], h: nalgebra::Vector3::new(j[(0, 3)], j[(1, 3)], j[(2, 3)]), i_o }
}

/// log-Cholesky coordinates θ (10) of a pseudo-inertia J = L Lᵀ: the logs of L's diagonal, then
/// its strictly lower entries.
fn theta_of(j: &Matrix4<f64>) -> [f64; 10] {
    let l = j.cholesky().map(|c| c.l()).unwrap_or_else(Matrix4::identity);
    [
        l[(0, 0)].ln(),
        l[(1, 1)].ln(),
        l[(2, 2)].ln(),
        l[(3, 3)].ln(),
        l[(1, 0)],
        l[(2, 0)],
        l[(2, 1)],
        l[(3, 0)],
        l[(3, 1)],
        l[(3, 2)],
    ]
}

fn pseudo_of(t: &[f64]) -> Matrix4<f64> {
    let mut l = Matrix4::zeros();
    for a in 0..4 {
        l[(a, a)] = t[a].exp();
    }
    (l[(1, 0)], l[(2, 0)], l[(2, 1)], l[(3, 0)], l[(3, 1)], l[(3, 2)]) = (t[4], t[5], t[6], t[7], t[8], t[9]);
    l * l.transpose()
}

/// The physically consistent parameter set closest to the data: Levenberg–Marquardt on
///
/// ```text
/// ‖Y p(θ) − τ‖² + ρ² ‖θ − θ₀‖²,   body j: π_j = π(J_j),  J_j = L_j L_jᵀ with L_j = log-Cholesky(θ_j)
///                                 friction and armature: p_k = θ_k² ≥ 0
/// ```
///
/// θ₀ the coordinates of the catalogue (each pseudo-inertia nudged to be positive definite) and ρ
/// small (1e-6 of the data term's scale): the data decides every identifiable combination, and
/// the unidentifiable rest stays near the catalogue in the log-Cholesky coordinates, which keeps
/// every body away from the boundary of physical consistency (a log-barrier-like distance;
/// Rucker & Wensing 2022). Started at the least-squares set with its non-physical bodies
/// replaced by the catalogue's.
pub(super) fn physical(
    model: &Model,
    w: &DMatrix<f64>,
    tau: &DVector<f64>,
    catalogue: &DVector<f64>,
    start: &DVector<f64>,
    warnings: &mut Vec<String>,
) -> DVector<f64> {
    let n = model.nv();
    let p_len = catalogue.len();
    let nb = BODY_PARAMETERS * n;
    // the data term through a QR factorisation: ‖W p − τ‖² = ‖R p − Qᵀτ‖² + const
    let qr = w.clone().qr();
    let (r, qt_tau) = (qr.r(), qr.q().transpose() * tau);
    let rho = 1e-6 * qt_tau.norm().max(1e-300);
    let params_of = |theta: &[f64]| -> DVector<f64> {
        let mut p = DVector::zeros(p_len);
        for j in 0..n {
            let range = BODY_PARAMETERS * j..BODY_PARAMETERS * (j + 1);
            let body = body_of_pseudo_inertia(&pseudo_of(&theta[range.clone()]));
            p.rows_mut(range.start, BODY_PARAMETERS).copy_from_slice(&body_parameters(&body));
        }
        for k in nb..p_len {
            p[k] = theta[k] * theta[k];
        }
        p
    };
    // θ of a parameter set: each pseudo-inertia with its eigenvalues clamped to ≥ 1e-6 of the
    // largest (a body that is not physical is replaced by `fallback`'s)
    let theta_of_set = |p: &DVector<f64>, fallback: &DVector<f64>| -> Vec<f64> {
        let mut theta = vec![0.0; p_len];
        for j in 0..n {
            let range = BODY_PARAMETERS * j..BODY_PARAMETERS * (j + 1);
            let mut body = body_from_parameters(&p.as_slice()[range.clone()]);
            if physical_check(&body).is_err() {
                body = body_from_parameters(&fallback.as_slice()[range.clone()]);
            }
            let e = pseudo_inertia(&body).symmetric_eigen();
            let floor = 1e-6 * e.eigenvalues.amax().max(1e-9);
            let clamped = e.eigenvalues.map(|x| x.max(floor));
            let pj = e.eigenvectors * Matrix4::from_diagonal(&clamped) * e.eigenvectors.transpose();
            theta[range].copy_from_slice(&theta_of(&pj));
        }
        for k in nb..p_len {
            theta[k] = p[k].max(0.0).sqrt().max(1e-3);
        }
        theta
    };
    let theta0 = theta_of_set(catalogue, catalogue);
    let residual = |theta: &[f64], p: &DVector<f64>| -> DVector<f64> {
        let data = &r * p - &qt_tau;
        let mut out = DVector::zeros(data.len() + p_len);
        out.rows_mut(0, data.len()).copy_from(&data);
        for k in 0..p_len {
            out[data.len() + k] = rho * (theta[k] - theta0[k]);
        }
        out
    };
    let mut theta = theta_of_set(start, catalogue);
    let mut p = params_of(&theta);
    let mut res = residual(&theta, &p);
    let mut cost = res.norm_squared();
    let mut lambda = 1e-3;
    for _ in 0..500 {
        // Jacobian: R ∂p/∂θ (central differences of the cheap map p(θ)) over ρ 1
        let mut jac = DMatrix::zeros(res.len(), p_len);
        for k in 0..p_len {
            let h = 1e-6 * theta[k].abs().max(1.0);
            let (mut up, mut down) = (theta.clone(), theta.clone());
            up[k] += h;
            down[k] -= h;
            let dp = (params_of(&up) - params_of(&down)) / (2.0 * h);
            jac.view_mut((0, k), (r.nrows(), 1)).copy_from(&(&r * &dp));
            jac[(r.nrows() + k, k)] = rho;
        }
        let jtj = jac.transpose() * &jac;
        let jtr = jac.transpose() * &res;
        let mut improved = false;
        for _ in 0..20 {
            let mut a = jtj.clone();
            for k in 0..p_len {
                a[(k, k)] += lambda * jtj[(k, k)];
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&(-&jtr))) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = theta.iter().zip(step.iter()).map(|(t, s)| t + s).collect();
            let p_trial = params_of(&trial);
            let res_trial = residual(&trial, &p_trial);
            let c = res_trial.norm_squared();
            if c.is_finite() && c < cost {
                let gain = (cost - c) / cost.max(1e-300);
                (theta, p, res, cost) = (trial, p_trial, res_trial, c);
                lambda = (lambda / 3.0).max(1e-12);
                improved = gain > 1e-12;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    for j in 0..n {
        let body = body_from_parameters(&p.as_slice()[BODY_PARAMETERS * j..BODY_PARAMETERS * (j + 1)]);
        if let Err(why) = physical_check(&body) {
            warnings.push(format!("body of joint '{}': {why}", model.joints()[j].name));
        }
    }
    p
}
