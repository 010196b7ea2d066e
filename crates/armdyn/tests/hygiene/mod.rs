//! The public algorithms as one table, for the workspace-hygiene tests (`no_alloc.rs`,
//! `workspace.rs`): every algorithm is called by name on a model, a workspace and a state, and its
//! result is returned as a borrow of the workspace (or a scalar), so calling allocates nothing
//! beyond what the algorithm itself allocates.
#![allow(dead_code)]

use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::{Data, Derivatives, Friction, Model, ReferenceFrame, Result};

/// Every public algorithm that writes into [`Data`] (or a [`Derivatives`] workspace), by name.
pub const ALGORITHMS: [&str; 28] = [
    "rnea",
    "rnea(full)",
    "rnea(viscous)",
    "crba",
    "coriolis",
    "gravity",
    "bias",
    "friction_torque",
    "aba",
    "aba(full)",
    "forward_dynamics_cholesky",
    "kinetic_energy",
    "potential_energy",
    "mechanical_energy",
    "forward_kinematics",
    "frame_jacobian(world)",
    "frame_jacobian(local_world_aligned)",
    "frame_jacobian(local)",
    "body_com_jacobian",
    "rnea_derivatives",
    "rnea_derivatives(dqd)",
    "rnea_derivatives(full)",
    "coriolis_derivatives",
    "aba_derivatives",
    "aba_derivatives(dqd)",
    "aba_derivatives(minv)",
    "aba_derivatives(full)",
    "gravity_derivatives",
];

/// One input state `(q, q̇, q̈, τ)`.
pub struct State {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub tau: Vec<f64>,
}

/// `count` seeded random states of `model` (see [`armdyn::testing::random_state`]).
pub fn states(model: &Model, seed: u64, count: usize) -> Vec<State> {
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .map(|_| {
            let (q, qd, qdd, tau) = random_state(model, &mut rng);
            State { q, qd, qdd, tau }
        })
        .collect()
}

/// The models the hygiene tests run on: random trees with every joint kind (revolute,
/// continuous, prismatic, fixed, friction, armature) and a random serial chain.
pub fn models() -> Vec<Model> {
    let mut out: Vec<Model> = [(1usize, 11u64), (4, 12), (9, 13), (20, 14)]
        .into_iter()
        .map(|(n, seed)| random_model(&RandomModelOptions::everything(n, seed)).unwrap())
        .collect();
    out.push(random_model(&RandomModelOptions::chain(7, 15)).unwrap());
    out
}

/// [`models`] and models with coupled joints (a random tree, the Panda with its hand), for the
/// algorithms of [`ALGORITHMS`], which all take them (on the full tree, through the Data's
/// full-tree buffers).
pub fn models_with_couplings() -> Vec<Model> {
    let mut out = models();
    let coupled = random_model(&RandomModelOptions::coupled(12, 17)).unwrap();
    assert!(coupled.couplings().len() >= 2, "seed 17 gives couplings");
    out.push(coupled);
    out.push(armdyn::load_model("panda_with_hand").unwrap());
    out
}

/// An algorithm's result.
#[derive(Debug)]
pub enum Out<'d> {
    /// A vector or matrix (column-major), borrowed from the workspace.
    Slice(&'d [f64]),
    /// A scalar (the energies).
    Scalar(f64),
    /// Forward kinematics: the world poses are read from `data.o_m_i` by [`outputs`].
    Poses,
}

/// The frame whose Jacobian is taken: the last one (a link of the deepest branch).
pub fn tip_frame(model: &Model) -> usize {
    model.frames().len() - 1
}

/// The workspaces the algorithms write: a [`Data`] and a [`Derivatives`].
pub struct Workspace {
    pub data: Data,
    pub derivatives: Derivatives,
}

impl Workspace {
    /// Both workspaces for `model`, every result reserved (so that not even a first call
    /// allocates).
    pub fn new(model: &Model) -> Self {
        let (mut data, mut derivatives) = (Data::new(model), Derivatives::new(model));
        data.reserve_all().unwrap();
        derivatives.reserve_all().unwrap();
        Self { data, derivatives }
    }
}

/// Calls the algorithm `name` (one of [`ALGORITHMS`]).
pub fn call<'d>(name: &str, model: &Model, ws: &'d mut Workspace, s: &State) -> Result<Out<'d>> {
    let last = model.joints().len() - 1;
    let (data, dv) = (&mut ws.data, &mut ws.derivatives);
    let jacobian = |data: &'d mut Data, rf| -> Result<Out<'d>> {
        Ok(Out::Slice(armdyn::frame_jacobian(model, data, &s.q, tip_frame(model), rf)?.as_slice()))
    };
    Ok(match name {
        "rnea" => Out::Slice(armdyn::rnea(model, data, &s.q, &s.qd, &s.qdd, Friction::None)?.as_slice()),
        "rnea(full)" => {
            Out::Slice(armdyn::rnea(model, data, &s.q, &s.qd, &s.qdd, Friction::Full)?.as_slice())
        }
        "rnea(viscous)" => {
            Out::Slice(armdyn::rnea(model, data, &s.q, &s.qd, &s.qdd, Friction::Viscous)?.as_slice())
        }
        "crba" => Out::Slice(armdyn::crba(model, data, &s.q)?.as_slice()),
        "coriolis" => Out::Slice(armdyn::coriolis(model, data, &s.q, &s.qd)?.as_slice()),
        "gravity" => Out::Slice(armdyn::gravity(model, data, &s.q)?.as_slice()),
        "bias" => Out::Slice(armdyn::bias(model, data, &s.q, &s.qd)?.as_slice()),
        "friction_torque" => {
            Out::Slice(armdyn::friction_torque(model, data, &s.qd, Friction::Full)?.as_slice())
        }
        "aba" => Out::Slice(armdyn::aba(model, data, &s.q, &s.qd, &s.tau, Friction::None)?.as_slice()),
        "aba(full)" => Out::Slice(armdyn::aba(model, data, &s.q, &s.qd, &s.tau, Friction::Full)?.as_slice()),
        "forward_dynamics_cholesky" => Out::Slice(
            armdyn::algorithms::cholesky::forward_dynamics_cholesky(
                model,
                data,
                &s.q,
                &s.qd,
                &s.tau,
                Friction::Full,
            )?
            .as_slice(),
        ),
        "kinetic_energy" => Out::Scalar(armdyn::kinetic_energy(model, data, &s.q, &s.qd)?),
        "potential_energy" => Out::Scalar(armdyn::potential_energy(model, data, &s.q)?),
        "mechanical_energy" => Out::Scalar(armdyn::mechanical_energy(model, data, &s.q, &s.qd)?),
        "forward_kinematics" => {
            armdyn::forward_kinematics(model, data, &s.q)?;
            Out::Poses
        }
        "frame_jacobian(world)" => jacobian(data, ReferenceFrame::World)?,
        "frame_jacobian(local_world_aligned)" => jacobian(data, ReferenceFrame::LocalWorldAligned)?,
        "frame_jacobian(local)" => jacobian(data, ReferenceFrame::Local)?,
        "body_com_jacobian" => Out::Slice(armdyn::body_com_jacobian(model, data, &s.q, last)?.as_slice()),
        "rnea_derivatives" => Out::Slice(
            armdyn::rnea_derivatives(model, data, dv, &s.q, &s.qd, &s.qdd, Friction::None)?
                .dtau_dq
                .as_slice(),
        ),
        "rnea_derivatives(dqd)" => Out::Slice(
            armdyn::rnea_derivatives(model, data, dv, &s.q, &s.qd, &s.qdd, Friction::None)?
                .dtau_dqd
                .as_slice(),
        ),
        "rnea_derivatives(full)" => Out::Slice(
            armdyn::rnea_derivatives(model, data, dv, &s.q, &s.qd, &s.qdd, Friction::Full)?
                .dtau_dqd
                .as_slice(),
        ),
        "coriolis_derivatives" => {
            Out::Slice(armdyn::coriolis_derivatives(model, data, dv, &s.q, &s.qd)?.dtau_dq.as_slice())
        }
        "aba_derivatives" => Out::Slice(
            armdyn::aba_derivatives(model, data, dv, &s.q, &s.qd, &s.tau, Friction::None)?.dqdd_dq.as_slice(),
        ),
        "aba_derivatives(dqd)" => Out::Slice(
            armdyn::aba_derivatives(model, data, dv, &s.q, &s.qd, &s.tau, Friction::None)?
                .dqdd_dqd
                .as_slice(),
        ),
        "aba_derivatives(minv)" => Out::Slice(
            armdyn::aba_derivatives(model, data, dv, &s.q, &s.qd, &s.tau, Friction::None)?.minv.as_slice(),
        ),
        "aba_derivatives(full)" => Out::Slice(
            armdyn::aba_derivatives(model, data, dv, &s.q, &s.qd, &s.tau, Friction::Full)?
                .dqdd_dqd
                .as_slice(),
        ),
        "gravity_derivatives" => Out::Slice(armdyn::gravity_derivatives(model, data, dv, &s.q)?.as_slice()),
        other => panic!("unknown algorithm {other}"),
    })
}

/// Calls `name` and copies its result out as plain numbers (allocates: not for `no_alloc`).
/// Forward kinematics yields every joint's and frame's world pose (rotation and translation).
pub fn outputs(name: &str, model: &Model, ws: &mut Workspace, s: &State) -> Vec<f64> {
    match call(name, model, ws, s).unwrap_or_else(|e| panic!("{name} on {}: {e}", model.name)) {
        Out::Slice(x) => x.to_vec(),
        Out::Scalar(x) => vec![x],
        Out::Poses => {
            let data = &ws.data;
            let joints = (0..model.joints().len()).map(|i| armdyn::joint_placement(model, data, i).unwrap());
            let frames = (0..model.frames().len()).map(|f| armdyn::frame_placement(model, data, f).unwrap());
            joints
                .chain(frames)
                .flat_map(|x| x.rot.iter().chain(x.trans.iter()).copied().collect::<Vec<_>>())
                .collect()
        }
    }
}
