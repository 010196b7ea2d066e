//! Inverse dynamics of the two-link planar arm, and the same torque from its terms M, C and g.
//!
//! Run with `cargo run --release -p armdyn --example inverse_dynamics`. This is the library
//! example of README.md; keep the two identical.

use armdyn::{builtin, coriolis, gravity, rnea, Data, Friction};

fn main() -> Result<(), armdyn::Error> {
    // The textbook two-link arm (m1 = m2 = 1 kg, L1 = L2 = 1 m), or armdyn::load_model("robot.urdf").
    let model = builtin::planar2(&Default::default())?;
    let mut data = Data::new(&model); // the only allocation: reuse it for every call

    let (q, qd, qdd) = ([0.3, -0.5], [1.0, 0.2], [0.0, 1.0]);
    let tau = rnea(&model, &mut data, &q, &qd, &qdd, Friction::Full)?.clone();

    // The same torque from its terms: τ = M q̈ + C q̇ + g (planar2 has no friction by default).
    let c = coriolis(&model, &mut data, &q, &qd)?.clone(); // also fills data.mass_matrix
    let m = data.mass_matrix.clone();
    let g = gravity(&model, &mut data, &q)?.clone();
    let qd = nalgebra::DVector::from_column_slice(&qd);
    let qdd = nalgebra::DVector::from_column_slice(&qdd);
    let terms = &m * &qdd + &c * &qd + &g;
    assert!((&tau - &terms).amax() < 1e-12);
    println!("tau = {:?}", tau.as_slice()); // ≈ [30.4467, 10.1350] N·m
    Ok(())
}
