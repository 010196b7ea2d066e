//! `armdyn simulate` (being written).

/// Arguments of `armdyn simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// The model: a .urdf or .toml path or a built-in name.
    #[arg(long, default_value = "planar2")]
    pub model: String,
}

/// Runs `armdyn simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let model = armdyn::load_model(&args.model)?;
    anyhow::bail!("'armdyn simulate' is not written yet (model {} loaded, nv = {})", model.name, model.nv())
}
