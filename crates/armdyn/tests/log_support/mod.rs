//! A recorded identification log for the tests of identification, the physical fit and payloads:
//! what a "real" arm's joint-torque sensors would give along an excitation.

use armdyn::identify::Log;
use armdyn::simulate::excitation::Fourier;
use armdyn::testing::SplitMix64;
use armdyn::{rnea, Data, Friction, Model};

/// The log of `real` along `excitation`: the torques it needs (its own inverse dynamics with
/// friction), sampled every `dt` for `duration`, with Gaussian noise of `noise` × the RMS torque
/// of each joint (seeded by `seed`; `noise = 0` leaves the torques exact).
pub fn record(real: &Model, excitation: &Fourier, duration: f64, dt: f64, noise: f64, seed: u64) -> Log {
    let n = real.nv();
    let mut data = Data::new(real);
    let mut log = Log { t: vec![], q: vec![], qd: vec![], qdd: vec![], tau: vec![], notes: vec![] };
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..=(duration / dt).round() as usize {
        let t = k as f64 * dt;
        excitation.eval(t, &mut q, &mut qd, &mut qdd);
        let tau = rnea(real, &mut data, &q, &qd, &qdd, Friction::Full).unwrap();
        log.t.push(t);
        log.q.push(q.clone());
        log.qd.push(qd.clone());
        log.qdd.push(qdd.clone());
        log.tau.push(tau.as_slice().to_vec());
    }
    if noise > 0.0 {
        let mut rng = SplitMix64::new(seed);
        for j in 0..n {
            let rms = (log.tau.iter().map(|r| r[j] * r[j]).sum::<f64>() / log.tau.len() as f64).sqrt();
            for r in log.tau.iter_mut() {
                r[j] += noise * rms * rng.normal();
            }
        }
    }
    log
}
