//! Tests of the articulated-body algorithm against the dense solve and the other routes.

use super::*;
use crate::algorithms::cholesky::{cholesky_factor, cholesky_solve_in_place};
use crate::testing::{random_model, random_state, RandomModelOptions, SplitMix64};

/// The articulated-body solve against the dense Cholesky solve of M, on random trees
/// (prismatic and fixed joints, friction and armature included) and chains.
#[test]
fn aba_solve_matches_the_dense_cholesky_solve_on_random_trees() {
    for seed in 0..20 {
        let n = 1 + (seed as usize * 7) % 23;
        let opts = if seed % 4 == 0 {
            RandomModelOptions::chain(n, seed)
        } else {
            RandomModelOptions::everything(n, seed)
        };
        let model = random_model(&opts).unwrap();
        let mut rng = SplitMix64::new(seed + 100);
        let (q, qd, _, tau) = random_state(&model, &mut rng);
        let mut data = Data::new(&model);
        data.reserve_all().unwrap();
        aba_unchecked(&model, &mut data, &q, &qd, &tau).unwrap();
        let mut x: Vec<f64> = (0..n).map(|k| tau[k] - 0.5 * k as f64).collect();
        let mut dense = DVector::from_column_slice(&x);
        aba_solve_in_place(&model, &mut data, &mut x);
        crate::algorithms::crba::crba_unchecked(&model, &mut data, &q);
        cholesky_factor(&model, &mut data).unwrap();
        cholesky_solve_in_place(&data, &mut dense);
        assert_close_scaled(&x, &dense, 1e-9, seed, "k");
    }
}

/// Asserts `|got_k − want_k| ≤ tol · max(|want|∞, 1)` for every k, the message naming the
/// seed and the entry (`"seed {seed}, {entry} {k}: {got_k} vs {want_k}"`).
fn assert_close_scaled(got: &[f64], want: &DVector<f64>, tol: f64, seed: u64, entry: &str) {
    let scale = want.amax().max(1.0);
    for k in 0..want.len() {
        assert!(
            (got[k] - want[k]).abs() <= tol * scale,
            "seed {seed}, {entry} {k}: {} vs {}",
            got[k],
            want[k]
        );
    }
}

fn random_tree_or_chain(seed: u64) -> Model {
    let n = 1 + (seed as usize * 5) % 17;
    let opts = if seed.is_multiple_of(3) {
        RandomModelOptions::chain(n, seed)
    } else {
        RandomModelOptions::everything(n, seed)
    };
    random_model(&opts).unwrap()
}

/// Hybrid dynamics satisfies the equation of motion with the prescribed q̈ and the given τ
/// where each was given: `M q̈ + C q̇ + g = τ` for the vectors it returns (RNEA of its q̈ is
/// its τ), on random chains and trees with armature, every subset of joints prescribed.
#[test]
fn hybrid_dynamics_satisfies_the_equation_of_motion_on_random_trees() {
    for seed in 0..30 {
        let model = random_tree_or_chain(seed);
        let n = model.nv_full();
        let mut rng = SplitMix64::new(seed + 7);
        let (q, qd, qdd_given, tau_given) = random_state(&model, &mut rng);
        let prescribed: Vec<bool> = (0..n).map(|_| rng.next_f64() < 0.4).collect();
        let mut data = Data::new(&model);
        let (qdd, tau) =
            hybrid_dynamics(&model, &mut data, &q, &qd, &qdd_given, &tau_given, &prescribed).unwrap();
        let (qdd, tau) = (qdd.clone(), tau.clone());
        for k in 0..n {
            if prescribed[k] {
                assert_eq!(qdd[k], qdd_given[k], "seed {seed}: prescribed q̈_{k} kept");
            } else {
                assert_eq!(tau[k], tau_given[k], "seed {seed}: given τ_{k} kept");
            }
        }
        let back = crate::rnea(&model, &mut data, &q, &qd, qdd.as_slice(), Friction::None).unwrap();
        assert_close_scaled(back.as_slice(), &tau, 1e-10, seed, "joint");
    }
}

/// Nothing prescribed is ABA bit for bit; everything prescribed is RNEA.
#[test]
fn hybrid_dynamics_spans_aba_and_rnea() {
    for seed in 0..20 {
        let model = random_tree_or_chain(seed);
        let n = model.nv_full();
        let mut rng = SplitMix64::new(seed + 11);
        let (q, qd, qdd, tau) = random_state(&model, &mut rng);
        let mut data = Data::new(&model);
        let free =
            hybrid_dynamics(&model, &mut data, &q, &qd, &qdd, &tau, &vec![false; n]).unwrap().0.clone();
        let plain = aba(&model, &mut data, &q, &qd, &tau, Friction::None).unwrap().clone();
        assert_eq!(free, plain, "seed {seed}");
        let (_, held) = hybrid_dynamics(&model, &mut data, &q, &qd, &qdd, &tau, &vec![true; n]).unwrap();
        let held = held.clone();
        let id = crate::rnea(&model, &mut data, &q, &qd, &qdd, Friction::None).unwrap();
        assert_close_scaled(held.as_slice(), id, 1e-10, seed, "joint");
    }
}

/// The lengths and values of the arguments are checked, naming the argument.
#[test]
fn hybrid_dynamics_checks_its_arguments() {
    let model = random_model(&RandomModelOptions::chain(3, 1)).unwrap();
    let mut data = Data::new(&model);
    let z = [0.0; 3];
    let err = hybrid_dynamics(&model, &mut data, &z, &z, &z, &z, &[true]).unwrap_err();
    assert!(matches!(err, AlgorithmError::Dimension { arg: "prescribed", expected: 3, got: 1 }), "{err}");
    let err = hybrid_dynamics(&model, &mut data, &z, &z, &[0.0, f64::NAN, 0.0], &z, &[false; 3]).unwrap_err();
    assert!(matches!(err, AlgorithmError::NonFinite { arg: "qdd", index: 1, .. }), "{err}");
}
