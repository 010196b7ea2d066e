//! Payload estimation from a 10 s log at 1 kHz (issue #33: < 100 ms on one core): the Panda,
//! UR5 and Kinova carrying a 1.5 kg tool, 1 % noise on τ, ols and physical.
//!
//! ```text
//! cargo bench -p armdyn --bench payload
//! RAYON_NUM_THREADS=1 cargo bench -p armdyn --bench payload    (one core: the estimation is serial)
//! ```

use armdyn::identify::{estimate_payload, Log, Method, PayloadOptions};
use armdyn::random::SplitMix64;
use armdyn::simulate::excitation::Fourier;
use armdyn::spatial::{Mat3, Vec3};
use armdyn::{load_model, rnea, Data, Friction};
use criterion::{criterion_group, criterion_main, Criterion};

fn log(arm: &str, frame: &str) -> (armdyn::Model, Log) {
    let model = load_model(arm).unwrap();
    let tool = Mat3::from_diagonal(&Vec3::new(4e-3, 5e-3, 3e-3));
    let real = model.clone().with_payload(frame, 1.5, Vec3::new(0.04, -0.03, 0.08), tool).unwrap();
    let excitation = Fourier::new(&model, 5, 0.1, 1);
    let n = model.nv();
    let mut data = Data::new(&real);
    let mut rng = SplitMix64::new(2);
    let mut log = Log { t: vec![], q: vec![], qd: vec![], qdd: vec![], tau: vec![], notes: vec![] };
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..=10_000 {
        let t = k as f64 * 1e-3;
        excitation.eval(t, &mut q, &mut qd, &mut qdd);
        let tau = rnea(&real, &mut data, &q, &qd, &qdd, Friction::Full).unwrap();
        log.t.push(t);
        log.q.push(q.clone());
        log.qd.push(qd.clone());
        log.qdd.push(qdd.clone());
        log.tau.push(tau.iter().map(|x| x * (1.0 + 0.01 * rng.normal())).collect());
    }
    (model, log)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("estimate_payload_10s_1kHz");
    group.sample_size(20);
    for (arm, frame) in [("panda", "panda_link8"), ("ur5", "tool0"), ("kinova", "j2s6s200_end_effector")] {
        let (model, log) = log(arm, frame);
        for (name, method, friction) in [
            ("ols", Method::Ols, Friction::None),
            ("physical", Method::Physical, Friction::None),
            ("physical+friction", Method::Physical, Friction::Full),
        ] {
            let options = PayloadOptions { method, friction };
            group.bench_function(format!("{arm}/{name}"), |b| {
                b.iter(|| estimate_payload(&model, &log, frame, options).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
