//! The physically consistent fit is the constrained optimum of the least-squares problem
//! (issue #33): when the truth is physical its residual is within 10 % of the unconstrained
//! least squares', also with noisy torques and short logs, and every body it returns is
//! physically consistent.

mod log_support;

use armdyn::algorithms::regressor::body_from_parameters;
use armdyn::identify::{self, physical_check, Columns, Method};
use armdyn::simulate::excitation::Fourier;
use armdyn::*;
use log_support::record;

#[test]
fn the_physical_fit_has_the_least_squares_residual_when_the_truth_is_physical() {
    let columns = Columns::from_friction(Friction::Full);
    for (arm, seed, duration, noise) in
        [("ur5", 3, 30.0, 0.01), ("ur5", 4, 5.0, 0.05), ("panda", 6, 10.0, 0.02), ("kinova", 2, 10.0, 0.01)]
    {
        let catalogue = load_model(arm).unwrap();
        let real = armdyn::random::perturbed_model(&catalogue, seed).unwrap();
        let log = record(&real, &Fourier::new(&catalogue, 5, 0.1, seed), duration, 0.01, noise, seed);
        let ols = identify::identify(&catalogue, &log, columns, Method::Ols).unwrap();
        let physical = identify::identify(&catalogue, &log, columns, Method::Physical).unwrap();
        let fit = physical.physical.as_ref().unwrap();
        println!(
            "{arm} (seed {seed}, {duration} s, noise {noise}): relative residual ols {:.4e}, physical {:.4e}; {fit:?}",
            ols.fit.relative_error, physical.fit.relative_error
        );
        assert!(physical.fit.relative_error <= 1.1 * ols.fit.relative_error, "{arm}: {fit:?}");
        assert!(fit.rms <= 1.1 * fit.least_squares_rms, "{arm}: {fit:?}");
        for j in 0..catalogue.nv() {
            let body = body_from_parameters(&physical.parameters.as_slice()[10 * j..10 * (j + 1)]);
            assert!(physical_check(&body).is_ok(), "{arm} body {j}: {body:?}");
        }
        assert!(physical.parameters.as_slice()[10 * catalogue.nv()..].iter().all(|&c| c > 0.0));
        assert!(identify::model_with_parameters(&catalogue, columns, &physical.parameters).is_ok());
    }
}
