//! `armdyn eval`: every term of the equation of motion for states read as JSON Lines.
//!
//! The contract (also in README.md, "CLI reference"):
//!
//! - Input: one JSON object per line, `{"q": [...], "qd": [...], "qdd": [...], "tau": [...],
//!   "fext": [[...], ...]}`. Only `q` is required; `qd` defaults to zeros. `q` has nq entries
//!   (nv, plus one per quaternion: a floating base's q is its position and quaternion x, y, z,
//!   w, then the joints'), `qd`, `qdd` and `tau` nv, in model order. `fext` is one
//!   `[f_x, f_y, f_z, n_x, n_y, n_z]` per joint (force first), each on the joint's body in its
//!   frame about its origin (Pinocchio's convention), applied to `tau` and `qdd`.
//!   Unknown keys are an error (a typo such as `"qdd "` must not be silently ignored), and so
//!   is `null` for a vector. Empty or blank lines are an error too, so that output line k always
//!   answers input line k.
//! - Output: one JSON object per input line, keys in this order: `M`, `C` (lists of rows), `g`,
//!   `bias` (= C q̇ + g), `tau` (only when `qdd` was given), `qdd` (only when `tau` was given),
//!   `kinetic_energy`, `potential_energy`; for a model with joint springs or gravity
//!   compensation (MJCF) also `spring_torque`, `spring_energy`, `gravcomp_torque` (the passive
//!   terms, never mixed into M, C, g, bias or tau). Numbers are printed in the shortest form that parses
//!   back to the same f64.
//! - Errors: the first bad line stops the run with `error: line N: …` on stderr and exit
//!   status 1; every line before it has been written and flushed.
//!
//! Lines are read in chunks; a large chunk is evaluated in parallel with
//! [`crate::workspace::map`] and written in input order, so the bytes written do not depend on
//! the number of threads. A chunk ends early when no more input is buffered, so a program that
//! writes one line and waits for the answer gets it.

use std::fs::File;
use std::io::{self, BufRead, BufReader, BufWriter, Read, Write};
use std::path::PathBuf;

use anyhow::{anyhow, Context};
use armdyn::batch::{self, State};
use armdyn::{Friction, Model};

use crate::eval_frame::{frame_record, FrameSettings, ReferenceArg};
use crate::eval_input::{parse_line, Line};
use crate::eval_record::{
    check_record, format_record, output_line, round_record, CentroidalRecord, Extras, Keys, Passive, Record,
};
use crate::workspace::{self, Workspace};

/// Most lines evaluated per chunk.
const CHUNK_LINES: usize = 4096;
/// Fewest lines in a chunk for it to be evaluated in parallel (below this, threads cost more).
const PARALLEL_MIN_LINES: usize = 256;
/// Input buffer size: large, so that chunks of a file are large.
const INPUT_BUFFER_BYTES: usize = 1 << 20;
/// The longest input line, in bytes (64 MiB: four vectors of a million joints fit). A longer
/// line is an error naming it, so that a stream without line breaks (`--input /dev/zero`)
/// cannot exhaust memory.
pub const MAX_LINE_BYTES: usize = 64 << 20;
/// A chunk ends once its lines hold this many bytes (bounds the memory of a chunk).
const CHUNK_BYTES: usize = 16 << 20;
/// From this many joints on, records (M and C: 2 nv² numbers) are evaluated one at a time and
/// serialized straight to the output instead of built whole in memory.
const STREAM_RECORD_NV: usize = 256;
/// The UTF-8 byte-order mark, skipped at the start of the input.
const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

/// Arguments of `armdyn eval`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: crate::args::ModelArg,
    /// Friction terms added to `tau` and removed in `qdd`: none, viscous (B q̇) or full
    /// (B q̇ + τ_c sign(q̇)).
    #[arg(long, value_parser = crate::args::FrictionParser, default_value = "full")]
    pub friction: Friction,
    #[command(flatten)]
    pub gravity: crate::args::GravityArg,
    /// Read states from FILE instead of standard input ("-" is standard input).
    #[arg(long, value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Write results to FILE instead of standard output ("-" is standard output).
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Which implementation computes the record: the recursive algorithms (RNEA, CRBA, ABA and
    /// the O(n²) Coriolis algorithm), the Euler–Lagrange route (M from Jacobians, C from the
    /// Christoffel symbols of M, g = ∂P/∂q, by dual numbers; O(n⁴), for checking), or both: the
    /// recursive record plus `max_difference`, the largest |recursive − lagrange| per quantity.
    #[arg(long, value_enum, default_value_t = Method::Recursive)]
    pub method: Method,
    /// Also print the Christoffel symbols of the first kind,
    /// `c_ijk = ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k)`, as `christoffel[i][j][k]`
    /// (so that `C_kj = Σ_i c_ijk q̇_i`).
    #[arg(long)]
    pub christoffel: bool,
    /// Also print the joint-torque regressor Y(q, q̇, q̈) as `regressor` (nv rows of 10·nv:
    /// column 10 j + k is parameter k of body j, [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz,
    /// I_yz, I_zz] in its joint frame, as Pinocchio), so that Y π = τ without friction and
    /// armature; q̈ = 0 when the line has none.
    #[arg(long)]
    pub regressor: bool,
    /// Round every number of the output to N significant digits (1–17) [default: the shortest
    /// text that reads back as the same double]. The last digits of a full-precision result can
    /// differ between CPUs (fused multiply-adds, ≈ 1e-15 relative); 12 digits do not.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=17))]
    pub digits: Option<u32>,
    /// Also print the analytical derivatives (lists of rows, row i = output i, column j =
    /// input j, honouring --friction and --gravity): `dtau_dq`, `dtau_dqd` (when qdd is
    /// given), `dqdd_dq`, `dqdd_dqd`, `dqdd_dtau` = M⁻¹ (when tau is given), `dg_dq` (always).
    #[arg(long)]
    pub derivatives: bool,
    /// Also print the task-space quantities of this frame (a link, fixed joint or joint name):
    /// frame_placement, frame_jacobian, frame_velocity, frame_acceleration and
    /// frame_classical_acceleration (when qdd is given), frame_jacobian_dot,
    /// frame_bias_acceleration, osim_inertia (Λ, or null with osim_sigma_min near a
    /// singularity), osim_inertia_inverse; 6-vectors and rows linear first [v; ω]. Added to
    /// the record whatever --only selects.
    #[arg(long, value_name = "NAME")]
    pub frame: Option<String>,
    /// Where --frame's 6-vectors and Jacobians are expressed: the frame's axes at its origin
    /// (local), world axes at the world origin (world), world axes at the frame origin.
    #[arg(long, value_enum, default_value_t = ReferenceArg::LocalWorldAligned, requires = "frame")]
    pub reference: ReferenceArg,
    /// With --frame: also print kinematic_hessian, [i][j][k] = ∂J_ij/∂q_k (6 × nv × nv).
    #[arg(long, requires = "frame")]
    pub hessian: bool,
    /// Also print com (the whole robot's centre of mass, world) and centroidal_momentum
    /// (h_g = A_g q̇: the linear momentum m ċ, then the angular momentum about the centre of
    /// mass, world axes).
    #[arg(long)]
    pub centroidal: bool,
    /// Only these keys of the record, comma separated (of M, C, g, bias, tau, qdd,
    /// kinetic_energy, potential_energy; recursive method): each computed by its own algorithm,
    /// so that only M and C need memory quadratic in the number of joints (`--only tau` on a
    /// 10,000-joint chain takes megabytes).
    #[arg(long, value_delimiter = ',', value_name = "KEYS")]
    pub only: Option<Vec<String>>,
    /// Worker threads for large inputs [default: all cores].
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
    pub threads: Option<u32>,
}

/// The `--method` choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// The recursive algorithms (fast).
    Recursive,
    /// The Euler–Lagrange route (independent, O(n⁴)).
    Lagrange,
    /// Both, with the largest difference per quantity.
    Both,
}

/// How each record is computed: the choices that apply to every line, read by
/// [`evaluate_record`].
#[derive(Clone, Copy, Debug)]
struct Settings {
    friction: Friction,
    method: Method,
    christoffel: bool,
    regressor: bool,
    digits: Option<u32>,
    derivatives: bool,
    frame: Option<FrameSettings>,
    centroidal: bool,
    /// The keys of the record (`--only`).
    keys: Keys,
}

/// Runs `armdyn eval`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let model = args.gravity.apply(args.model.load()?)?;
    let settings = Settings {
        friction: args.friction,
        method: args.method,
        christoffel: args.christoffel,
        regressor: args.regressor,
        digits: args.digits,
        derivatives: args.derivatives,
        frame: args
            .frame
            .as_deref()
            .map(|name| FrameSettings::new(&model, name, args.reference, args.hessian))
            .transpose()?,
        centroidal: args.centroidal,
        keys: match &args.only {
            Some(list) => Keys::parse(list).map_err(crate::Usage)?,
            None => Keys::ALL,
        },
    };
    if !settings.keys.all() && (settings.method != Method::Recursive || settings.christoffel) {
        crate::usage!("--only goes with the recursive method and without --christoffel");
    }
    let input: Box<dyn Read> = match &args.input {
        Some(path) if path.as_os_str() != "-" => Box::new(
            File::open(path).with_context(|| format!("cannot open input file '{}'", path.display()))?,
        ),
        _ => Box::new(io::stdin()),
    };
    let output: Box<dyn Write> = match &args.output {
        Some(path) if path.as_os_str() != "-" => Box::new(
            File::create(path).with_context(|| format!("cannot create output file '{}'", path.display()))?,
        ),
        _ => Box::new(io::stdout()),
    };
    let threads = match args.threads {
        Some(k) => k as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = match threads {
        1 => None,
        k => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .with_context(|| format!("cannot start {k} threads"))?,
        ),
    };
    let n = model.nv() as f64;
    let christoffel = if args.christoffel { n * n * n * 41.0 } else { 0.0 };
    // --hessian: 6 nv² numbers a record, as numbers and as JSON text
    let hessian = if args.hessian { 6.0 * n * n * 41.0 } else { 0.0 };
    // M (and its factor, for Λ) are nv × nv
    let matrices =
        settings.keys.matrices() || settings.derivatives || settings.regressor || settings.frame.is_some();
    crate::memory::ensure_fits(
        &format!("evaluating a {}-joint model with {threads} threads", model.nv()),
        threads as f64 * crate::memory::data_bytes(model.nv(), matrices)
            + (record_bytes(model.nv(), matrices) + christoffel + hessian)
                * lines_per_chunk(model.nv(), matrices) as f64,
    )?;
    let mut reader = BufReader::with_capacity(INPUT_BUFFER_BYTES, input);
    let mut writer = BufWriter::new(output);
    match eval_stream(&model, settings, pool.as_ref(), &mut reader, &mut writer) {
        // The reader of our output went away (e.g. `armdyn eval | head`): not an error.
        Err(EvalError::Write(e)) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
        Err(EvalError::Write(e)) => {
            Err(anyhow!(e).context(format!("cannot write {}", describe(&args.output, "stdout"))))
        }
        Err(EvalError::Read(e)) => {
            Err(anyhow!(e).context(format!("cannot read {}", describe(&args.input, "stdin"))))
        }
        Err(EvalError::Line(line, message)) => {
            Err(anyhow!("line {line}: {}", armdyn::error::one_line(&message)))
        }
        Ok(()) => Ok(()),
    }
}

/// Why a run stopped.
#[derive(Debug)]
enum EvalError {
    /// Reading the input failed.
    Read(io::Error),
    /// Writing the output failed.
    Write(io::Error),
    /// Input line (1-based) was bad; the message says why.
    Line(usize, String),
}

/// Names an input or output for messages: its path, or `standard` when none was given.
fn describe(path: &Option<PathBuf>, standard: &str) -> String {
    match path {
        Some(p) if p.as_os_str() != "-" => format!("'{}'", p.display()),
        _ => standard.to_string(),
    }
}

/// Bytes of one record of an `nv`-joint model in memory: M and C (when asked for) as numbers
/// and as JSON text, and the vectors.
fn record_bytes(nv: usize, matrices: bool) -> f64 {
    let n = nv as f64;
    let m = if matrices { 2.0 * n * n * (8.0 + 25.0) } else { 0.0 };
    m + 8.0 * 25.0 * n + 1000.0
}

/// Lines per chunk: [`CHUNK_LINES`], fewer for large models so that a chunk's records take at
/// most about [`CHUNK_BYTES`], and one (streamed) from [`STREAM_RECORD_NV`] joints on when the
/// records hold M and C.
fn lines_per_chunk(nv: usize, matrices: bool) -> usize {
    if matrices && nv >= STREAM_RECORD_NV {
        return 1;
    }
    ((CHUNK_BYTES as f64 / record_bytes(nv, matrices)) as usize).clamp(1, CHUNK_LINES)
}

/// Evaluates every line of `reader` and writes one JSON line per input line to `writer`,
/// flushing after each chunk; stops at the first bad line. Large chunks run on `pool`.
fn eval_stream(
    model: &Model,
    settings: Settings,
    pool: Option<&rayon::ThreadPool>,
    reader: &mut BufReader<Box<dyn Read>>,
    writer: &mut impl Write,
) -> Result<(), EvalError> {
    let mut chunk: Vec<Vec<u8>> = Vec::with_capacity(CHUNK_LINES);
    let mut first_line = 1;
    // M (and its factor, for Λ) are nv × nv
    let matrices =
        settings.keys.matrices() || settings.derivatives || settings.regressor || settings.frame.is_some();
    let lines_per_chunk = lines_per_chunk(model.nv(), matrices);
    loop {
        chunk.clear();
        let mut bytes = 0;
        while chunk.len() < lines_per_chunk && bytes < CHUNK_BYTES {
            let mut line = Vec::new();
            let got = reader
                .by_ref()
                .take(MAX_LINE_BYTES as u64 + 1)
                .read_until(b'\n', &mut line)
                .map_err(EvalError::Read)?;
            if got == 0 {
                break;
            }
            if line.len() > MAX_LINE_BYTES {
                writer.flush().map_err(EvalError::Write)?;
                return Err(EvalError::Line(
                    first_line + chunk.len(),
                    format!(
                        "the line is longer than {} MiB without a line break (the limit of an input line)",
                        MAX_LINE_BYTES >> 20
                    ),
                ));
            }
            if first_line == 1 && chunk.is_empty() && line.starts_with(UTF8_BOM) {
                // a byte-order mark before the first line, as editors on Windows write
                line.drain(..UTF8_BOM.len());
            }
            bytes += line.len();
            chunk.push(line);
            // Do not block for more input while lines are waiting for their answers.
            if reader.buffer().is_empty() {
                break;
            }
        }
        if chunk.is_empty() {
            return Ok(());
        }
        if lines_per_chunk == 1 {
            // A large model: evaluate, check and serialize the record straight to the output.
            let mut ws = Workspace::new(model);
            let result = eval_line_parts(model, &mut ws, &chunk[0], settings)
                .and_then(|(e, x)| check_record(&e, &x).map(|()| (e, x)));
            match result {
                Ok((e, x)) => {
                    serde_json::to_writer(&mut *writer, &output_line(&e, &x))
                        .map_err(|e| EvalError::Write(e.into()))?;
                    writer.write_all(b"\n").map_err(EvalError::Write)?;
                    writer.flush().map_err(EvalError::Write)?;
                }
                Err(message) => {
                    writer.flush().map_err(EvalError::Write)?;
                    return Err(EvalError::Line(first_line, message));
                }
            }
            first_line += 1;
            continue;
        }
        let parallel = pool.filter(|_| chunk.len() >= PARALLEL_MIN_LINES);
        let results = if settings.plain() && !has_passive(model) {
            eval_lines_in_lanes(model, &chunk, settings, parallel)
        } else {
            workspace::map(model, &chunk, parallel, |ws, line| eval_line(model, ws, line, settings))
        };
        for (k, result) in results.into_iter().enumerate() {
            match result {
                Ok(bytes) => writer.write_all(&bytes).map_err(EvalError::Write)?,
                Err(message) => {
                    writer.flush().map_err(EvalError::Write)?;
                    return Err(EvalError::Line(first_line + k, message));
                }
            }
        }
        writer.flush().map_err(EvalError::Write)?;
        first_line += chunk.len();
    }
}

impl Settings {
    /// Only the contract's keys by the recursive route: what `batch::evaluate` computes.
    fn plain(&self) -> bool {
        self.method == Method::Recursive
            && !self.christoffel
            && !self.regressor
            && !self.derivatives
            && self.frame.is_none()
            && !self.centroidal
            && self.keys.all()
    }
}

/// The lines of a chunk by [`batch::evaluate`], which takes consecutive states of the same
/// shape L at a time in SIMD lanes (the same bits as one by one): parse every line, evaluate
/// the states that parsed, format every record; each line's result (or what is wrong with it)
/// in input order.
fn eval_lines_in_lanes(
    model: &Model,
    chunk: &[Vec<u8>],
    settings: Settings,
    pool: Option<&rayon::ThreadPool>,
) -> Vec<Result<Vec<u8>, String>> {
    let parsed = workspace::map(model, chunk, pool, |_, line: &Vec<u8>| {
        let line = line.strip_suffix(b"\n").unwrap_or(line);
        parse_line(model, line.strip_suffix(b"\r").unwrap_or(line))
    });
    let mut states: Vec<State> = Vec::with_capacity(parsed.len());
    // the lines with external forces: their τ and q̈ are computed again with the forces
    let mut forces: Vec<Option<Vec<[f64; 6]>>> = Vec::with_capacity(parsed.len());
    let slots: Vec<Result<(), String>> = parsed
        .into_iter()
        .map(|p| {
            p.and_then(|line| match line {
                Line { fext: Some(_), state } if state.qdd.is_none() && state.tau.is_none() => {
                    Err("fext acts on tau (through qdd) and qdd (through tau): give qdd or tau with it"
                        .into())
                }
                line => Ok(line),
            })
            .map(|Line { state, fext }| {
                states.push(state);
                forces.push(fext);
            })
        })
        .collect();
    let evaluated = match pool {
        Some(workers) => workers.install(|| batch::evaluate(model, &states, settings.friction)),
        None => batch::evaluate_sequential(model, &states, settings.friction),
    };
    let mut evaluated = evaluated.into_iter().zip(states.iter().zip(forces));
    let mut data: Option<armdyn::Data> = None;
    slots
        .into_iter()
        .map(|slot| {
            slot?;
            let (evaluation, (state, fext)) =
                evaluated.next().ok_or("internal error: a state without its evaluation")?;
            let mut e: Record = evaluation.map_err(|e| e.to_string())?.into();
            if let Some(fext) = fext {
                let data = data.get_or_insert_with(|| armdyn::Data::new(model));
                with_forces(model, data, state, &fext, settings.friction, &mut e)
                    .map_err(|e| e.to_string())?;
            }
            let mut extras = Extras::default();
            if let Some(digits) = settings.digits {
                round_record(&mut e, &mut extras, digits);
            }
            format_record(&e, &extras)
        })
        .collect()
}

/// Parses, evaluates and formats one input line (with its line break): the JSON output line,
/// or what is wrong with the line.
fn eval_line(model: &Model, ws: &mut Workspace, line: &[u8], settings: Settings) -> Result<Vec<u8>, String> {
    let (evaluation, extras) = eval_line_parts(model, ws, line, settings)?;
    format_record(&evaluation, &extras)
}

/// Parses and evaluates one input line (with its line break), or says what is wrong with it.
fn eval_line_parts(
    model: &Model,
    ws: &mut Workspace,
    line: &[u8],
    settings: Settings,
) -> Result<(Record, Extras), String> {
    let line = line.strip_suffix(b"\n").unwrap_or(line);
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    let Line { state, fext } = parse_line(model, line)?;
    if fext.is_some() && state.qdd.is_none() && state.tau.is_none() {
        return Err("fext acts on tau (through qdd) and qdd (through tau): give qdd or tau with it".into());
    }
    let (mut evaluation, mut extras) =
        evaluate_record(model, ws, &state, fext.as_deref(), settings).map_err(|e| e.to_string())?;
    if let Some(digits) = settings.digits {
        round_record(&mut evaluation, &mut extras, digits);
    }
    Ok((evaluation, extras))
}

/// Computes one output record from a parsed state, as `settings` asks.
fn evaluate_record(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    fext: Option<&[[f64; 6]]>,
    settings: Settings,
) -> armdyn::Result<(Record, Extras)> {
    let friction = settings.friction;
    let data = &mut ws.data;
    let mut extras = Extras::default();
    let mut evaluation = match settings.method {
        _ if !settings.keys.all() => selected(model, data, state, settings)?,
        Method::Recursive => batch::evaluate_state(model, data, state, friction)?.into(),
        Method::Lagrange => batch::evaluate_state_lagrange(model, state, friction)?.into(),
        Method::Both => {
            let recursive = batch::evaluate_state(model, data, state, friction)?;
            let lagrange = batch::evaluate_state_lagrange(model, state, friction)?;
            extras.max_difference = Some(recursive.max_abs_differences(&lagrange));
            recursive.into()
        }
    };
    if let Some(fext) = fext {
        with_forces(model, data, state, fext, friction, &mut evaluation)?;
    }
    if settings.christoffel {
        // lagrange::christoffel gives [k][(i, j)] = c_ijk; print [i][j][k].
        let c = armdyn::lagrange::christoffel(model, &state.q)?;
        let n = model.nv();
        extras.christoffel =
            Some((0..n).map(|i| (0..n).map(|j| (0..n).map(|k| c[k][(i, j)]).collect()).collect()).collect());
    }
    if settings.regressor {
        use armdyn::algorithms::regressor::{joint_torque_regressor, Regressor};
        let n = model.nv();
        let mut reg = Regressor::new(model);
        let zeros = vec![0.0; n];
        let qdd = state.qdd.as_deref().unwrap_or(&zeros);
        let y = joint_torque_regressor(model, data, &mut reg, &state.q, &state.qd, qdd)?;
        extras.regressor = Some((0..n).map(|i| y.row(i).iter().copied().collect()).collect());
    }
    extras.passive = passive_record(model, data, &state.q)?;
    if let Some(frame) = &settings.frame {
        extras.frame = Some(frame_record(model, data, state, frame)?);
    }
    if settings.centroidal {
        let (data, centroidal) = ws.with_centroidal(model);
        let h = armdyn::centroidal_momentum(model, data, centroidal, &state.q, &state.qd)?;
        let (c, h) = (centroidal.com, h.to_array());
        extras.centroidal = Some(CentroidalRecord {
            com: [c.x, c.y, c.z],
            centroidal_momentum: armdyn::algorithms::frame_motion::LINEAR_FIRST.map(|k| h[k]),
        });
    }
    if settings.derivatives {
        let (data, derivatives) = ws.with_derivatives(model);
        extras.derivatives =
            Some(crate::linearize::derivative_record(model, data, derivatives, state, friction)?);
    }
    Ok((evaluation, extras))
}

/// The keys `--only` asks for, each by its own algorithm (nothing quadratic in nv unless M or C
/// is asked for).
fn selected(
    model: &Model,
    data: &mut armdyn::Data,
    state: &State,
    settings: Settings,
) -> armdyn::Result<Record> {
    let (keys, friction, q, qd) = (settings.keys, settings.friction, &state.q, &state.qd);
    let mut r = Record::default();
    if keys.has("M") {
        r.mass_matrix = Some(armdyn::crba(model, data, q)?.clone());
    }
    if keys.has("C") {
        r.coriolis = Some(armdyn::coriolis(model, data, q, qd)?.clone());
    }
    if keys.has("g") {
        r.gravity_torque = Some(armdyn::gravity(model, data, q)?.clone());
    }
    if keys.has("bias") {
        r.bias = Some(armdyn::bias(model, data, q, qd)?.clone());
    }
    if let (true, Some(qdd)) = (keys.has("tau"), &state.qdd) {
        r.tau = Some(armdyn::rnea(model, data, q, qd, qdd, friction)?.clone());
    }
    if let (true, Some(tau)) = (keys.has("qdd"), &state.tau) {
        r.qdd = Some(armdyn::aba(model, data, q, qd, tau, friction)?.clone());
    }
    if keys.has("kinetic_energy") {
        r.kinetic_energy = Some(armdyn::kinetic_energy(model, data, q, qd)?);
    }
    if keys.has("potential_energy") {
        r.potential_energy = Some(armdyn::potential_energy(model, data, q)?);
    }
    Ok(r)
}

/// τ and q̈ of a record again, with the external forces `fext` (a line's `[f; n]` rows, one per
/// joint): `rnea_with_forces` where the record has τ, `aba_with_forces` where it has q̈.
fn with_forces(
    model: &Model,
    data: &mut armdyn::Data,
    state: &State,
    fext: &[[f64; 6]],
    friction: Friction,
    record: &mut Record,
) -> armdyn::Result<()> {
    use armdyn::spatial::{Force, Vec3};
    let forces: Vec<Force> =
        fext.iter().map(|r| Force::new(Vec3::new(r[3], r[4], r[5]), Vec3::new(r[0], r[1], r[2]))).collect();
    let (q, qd) = (&state.q, &state.qd);
    if let (Some(_), Some(qdd)) = (&record.tau, &state.qdd) {
        record.tau = Some(armdyn::rnea_with_forces(model, data, q, qd, qdd, &forces, friction)?.clone());
    }
    if let (Some(_), Some(tau)) = (&record.qdd, &state.tau) {
        record.qdd = Some(armdyn::aba_with_forces(model, data, q, qd, tau, &forces, friction)?.clone());
    }
    Ok(())
}

/// Whether the model has passive terms beyond friction (springs, gravity compensation).
fn has_passive(model: &Model) -> bool {
    !model.springs().is_empty() || !model.gravity_compensation().is_empty()
}

/// `spring_torque`, `spring_energy`, `gravcomp_torque` of a model with springs or gravity
/// compensation (none otherwise).
fn passive_record(model: &Model, data: &mut armdyn::Data, q: &[f64]) -> armdyn::Result<Option<Passive>> {
    if !has_passive(model) {
        return Ok(None);
    }
    let n = model.nv();
    let (mut spring, mut gravcomp) = (None, None);
    if !model.springs().is_empty() {
        let mut tau = vec![0.0; n];
        model.spring_torque(q, &mut tau);
        spring = Some(tau);
    }
    if !model.gravity_compensation().is_empty() {
        let (mut tau, mut forces) = (vec![0.0; n], vec![[0.0; 6]; model.nv_full()]);
        armdyn::algorithms::passive::gravity_compensation(model, data, q, &mut tau, &mut forces)?;
        gravcomp = Some(tau);
    }
    let energy = spring.as_ref().map(|_| model.spring_energy(q));
    Ok(Some(Passive { spring_torque: spring, spring_energy: energy, gravcomp_torque: gravcomp }))
}
