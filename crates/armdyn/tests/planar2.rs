//! The textbook two-link planar arm: closed-form M, C, g and P over random states and parameters.

use armdyn::{coriolis, crba, gravity, potential_energy, Data};

mod common;

#[test]
fn planar2_matches_closed_form() {
    for (case, model) in common::planar2::cases(7, 200) {
        let mut data = Data::new(&model);
        let (q, qd) = (case.q, case.qd);
        let m = crba(&model, &mut data, &q).unwrap().clone();
        let c = coriolis(&model, &mut data, &q, &qd).unwrap().clone();
        let gv = gravity(&model, &mut data, &q).unwrap().clone();
        let p = potential_energy(&model, &mut data, &q).unwrap();
        case.assert_closed_forms(&m, &c, &gv, p);
    }
}
