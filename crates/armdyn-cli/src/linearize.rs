//! `armdyn linearize`: the state-space matrices of `ẋ = f(x, τ)`, `x = (q, q̇)`, at one state,
//! from the analytical derivatives; and the derivative keys of `armdyn eval --derivatives`.
//!
//! ```text
//! A = ∂f/∂x = [[0, 1], [∂q̈/∂q, ∂q̈/∂q̇]]   (2n × 2n)      B = ∂f/∂τ = [[0], [M⁻¹]]   (2n × n)
//! ```
//!
//! With `--dt h`, also the Jacobians `A_d = ∂x⁺/∂x`, `B_d = ∂x⁺/∂τ` of one step `x⁺ = Φ_h(x, τ)`
//! of an integrator with τ held over the step (exact derivatives of the step map, not of the
//! continuous flow): euler `A_d = 1 + h A`, `B_d = h B`; semi-implicit-euler (q̇ first, then q
//! with the new q̇); rk4 (the chain rule through the four stages, A and B at each stage);
//! implicit-euler `A_d = (1 − h A⁺)⁻¹`, `B_d = (1 − h A⁺)⁻¹ h B⁺` at the new state x⁺, which
//! the library's simulator finds (joint limits ignored; Coulomb friction at the initial
//! velocity, as the simulator's implicit Euler takes it).

use anyhow::{bail, Context};
use armdyn::batch::State;
use armdyn::simulate::{Input, Integrator, JointLimits, Settings, Simulator};
use armdyn::{Data, Derivatives, Friction, Model};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use serde_json::{json, Value};

use crate::args::FrictionArg;

/// Arguments of `armdyn linearize`.
#[derive(clap::Args)]
pub struct Args {
    /// The model: a .urdf, .toml or .xml (MJCF) path or a built-in name (e.g. ur5, panda, planar2).
    #[arg(long, default_value = "planar2")]
    pub model: String,
    /// Joint positions q, comma separated (length nv).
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
    #[arg(long, value_enum, default_value_t = FrictionArg::Full)]
    pub friction: FrictionArg,
    /// Gravity acceleration in the world frame, m/s², as X,Y,Z (replaces the model's).
    #[arg(long, value_name = "X,Y,Z", value_parser = crate::args::parse_gravity, allow_hyphen_values = true)]
    pub gravity: Option<[f64; 3]>,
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

/// `(A, B)` of `ẋ = f(x, τ)` at `(q, q̇, τ)`, and q̈ there.
fn continuous(
    model: &Model,
    data: &mut Data,
    x: &[f64],
    tau: &[f64],
    friction: Friction,
) -> armdyn::Result<(DMatrix<f64>, DMatrix<f64>, DVector<f64>)> {
    let n = model.nv();
    let (q, qd) = x.split_at(n);
    let mut derivatives = Derivatives::new(model);
    let d = armdyn::aba_derivatives(model, data, &mut derivatives, q, qd, tau, friction)?;
    let (dq, dv, minv) = (d.dqdd_dq, d.dqdd_dqd, d.minv);
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    let mut b = DMatrix::zeros(2 * n, n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
    }
    a.view_mut((n, 0), (n, n)).copy_from(dq);
    a.view_mut((n, n), (n, n)).copy_from(dv);
    b.view_mut((n, 0), (n, n)).copy_from(minv);
    Ok((a, b, data.qdd.clone()))
}

/// One step of `integrator` from x with τ held: the new state (the library's simulator).
fn step(
    model: &Model,
    integrator: Integrator,
    h: f64,
    x: &[f64],
    tau: &[f64],
    friction: Friction,
) -> anyhow::Result<Vec<f64>> {
    let n = model.nv();
    let settings = Settings {
        integrator,
        dt: h,
        friction,
        joint_limits: JointLimits::Ignore,
        max_state: f64::MAX,
        ..Settings::default()
    };
    let mut sim = Simulator::new(model, settings, Input::Constant(tau.to_vec()), &x[..n], &x[n..])?;
    sim.advance_to(h)?;
    Ok(sim.q().iter().chain(sim.qd()).copied().collect())
}

/// `(A_d, B_d)` of one step (see the module documentation).
fn discrete(
    model: &Model,
    data: &mut Data,
    integrator: StepArg,
    h: f64,
    x: &[f64],
    tau: &[f64],
    friction: Friction,
) -> anyhow::Result<(DMatrix<f64>, DMatrix<f64>, Vec<f64>)> {
    let n = model.nv();
    let x_next = step(model, integrator.integrator(), h, x, tau, friction)?;
    let id = DMatrix::<f64>::identity(2 * n, 2 * n);
    let (ad, bd) = match integrator {
        StepArg::Euler => {
            let (a, b, _) = continuous(model, data, x, tau, friction)?;
            (&id + &a * h, b * h)
        }
        StepArg::SemiImplicitEuler => {
            // q̇⁺ = q̇ + h q̈(q, q̇, τ),  q⁺ = q + h q̇⁺
            let (a, b, _) = continuous(model, data, x, tau, friction)?;
            let lower_a = a.rows(n, n).into_owned();
            let lower_b = b.rows(n, n).into_owned();
            let mut dvx = lower_a * h; // ∂q̇⁺/∂x
            for i in 0..n {
                dvx[(i, n + i)] += 1.0;
            }
            let dvb = lower_b * h;
            let mut ad = DMatrix::zeros(2 * n, 2 * n);
            let mut bd = DMatrix::zeros(2 * n, n);
            // ∂q⁺/∂x = [1, 0] + h ∂q̇⁺/∂x,  ∂q⁺/∂τ = h ∂q̇⁺/∂τ
            let mut dqx = &dvx * h;
            for i in 0..n {
                dqx[(i, i)] += 1.0;
            }
            ad.rows_mut(0, n).copy_from(&dqx);
            ad.rows_mut(n, n).copy_from(&dvx);
            bd.rows_mut(0, n).copy_from(&(&dvb * h));
            bd.rows_mut(n, n).copy_from(&dvb);
            (ad, bd)
        }
        StepArg::Rk4 => {
            // x_s = x + c_s h k_{s−1};  dk_s = A_s dx_s + B_s dτ;  x⁺ = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
            let xv = DVector::from_column_slice(x);
            let mut stage_x = xv.clone();
            let (mut dxs_x, mut dxs_t) = (id.clone(), DMatrix::zeros(2 * n, n));
            let (mut ad, mut bd) = (id.clone(), DMatrix::zeros(2 * n, n));
            for (s, (c, weight)) in [(0.5, 1.0), (0.5, 2.0), (1.0, 2.0), (0.0, 1.0)].into_iter().enumerate() {
                let (a, b, qdd) = continuous(model, data, stage_x.as_slice(), tau, friction)?;
                let k = DVector::from_iterator(
                    2 * n,
                    stage_x.rows(n, n).iter().copied().chain(qdd.iter().copied()),
                );
                let dk_x = &a * &dxs_x;
                let dk_t = &a * &dxs_t + &b;
                ad += &dk_x * (h * weight / 6.0);
                bd += &dk_t * (h * weight / 6.0);
                if s < 3 {
                    stage_x = &xv + &k * (c * h);
                    dxs_x = &id + &dk_x * (c * h);
                    dxs_t = &dk_t * (c * h);
                }
            }
            (ad, bd)
        }
        StepArg::ImplicitEuler => {
            // x⁺ = x + h f(x⁺, τ):  (1 − h A⁺) dx⁺ = dx + h B⁺ dτ, with Coulomb friction at the
            // step's initial velocity, as the simulator takes it (constant in x⁺)
            let viscous = if friction == Friction::Full { Friction::Viscous } else { friction };
            let held: Vec<f64> = (0..n)
                .map(|k| {
                    let j = &model.joints()[k];
                    tau[k] - (friction.torque(j, x[n + k]) - viscous.torque(j, x[n + k]))
                })
                .collect();
            let (a, b, _) = continuous(model, data, &x_next, &held, viscous)?;
            let lu = (&id - &a * h).lu();
            let ad = lu.try_inverse().context("implicit Euler: 1 − h A is singular")?;
            let bd = &ad * &b * h;
            (ad, bd)
        }
    };
    Ok((ad, bd, x_next))
}

/// Checks a vector argument's length and entries (a usage error, exit status 2).
fn joint_vector(model: &Model, what: &str, v: &[f64]) -> anyhow::Result<()> {
    if v.len() != model.nv() {
        crate::usage!("--{what} has {} entries, but the model has {} joints", v.len(), model.nv());
    }
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        crate::usage!("--{what}[{k}] = {} is not finite", v[k]);
    }
    Ok(())
}

/// Computes the JSON record of `armdyn linearize` (see the module documentation).
pub fn linearize(model: &Model, args: &Args) -> anyhow::Result<Value> {
    let n = model.nv();
    let friction: Friction = args.friction.into();
    let qd = args.qd.clone().unwrap_or_else(|| vec![0.0; n]);
    joint_vector(model, "q", &args.q)?;
    joint_vector(model, "qd", &qd)?;
    let mut data = Data::new(model);
    let tau = match (&args.tau, &args.qdd) {
        (Some(tau), _) => {
            joint_vector(model, "tau", tau)?;
            tau.clone()
        }
        (None, qdd) => {
            let qdd = qdd.clone().unwrap_or_else(|| vec![0.0; n]);
            joint_vector(model, "qdd", &qdd)?;
            armdyn::rnea(model, &mut data, &args.q, &qd, &qdd, friction)?.as_slice().to_vec()
        }
    };
    let x: Vec<f64> = args.q.iter().chain(&qd).copied().collect();
    let (a, b, qdd) = continuous(model, &mut data, &x, &tau, friction)?;
    let mut out = json!({
        "model": model.name,
        "nv": n,
        "friction": format!("{friction:?}").to_lowercase(),
        "state": "x = (q, qd), input u = tau",
        "q": args.q,
        "qd": qd,
        "tau": tau,
        "qdd": qdd.as_slice(),
        "A": rows(&a),
        "B": rows(&b),
    });
    if let Some(h) = args.dt {
        if !(h.is_finite() && h > 0.0) {
            crate::usage!("--dt = {h} must be finite and > 0");
        }
        let (ad, bd, x_next) = discrete(model, &mut data, args.integrator, h, &x, &tau, friction)?;
        out["dt"] = json!(h);
        out["integrator"] = json!(args.integrator.integrator().name());
        out["x_next"] = json!(x_next);
        out["Ad"] = json!(rows(&ad));
        out["Bd"] = json!(rows(&bd));
    }
    fn finite(v: &Value) -> bool {
        match v {
            Value::Null => false,
            Value::Array(a) => a.iter().all(finite),
            _ => true,
        }
    }
    if !out.as_object().unwrap().values().all(finite) {
        bail!("a result is not finite: the inputs are too large for double precision");
    }
    Ok(out)
}

/// Runs `armdyn linearize`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut model = armdyn::load_model(&args.model)?;
    if let Some([x, y, z]) = args.gravity {
        model = model.with_gravity(armdyn::spatial::Vec3::new(x, y, z))?;
    }
    let out = linearize(&model, &args)?;
    crate::outln!("{}", serde_json::to_string(&out)?);
    Ok(())
}
