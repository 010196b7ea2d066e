//! `armdyn identify`: dynamic parameters from a recorded trajectory (see `armdyn::identify`).
//!
//! Reads a log in the layout `armdyn simulate` writes, stacks the regressor with the friction
//! columns, fits the base parameters (ols, wls) or a physically consistent full set (physical),
//! prints the fit and writes a JSON report and, for a URDF model, the URDF with the identified
//! `<inertial>` and `<dynamics>`.

use anyhow::Context;
use armdyn::identify::{self, Columns, Log, Method};
use armdyn::Model;

/// Arguments of `armdyn identify`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: crate::args::ModelArg,
    /// The recorded trajectory: a CSV with t, q_<joint>, qd_<joint>, tau_<joint> and optionally
    /// qdd_<joint> columns (other columns are ignored; missing q̇ or q̈ are differentiated by a
    /// 7-point Savitzky–Golay filter).
    #[arg(long, value_name = "LOG.csv", required_unless_present = "base_parameters")]
    pub data: Option<String>,
    /// Friction columns: none, viscous (b q̇) or full (b q̇ + τ_c sign(q̇), symmetric as URDF)
    /// [default: full; with --payload none: the model's friction is taken as known, and
    /// viscous or full re-fits the arm's friction alongside the payload].
    #[arg(long, value_parser = crate::args::FrictionParser)]
    pub friction: Option<armdyn::Friction>,
    /// Estimate the payload (a tool, a part) carried on FRAME (a link, a fixed joint or a joint)
    /// instead of the arm's parameters: --model is then the arm without it (catalogue or
    /// identified), and the report gives the payload's ten parameters with their standard
    /// deviations, mass, centre of mass and inertia in FRAME's axes, and what the log cannot see;
    /// --urdf-out writes the arm with the payload as a link fixed to FRAME.
    #[arg(long, value_name = "FRAME", conflicts_with = "base_parameters")]
    pub payload: Option<String>,
    /// The fit: ols (least squares on the base parameters), wls (rows weighted by 1/σ per joint)
    /// or physical (the physically consistent full parameter set with the least residual: the ols
    /// fit itself whenever that is physical; the catalogue decides only what the data leave free).
    #[arg(long, value_enum, default_value = "physical")]
    pub method: MethodArg,
    /// Write the report (base parameters with names, the full parameter set per body, friction,
    /// fit statistics) as JSON.
    #[arg(long, value_name = "ID.json")]
    pub output: Option<String>,
    /// Write the model's URDF with the identified <inertial> and <dynamics> (needs a URDF model).
    #[arg(long, value_name = "ID.urdf")]
    pub urdf_out: Option<String>,
    /// A second log, not used in the fit: report how well the catalogue and the identified
    /// parameters predict its torques (relative RMS error), and plot it with --plot.
    #[arg(long, value_name = "LOG.csv")]
    pub validate: Option<String>,
    /// Write a PNG comparing, per joint, the measured torques with the predictions of the
    /// catalogue model and of the identified one.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<String>,
    /// Print the model's base parameters (the identifiable combinations) and stop.
    #[arg(long)]
    pub base_parameters: bool,
}

/// The `--method` choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Ordinary least squares on the base parameters.
    Ols,
    /// Weighted least squares.
    Wls,
    /// Physically consistent full parameter set.
    Physical,
}

/// The URDF text of a model spec, if it is one: a built-in real arm or a .urdf file.
fn urdf_text(spec: &str) -> anyhow::Result<Option<(String, String)>> {
    Ok(armdyn::ModelSpec::parse(spec)?.urdf_text()?)
}

/// Runs `armdyn identify`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let model = args.model.load()?;
    model.require_one_axis("the identification")?;
    let friction: armdyn::Friction = match (args.friction, &args.payload) {
        (Some(f), _) => f,
        (None, None) => armdyn::Friction::Full,
        (None, Some(_)) => armdyn::Friction::None,
    };
    let columns = Columns::from_friction(friction);
    if args.base_parameters {
        return list_base_parameters(&model, columns);
    }
    let Some(data) = &args.data else { crate::usage!("--data LOG.csv is required") };
    let text = std::fs::read_to_string(data).with_context(|| format!("cannot read '{data}'"))?;
    let log = Log::from_csv(&text, data, &model)?;
    let method = match args.method {
        MethodArg::Ols => Method::Ols,
        MethodArg::Wls => Method::Wls,
        MethodArg::Physical => Method::Physical,
    };
    let urdf = match &args.urdf_out {
        Some(_) => Some(urdf_text(&args.model.spec)?.ok_or_else(|| {
            crate::Usage(format!(
                "--urdf-out needs a URDF model (a built-in arm or a .urdf file), not '{}'",
                args.model.spec
            ))
        })?),
        None => None,
    };
    if let Some(frame) = &args.payload {
        let run = crate::identify_payload::PayloadRun {
            spec: &args.model.spec,
            frame,
            log: (&log, data),
            options: identify::PayloadOptions { method, friction },
            output: args.output.as_deref(),
            validate: args.validate.as_deref(),
            plot: args.plot.as_deref(),
            urdf_out: args.urdf_out.as_deref().zip(urdf),
        };
        return crate::identify_payload::run(&model, run);
    }
    let id = identify::identify(&model, &log, columns, method)?;
    for line in id.summary(&model, &log, method) {
        crate::outln!("{line}");
    }
    let identified = identify::model_with_parameters(&model, columns, &id.parameters);
    if let Some(path) = &args.output {
        let json = id.report(&model, &log, method, identified.as_ref().ok());
        std::fs::write(path, serde_json::to_string_pretty(&json)? + "\n")
            .with_context(|| format!("cannot write '{path}'"))?;
        crate::outln!("wrote {path}");
    }
    let validation = args.validate.as_deref().map(|path| validate(&model, &id, path)).transpose()?;
    if let Some(path) = &args.plot {
        plot(path, &model, validation.as_ref().unwrap_or(&log), &id)?;
        crate::outln!("wrote {path} (measured torques and the two models' predictions)");
    }
    if let (Some(path), Some((text, source))) = (&args.urdf_out, urdf) {
        let identified = identified.context("the identified parameters are not physically consistent")?;
        let out = armdyn::loaders::urdf_write::with_dynamics(&text, &source, &identified)?;
        std::fs::write(path, out).with_context(|| format!("cannot write '{path}'"))?;
        crate::outln!("wrote {path} (loads as a model with the identified dynamics)");
    }
    Ok(())
}

/// `--base-parameters`: the identifiable combinations of the model's parameters.
fn list_base_parameters(model: &Model, columns: Columns) -> anyhow::Result<()> {
    let base = identify::base_parameters(model, columns, 40, 7)?;
    let names = base.names(&columns.names(model));
    crate::outln!(
        "model {}: {} parameters, {} base parameters (identifiable combinations):",
        model.name,
        columns.count(model),
        base.len()
    );
    for (k, name) in names.iter().enumerate() {
        crate::outln!("  β{:<3} = {name}", k + 1);
    }
    Ok(())
}

/// `--validate LOG`: the relative RMS torque error of the catalogue and of the identified
/// parameters on a held-out log (printed); the log, for the plot.
fn validate(model: &Model, id: &identify::Identification, path: &str) -> anyhow::Result<Log> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read '{path}'"))?;
    let held_out = Log::from_csv(&text, path, model)?;
    crate::outln!("{}", identify::validate(model, id, &held_out)?.summary(path));
    Ok(held_out)
}

/// The comparison plot: measured τ, the catalogue's prediction and the identified one, on at most
/// about 2000 samples of the log.
fn plot(path: &str, model: &Model, log: &Log, id: &identify::Identification) -> anyhow::Result<()> {
    let every = log.t.len().div_ceil(2000).max(1);
    let rows: Vec<usize> = (0..log.t.len()).step_by(every).collect();
    let predict = |p: &nalgebra::DVector<f64>| -> anyhow::Result<Vec<Vec<f64>>> {
        rows.iter()
            .map(|&r| {
                Ok(identify::predicted_torque(model, id.columns, p, &log.q[r], &log.qd[r], &log.qdd[r])?
                    .as_slice()
                    .to_vec())
            })
            .collect()
    };
    let t: Vec<f64> = rows.iter().map(|&r| log.t[r]).collect();
    let measured: Vec<Vec<f64>> = rows.iter().map(|&r| log.tau[r].clone()).collect();
    let catalogue = predict(&id.catalogue)?;
    let identified = predict(&id.parameters)?;
    let title = format!("{}: measured torques, catalogue and identified models", model.name);
    // one panel per column of τ (the independent joints' on a model with coupled joints)
    let [_, _, joints] = armdyn::simulate::coordinate_names(model);
    crate::plot::write_torque_comparison(
        path,
        &title,
        &t,
        &joints.iter().map(String::as_str).collect::<Vec<_>>(),
        &measured,
        &[("catalogue", catalogue), ("identified", identified)],
    )
}
