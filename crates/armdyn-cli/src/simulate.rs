//! `armdyn simulate`: integrate the equation of motion, stream a CSV trajectory, plot and animate.

use anyhow::Context;
use armdyn::simulate::excitation::Fourier;
use armdyn::simulate::{
    effort_limits, output_intervals, Controller, Controls, Decimate, Gains, Input, Integrator, JointLimits,
    Reference, Sample, Settings, Simulator, Sink, SplineReference, TorqueSeries, Trajectory, Wrench,
    WrenchSeries, WrenchSource,
};
use armdyn::Model;
use std::io::{IsTerminal, Write};

const EXAMPLES: &str = "\
With no arguments: the main job. The planar2 arm released from rest at q = (0.5, 0.5) rad,
5 s, rk4, dt = 1 ms; writes planar2.csv, planar2.png, planar2.svg, planar2.gif and planar2.html
here.

Plots (--plot), the animation (--animate) and the 3-D page (--html) are written by the bare
command, and otherwise only when asked for.

Examples:
  armdyn simulate
  armdyn simulate --integrator dopri5 --rtol 1e-10 --atol 1e-10 --dt 0.01 --plot
  armdyn simulate --model planar2:b=0.5 --friction viscous --q0 1.0,0 --plot --animate
  armdyn simulate --tau 1.0,0.5 --duration 2
  armdyn simulate --model panda --duration 5 --html     # panda.html: the arm in 3-D, plays, scrubs, plots
  armdyn simulate --tau-file torques.csv               # header t,tau_joint1,tau_joint2
  armdyn simulate --controller pd --setpoint 0,0 --kp 100 --kd 20
  armdyn simulate --controller pd-gravity --setpoint 1.0,-0.5 --kp 50,20 --kd 10,5
  armdyn simulate --controller computed-torque --setpoint 0.5,0.5 --amplitude 0.5,0.3 --frequency 0.5,1
  armdyn simulate --controller computed-torque --reference-file ref.csv   # t,q_joint1,q_joint2
  armdyn simulate --model panda --controller task-space --target 0.4,0.2,0.5 --duration 3
  armdyn simulate --model panda --controller task-space --target-file examples/panda_circle.csv
  armdyn simulate --model panda --wrench panda_hand_tcp:0,0,-20,0,0,0 --duration 1   # N, N·m, world axes
  armdyn simulate --model panda --wrench-csv panda_hand_tcp:push.csv  # header t,fx,fy,fz,nx,ny,nz

CSV columns: t,q_<joint>...,qd_<joint>...,tau_<joint>...,kinetic_energy,potential_energy,energy
(one row per output sample, from t = 0; tau is the torque applied at that state). A joint of
several coordinates has one column per coordinate, q_<joint>.<c>: a free-flyer's q is x,y,z,
qx,qy,qz,qw, its qd vx,vy,vz,wx,wy,wz (joint frame), its tau fx,fy,fz,nx,ny,nz.";

/// The time-stepping method (see the library docs of `armdyn::simulate`).
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum IntegratorArg {
    /// Explicit Euler (order 1; q advances with the old velocity).
    Euler,
    /// Semi-implicit (symplectic) Euler (order 1).
    SemiImplicitEuler,
    /// Classic Runge–Kutta (order 4).
    Rk4,
    /// Adaptive Dormand–Prince 5(4); --dt is then the output interval.
    Dopri5,
    /// Backward (implicit) Euler with Newton iterations on the analytical Jacobian (order 1;
    /// stable for stiff gains and friction).
    ImplicitEuler,
}

/// The feedback controller.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerArg {
    /// τ = Kp (q* − q) − Kd q̇.
    Pd,
    /// τ = Kp (q* − q) − Kd q̇ + g(q).
    PdGravity,
    /// τ = M (q̈_ref + Kd ė + Kp e) + C q̇ + g + friction, with the model itself.
    ComputedTorque,
    /// Operational-space impedance control of a frame's pose (--frame, --target or
    /// --target-file), τ = Jᵀ (Λ (ẍ_d + Kd ė + Kp e) + μ + p) + Nᵀ τ_posture, --kp and --kd in 1/s²
    /// and 1/s per task row (rotation x, y, z, position x, y, z).
    TaskSpace,
    /// The model's own actuators (MJCF <actuator>): τ = Σ gear · force(ctrl, q, q̇), with the
    /// controls of --ctrl, --ctrl-file or the --keyframe (default zeros).
    Actuators,
}

/// Joint-limit behaviour.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum LimitsArg {
    /// Inelastic stop: held on the limit, velocity into it set to zero.
    Stop,
    /// Ignore position limits.
    Ignore,
}

/// Arguments of `armdyn simulate` (boxed: the options are many, the subcommand enum stays small).
#[derive(clap::Args)]
#[command(after_help = EXAMPLES, allow_negative_numbers = true)]
pub struct Args {
    #[command(flatten)]
    options: Box<Options>,
}

/// The options of `armdyn simulate`.
#[derive(clap::Args)]
pub struct Options {
    #[command(flatten)]
    pub model: crate::args::ModelArg,
    /// Simulated time (s).
    #[arg(long, default_value_t = 5.0)]
    pub duration: f64,
    /// Step (s) of the fixed-step methods; the output interval of dopri5.
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// The integrator.
    #[arg(long, value_enum, default_value = "rk4")]
    pub integrator: IntegratorArg,
    /// Absolute tolerance of dopri5.
    #[arg(long, default_value_t = 1e-8)]
    pub atol: f64,
    /// Relative tolerance of dopri5.
    #[arg(long, default_value_t = 1e-8)]
    pub rtol: f64,
    /// Initial joint positions, comma separated (default 0.5 rad for every joint, or the
    /// nearest limit).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q0: Option<Vec<f64>>,
    /// Initial joint velocities (default zero).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub qd0: Option<Vec<f64>>,
    /// Start from the model's keyframe NAME (MJCF <key>): its q and q̇ (unless --q0/--qd0 are
    /// given), and its controls for --controller actuators (unless --ctrl/--ctrl-file are).
    #[arg(long, value_name = "NAME")]
    pub keyframe: Option<String>,
    /// --controller actuators: a constant control per actuator, comma separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, conflicts_with = "ctrl_file")]
    pub ctrl: Option<Vec<f64>>,
    /// --controller actuators: the controls over time, a CSV with header t,ctrl_<actuator>...
    /// (linearly interpolated, held before the first and after the last row).
    #[arg(long)]
    pub ctrl_file: Option<String>,
    /// A constant torque per joint (N·m or N), e.g. --tau 1.0,0.5.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, conflicts_with_all = ["tau_file", "controller"])]
    pub tau: Option<Vec<f64>>,
    /// A torque time series CSV with header t,tau_<joint>... (linearly interpolated, held
    /// before the first and after the last row).
    #[arg(long, conflicts_with = "controller")]
    pub tau_file: Option<String>,
    /// A feedback controller.
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Setpoint of pd / pd-gravity, and the reference (or the centre of the sinusoid) of
    /// computed-torque (default: q0; on a floating base a configuration of nq values, as --q0).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub setpoint: Option<Vec<f64>>,
    /// Position gains, one value or one per joint (default 100; computed-torque: 1/s²). On a
    /// model with a free-flyer, spherical or planar joint, one value is the one-axis joints'
    /// gain and the multi-dof joints' gains stay 0 (unactuated); nv values set every velocity
    /// coordinate.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub kp: Option<Vec<f64>>,
    /// Velocity gains, one value or one per joint (default 20; computed-torque: 1/s); as --kp on
    /// a model with multi-dof joints.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub kd: Option<Vec<f64>>,
    /// computed-torque: sinusoid amplitudes (rad or m) around the setpoint.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, requires = "frequency")]
    pub amplitude: Option<Vec<f64>>,
    /// computed-torque: sinusoid frequencies (Hz), one value or one per joint.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, requires = "amplitude")]
    pub frequency: Option<Vec<f64>>,
    /// computed-torque: sinusoid phases (rad), one value or one per joint (default 0).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, requires = "amplitude")]
    pub phase: Option<Vec<f64>>,
    /// computed-torque: a reference CSV with header t,q_<joint>... (natural cubic spline, which
    /// gives the reference velocity and acceleration).
    #[arg(long, conflicts_with = "amplitude")]
    pub reference_file: Option<String>,
    /// computed-torque: track an identification excitation, a Fourier series of 5 harmonics of
    /// 0.1 Hz per joint within the joint and velocity limits (Swevers et al. 1997): SEED
    /// [default 1] draws its coefficients; payload:FRAME[:SEED] then searches them for the
    /// trajectory that best conditions the regressor of a payload on FRAME (for identify
    /// --payload FRAME; one period, 10 s, is a good log). q0 and qd0 default to its start.
    #[arg(long, value_name = "SEED|payload:FRAME[:SEED]", num_args = 0..=1, default_missing_value = "1", conflicts_with_all = ["amplitude", "reference_file"])]
    pub excitation: Option<ExcitationArg>,
    /// An external wrench on a frame (link) during the run: FRAME:fx,fy,fz,nx,ny,nz in N and
    /// N·m, world-aligned axes at the frame's origin.
    #[arg(
        long,
        value_name = "FRAME:fx,fy,fz,nx,ny,nz",
        allow_hyphen_values = true,
        conflicts_with = "wrench_csv"
    )]
    pub wrench: Option<WrenchArg>,
    /// An external wrench over time: FRAME:FILE, a CSV with header t,fx,fy,fz,nx,ny,nz (world
    /// axes at the frame's origin; linearly interpolated, held before the first and after the
    /// last row).
    #[arg(long, value_name = "FRAME:FILE")]
    pub wrench_csv: Option<WrenchArg>,
    /// Clamp the torques to the model's effort limits.
    #[arg(long)]
    pub torque_limits: bool,
    /// Clamp the torques to these limits (one value or one per joint).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, conflicts_with = "torque_limits")]
    pub max_tau: Option<Vec<f64>>,
    /// Friction terms in the dynamics.
    #[arg(long, value_parser = crate::args::FrictionParser, default_value = "full")]
    pub friction: armdyn::Friction,
    /// Joint position limits.
    #[arg(long, value_enum, default_value = "stop")]
    pub joint_limits: LimitsArg,
    /// Divergence bound on every |q| and |q̇|.
    #[arg(long, default_value_t = 1e6)]
    pub max_state: f64,
    /// Output prefix: writes PREFIX.csv (and .png, .svg, .gif) [default: the model's name].
    #[arg(long)]
    pub out: Option<String>,
    /// Write PREFIX.png and PREFIX.svg: angles, velocities, torques and energy against time.
    #[arg(long)]
    pub plot: bool,
    /// Write PREFIX.gif: an animation of the arm.
    #[arg(long)]
    pub animate: bool,
    /// Write a 3-D page of the run, PATH or PREFIX.html: one HTML file that opens in a browser,
    /// with play/pause, a time slider and the plots (see `armdyn view`).
    #[arg(long, value_name = "PATH", num_args = 0..=1, default_missing_value = "")]
    pub html: Option<String>,
    /// Write the CSV even when it would be larger than 1 GiB (by default such a run is refused
    /// with an estimate of its size).
    #[arg(long)]
    pub large_output: bool,
    /// Frames per second of the animation (lowered for long runs: at most 750 frames).
    #[arg(long, default_value_t = 25.0)]
    pub fps: f64,
    #[command(flatten)]
    pub task: crate::simulate_task::TaskOptions,
}

/// A `--wrench` or `--wrench-csv` value: the frame and the text after its colon (the six
/// numbers, or the file), split at the last colon of the frame part (frame names have none).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WrenchArg {
    /// The frame.
    pub frame: String,
    /// `fx,fy,fz,nx,ny,nz` or the CSV file.
    pub value: String,
}

impl std::str::FromStr for WrenchArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once(':') {
            Some((frame, value)) if !frame.trim().is_empty() && !value.trim().is_empty() => {
                Ok(Self { frame: frame.trim().into(), value: value.trim().into() })
            }
            _ => Err(format!("expected FRAME:VALUE (e.g. link7:0,0,-10,0,0,0 or link7:push.csv), got '{s}'")),
        }
    }
}

/// The wrench of `--wrench FRAME:fx,fy,fz,nx,ny,nz` or `--wrench-csv FRAME:FILE`.
fn wrench(args: &Options) -> anyhow::Result<Option<Wrench>> {
    if let Some(w) = &args.wrench {
        let parts: Vec<&str> = w.value.split(',').map(str::trim).collect();
        let numbers: Vec<f64> =
            parts.iter().filter_map(|p| p.parse::<f64>().ok().filter(|x| x.is_finite())).collect();
        if parts.len() != 6 || numbers.len() != 6 {
            crate::usage!(
                "--wrench {}:{}: expected six finite numbers fx,fy,fz,nx,ny,nz (N, N·m, world axes) after the frame",
                w.frame,
                w.value
            );
        }
        let (f, n) = (
            armdyn::spatial::Vec3::new(numbers[0], numbers[1], numbers[2]),
            armdyn::spatial::Vec3::new(numbers[3], numbers[4], numbers[5]),
        );
        let source = WrenchSource::Constant(armdyn::spatial::Force { n, f });
        return Ok(Some(Wrench { frame: w.frame.clone(), source }));
    }
    let Some(w) = &args.wrench_csv else { return Ok(None) };
    let series = WrenchSeries::from_csv_file(&w.value)?;
    Ok(Some(Wrench { frame: w.frame.clone(), source: WrenchSource::Series(series) }))
}

/// The `--excitation` value: a seed, optionally for a payload's frame.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExcitationArg {
    /// The seed of the coefficients (the search's start and its random steps).
    pub seed: u64,
    /// The frame whose payload the excitation is chosen for.
    pub payload: Option<String>,
}

impl std::str::FromStr for ExcitationArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let seed =
            |t: &str| t.parse::<u64>().map_err(|_| format!("'{t}' is not a seed (a whole number ≥ 0)"));
        match s.strip_prefix("payload:") {
            None => Ok(ExcitationArg { seed: seed(s)?, payload: None }),
            Some(rest) => {
                let (frame, seed) = match rest.rsplit_once(':') {
                    Some((frame, tail)) if tail.parse::<u64>().is_ok() => (frame, seed(tail)?),
                    _ => (rest, 1),
                };
                if frame.is_empty() {
                    return Err("payload: needs a frame, e.g. payload:tool0".into());
                }
                Ok(ExcitationArg { seed, payload: Some(frame.to_string()) })
            }
        }
    }
}

/// The excitation trajectory of `--excitation`, and for a payload excitation the line that
/// reports its condition number.
fn excitation(arg: &ExcitationArg, model: &Model) -> anyhow::Result<(Fourier, Option<String>)> {
    match &arg.payload {
        None => Ok((Fourier::new(model, 5, 0.1, arg.seed), None)),
        Some(frame) => {
            let e = armdyn::identify::payload_excitation(model, frame, 5, 0.1, arg.seed)?;
            let line = format!(
                "excitation for a payload on {frame}: condition number of its regressor {:.3} (seeded start {:.3})",
                e.condition_number, e.start_condition_number
            );
            Ok((e.fourier, Some(line)))
        }
    }
}

/// The largest CSV a run writes without `--large-output` (bytes, estimated before the run).
const MAX_CSV_BYTES: f64 = (1u64 << 30) as f64;
/// Bytes per number in the estimate of the CSV size (a typical shortest round-trip number
/// such as `-0.12345678901234567` with its comma).
const CSV_BYTES_PER_NUMBER: f64 = 20.0;

/// Expands a list of one value or one per joint.
fn per_joint(what: &str, v: &[f64], model: &Model) -> anyhow::Result<Vec<f64>> {
    let n = model.nv();
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        crate::usage!("--{what}: value {x} is not finite");
    }
    match v.len() {
        1 => Ok(vec![v[0]; n]),
        k if k == n => Ok(v.to_vec()),
        k => crate::usage!(
            "--{what} has {k} values; give one, or one per joint ({n}: {})",
            model.joint_names().join(", ")
        ),
    }
}

/// `--kp`/`--kd`: as [`per_joint`], except that on a model with multi-dof joints one value is
/// every one-axis joint's and the multi-dof joints' velocity coordinates get 0 (their base or
/// ball unactuated by the controller); nv values are taken as they are.
fn gain_vector(what: &str, v: &[f64], model: &Model) -> anyhow::Result<Vec<f64>> {
    let mut out = per_joint(what, v, model)?;
    if v.len() == 1 && !model.is_one_axis() {
        for j in model.joints().iter().filter(|j| !j.kind.is_one_axis()) {
            out[j.idx_v..j.idx_v + j.kind.nv()].fill(0.0);
        }
    }
    Ok(out)
}

/// A configuration `--q0` (`velocities` false: one value per coordinate, nq; the simulator checks
/// the quaternions) or a velocity vector `--qd0` (`velocities`: one per velocity coordinate, nv),
/// named by `coordinate_names`; one value per joint on a one-axis model.
fn coordinate_vector(what: &str, v: &[f64], model: &Model, velocities: bool) -> anyhow::Result<Vec<f64>> {
    if model.is_one_axis() {
        return joint_vector(what, v, model);
    }
    let (k, len, noun) =
        if velocities { (1, model.nv(), "velocity coordinates") } else { (0, model.nq(), "coordinates") };
    let names = &armdyn::simulate::coordinate_names(model)[k];
    if v.len() != len {
        crate::usage!(
            "--{what} has {} values, but the model has {len} {noun} ({})",
            v.len(),
            names.join(", ")
        );
    }
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        crate::usage!("--{what}: value {} for coordinate '{}' is not finite", v[k], names[k]);
    }
    Ok(v.to_vec())
}

/// A full joint vector (also `armdyn view --q`).
pub(crate) fn joint_vector(what: &str, v: &[f64], model: &Model) -> anyhow::Result<Vec<f64>> {
    if v.len() != model.nv() {
        crate::usage!(
            "--{what} has {} values, but the model has {} joints ({})",
            v.len(),
            model.nv(),
            model.joint_names().join(", ")
        );
    }
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        crate::usage!("--{what}: value {} for joint '{}' is not finite", v[k], model.joints()[k].name);
    }
    Ok(v.to_vec())
}

fn build_input(
    args: &Options,
    model: &Model,
    q0: &[f64],
    excitation: Option<Fourier>,
) -> anyhow::Result<Input> {
    if args.controller != Some(ControllerArg::Actuators) && (args.ctrl.is_some() || args.ctrl_file.is_some())
    {
        crate::usage!("--ctrl and --ctrl-file need --controller actuators");
    }
    if let Some(flag) = args.task.given().filter(|_| args.controller != Some(ControllerArg::TaskSpace)) {
        crate::usage!("--{flag} needs --controller task-space");
    }
    if args.controller == Some(ControllerArg::Actuators) {
        return actuator_input(args, model);
    }
    let controller_only = [
        ("setpoint", args.setpoint.is_some()),
        ("kp", args.kp.is_some()),
        ("kd", args.kd.is_some()),
        ("amplitude", args.amplitude.is_some()),
        ("reference-file", args.reference_file.is_some()),
        ("excitation", args.excitation.is_some()),
    ];
    if args.controller == Some(ControllerArg::TaskSpace) {
        if let Some((flag, _)) =
            controller_only.iter().find(|(name, given)| *given && !["kp", "kd"].contains(name))
        {
            crate::usage!("--{flag} is not an option of --controller task-space");
        }
        return task_space_input(args, model, q0);
    }
    let Some(kind) = args.controller else {
        if let Some((flag, _)) = controller_only.iter().find(|(_, given)| *given) {
            crate::usage!("--{flag} needs --controller pd|pd-gravity|computed-torque|task-space");
        }
        if let Some(tau) = &args.tau {
            return Ok(Input::Constant(joint_vector("tau", tau, model)?));
        }
        if let Some(f) = &args.tau_file {
            return Ok(Input::Series(TorqueSeries::from_csv_file(f, model)?));
        }
        return Ok(Input::Zero);
    };
    let setpoint = match &args.setpoint {
        Some(s) => coordinate_vector("setpoint", s, model, false)?,
        None => q0.to_vec(),
    };
    let gains = Gains {
        kp: gain_vector("kp", args.kp.as_deref().unwrap_or(&[100.0]), model)?,
        kd: gain_vector("kd", args.kd.as_deref().unwrap_or(&[20.0]), model)?,
    };
    if kind != ControllerArg::ComputedTorque
        && (args.amplitude.is_some() || args.reference_file.is_some() || args.excitation.is_some())
    {
        crate::usage!(
            "--amplitude/--frequency/--reference-file/--excitation are for --controller computed-torque"
        );
    }
    Ok(Input::Controller(match kind {
        ControllerArg::Actuators => return actuator_input(args, model),
        ControllerArg::TaskSpace => return task_space_input(args, model, q0),
        ControllerArg::Pd => Controller::Pd { gains, setpoint },
        ControllerArg::PdGravity => Controller::PdGravity { gains, setpoint },
        ControllerArg::ComputedTorque => {
            let reference = if let Some(fourier) = excitation {
                Reference::Fourier(fourier)
            } else if let Some(f) = &args.reference_file {
                Reference::Spline(SplineReference::from_csv_file(f, model)?)
            } else if let (Some(a), Some(f)) = (&args.amplitude, &args.frequency) {
                Reference::Sinusoid {
                    offset: setpoint,
                    amplitude: per_joint("amplitude", a, model)?,
                    frequency: per_joint("frequency", f, model)?,
                    phase: per_joint("phase", args.phase.as_deref().unwrap_or(&[0.0]), model)?,
                }
            } else {
                Reference::Setpoint(setpoint)
            };
            Controller::ComputedTorque { gains, reference }
        }
    }))
}

/// `--controller task-space`: the frame, target and gains of `--frame`, `--target`/`--target-file`,
/// `--kp`, `--kd` and the posture options.
fn task_space_input(args: &Options, model: &Model, q0: &[f64]) -> anyhow::Result<Input> {
    crate::simulate_task::input(&args.task, args.kp.as_deref(), args.kd.as_deref(), model, q0)
}

/// `--controller actuators`: the model's actuators driven by `--ctrl-file`, `--ctrl`, the
/// keyframe's controls or zero.
fn actuator_input(args: &Options, model: &Model) -> anyhow::Result<Input> {
    let nu = model.actuators().len();
    if nu == 0 {
        crate::usage!("--controller actuators: the model has no actuators (an MJCF <actuator> section)");
    }
    let names: Vec<&str> = model.actuators().iter().map(|a| a.name.as_str()).collect();
    let controls = if let Some(f) = &args.ctrl_file {
        Controls::from_csv_file(f, model)?
    } else if let Some(c) = &args.ctrl {
        if c.len() != nu {
            crate::usage!(
                "--ctrl has {} values, but the model has {nu} actuators ({})",
                c.len(),
                names.join(", ")
            );
        }
        Controls::Constant(c.clone())
    } else if let Some(key) = args.keyframe.as_deref().and_then(|k| model.keyframe(k)) {
        Controls::Constant(key.ctrl.clone())
    } else {
        Controls::Constant(vec![0.0; nu])
    };
    Ok(Input::Actuators(controls))
}

/// The model's keyframe `--keyframe` names (none without the option).
fn keyframe<'m>(args: &Options, model: &'m Model) -> anyhow::Result<Option<&'m armdyn::model::Keyframe>> {
    let Some(name) = args.keyframe.as_deref() else { return Ok(None) };
    match model.keyframe(name) {
        Some(k) => Ok(Some(k)),
        None => {
            let names: Vec<&str> = model.keyframes().iter().map(|k| k.name.as_str()).collect();
            let known = if names.is_empty() { "none".to_string() } else { names.join(", ") };
            crate::usage!("--keyframe {name}: the model has no such keyframe (its keyframes: {known})");
        }
    }
}

/// Formats a number for the CSV: shortest round-trip form, exponent for tiny or huge values.
pub fn num(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Progress on stderr for runs longer than half a second: a bar redrawn in place when stderr is
/// a terminal, otherwise (a log, a pipe) one line every [`PROGRESS_LINE_SECONDS`].
struct Progress {
    terminal: bool,
    start: std::time::Instant,
    total: f64,
    last_percent: i64,
    shown: bool,
    /// Elapsed seconds at the last progress line (not on a terminal).
    last_line: f64,
}

/// Seconds between progress lines when stderr is not a terminal.
const PROGRESS_LINE_SECONDS: f64 = 10.0;

impl Progress {
    fn new(total: f64) -> Self {
        Self {
            terminal: std::io::stderr().is_terminal(),
            start: std::time::Instant::now(),
            total,
            last_percent: -1,
            shown: false,
            last_line: 0.0,
        }
    }
    fn update(&mut self, t: f64) {
        let elapsed = self.start.elapsed().as_secs_f64();
        if elapsed < 0.5 {
            return;
        }
        let percent = if self.total > 0.0 { (100.0 * t / self.total) as i64 } else { 100 };
        if !self.terminal {
            if elapsed - self.last_line >= PROGRESS_LINE_SECONDS {
                self.last_line = elapsed;
                eprintln!(
                    "simulating: {percent}% (t = {t:.3} s of {} s, {elapsed:.0} s elapsed)",
                    self.total
                );
            }
            return;
        }
        if percent == self.last_percent {
            return;
        }
        self.last_percent = percent;
        self.shown = true;
        let filled = (percent as usize * 30 / 100).min(30);
        eprint!(
            "\rsimulating [{}{}] {percent:3}%  t = {t:.3} s ",
            "#".repeat(filled),
            ".".repeat(30 - filled)
        );
    }
    fn finish(&mut self) {
        if self.shown {
            eprint!("\r{}\r", " ".repeat(70));
        }
    }
}

impl<E> Sink<E> for Progress {
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), E> {
        self.update(sample.t);
        Ok(())
    }
}

/// The CSV trajectory: a header, then one row per sample (t, q, q̇, τ, T, P, E); it also keeps
/// what the summary needs (rows written, first energy, last time, energy and works).
struct CsvSink<W: Write> {
    out: W,
    path: String,
    line: String,
    rows: u64,
    first: Option<(f64, f64)>,
    last: (f64, f64, f64, f64, f64),
}

impl<W: Write> CsvSink<W> {
    /// Writes the header for `model`'s joints.
    fn new(mut out: W, path: &str, model: &Model) -> anyhow::Result<Self> {
        let names = armdyn::simulate::coordinate_names(model);
        let mut header = vec!["t".to_string()];
        for (p, names) in ["q", "qd", "tau"].iter().zip(&names) {
            header.extend(names.iter().map(|c| format!("{p}_{c}")));
        }
        header.extend(["kinetic_energy", "potential_energy", "energy"].map(String::from));
        writeln!(out, "{}", header.join(",")).with_context(|| format!("cannot write '{path}'"))?;
        Ok(Self {
            out,
            path: path.into(),
            line: String::new(),
            rows: 0,
            first: None,
            last: (0.0, 0.0, 0.0, 0.0, 0.0),
        })
    }
    fn flush(&mut self) -> anyhow::Result<()> {
        self.out.flush().with_context(|| format!("cannot write '{}'", self.path))
    }
}

impl<W: Write> Sink<anyhow::Error> for CsvSink<W> {
    fn record(&mut self, s: &Sample<'_>) -> anyhow::Result<()> {
        let line = &mut self.line;
        line.clear();
        line.push_str(&num(s.t));
        for v in s.q.iter().chain(s.qd).chain(s.tau) {
            line.push(',');
            line.push_str(&num(*v));
        }
        for v in [s.kinetic_energy, s.potential_energy, s.energy()] {
            line.push(',');
            line.push_str(&num(v));
        }
        writeln!(self.out, "{line}").with_context(|| format!("cannot write '{}'", self.path))?;
        self.rows += 1;
        self.first.get_or_insert((s.t, s.energy()));
        self.last = (s.t, s.energy(), s.actuator_work, s.friction_work, s.impact_work);
        Ok(())
    }
}

/// Runs `armdyn simulate`: the model and the start state, the settings and the input, the run
/// streamed to the CSV (and recorded for the plot and the animation), then the summary, the
/// plots and the energy balance. `bare` is the main job (no option given): it also plots and
/// animates.
pub fn run(args: Args, bare: bool) -> anyhow::Result<()> {
    let args = *args.options;
    let (plot, animate) = (args.plot || bare, args.animate || bare);
    let html = args.html.clone().or_else(|| bare.then(String::new));
    let model = args.model.load()?;
    let n = model.nv();
    let excitation = args.excitation.as_ref().map(|e| excitation(e, &model)).transpose()?;
    let (fourier, excitation_line) = match excitation {
        Some((fourier, line)) => (Some(fourier), line),
        None => (None, None),
    };
    let (q0, qd0) = start_state(&args, &model, fourier.as_ref())?;
    check_times(&args, &model)?;
    if !model.is_one_axis() && (plot || animate || html.is_some()) {
        crate::usage!(
            "--plot, --animate and --html draw one-axis joints only; '{}' has multi-dof joints (the CSV has every coordinate)",
            model.name
        );
    }
    let settings = settings(&args, &model)?;
    let integrator = settings.integrator;
    // implicit Euler's Newton matrix and derivatives are nv × nv; the explicit methods need none
    let implicit = integrator == Integrator::ImplicitEuler;
    crate::memory::ensure_fits(
        &format!("simulating a {n}-joint model"),
        2.0 * crate::memory::data_bytes(n, implicit) + if implicit { 24.0 * (n * n) as f64 } else { 0.0 },
    )?;
    let input = build_input(&args, &model, &q0, fourier)?;
    let prefix = args.out.clone().unwrap_or_else(|| file_stem(&model.name));
    let total_rows = output_intervals(args.duration, args.dt) + 1;
    // the task-space controller's record of its frame (PREFIX_task.csv)
    let mut tracking = crate::simulate_task::Tracking::open(&input, &model, &prefix, total_rows)?;
    let mut sim = Simulator::new(&model, settings, input, &q0, &qd0)?;
    let csv_path = format!("{prefix}.csv");
    let file = std::fs::File::create(&csv_path).with_context(|| format!("cannot create '{csv_path}'"))?;
    let mut csv = CsvSink::new(std::io::BufWriter::new(file), &csv_path, &model)?;
    // the plot and the animation get at most about 4000 samples, the first and the last among them
    let mut recorded = match plot || animate || html.is_some() {
        true => Decimate::at_most(Trajectory::with_sizes(model.nq(), n), total_rows, 4000),
        false => Decimate::new(Trajectory::with_sizes(model.nq(), n), 0, u64::MAX),
    };
    let mut progress = Progress::new(args.duration);
    let started = std::time::Instant::now();
    let sinks = &mut (&mut csv, (&mut progress, (&mut recorded, &mut tracking)));
    let result = sim.run_into(args.duration, sinks);
    progress.finish();
    csv.flush()?;
    if let Some(t) = &mut tracking {
        t.flush()?;
    }
    let stats = result.map_err(|e| {
        let (rows, t) = (csv.rows, csv.last.0);
        e.context(format!(
            "{rows} rows (t = 0 … {} s) were written to {csv_path} before the run stopped",
            num(t)
        ))
    })?;
    summary(&model, &args, integrator, &stats, started.elapsed().as_secs_f64());
    if let Some(line) = excitation_line {
        crate::outln!("{line}");
    }
    crate::outln!("wrote {csv_path} ({} rows)", csv.rows);
    if let Some(t) = &tracking {
        crate::outln!("{}", t.report());
    }
    let title = format!("{} — {}, Δt = {} s", model.name, integrator.name(), args.dt);
    let recorded = recorded.into_inner();
    if plot {
        let (png, svg) = (format!("{prefix}.png"), format!("{prefix}.svg"));
        crate::plot::write_plots(&model, &recorded, &title, &png, &svg)?;
        crate::outln!("wrote {png}, {svg} (plot)");
        if let Some(t) = &tracking {
            crate::task_plot::write_plots(&model, t, &title, &prefix)?;
        }
    }
    if animate {
        let gif = format!("{prefix}.gif");
        let (frames, fps) = crate::animate::write_gif(&model, &recorded, &title, args.fps, &gif)?;
        crate::outln!("wrote {gif} (animation, {frames} frames at {} fps)", (fps * 1000.0).round() / 1000.0);
    }
    if let Some(path) = html {
        let path = if path.is_empty() { format!("{prefix}.html") } else { path };
        crate::view::write_trajectory_page(&model, &recorded, csv.rows, &title, &path)?;
    }
    energy_balance(csv.first, csv.last);
    Ok(())
}

/// The start state: `--q0`/`--qd0`, else the excitation's own start, else the `--keyframe`, else
/// 0.5 rad for every joint (or the nearest limit) at rest.
fn start_state(
    args: &Options,
    model: &Model,
    excitation: Option<&Fourier>,
) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let n = model.nv();
    // an excitation starts on its own trajectory
    let excitation_start = excitation.map(|fourier| {
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        fourier.eval(0.0, &mut q, &mut qd, &mut qdd);
        (q, qd)
    });
    let key = keyframe(args, model)?;
    let q0 = match (&args.q0, &excitation_start) {
        (Some(q), _) => coordinate_vector("q0", q, model, false)?,
        (None, Some((q, _))) => q.clone(),
        (None, None) if key.is_some() => key.map(|k| k.q.clone()).unwrap_or_default(),
        (None, None) => armdyn::simulate::default_start(model),
    };
    let qd0 = match (&args.qd0, &excitation_start) {
        (Some(q), _) => coordinate_vector("qd0", q, model, true)?,
        (None, Some((_, qd))) => qd.clone(),
        (None, None) if key.is_some() => key.map(|k| k.qd.clone()).unwrap_or_default(),
        (None, None) => vec![0.0; n],
    };
    Ok((q0, qd0))
}

/// The duration, the output interval and the frame rate are in range, and the CSV they ask for
/// fits (or `--large-output` says so).
fn check_times(args: &Options, model: &Model) -> anyhow::Result<()> {
    let columns = model.nq() + 2 * model.nv() + 4;
    for (what, v) in [("duration", args.duration), ("dt", args.dt)] {
        if !v.is_finite() || v <= 0.0 {
            crate::usage!("--{what} = {v} must be a finite number > 0");
        }
    }
    if !(args.fps.is_finite() && args.fps > 0.0 && args.fps <= 100.0) {
        crate::usage!("--fps = {} must be in (0, 100]", args.fps);
    }
    if args.dt > args.duration * (1.0 + 1e-9) {
        crate::usage!(
            "--dt = {} s is longer than --duration = {} s: no output interval fits; give --dt ≤ --duration",
            args.dt,
            args.duration
        );
    }
    let rows = output_intervals(args.duration, args.dt) + 1;
    let csv_bytes = rows as f64 * columns as f64 * CSV_BYTES_PER_NUMBER;
    if csv_bytes > MAX_CSV_BYTES && !args.large_output {
        crate::usage!(
            "the trajectory would be about {:.1} GB of CSV ({rows} rows of {} columns), more than the \
             {} GiB limit: use a larger --dt or a shorter --duration, or --large-output to write it anyway",
            csv_bytes / 1e9,
            columns,
            MAX_CSV_BYTES / f64::from(1u32 << 30)
        );
    }
    if output_intervals(args.duration, args.dt) > 100_000_000 {
        crate::usage!("--duration / --dt gives more than 1e8 output rows; use a larger --dt");
    }
    Ok(())
}

/// The simulator's settings from the options.
fn settings(args: &Options, model: &Model) -> anyhow::Result<Settings> {
    let torque_limits = match args.torque_limits {
        true => Some(effort_limits(model)),
        false => args.max_tau.as_deref().map(|m| per_joint("max-tau", m, model)).transpose()?,
    };
    let integrator = match args.integrator {
        IntegratorArg::Euler => Integrator::Euler,
        IntegratorArg::SemiImplicitEuler => Integrator::SemiImplicitEuler,
        IntegratorArg::Rk4 => Integrator::Rk4,
        IntegratorArg::Dopri5 => Integrator::Dopri5,
        IntegratorArg::ImplicitEuler => Integrator::ImplicitEuler,
    };
    let joint_limits = match args.joint_limits {
        LimitsArg::Stop => JointLimits::InelasticStop,
        LimitsArg::Ignore => JointLimits::Ignore,
    };
    Ok(Settings {
        integrator,
        dt: args.dt,
        friction: args.friction,
        atol: args.atol,
        rtol: args.rtol,
        joint_limits,
        torque_limits,
        max_state: args.max_state,
        wrench: wrench(args)?,
    })
}

/// A file name from a model name: letters, digits, `-` and `_` kept, anything else `_`.
fn file_stem(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

/// The run's summary: integrator, steps, evaluations, time taken, and the joint-limit counts.
fn summary(
    model: &Model,
    args: &Options,
    integrator: Integrator,
    stats: &armdyn::simulate::Stats,
    secs: f64,
) {
    let steps = match integrator {
        Integrator::Dopri5 => format!("{} steps accepted, {} rejected", stats.steps, stats.rejected),
        _ => format!("{} steps", stats.steps),
    };
    crate::outln!(
        "{}: {}, dt = {} s, {} s simulated: {steps}, {} evaluations, {:.2} s",
        model.name,
        integrator.name(),
        args.dt,
        args.duration,
        stats.evaluations,
        secs
    );
    if stats.limit_stops > 0 || stats.held_evaluations > 0 {
        crate::outln!(
            "joint limits: {} inelastic stops; {} of the evaluations with a joint held resting on its limit",
            stats.limit_stops,
            stats.held_evaluations
        );
    }
}

/// The energy line: the drift of a passive run, or the balance of the works.
fn energy_balance(first: Option<(f64, f64)>, last: (f64, f64, f64, f64, f64)) {
    let (e0, (_, e1, w_tau, w_f, w_s)) = (first.map(|f| f.1).unwrap_or(0.0), last);
    let drift = e1 - e0;
    if w_tau == 0.0 && w_f == 0.0 && w_s == 0.0 {
        crate::outln!(
            "energy drift: E({} s) − E(0) = {drift:.3e} J ({:.3e} of |E(0)| = {:.4} J)",
            num(last.0),
            drift / e0.abs().max(f64::MIN_POSITIVE),
            e0.abs()
        );
    } else {
        let stops =
            if w_s == 0.0 { String::new() } else { format!("; removed by joint-limit stops {w_s:.6} J") };
        crate::outln!(
            "energy: E({} s) − E(0) = {drift:.6} J; work of the torques {w_tau:.6} J; dissipated by friction {w_f:.6} J{stops}; balance error {:.3e} J",
            num(last.0),
            drift - w_tau + w_f + w_s
        );
    }
}
