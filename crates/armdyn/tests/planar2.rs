//! The textbook two-link planar arm: closed-form M, C, g and P over random states and parameters.

use armdyn::builtin::{planar2, PlanarParams};
use armdyn::{coriolis, crba, gravity, potential_energy, Data};

mod common;
use common::Rng;

#[test]
fn planar2_matches_closed_form() {
    let mut rng = Rng::new(7);
    for _ in 0..200 {
        let (m1, m2) = (rng.uniform(0.1, 5.0), rng.uniform(0.1, 5.0));
        let (l1, l2) = (rng.uniform(0.1, 2.0), rng.uniform(0.1, 2.0));
        let (i1, i2) = (rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.5));
        let g = rng.uniform(0.0, 20.0);
        let params = PlanarParams {
            masses: vec![m1, m2],
            lengths: vec![l1, l2],
            inertias: vec![i1, i2],
            damping: vec![0.0; 2],
            coulomb: vec![0.0; 2],
            g,
        };
        let model = planar2(&params).unwrap();
        let mut data = Data::new(&model);
        let q = [rng.uniform(-3.2, 3.2), rng.uniform(-3.2, 3.2)];
        let qd = [rng.normal(), rng.normal()];
        let (c1, s1, c2, s2) = (q[0].cos(), q[0].sin(), q[1].cos(), q[1].sin());
        let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
        let m_expected = [
            [
                m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2) + i1 + i2,
                m2 * (l2 * l2 + l1 * l2 * c2) + i2,
            ],
            [m2 * (l2 * l2 + l1 * l2 * c2) + i2, m2 * l2 * l2 + i2],
        ];
        let h = m2 * l1 * l2 * s2;
        let c_expected = [[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]];
        let g_expected = [g * (m1 + m2) * l1 * c1 + g * m2 * l2 * c12, g * m2 * l2 * c12];
        let p_expected = g * (m1 + m2) * l1 * s1 + g * m2 * l2 * s12;

        let m = crba(&model, &mut data, &q).unwrap().clone();
        let c = coriolis(&model, &mut data, &q, &qd).unwrap().clone();
        let gv = gravity(&model, &mut data, &q).unwrap().clone();
        let p = potential_energy(&model, &mut data, &q).unwrap();
        for r in 0..2 {
            for k in 0..2 {
                assert!(
                    (m[(r, k)] - m_expected[r][k]).abs() < 1e-12,
                    "M[{r}][{k}] {} vs {}",
                    m[(r, k)],
                    m_expected[r][k]
                );
                assert!(
                    (c[(r, k)] - c_expected[r][k]).abs() < 1e-12,
                    "C[{r}][{k}] {} vs {}",
                    c[(r, k)],
                    c_expected[r][k]
                );
            }
            assert!((gv[r] - g_expected[r]).abs() < 1e-12, "g[{r}]");
        }
        assert!((p - p_expected).abs() < 1e-12);
    }
}
