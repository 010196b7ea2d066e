//! Writes a "real" arm that differs from its catalogue URDF, for identification walk-throughs:
//! `armdyn::testing::perturbed_model` of a built-in arm, written back into its URDF text.
//!
//! ```text
//! cargo run --release --example perturbed_arm -- ur5 3 examples/ur5_real.urdf
//! ```
//!
//! (model, seed, output file; this is how `examples/ur5_real.urdf` was made).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [name, seed, out] = args.as_slice() else {
        return Err("usage: perturbed_arm MODEL SEED OUTPUT.urdf (MODEL a built-in arm, e.g. ur5)".into());
    };
    let robot =
        armdyn::builtin::robots::find(name).ok_or_else(|| format!("'{name}' is not a built-in arm"))?;
    let catalogue = armdyn::load_model(name)?;
    let real = armdyn::testing::perturbed_model(&catalogue, seed.parse()?)?;
    let text = armdyn::loaders::urdf_write::with_dynamics(robot.urdf, name, &real)?;
    std::fs::write(out, text)?;
    println!("wrote {out}: {name} with perturbed bodies and friction (seed {seed})");
    Ok(())
}
