//! Options shared by the subcommands: the friction terms (`--friction`, for eval, linearize,
//! identify and simulate) and a gravity vector (`--gravity`, for eval and linearize).

use armdyn::Friction;

/// The `--friction` choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FrictionArg {
    /// Rigid-body dynamics only.
    None,
    /// Viscous friction B q̇ only.
    Viscous,
    /// Viscous and Coulomb friction B q̇ + τ_c sign(q̇).
    Full,
}

impl From<FrictionArg> for Friction {
    fn from(f: FrictionArg) -> Self {
        match f {
            FrictionArg::None => Friction::None,
            FrictionArg::Viscous => Friction::Viscous,
            FrictionArg::Full => Friction::Full,
        }
    }
}

/// Parses `--gravity X,Y,Z` into three finite numbers.
pub(crate) fn parse_gravity(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let usage =
        || format!("expected three comma-separated numbers X,Y,Z in m/s² (e.g. 0,0,-9.81), got '{s}'");
    if parts.len() != 3 {
        return Err(usage());
    }
    let mut g = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        g[k] = p.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(usage)?;
    }
    Ok(g)
}
