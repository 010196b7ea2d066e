//! `armdyn linearize`: the state-space matrices of `ẋ = f(x, τ)`, `x = (q, q̇)`, at one state,
//! from the analytical derivatives; and the derivative keys of `armdyn eval --derivatives`.
//!
//! ```text
//! A = ∂f/∂x = [[0, 1], [∂q̈/∂q, ∂q̈/∂q̇]]   (2n × 2n)      B = ∂f/∂τ = [[0], [M⁻¹]]   (2n × n)
//! ```
//!
//! With `--dt h`, also the Jacobians `A_d = ∂x⁺/∂x`, `B_d = ∂x⁺/∂τ` of one step of an
//! integrator with τ held over the step: the library's [`armdyn::linearize`] computes them (see
//! its documentation for each integrator); this module reads the options and writes the JSON.
//!
//! On a model with multi-dof joints (a free-flyer, spherical or planar joint) `--q` has nq
//! entries (their coordinates, unit quaternions) and the matrices are in the tangent space: the
//! state's rows are the perturbation (δq, δq̇) of 2 nv entries, `q ⊕ δq`; the record says so in
//! `state` and names every row in `state_names` (`q.<velocity coordinate>`, `qd.<…>`, the
//! names of `armdyn simulate`'s velocity columns).

use armdyn::batch::State;
use armdyn::linearize::Point;
use armdyn::simulate::Integrator;
use armdyn::{Data, Derivatives, Friction, Model};
use nalgebra::DMatrix;
use serde::Serialize;
use serde_json::{json, Value};

/// Arguments of `armdyn linearize`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: crate::args::ModelArg,
    /// Joint positions q, comma separated (length nq: a free-flyer's x,y,z,qx,qy,qz,qw, a unit
    /// quaternion).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
    pub q: Vec<f64>,
    /// Joint velocities q̇ (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub qd: Option<Vec<f64>>,
    /// The torque τ held at the point.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, conflicts_with = "qdd")]
    pub tau: Option<Vec<f64>>,
    /// Instead of τ: the acceleration q̈ at the point; τ = inverse dynamics (q, q̇, q̈) [default:
    /// q̈ = 0, the torque that holds the state].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub qdd: Option<Vec<f64>>,
    /// Friction terms in f: none, viscous (B q̇) or full (B q̇ + τ_c sign(q̇); the Coulomb term
    /// has zero derivative away from q̇ = 0).
    #[arg(long, value_parser = crate::args::FrictionParser, default_value = "full")]
    pub friction: Friction,
    #[command(flatten)]
    pub gravity: crate::args::GravityArg,
    /// Also the discrete-time matrices of one integrator step of this length (s).
    #[arg(long, value_name = "H")]
    pub dt: Option<f64>,
    /// The integrator whose step `--dt` linearises.
    #[arg(long, value_enum, default_value_t = StepArg::ImplicitEuler, requires = "dt")]
    pub integrator: StepArg,
}

/// The integrators `--dt` can linearise.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StepArg {
    /// Explicit Euler.
    Euler,
    /// Semi-implicit (symplectic) Euler.
    SemiImplicitEuler,
    /// Classic Runge–Kutta.
    Rk4,
    /// Backward Euler.
    ImplicitEuler,
}

impl StepArg {
    fn integrator(self) -> Integrator {
        match self {
            StepArg::Euler => Integrator::Euler,
            StepArg::SemiImplicitEuler => Integrator::SemiImplicitEuler,
            StepArg::Rk4 => Integrator::Rk4,
            StepArg::ImplicitEuler => Integrator::ImplicitEuler,
        }
    }
}

/// The derivative keys of one `armdyn eval --derivatives` record (rows = output, columns = input).
#[derive(Serialize)]
pub struct DerivativeRecord {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dtau_dq: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dtau_dqd: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dqdd_dq: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dqdd_dqd: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dqdd_dtau: Option<Vec<Vec<f64>>>,
    pub dg_dq: Vec<Vec<f64>>,
}

impl DerivativeRecord {
    /// Every matrix present, as lists of rows.
    pub fn matrices_mut(&mut self) -> impl Iterator<Item = &mut Vec<Vec<f64>>> {
        [&mut self.dtau_dq, &mut self.dtau_dqd, &mut self.dqdd_dq, &mut self.dqdd_dqd, &mut self.dqdd_dtau]
            .into_iter()
            .flatten()
            .chain(std::iter::once(&mut self.dg_dq))
    }
    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        let ok = |m: &Vec<Vec<f64>>| m.iter().flatten().all(|x| x.is_finite());
        [&self.dtau_dq, &self.dtau_dqd, &self.dqdd_dq, &self.dqdd_dqd, &self.dqdd_dtau]
            .into_iter()
            .flatten()
            .all(ok)
            && ok(&self.dg_dq)
    }
}

/// A matrix as a list of rows.
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|r| m.row(r).iter().copied().collect()).collect()
}

/// The derivatives of one state: ∂τ/∂q, ∂τ/∂q̇ when q̈ is given, ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹ when τ is
/// given, ∂g/∂q always, with `friction`.
pub fn derivative_record(
    model: &Model,
    data: &mut Data,
    derivatives: &mut Derivatives,
    state: &State,
    friction: Friction,
) -> armdyn::Result<DerivativeRecord> {
    let mut record = DerivativeRecord {
        dtau_dq: None,
        dtau_dqd: None,
        dqdd_dq: None,
        dqdd_dqd: None,
        dqdd_dtau: None,
        dg_dq: rows(armdyn::gravity_derivatives(model, data, derivatives, &state.q)?),
    };
    if let Some(qdd) = &state.qdd {
        let d = armdyn::rnea_derivatives(model, data, derivatives, &state.q, &state.qd, qdd, friction)?;
        record.dtau_dq = Some(rows(d.dtau_dq));
        record.dtau_dqd = Some(rows(d.dtau_dqd));
    }
    if let Some(tau) = &state.tau {
        let d = armdyn::aba_derivatives(model, data, derivatives, &state.q, &state.qd, tau, friction)?;
        record.dqdd_dq = Some(rows(d.dqdd_dq));
        record.dqdd_dqd = Some(rows(d.dqdd_dqd));
        record.dqdd_dtau = Some(rows(d.minv));
    }
    Ok(record)
}

/// Checks a vector argument's length and entries (a usage error, exit status 2): `--q` has nq
/// entries, the others nv.
fn joint_vector(model: &Model, what: &str, v: &[f64]) -> anyhow::Result<()> {
    if what == "q" && !model.is_one_axis() {
        if v.len() != model.nq() {
            let (nq, nv) = (model.nq(), model.nv());
            crate::usage!(
                "--q has {} entries, but the model's configuration has nq = {nq} (nv = {nv})",
                v.len()
            );
        }
    } else if v.len() != model.nv() {
        crate::usage!("--{what} has {} entries, but the model has {} joints", v.len(), model.nv());
    }
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        crate::usage!("--{what}[{k}] = {} is not finite", v[k]);
    }
    Ok(())
}

/// Computes the JSON record of `armdyn linearize` (the library's [`armdyn::linearize`]).
pub fn linearize(model: &Model, args: &Args) -> anyhow::Result<Value> {
    let n = model.nv();
    let friction = args.friction;
    let qd = args.qd.clone().unwrap_or_else(|| vec![0.0; n]);
    joint_vector(model, "q", &args.q)?;
    joint_vector(model, "qd", &qd)?;
    let zeros = vec![0.0; n];
    let point = match (&args.tau, &args.qdd) {
        (Some(tau), _) => {
            joint_vector(model, "tau", tau)?;
            Point::Torque(tau)
        }
        (None, qdd) => {
            let qdd = qdd.as_deref().unwrap_or(&zeros);
            joint_vector(model, "qdd", qdd)?;
            Point::Acceleration(qdd)
        }
    };
    if let Some(h) = args.dt {
        if !(h.is_finite() && h > 0.0) {
            crate::usage!("--dt = {h} must be finite and > 0");
        }
    }
    let step = args.dt.map(|h| (args.integrator.integrator(), h));
    let lin = armdyn::linearize::linearize(model, &args.q, &qd, point, friction, step)?;
    let state = if model.is_one_axis() {
        "x = (q, qd), input u = tau"
    } else {
        "x = (q, qd) with q of nq entries; A, B, Ad, Bd act on its tangent perturbation \
         dx = (dq, dqd) of 2 nv entries (the perturbed q is integrate(q, dq); after a step, dq is \
         difference(q of x_next, the perturbed q)); input u = tau"
    };
    let velocities = &armdyn::simulate::coordinate_names(model)[1];
    let state_names: Vec<String> =
        ["q", "qd"].iter().flat_map(|p| velocities.iter().map(move |v| format!("{p}.{v}"))).collect();
    let mut out = json!({
        "model": model.name,
        "nv": n,
        "nq": model.nq(),
        "friction": friction.name(),
        "state": state,
        "state_names": state_names,
        "q": args.q,
        "qd": qd,
        "tau": lin.tau.as_slice(),
        "qdd": lin.qdd.as_slice(),
        "A": rows(&lin.a),
        "B": rows(&lin.b),
    });
    if let Some(step) = &lin.step {
        out["dt"] = json!(step.dt);
        out["integrator"] = json!(step.integrator.name());
        out["x_next"] = json!(step.x_next);
        out["Ad"] = json!(rows(&step.ad));
        out["Bd"] = json!(rows(&step.bd));
    }
    Ok(out)
}

/// Runs `armdyn linearize`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let model = args.gravity.apply(args.model.load()?)?;
    let out = linearize(&model, &args)?;
    crate::outln!("{}", serde_json::to_string(&out)?);
    Ok(())
}
