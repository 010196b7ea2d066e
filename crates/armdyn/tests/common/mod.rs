//! Shared test helpers: a seeded RNG, random models, tolerances.
#![allow(dead_code)]

/// Simulator settings of `integrator` at step `dt` without friction and without joint limits
/// (the floating-base tests' free runs).
pub fn free_run_settings(integrator: armdyn::simulate::Integrator, dt: f64) -> armdyn::simulate::Settings {
    armdyn::simulate::Settings {
        integrator,
        dt,
        friction: armdyn::Friction::None,
        joint_limits: armdyn::simulate::JointLimits::Ignore,
        ..Default::default()
    }
}

/// The library's seeded RNG (SplitMix64), shared by the tests.
#[allow(unused_imports)]
pub use armdyn::testing::SplitMix64 as Rng;

/// The vendored Pinocchio 4.1 reference data (`tests/data/pinocchio/`, provenance in its README).
pub fn reference_dir() -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio"))
}

/// A JSON file of the reference data, parsed; a missing or malformed file names itself.
pub fn read_json(path: &std::path::Path) -> serde_json::Value {
    let text =
        std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

pub mod coulomb;
pub mod json;

/// A reference vector in the model's dof order: entry `k` of `v` (the peer's order) is dof
/// `perm[k]`.
pub fn in_model_order(v: &[f64], perm: &[usize]) -> Vec<f64> {
    let mut out = vec![0.0; perm.len()];
    for (k, &dof) in perm.iter().enumerate() {
        out[dof] = v[k];
    }
    out
}

/// The URDF of a reference robot: `urdf_file` of `index.json` (`urdf/NAME.urdf`) names a file of
/// the library's embedded robots (`crates/armdyn/robots/`), the same bytes Pinocchio loaded.
pub fn reference_urdf(urdf_file: &str) -> std::path::PathBuf {
    let name = std::path::Path::new(urdf_file).file_name().expect("urdf_file names a file");
    std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/robots")).join(name)
}

fn max_abs(m: &nalgebra::DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a, x| a.max(x.abs()))
}

/// `max |a − b| ≤ rel (1 + max(|a|, |b|))`, with the culprit in the message.
pub fn assert_close_mat(a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>, rel: f64, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes differ");
    let scale = 1.0 + max_abs(a).max(max_abs(b));
    let err = max_abs(&(a - b));
    assert!(err <= rel * scale, "{what}: max difference {err:e} (scale {scale:e})\n{a}\n{b}");
}

/// [`assert_close_mat`] of two vectors (as columns).
pub fn assert_close_vec(a: &nalgebra::DVector<f64>, b: &nalgebra::DVector<f64>, rel: f64, what: &str) {
    let col = |v: &nalgebra::DVector<f64>| nalgebra::DMatrix::from_column_slice(v.len(), 1, v.as_slice());
    assert_close_mat(&col(a), &col(b), rel, what);
}

/// Frame `frame_a` of `a` and frame `frame_b` of `b` have one world placement at `q` (rotation
/// and translation to 1e-12): two descriptions of one arm. Allocates.
pub fn assert_same_placement(a: &armdyn::Model, frame_a: &str, b: &armdyn::Model, frame_b: &str, q: &[f64]) {
    let (mut da, mut db) = (armdyn::Data::new(a), armdyn::Data::new(b));
    armdyn::forward_kinematics(a, &mut da, q).unwrap();
    armdyn::forward_kinematics(b, &mut db, q).unwrap();
    let pa = armdyn::placement_by_name(a, &da, frame_a).unwrap();
    let pb = armdyn::placement_by_name(b, &db, frame_b).unwrap();
    assert!(
        (pa.trans - pb.trans).norm() < 1e-12 && (pa.rot - pb.rot).norm() < 1e-12,
        "{frame_a} of {} vs {frame_b} of {} at q = {q:?}",
        a.name,
        b.name
    );
}

/// The two points `x ± h dx` of a central difference along `dx`: (`x + h dx`, `x − h dx`).
pub fn central_points(x: &[f64], dx: &[f64], h: f64) -> (Vec<f64>, Vec<f64>) {
    let xp = x.iter().zip(dx).map(|(a, b)| a + h * b).collect();
    let xm = x.iter().zip(dx).map(|(a, b)| a - h * b).collect();
    (xp, xm)
}

/// The gradient of `f` at `x` by central differences with step `h`: entry k is
/// `(f(x + h e_k) − f(x − h e_k)) / 2h`.
pub fn central_gradient(x: &[f64], h: f64, mut f: impl FnMut(&[f64]) -> f64) -> nalgebra::DVector<f64> {
    nalgebra::DVector::from_fn(x.len(), |k, _| {
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[k] += h;
        xm[k] -= h;
        (f(&xp) - f(&xm)) / (2.0 * h)
    })
}

/// A random state `(q, q̇, q̈, τ)` of [`armdyn::testing::random_state`].
pub type State = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// Runs `check` on `count` random states of each of `models`, drawn for every model afresh from
/// `Rng::new(seed)`, with one workspace per model reused from state to state.
pub fn for_random_states(
    models: &[armdyn::Model],
    seed: u64,
    count: usize,
    mut check: impl FnMut(&armdyn::Model, &mut armdyn::Data, State),
) {
    for model in models {
        let mut data = armdyn::Data::new(model);
        let mut rng = Rng::new(seed);
        for _ in 0..count {
            check(model, &mut data, armdyn::testing::random_state(model, &mut rng));
        }
    }
}

/// solo12 half a metre above the ground (q₀) with constant torques that drive its legs into
/// their limits (τ: 0 on the free-flyer, 0.5, 0.4, 0.3 N·m on each leg's three joints).
pub fn solo12_dropped_into_its_limits() -> (armdyn::Model, Vec<f64>, Vec<f64>) {
    let model = armdyn::load_model("solo12").unwrap();
    let mut q0 = model.neutral();
    q0[2] = 0.5;
    let tau: Vec<f64> =
        (0..model.nv()).map(|k| if k < 6 { 0.0 } else { 0.5 - 0.1 * (k % 3) as f64 }).collect();
    (model, q0, tau)
}

/// A body of 1 kg with its centre at (x, 0, 0) and the inertia 0.01·1 kg·m² about it: the link
/// of the small hand-built models.
pub fn kilogram_at(x: f64) -> armdyn::model::Inertial {
    use armdyn::spatial::{Mat3, Vec3};
    armdyn::model::Inertial { mass: 1.0, com: Vec3::new(x, 0.0, 0.0), inertia: Mat3::identity() * 0.01 }
}

/// Tolerances, in one place. Relative to `1 + max |entry|` of the compared quantities.
pub mod tol {
    /// Two exact formulas for the same quantity (round-off only).
    pub const ALGEBRAIC: f64 = 1e-11;
    /// Results of a linear solve (conditioning of M enters).
    pub const SOLVE: f64 = 1e-9;
    /// Central differences with h = 1e-5: truncation O(h²) ≈ 1e-10 times third derivatives,
    /// round-off ≈ 1e-16 / h ≈ 1e-11.
    pub const FINITE_DIFFERENCE: f64 = 1e-7;
    /// Textbook closed forms (the two-link arm), absolute, as the textbook states them.
    pub const CLOSED_FORM: f64 = 1e-12;
    /// Two independent routes to one quantity (recursive vs Euler–Lagrange), relative.
    pub const TWO_ROUTES: f64 = 1e-10;
    /// Pinocchio reference data (`tests/data/pinocchio`), relative; the JSON holds 17 digits,
    /// Pinocchio's own consistency checks reach 1e-14 and |q̈| reaches 1e5 on the small robots.
    pub const PEER: f64 = 1e-9;
    /// Agreement with Pinocchio's reference data (`tests/data/pinocchio`): absolute for
    /// entries with |x| ≤ 1, relative for larger ones, as the issue and the data's README ask.
    pub const REFERENCE: f64 = 1e-9;
    /// Two descriptions of the same arm (DH table vs URDF, native file vs built-in): the
    /// models differ only in how their frames were composed, so round-off only.
    pub const SAME_ARM: f64 = 1e-10;
}

/// The textbook two-link planar arm with random parameters and state, and its closed forms
/// (Spong et al. §7.4 with the masses at the link ends).
pub mod planar2 {
    use super::tol::CLOSED_FORM;
    use armdyn::builtin::PlanarParams;
    use nalgebra::{DMatrix, DVector};

    /// One random case: parameters, state and the expected M, C, g, P and `h = m2 L1 L2 sin q2`.
    pub struct Case {
        pub params: PlanarParams,
        pub q: [f64; 2],
        pub qd: [f64; 2],
        pub m: [[f64; 2]; 2],
        pub c: [[f64; 2]; 2],
        pub g: [f64; 2],
        pub p: f64,
        pub h: f64,
    }

    /// Draws parameters (m in [0.1, 5], L in [0.1, 2], I in [0, 0.5], g in [0, 20]), q in
    /// [−3.2, 3.2], q̇ ~ N(0, 1), and evaluates the closed forms.
    pub fn random_case(rng: &mut super::Rng) -> Case {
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
        let q = [rng.uniform(-3.2, 3.2), rng.uniform(-3.2, 3.2)];
        let qd = [rng.normal(), rng.normal()];
        let (c1, s1, c2, s2) = (q[0].cos(), q[0].sin(), q[1].cos(), q[1].sin());
        let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
        let m = [
            [
                m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2) + i1 + i2,
                m2 * (l2 * l2 + l1 * l2 * c2) + i2,
            ],
            [m2 * (l2 * l2 + l1 * l2 * c2) + i2, m2 * l2 * l2 + i2],
        ];
        let h = m2 * l1 * l2 * s2;
        let c = [[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]];
        let gv = [g * (m1 + m2) * l1 * c1 + g * m2 * l2 * c12, g * m2 * l2 * c12];
        let p = g * (m1 + m2) * l1 * s1 + g * m2 * l2 * s12;
        Case { params, q, qd, m, c, g: gv, p, h }
    }

    /// `count` random cases drawn from `seed`, each with its model (`builtin::planar2`).
    pub fn cases(seed: u64, count: usize) -> impl Iterator<Item = (Case, armdyn::Model)> {
        let mut rng = super::Rng::new(seed);
        (0..count).map(move |_| {
            let case = random_case(&mut rng);
            let model = armdyn::builtin::planar2(&case.params).unwrap();
            (case, model)
        })
    }

    impl Case {
        /// A route's M, C, g and P are the closed forms to `tol::CLOSED_FORM` (absolute).
        pub fn assert_closed_forms(&self, m: &DMatrix<f64>, c: &DMatrix<f64>, g: &DVector<f64>, p: f64) {
            for r in 0..2 {
                for k in 0..2 {
                    let (mr, cr) = (m[(r, k)], c[(r, k)]);
                    assert!((mr - self.m[r][k]).abs() < CLOSED_FORM, "M[{r}][{k}] {mr} vs {}", self.m[r][k]);
                    assert!((cr - self.c[r][k]).abs() < CLOSED_FORM, "C[{r}][{k}] {cr} vs {}", self.c[r][k]);
                }
                assert!((g[r] - self.g[r]).abs() < CLOSED_FORM, "g[{r}] {} vs {}", g[r], self.g[r]);
            }
            assert!((p - self.p).abs() < CLOSED_FORM, "P {p} vs {}", self.p);
        }
    }
}

/// The Panda's hand (`panda_hand_tcp`) under the task-space controller with the tests' gains.
pub mod panda_hand {
    use armdyn::simulate::task_space::{PoseTarget, TaskSpaceController};
    use armdyn::{load_model, Model, TaskFrame};

    /// The Panda and its hand frame.
    pub fn model() -> (Model, TaskFrame) {
        let model = load_model("panda").unwrap();
        let hand = TaskFrame::by_name(&model, "panda_hand_tcp").unwrap();
        (model, hand)
    }

    /// The controller of `hand` toward `target` with the null-space posture `posture`: gains
    /// 100 and 20 in the task space, 10 and 5 on each coordinate of the posture, damping 1e-3.
    pub fn controller(hand: TaskFrame, target: PoseTarget, posture: &[f64]) -> TaskSpaceController {
        TaskSpaceController {
            frame: hand,
            target,
            kp: [100.0; 6],
            kd: [20.0; 6],
            posture: posture.to_vec(),
            posture_kp: vec![10.0; posture.len()],
            posture_kd: vec![5.0; posture.len()],
            damping: 1e-3,
        }
    }
}

/// A model with coupled joints beside the same tree with every joint independent, and G.
pub mod coupling {
    use armdyn::model::{Inertial, JointSpec, ModelBuilder};
    use armdyn::Model;
    use nalgebra::DMatrix;

    /// The independent-joint model of `model`'s tree (every joint and merged body as built, no
    /// couplings; one link per joint, so its frames are not `model`'s: compare joint frames).
    pub fn rebuild_without_couplings(model: &Model) -> Model {
        let mut b = ModelBuilder::new("free");
        b.add_link("world", None);
        for j in model.joints() {
            let (m, com, i) = (j.body.mass, j.body.com(), j.body.inertia_com());
            b.add_link(&j.link, Some(Inertial { mass: m, com, inertia: i }));
            let parent = j.parent.map_or("world".to_string(), |p| model.joints()[p].link.clone());
            let mut spec = JointSpec::new(&j.name, j.kind, &parent, &j.link, j.axis).origin(j.placement);
            spec.limits = j.limits;
            spec = spec.damping(j.damping).coulomb(j.friction, -j.friction_negative).armature(j.armature);
            b.add_joint(spec);
        }
        b.gravity(model.gravity());
        b.build().unwrap()
    }

    /// G (nv_full × nv) from the couplings: q̇_full = G q̇.
    pub fn g_matrix(model: &Model) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(model.nv_full(), model.nv());
        for (k, j) in model.joints().iter().enumerate() {
            let (_, iv_full) = model.full_index(k);
            let m = model.coupling_of(&j.name).map_or(1.0, |c| c.multiplier);
            for d in 0..j.kind.nv() {
                g[(iv_full + d, j.idx_v + d)] = m;
            }
        }
        g
    }
}
