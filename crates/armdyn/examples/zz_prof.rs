use armdyn::batch::kernel::{fill, ForwardDynamics, GravityTorque, InverseDynamics, MassMatrix, Path};
use armdyn::Friction;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let robot = &args[1];
    let alg = &args[2];
    let path = if args[3] == "lanes" { Path::Lanes } else { Path::Scalar };
    let reps: usize = args[4].parse().unwrap();
    let model = armdyn::load_model(robot).unwrap();
    let nv = model.nv();
    let n: usize = std::env::var("N").map(|v| v.parse().unwrap()).unwrap_or(4096);
    let mut rng = armdyn::random::SplitMix64::new(1);
    let mut q = vec![0.0; n * nv];
    let mut qd = vec![0.0; n * nv];
    let mut qdd = vec![0.0; n * nv];
    for k in 0..n {
        let (a, b, c, _) = armdyn::random::random_state(&model, &mut rng);
        q[k * nv..(k + 1) * nv].copy_from_slice(&a);
        qd[k * nv..(k + 1) * nv].copy_from_slice(&b);
        qdd[k * nv..(k + 1) * nv].copy_from_slice(&c);
    }
    let run = |path: Path| {
        let t = std::time::Instant::now();
        match alg.as_str() {
            "crba" => {
                let mut out = vec![0.0; n * nv * nv];
                for _ in 0..reps {
                    fill(&model, &MassMatrix, &[&q], &mut out, path).unwrap();
                }
            }
            "gravity" => {
                let mut out = vec![0.0; n * nv];
                for _ in 0..reps {
                    fill(&model, &GravityTorque, &[&q], &mut out, path).unwrap();
                }
            }
            "rnea" => {
                let mut out = vec![0.0; n * nv];
                for _ in 0..reps {
                    fill(&model, &InverseDynamics(Friction::None), &[&q, &qd, &qdd], &mut out, path).unwrap();
                }
            }
            "aba" => {
                let mut out = vec![0.0; n * nv];
                for _ in 0..reps {
                    fill(&model, &ForwardDynamics(Friction::None), &[&q, &qd, &qdd], &mut out, path).unwrap();
                }
            }
            _ => panic!(),
        }
        t.elapsed().as_nanos() as f64 / (n * reps) as f64
    };
    let _ = path;
    let (mut a, mut b) = (f64::MAX, f64::MAX);
    let only = std::env::var("ONLY").ok();
    for _ in 0..60 {
        if only.as_deref() != Some("lanes") {
            a = a.min(run(Path::Scalar));
        }
        b = b.min(run(Path::Lanes));
    }
    println!("{robot} {alg}: scalar {a:.1} lanes {b:.1} ratio {:.3}", b / a);
}
