//! The textbook two-link planar arm: closed-form M, C, g and P over random states and parameters.

use armdyn::builtin::planar2;
use armdyn::{coriolis, crba, gravity, potential_energy, Data};

mod common;
use common::{tol, Rng};

#[test]
fn planar2_matches_closed_form() {
    let mut rng = Rng::new(7);
    for _ in 0..200 {
        let case = common::planar2::random_case(&mut rng);
        let model = planar2(&case.params).unwrap();
        let mut data = Data::new(&model);
        let (q, qd) = (case.q, case.qd);
        let (m_expected, c_expected, g_expected, p_expected) = (case.m, case.c, case.g, case.p);

        let m = crba(&model, &mut data, &q).unwrap().clone();
        let c = coriolis(&model, &mut data, &q, &qd).unwrap().clone();
        let gv = gravity(&model, &mut data, &q).unwrap().clone();
        let p = potential_energy(&model, &mut data, &q).unwrap();
        for r in 0..2 {
            for k in 0..2 {
                assert!(
                    (m[(r, k)] - m_expected[r][k]).abs() < tol::CLOSED_FORM,
                    "M[{r}][{k}] {} vs {}",
                    m[(r, k)],
                    m_expected[r][k]
                );
                assert!(
                    (c[(r, k)] - c_expected[r][k]).abs() < tol::CLOSED_FORM,
                    "C[{r}][{k}] {} vs {}",
                    c[(r, k)],
                    c_expected[r][k]
                );
            }
            assert!((gv[r] - g_expected[r]).abs() < tol::CLOSED_FORM, "g[{r}]");
        }
        assert!((p - p_expected).abs() < tol::CLOSED_FORM);
    }
}
