//! Simulates the two-link planar arm under a PD + gravity-compensation controller and prints a
//! few samples: the arm moves from q = (0.5, 0.5) to the setpoint (1.0, −0.5) and stops there.
//!
//! Run with `cargo run -p armdyn --example simulate_arm`.

use armdyn::builtin::planar2;
use armdyn::simulate::{Controller, Gains, Input, Settings, Simulator};

fn main() -> armdyn::Result<()> {
    let model = planar2(&Default::default())?;
    let controller =
        Controller::PdGravity { gains: Gains::uniform(2, 60.0, 15.0), setpoint: vec![1.0, -0.5] };
    let settings = Settings { dt: 1e-3, ..Settings::default() };
    let mut sim = Simulator::new(&model, settings, Input::Controller(controller), &[0.5, 0.5], &[0.0, 0.0])?;
    println!("{:>6} {:>9} {:>9} {:>9} {:>9}", "t (s)", "q1", "q2", "tau1", "tau2");
    let stats = sim.run(4.0, |s| -> armdyn::Result<()> {
        // Print every 0.25 s (the callback sees every 1 ms sample).
        if s.step % 250 == 0 {
            println!("{:6.2} {:9.5} {:9.5} {:9.4} {:9.4}", s.t, s.q[0], s.q[1], s.tau[0], s.tau[1]);
        }
        Ok(())
    })?;
    println!("{} rk4 steps, {} evaluations of the forward dynamics", stats.steps, stats.evaluations);
    Ok(())
}
