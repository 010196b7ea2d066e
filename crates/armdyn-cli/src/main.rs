//! `armdyn`: the command line of the armdyn dynamics library.
//!
//! The binary is thin: it parses arguments, calls the library and formats results. Each
//! subcommand lives in its own module with an `Args` struct and a `run` function.

mod animate;
mod bench;
mod eval;
mod info;
mod plot;
mod simulate;

use clap::{Parser, Subcommand};

/// Dynamics of robot arms: τ = M(q) q̈ + C(q, q̇) q̇ + B q̇ + τ_c sign(q̇) + g(q).
#[derive(Parser)]
#[command(name = "armdyn", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate M, C, g, bias, τ, q̈ and energies for states read as JSON Lines.
    Eval(eval::Args),
    /// Describe a model: joints, bodies, masses, warnings.
    Info(info::Args),
    /// Simulate an arm in time and write a trajectory, plot and animation.
    Simulate(simulate::Args),
    /// Time the algorithms on random states.
    Bench(bench::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Eval(a) => eval::run(a),
        Command::Info(a) => info::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Bench(a) => bench::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
