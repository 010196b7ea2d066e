//! Batch evaluation: parallel results equal sequential ones bit for bit, in input order, and
//! equal the single-state algorithms.

use armdyn::batch::kernel::{self, InverseDynamics, Kernel, MassMatrix, Path};
use armdyn::batch::{self, State};
use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::{aba, coriolis, rnea, AlgorithmError, Data, Error, Friction};

fn states(model: &armdyn::Model, n: usize, seed: u64) -> Vec<State> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|k| {
            let (q, qd, qdd, tau) = random_state(model, &mut rng);
            // Vary which optional inputs are present.
            State { q, qd, qdd: (k % 2 == 0).then_some(qdd), tau: (k % 3 != 1).then_some(tau) }
        })
        .collect()
}

#[test]
fn parallel_equals_sequential_bit_for_bit_in_order() {
    let model = random_model(&RandomModelOptions::everything(9, 7)).unwrap();
    let states = states(&model, 500, 11);
    let seq = batch::evaluate_sequential(&model, &states, Friction::Full);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let par = pool.install(|| batch::evaluate(&model, &states, Friction::Full));
    assert_eq!(seq.len(), states.len());
    assert_eq!(par, seq);
    // And each entry is the single-state evaluation of the state at the same index.
    let mut data = Data::new(&model);
    for (k, s) in states.iter().enumerate() {
        let one = batch::evaluate_state(&model, &mut data, s, Friction::Full).unwrap();
        assert_eq!(par[k].as_ref().unwrap(), &one, "state {k}");
    }
}

#[test]
fn evaluation_matches_the_algorithms() {
    let model = random_model(&RandomModelOptions::everything(6, 3)).unwrap();
    let states = states(&model, 6, 5);
    let mut data = Data::new(&model);
    for (s, e) in states.iter().zip(batch::evaluate_sequential(&model, &states, Friction::Viscous)) {
        let e = e.unwrap();
        assert_eq!(&e.coriolis, coriolis(&model, &mut data, &s.q, &s.qd).unwrap());
        assert_eq!(e.mass_matrix, data.mass_matrix);
        assert_eq!(e.tau.is_some(), s.qdd.is_some());
        assert_eq!(e.qdd.is_some(), s.tau.is_some());
        if let Some(qdd) = &s.qdd {
            let tau = rnea(&model, &mut data, &s.q, &s.qd, qdd, Friction::Viscous).unwrap();
            assert_eq!(e.tau.as_ref().unwrap(), tau);
        }
        if let Some(tau) = &s.tau {
            let qdd = aba(&model, &mut data, &s.q, &s.qd, tau, Friction::Viscous).unwrap();
            assert_eq!(e.qdd.as_ref().unwrap(), qdd);
        }
    }
}

#[test]
fn a_bad_state_fails_alone() {
    let model = armdyn::builtin::planar2(&Default::default()).unwrap();
    let mut states: Vec<State> = (0..40).map(|k| State::at_rest(vec![0.1 * k as f64, 0.2])).collect();
    states[17].qd = vec![0.0; 3];
    let results = batch::evaluate(&model, &states, Friction::Full);
    for (k, r) in results.iter().enumerate() {
        if k == 17 {
            assert_eq!(
                r.as_ref().unwrap_err(),
                &Error::Algorithm(AlgorithmError::Dimension { arg: "qd", expected: 2, got: 3 })
            );
        } else {
            assert!(r.is_ok(), "state {k}");
        }
    }
}

#[test]
fn kernel_rows_equal_single_calls_bit_for_bit() {
    let model = random_model(&RandomModelOptions::everything(7, 13)).unwrap();
    let n = model.nv();
    let states = states(&model, 300, 17);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let (q, qd): (Vec<f64>, Vec<f64>) = (
        states.iter().flat_map(|s| s.q.clone()).collect(),
        states.iter().flat_map(|s| s.qd.clone()).collect(),
    );
    let qdd = vec![0.5; states.len() * n];
    let mut out = vec![f64::NAN; states.len() * n];
    let kernel = InverseDynamics(Friction::Full);
    pool.install(|| kernel::par_fill(&model, &kernel, &[&q, &qd, &qdd], &mut out, Path::Lanes)).unwrap();
    let mut data = Data::new(&model);
    for (k, s) in states.iter().enumerate() {
        let tau = rnea(&model, &mut data, &s.q, &s.qd, &vec![0.5; n], Friction::Full).unwrap();
        assert_eq!(&out[k * n..(k + 1) * n], tau.as_slice(), "row {k}");
    }
}

#[test]
fn kernels_report_the_lowest_failing_row() {
    let model = armdyn::builtin::planar2(&Default::default()).unwrap();
    let mut q: Vec<f64> = (0..200).map(|k| 0.01 * k as f64).collect();
    for k in [29, 59, 89] {
        q[2 * k + 1] = f64::NAN;
    }
    let mut out = vec![0.0; 400];
    let r = kernel::par_fill(&model, &MassMatrix, &[&q], &mut out, Path::Lanes);
    let (row, e) = r.unwrap_err();
    assert_eq!(row, 29);
    assert!(matches!(e, Error::Algorithm(AlgorithmError::NonFinite { arg: "q", index: 1, .. })), "{e}");
    // every other row is computed: M22 = m2 L2² + I2 = 1 for planar2
    assert_eq!(out[4 * 99 + 3], 1.0, "every row is computed");
    // zero states
    assert_eq!(kernel::fill(&model, &MassMatrix, &[&[]], &mut [], Path::Lanes), Ok(()));
}

#[test]
fn a_result_that_overflows_is_an_error_of_its_state_naming_the_quantity() {
    // finite inputs too large for double precision: q̇² overflows in C q̇ (issue #32)
    let model = armdyn::load_model("ur5").unwrap();
    let n = model.nv();
    let states = 37;
    let mut qd = vec![0.3; states * n];
    for k in [21, 30] {
        qd[k * n..(k + 1) * n].fill(1e308);
    }
    let (q, qdd) = (vec![0.2; states * n], vec![0.0; states * n]);
    for path in [Path::Lanes, Path::Scalar] {
        let mut out = vec![f64::NAN; states * n];
        let kernel = InverseDynamics(Friction::None);
        let (row, e) = kernel::par_fill(&model, &kernel, &[&q, &qd, &qdd], &mut out, path).unwrap_err();
        assert_eq!((row, &e), (21, &Error::Overflow { quantity: "tau" }), "{path:?}");
        assert_eq!(e.to_string(), "tau is not finite: the inputs are too large for double precision");
        // the other states are computed, and a single state says the same
        assert!(out[..21 * n].iter().chain(&out[31 * n..]).all(|x| x.is_finite()), "{path:?}");
        let mut data = Data::new(&model);
        let mut one = vec![0.0; n];
        let x: [&[f64]; 3] = [&q[..n], &qd[21 * n..22 * n], &qdd[..n]];
        assert_eq!(
            kernel.eval_checked(&model, &mut data, &x, &mut one),
            Err(Error::Overflow { quantity: "tau" })
        );
    }
    // every term at once names the first part that overflows (C, before the bias)
    let mut out = vec![0.0; states * batch::kernel::AllTerms.width(&model)];
    let (row, e) =
        kernel::fill(&model, &batch::kernel::AllTerms, &[&q, &qd], &mut out, Path::Lanes).unwrap_err();
    assert_eq!((row, e), (21, Error::Overflow { quantity: "C" }));
}
