//! Shared by `tests/lanes.rs` and `tests/task_space_lanes.rs`: random states as batch arrays, and
//! one batch kernel on the f64 path, the lane path and the parallel lane path, bit for bit.

use armdyn::batch::kernel::{fill, par_fill, Kernel, Path};
use armdyn::testing::{random_state, SplitMix64};
use armdyn::Model;

/// `n` random states (q, q̇, q̈, τ) as row-major arrays: N × nq for q, N × nv for the others.
pub fn states(model: &Model, n: usize, seed: u64) -> [Vec<f64>; 4] {
    let mut rng = SplitMix64::new(seed);
    let mut out: [Vec<f64>; 4] = Default::default();
    for _ in 0..n {
        let (q, qd, qdd, tau) = random_state(model, &mut rng);
        for (o, v) in out.iter_mut().zip([q, qd, qdd, tau]) {
            o.extend(v);
        }
    }
    out
}

/// The rows of state `k` in each of the row-major N × `nv` batch arrays `arrays`.
pub fn state<const N: usize>(arrays: [&[f64]; N], k: usize, nv: usize) -> [&[f64]; N] {
    arrays.map(|a| &a[k * nv..(k + 1) * nv])
}

/// State `k`'s q (nq wide) and its rows of the N × nv arrays `others`.
#[allow(dead_code)]
pub fn state_q<'a, const N: usize>(
    model: &Model,
    q: &'a [f64],
    others: [&'a [f64]; N],
    k: usize,
) -> (&'a [f64], [&'a [f64]; N]) {
    let (nq, nv) = (model.nq(), model.nv());
    (&q[k * nq..(k + 1) * nq], others.map(|a| &a[k * nv..(k + 1) * nv]))
}

/// solo12 and b1-z1 on a free-flyer root (`tests/data/pinocchio-floating`), as
/// `tests/floating_reference.rs` loads them.
#[allow(dead_code)]
pub fn floating_bases() -> Vec<Model> {
    let dir =
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio-floating/urdf"));
    let options = armdyn::loaders::urdf::LoadOptions {
        root: armdyn::model::JointKind::FreeFlyer,
        allow_triangle_violation: true,
        ..Default::default()
    };
    ["solo12.urdf", "b1-z1.urdf"]
        .iter()
        .map(|f| {
            armdyn::loaders::urdf::from_file_with(dir.join(f), &options)
                .unwrap_or_else(|e| panic!("{f}: {e}"))
        })
        .collect()
}

/// Runs `kernel` on `n` states of `inputs` on the f64 path, the lane path and the parallel lane
/// path (each output filled with other junk first); asserts equal bits and returns the f64
/// result.
pub fn check_bits<K: Kernel>(model: &Model, kernel: &K, inputs: &[&[f64]], n: usize, what: &str) -> Vec<f64> {
    let w = kernel.width(model);
    let (mut scalar, mut lanes, mut par) = (vec![0.0; n * w], vec![1.0; n * w], vec![2.0; n * w]);
    fill(model, kernel, inputs, &mut scalar, Path::Scalar)
        .unwrap_or_else(|(k, e)| panic!("{what}, state {k}: {e}"));
    fill(model, kernel, inputs, &mut lanes, Path::Lanes).unwrap();
    par_fill(model, kernel, inputs, &mut par, Path::Lanes).unwrap();
    for (i, ((s, l), p)) in scalar.iter().zip(&lanes).zip(&par).enumerate() {
        assert_eq!(
            s.to_bits(),
            l.to_bits(),
            "{what} on {}: state {}, entry {}: {s:e} vs {l:e}",
            model.name,
            i / w,
            i % w
        );
        assert_eq!(l.to_bits(), p.to_bits(), "{what} on {}: par_fill differs at {i}", model.name);
    }
    scalar
}
