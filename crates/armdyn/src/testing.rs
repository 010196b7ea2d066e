//! Testing aids: seeded random models and states, for tests, benchmarks, `armdyn bench` and the
//! `random:N` model specs (feature `testing`, which the command line and the Python package
//! enable).
//!
//! The generator is the library's own [`SplitMix64`], a small, well-mixed 64-bit RNG.

use crate::error::Result;
use crate::model::{Inertial, JointKind, JointSpec, Model, ModelBuilder};
use crate::spatial::{Mat3, Se3, Vec3};

pub use crate::rng::{random_configuration, random_state, SplitMix64};

/// What a random model may contain.
#[derive(Clone, Debug, PartialEq)]
pub struct RandomModelOptions {
    /// Number of moving joints.
    pub nv: usize,
    /// Seed.
    pub seed: u64,
    /// Branching trees (a random earlier parent) instead of a serial chain.
    pub tree: bool,
    /// Allow prismatic joints (about one in four).
    pub prismatic: bool,
    /// Insert fixed joints with extra massive links (about one in four joints).
    pub fixed: bool,
    /// Axis-aligned axes only (±x, ±y, ±z) and joint origins turned by quarter turns, instead of
    /// random unit axes and random rotations.
    pub aligned_axes: bool,
    /// Random viscous/Coulomb friction and armature.
    pub friction: bool,
    /// Joints of several degrees of freedom: a free-flyer root, and spherical and planar joints
    /// (about one in four of the others each).
    pub multi_dof: bool,
    /// A free-flyer root (the first moving joint) and one-axis joints elsewhere: a floating
    /// base as legged robots and mobile manipulators have (with `multi_dof`, spherical and planar
    /// joints join them).
    pub floating: bool,
    /// Coupled joints ([`crate::ModelBuilder::couple`]): about one in four one-axis joints after
    /// the first follows a random earlier one-axis joint (in any branch, possibly itself coupled:
    /// chains of couplings), with a multiplier of magnitude in [0.3, 1.5] of either sign and an
    /// offset in [−0.3, 0.3]. `nv` counts the moving joints, coupled ones included.
    pub coupled: bool,
}

impl RandomModelOptions {
    /// A serial chain of `nv` revolute joints with random axes, seed `seed`.
    pub fn chain(nv: usize, seed: u64) -> Self {
        Self {
            nv,
            seed,
            tree: false,
            prismatic: false,
            fixed: false,
            aligned_axes: false,
            friction: false,
            multi_dof: false,
            floating: false,
            coupled: false,
        }
    }
    /// A tree with every joint kind and feature.
    pub fn everything(nv: usize, seed: u64) -> Self {
        Self {
            nv,
            seed,
            tree: true,
            prismatic: true,
            fixed: true,
            aligned_axes: false,
            friction: true,
            multi_dof: false,
            floating: false,
            coupled: false,
        }
    }
    /// A tree of `nv` moving joints on a free-flyer root (the first of them), with spherical,
    /// planar, prismatic, revolute and continuous joints, fixed joints, friction and armature.
    pub fn multi_dof(nv: usize, seed: u64) -> Self {
        Self { multi_dof: true, ..Self::everything(nv, seed) }
    }
    /// A tree of `nv` moving joints on a free-flyer root (the first of them), every other joint
    /// one-axis (revolute, continuous, prismatic), with fixed joints, friction and armature.
    pub fn floating(nv: usize, seed: u64) -> Self {
        Self { floating: true, ..Self::everything(nv, seed) }
    }
    /// A tree with every one-axis joint kind and feature ([`RandomModelOptions::everything`]) and
    /// coupled joints.
    pub fn coupled(nv: usize, seed: u64) -> Self {
        Self { coupled: true, ..Self::everything(nv, seed) }
    }
}

/// A random physical inertia: mass in [0.5, 3], offset and rotated centre of mass, full tensor.
pub fn random_inertial(rng: &mut SplitMix64) -> Inertial {
    let mass = rng.uniform(0.5, 3.0);
    // Principal moments of a random box (always satisfy the triangle inequality).
    let (a, b, c) = (rng.uniform(0.05, 0.5), rng.uniform(0.05, 0.5), rng.uniform(0.05, 0.5));
    let d = Vec3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (mass / 12.0);
    let r = rng.rotation();
    let inertia = r * Mat3::from_diagonal(&d) * r.transpose();
    let com = Vec3::new(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    Inertial { mass, com, inertia: (inertia + inertia.transpose()) * 0.5 }
}

/// Builds a random model (seeded, reproducible). Joints are named `j0..`, links `l0..`.
///
/// # Errors
/// If `nv == 0` or `nv > MAX_JOINTS` ([`crate::model::MAX_JOINTS`]).
pub fn random_model(opts: &RandomModelOptions) -> Result<Model> {
    if opts.nv > crate::model::MAX_JOINTS {
        let limit = crate::model::MAX_JOINTS;
        return Err(crate::error::ModelSpecError::RandomTooLarge { joints: opts.nv, limit }.into());
    }
    let mut rng = SplitMix64::new(opts.seed);
    let mut b = ModelBuilder::new(&format!("random{}-{}", opts.nv, opts.seed));
    b.add_link("base", None);
    let mut links: Vec<String> = vec!["base".into()];
    let aligned = [Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y(), Vec3::z(), -Vec3::z()];
    let mut moving = 0;
    let mut k = 0;
    let mut one_axis: Vec<String> = Vec::new();
    while moving < opts.nv {
        // (a floating base carries everything: nothing else hangs from the world)
        let from = usize::from(opts.floating && links.len() > 1);
        let parent = if opts.tree {
            links[from + rng.below(links.len() - from)].clone()
        } else {
            links.last().unwrap().clone()
        };
        let fixed = opts.fixed && k > 0 && rng.below(4) == 0;
        let multi = if opts.multi_dof && !fixed { rng.below(4) } else { 3 };
        let kind = if fixed {
            JointKind::Fixed
        } else if (opts.multi_dof || opts.floating) && moving == 0 {
            JointKind::FreeFlyer
        } else if multi == 0 {
            JointKind::Spherical
        } else if multi == 1 {
            JointKind::Planar
        } else if opts.prismatic && rng.below(4) == 0 {
            JointKind::Prismatic
        } else if rng.below(2) == 0 {
            JointKind::Continuous
        } else {
            JointKind::Revolute
        };
        let axis = if opts.aligned_axes { aligned[rng.below(6)] } else { rng.unit_vector() };
        // with aligned axes the origins turn by quarter turns too, as in real arms' URDFs, so that
        // consecutive axes are parallel, perpendicular or opposite
        let rotation = if opts.aligned_axes {
            let quarter = |rng: &mut SplitMix64| (rng.below(4) as f64) * std::f64::consts::FRAC_PI_2;
            crate::spatial::rpy(quarter(&mut rng), quarter(&mut rng), quarter(&mut rng))
        } else {
            rng.rotation()
        };
        let origin = Se3::new(
            rotation,
            Vec3::new(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)),
        );
        let link = format!("l{k}");
        b.add_link(&link, Some(random_inertial(&mut rng)));
        let mut spec = JointSpec::new(&format!("j{k}"), kind, &parent, &link, axis).origin(origin);
        if kind == JointKind::Revolute {
            spec = spec.position_limits(-2.5, 2.5);
        } else if matches!(kind, JointKind::Prismatic | JointKind::Planar | JointKind::FreeFlyer) {
            spec = spec.position_limits(-0.5, 0.5);
        }
        if opts.friction && !fixed {
            spec = spec
                .damping(rng.uniform(0.0, 1.0))
                .friction(rng.uniform(0.0, 0.5))
                .armature(rng.uniform(0.0, 0.2));
        }
        if opts.coupled && kind.is_one_axis() && kind != JointKind::Fixed {
            if !one_axis.is_empty() && rng.below(4) == 0 {
                let follows = one_axis[rng.below(one_axis.len())].clone();
                let k = rng.uniform(0.3, 1.5) * if rng.below(2) == 0 { 1.0 } else { -1.0 };
                b.couple(&spec.name, &follows, k, rng.uniform(-0.3, 0.3));
            }
            one_axis.push(spec.name.clone());
        }
        b.add_joint(spec);
        links.push(link);
        if !fixed {
            moving += 1;
        }
        k += 1;
    }
    b.build()
}

/// A full state sample: positions, velocities, accelerations and torques (see [`random_sample`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Joint positions q.
    pub q: Vec<f64>,
    /// Joint velocities q̇.
    pub qd: Vec<f64>,
    /// Joint accelerations q̈.
    pub qdd: Vec<f64>,
    /// Joint torques τ.
    pub tau: Vec<f64>,
}

/// [`random_state`] as a [`Sample`] (the states `armdyn bench` times).
pub fn random_sample(model: &Model, rng: &mut SplitMix64) -> Sample {
    let (q, qd, qdd, tau) = random_state(model, rng);
    Sample { q, qd, qdd, tau }
}

/// A copy of `model` as a real arm might differ from its catalogue: every moving body's mass
/// scaled by 0.8–1.2, its centre of mass moved by up to 2 cm along each axis, its principal
/// moments about the centre of mass scaled by 0.7–1.3 (drawn again until the triangle inequality
/// holds with 1 % margin), viscous friction 0.5–3 N·m·s/rad and Coulomb friction 0.5–4 N·m on
/// every joint (symmetric). Seeded; for identification studies and tests.
///
/// # Errors
/// None in practice for a valid model (the perturbed bodies are physical).
pub fn perturbed_model(model: &Model, seed: u64) -> Result<Model> {
    use crate::spatial::Inertia;
    let mut rng = SplitMix64::new(seed);
    // one body and coefficient per joint (a coupled joint's too; nv on a one-axis model without)
    let n = model.joints().len();
    let bodies: Vec<Inertia> = model
        .joints()
        .iter()
        .map(|j| {
            let b = j.body;
            let mass = b.mass * rng.uniform(0.8, 1.2);
            let shift =
                Vec3::new(rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02));
            let e = b.inertia_com().symmetric_eigen();
            let moments = loop {
                let m = e.eigenvalues.map(|x| x * rng.uniform(0.7, 1.3));
                if m[0] + m[1] >= 1.01 * m[2] && m[1] + m[2] >= 1.01 * m[0] && m[0] + m[2] >= 1.01 * m[1] {
                    break m;
                }
            };
            let inertia = e.eigenvectors * Mat3::from_diagonal(&moments) * e.eigenvectors.transpose();
            Inertia::from_com(mass, b.com() + shift, inertia)
        })
        .collect();
    let damping: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 3.0)).collect();
    let friction: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 4.0)).collect();
    model.clone().with_bodies(&bodies, Some(&damping), Some(&friction), None)
}

/// The floating-base kernels' test models, each with its seed: 40 random trees of one-axis joints
/// on a free-flyer root ([`RandomModelOptions::floating`]; branched, random or axis-aligned axes,
/// prismatic and fixed joints, armature), whose base axes are not unit vectors in the body frame,
/// then solo12 and b1-z1 on a free-flyer (seeds 40 and 41), whose are.
#[cfg(test)]
pub(crate) fn floating_test_models() -> Vec<(u64, Model)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio-floating/urdf");
    let mut models: Vec<(u64, Model)> = (0..40u64)
        .map(|seed| {
            let opts = RandomModelOptions {
                tree: seed % 3 != 0,
                aligned_axes: seed % 4 == 1,
                ..RandomModelOptions::floating(2 + seed as usize % 12, seed)
            };
            (seed, random_model(&opts).unwrap())
        })
        .collect();
    for (seed, robot) in [(40, "solo12"), (41, "b1-z1")] {
        let path = format!("{dir}/{robot}.urdf");
        models.push((seed, crate::spec::load_model_with_root(&path, JointKind::FreeFlyer).unwrap()));
    }
    models
}
