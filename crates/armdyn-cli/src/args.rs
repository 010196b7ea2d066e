//! Options shared by the subcommands: the friction terms (`--friction`, for eval, linearize,
//! identify, symbolic and simulate: the library's `Friction` names) and a gravity vector
//! (`--gravity`, for eval, linearize and symbolic).

use armdyn::Friction;
use clap::builder::{PossibleValue, TypedValueParser};

/// The `--friction` parser: the library's `Friction` names (`FromStr`), with a help line per
/// setting.
#[derive(Clone, Copy, Debug)]
pub struct FrictionParser;

impl FrictionParser {
    fn help(f: Friction) -> &'static str {
        match f {
            Friction::None => "Rigid-body dynamics only",
            Friction::Viscous => "Viscous friction B q̇ only",
            _ => "Viscous and Coulomb friction B q̇ + τ_c sign(q̇)",
        }
    }
}

impl TypedValueParser for FrictionParser {
    type Value = Friction;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<Friction, clap::Error> {
        let name = value.to_str().unwrap_or_default();
        name.parse::<Friction>().map_err(|_| {
            let mut e = clap::Error::new(clap::error::ErrorKind::InvalidValue).with_cmd(cmd);
            use clap::error::{ContextKind, ContextValue};
            if let Some(arg) = arg {
                e.insert(ContextKind::InvalidArg, ContextValue::String(arg.to_string()));
            }
            e.insert(ContextKind::InvalidValue, ContextValue::String(value.to_string_lossy().into_owned()));
            let known = Friction::ALL.iter().map(|f| f.name().to_string()).collect();
            e.insert(ContextKind::ValidValue, ContextValue::Strings(known));
            e
        })
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(Friction::ALL.into_iter().map(|f| PossibleValue::new(f.name()).help(Self::help(f)))))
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
