//! `armdyn`: the command line of the armdyn dynamics library.
//!
//! The binary is thin: it parses arguments, calls the library and formats results. Each
//! subcommand lives in its own module with an `Args` struct and a `run` function.

mod animate;
mod args;
mod bench;
mod eval;
mod eval_frame;
mod eval_input;
mod eval_record;
mod identify;
mod identify_payload;
mod info;
mod info_extras;
mod linearize;
mod memory;
mod plot;
mod simulate;
mod simulate_task;
mod symbolic;
mod task_plot;
mod view;
mod workspace;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// Writes to standard output. A closed pipe (e.g. `armdyn info | head`) ends the program quietly
/// with status 0, as other command-line tools do; any other write error is reported.
pub fn write_stdout(text: std::fmt::Arguments) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(text).and_then(|()| stdout.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to standard output: {e}");
        std::process::exit(1);
    }
}

/// An error in the command line itself: an option's value out of range, of the wrong length for
/// the model, or options that do not go together. `armdyn` exits with status 2 for these, as for
/// clap's own argument errors, and 1 when a run fails on its inputs (a model file, an input line,
/// a diverging simulation, I/O).
#[derive(Debug)]
pub struct Usage(pub String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// Returns a [`Usage`] error (exit status 2) from the enclosing function, like `anyhow::bail!`.
#[macro_export]
macro_rules! usage {
    ($($t:tt)*) => { return Err(anyhow::Error::new($crate::Usage(format!($($t)*)))) };
}

/// `println!` through [`write_stdout`].
#[macro_export]
macro_rules! outln {
    () => { $crate::write_stdout(format_args!("\n")) };
    ($($t:tt)*) => { $crate::write_stdout(format_args!("{}\n", format_args!($($t)*))) };
}

/// `print!` through [`write_stdout`].
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => { $crate::write_stdout(format_args!($($t)*)) };
}

/// Dynamics of robot arms: τ = M(q) q̈ + C(q, q̇) q̇ + B q̇ + τ_c sign(q̇) + g(q).
#[derive(Parser)]
#[command(name = "armdyn", version, about, long_about = None, after_help = MAIN_EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate M, C, g, bias, τ, q̈ and energies for states read as JSON Lines.
    #[command(after_help = EVAL_EXAMPLES)]
    Eval(eval::Args),
    /// Describe a model: joints, bodies, masses, warnings.
    #[command(after_help = INFO_EXAMPLES)]
    Info(info::Args),
    /// Simulate an arm in time and write a trajectory, plot, animation and 3-D page.
    #[command(after_help = SIMULATE_EXAMPLES)]
    Simulate(simulate::Args),
    /// Time the algorithms on random states.
    #[command(after_help = BENCH_EXAMPLES)]
    Bench(bench::Args),
    /// Identify the dynamic parameters of an arm from a recorded trajectory.
    #[command(after_help = IDENTIFY_EXAMPLES)]
    Identify(identify::Args),
    /// State-space matrices A, B of ẋ = f(x, τ) at one state (and of one integrator step).
    #[command(after_help = LINEARIZE_EXAMPLES)]
    Linearize(linearize::Args),
    /// Closed forms of M, C, g and τ: text, LaTeX, JSON, the derivation, or generated code.
    #[command(after_help = SYMBOLIC_EXAMPLES)]
    Symbolic(symbolic::Args),
    /// A 3-D page of a model or a saved trajectory: one HTML file that opens in a browser.
    View(view::Args),
}

const MAIN_EXAMPLES: &str = "\
Examples:
  armdyn simulate                                  simulate the two-link arm planar2
  armdyn simulate --model panda                    simulate the Franka Panda falling under gravity
  armdyn simulate --model panda --html             ... and write panda.html, a 3-D page of the run
  echo '{\"q\": [0.1, 0.2]}' | armdyn eval          M, C, g, bias and energies at one state
  armdyn info --model ur5                          describe a built-in arm (or a .urdf/.toml file)
  armdyn bench --model panda                       time the algorithms

Models: a .urdf, .toml or .xml (MJCF) path, or a built-in: the real arms panda, panda_with_hand, ur5, ur10, kinova,
xarm7, z1, talos_left_arm, finger_edu, double_pendulum; the quadruped solo12 (on a free-flyer); puma560;
planar2[:m1=..,m2=..,L1=..,L2=..,I1=..,I2=..,b=..,fc=..,g=..], planarN (e.g. planar7).
Run 'armdyn <COMMAND> --help' for each command's options.";

const EVAL_EXAMPLES: &str = "\
Input: one JSON object per line, {\"q\": [...], \"qd\": [...], \"qdd\": [...], \"tau\": [...], \"fext\": [...]};
only q is required (nq entries: a floating base's position and quaternion x,y,z,w first), qd defaults to
zeros; fext: one [fx,fy,fz,nx,ny,nz] per joint, in its frame, applied to tau and qdd. Output: one JSON object per line with M, C (lists of rows), g, bias,
tau (when qdd is given), qdd (when tau is given), kinetic_energy, potential_energy.
A bad line stops the run with 'error: line N: ...' and exit status 1; earlier lines are written.

Examples:
  echo '{\"q\": [0.1, 0.2], \"qd\": [0.5, -1], \"qdd\": [0, 1]}' | armdyn eval
  armdyn eval --model planar2:b=0.3,fc=0.2 --friction viscous --input states.jsonl --output out.jsonl
  armdyn eval --model robot.urdf --gravity 0,0,-9.81 --threads 2 < states.jsonl
  armdyn eval --method both --christoffel < states.jsonl      # compare with the Euler-Lagrange route
  armdyn eval --model ur5 --root free-flyer --centroidal < states.jsonl   # a floating base: com, h_g";

const INFO_EXAMPLES: &str = "\
Examples:
  armdyn info
  armdyn info --model planar7:b=0.1
  armdyn info --model robot.urdf";

const SIMULATE_EXAMPLES: &str = "\
Examples:
  armdyn simulate                       the main job: planar2 from rest at (0.5, 0.5), 5 s, rk4, CSV, plot, GIF, 3-D page
  armdyn simulate --model planar3:b=0.1 --duration 10 --plot
  armdyn simulate --integrator dopri5 --atol 1e-10 --rtol 1e-10 --q0 1.0,0.0
  armdyn simulate --tau 1.0,0.5 --friction viscous --out run1
  armdyn simulate --tau-file torques.csv               # columns t,tau_joint1,tau_joint2
  armdyn simulate --controller pd-gravity --setpoint 1.0,-0.5 --kp 50 --kd 10 --plot --animate
  armdyn simulate --model robot.urdf --controller computed-torque --reference-file ref.csv";

const BENCH_EXAMPLES: &str = "\
Examples:
  armdyn bench                                          planar2, every algorithm, ns per call
  armdyn bench --model robot.urdf --states 100000 --reps 5 --json
  armdyn bench --model random:30 --algs rnea,crba,aba
  armdyn bench --model planar7 --threads 2              batch throughput with 1 and 2 threads";

const IDENTIFY_EXAMPLES: &str = "\
--model gives the structure that is identified (its kinematics; its dynamic parameters are the
catalogue values).

Examples:
  armdyn identify --model ur5 --base-parameters                      the identifiable combinations
  armdyn simulate --model ur5 --controller computed-torque --excitation --duration 30 --out exp
  armdyn identify --model ur5 --data exp.csv --output id.json --urdf-out ur5_identified.urdf
  armdyn identify --model robot.urdf --data log.csv --friction viscous --method wls
  armdyn identify --model ur5 --data tool.csv --payload tool0 --output payload.json    the tool on tool0";
const LINEARIZE_EXAMPLES: &str = "\
x = (q, qd), u = tau: A = [[0, I], [dqdd/dq, dqdd/dqd]], B = [[0], [M^-1]] as JSON (and Ad, Bd with --dt).
Examples:
  armdyn linearize --model ur5 --q 0,-1,1,0,0.5,0                 about a held state (qdd = 0)
  armdyn linearize --model panda --q 0,0,0,-1.5,0,1.5,0 --qd 0.1,0,0,0,0,0,0 --tau 0,0,0,0,0,0,0
  armdyn linearize --model planar2 --q 0.3,0.2 --dt 0.01 --integrator rk4   discrete-time Ad, Bd";

const SYMBOLIC_EXAMPLES: &str = "\
Variables q1..qn, qd1..qdn, qdd1..qdn (1-based, joint order). Without --symbols the model's numbers
are folded in. Size limit: 200000 terms per expression (the expanded closed forms grow fast with the
number of joints; past the limit the run stops with an error).
Examples:
  armdyn symbolic --model planar2 --symbols                  the lecture's M, C, g, tau
  armdyn symbolic --model planar2 --symbols --format latex --what M,g
  armdyn symbolic --model planar3 --symbols --format derivation --output planar3.md
  armdyn symbolic --model ur5 --format json --what g        SymPy-readable expressions
  armdyn symbolic --model puma560 --format c --name puma --output puma.c";

fn main() {
    let matches = Cli::command().try_get_matches();
    // `armdyn simulate` with no option at all is the main job (it also plots and animates):
    // every value of its matches came from a default
    let bare = matches.as_ref().ok().and_then(|m| m.subcommand_matches("simulate")).is_some_and(|m| {
        m.ids().all(|id| {
            m.value_source(id.as_str()).is_none_or(|s| s == clap::parser::ValueSource::DefaultValue)
        })
    });
    let cli = match matches.and_then(|m| Cli::from_arg_matches(&m)) {
        Ok(cli) => cli,
        // --help and --version print as clap formats them; an argument error is one line.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            // clap's message, its tips and argument lists, without the usage block.
            let rendered = e.render().to_string();
            let lines: Vec<&str> = rendered
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .filter(|l| !l.is_empty())
                .collect();
            let text = lines.join("; ");
            let text = text.strip_prefix("error: ").unwrap_or(&text);
            eprintln!("error: {}; try '--help'", armdyn::error::one_line(text));
            std::process::exit(2);
        }
    };
    let result = match cli.command {
        Command::Eval(a) => eval::run(a),
        Command::Info(a) => info::run(a),
        Command::Simulate(a) => simulate::run(a, bare),
        Command::Bench(a) => bench::run(a),
        Command::Identify(a) => identify::run(a),
        Command::Linearize(a) => linearize::run(a),
        Command::Symbolic(a) => symbolic::run(a),
        Command::View(a) => view::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {}", armdyn::error::one_line(&format!("{e:#}")));
        let usage = e.chain().any(|cause| cause.is::<Usage>());
        std::process::exit(if usage { 2 } else { 1 });
    }
}
