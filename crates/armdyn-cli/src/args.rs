//! Options shared by the subcommands: the friction terms (`--friction`, for eval, linearize,
//! identify, symbolic and simulate: the library's `Friction` names) and a gravity vector
//! (`--gravity`, for eval, linearize and symbolic), and `--root` with its model loader for every
//! subcommand that takes `--model`.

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

/// `--model` with its `--root` and `--mimic`: how every subcommand but `bench` (which also takes
/// random models) names the model it loads.
#[derive(clap::Args, Clone, Debug)]
pub struct ModelArg {
    /// The model: a .urdf, .toml or .xml (MJCF) path or a built-in name (`armdyn --help` lists them;
    /// e.g. ur5, panda, planar2:m1=2,b=0.1).
    #[arg(long = "model", id = "model", value_name = "MODEL", default_value = "planar2")]
    pub spec: String,
    #[command(flatten)]
    pub root: RootArg,
}

impl ModelArg {
    /// Loads `--model` with `--root` and `--mimic` ([`load_model`]).
    pub fn load(&self) -> armdyn::Result<armdyn::Model> {
        load_model(&self.spec, self.root)
    }
}

/// `--gravity`, which replaces the model's gravity (`eval`, `linearize`, `symbolic`).
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct GravityArg {
    /// Gravity acceleration in the world frame, m/s², as X,Y,Z (replaces the model's).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_gravity, allow_hyphen_values = true)]
    pub gravity: Option<[f64; 3]>,
}

impl GravityArg {
    /// `model` with the `--gravity` acceleration in place of its own, when one is given.
    pub fn apply(self, model: armdyn::Model) -> armdyn::Result<armdyn::Model> {
        match self.gravity {
            Some([x, y, z]) => model.with_gravity(armdyn::spatial::Vec3::new(x, y, z)),
            None => Ok(model),
        }
    }
}

/// `--root` and `--mimic`, shared by every subcommand that takes `--model`: a joint between the world and the
/// model's root link (the library's `ModelSpec::load_with_root`).
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct RootArg {
    /// A joint between the world and the model's root link: none (fixed, the model as
    /// described; the built-in solo12 keeps its own free-flyer), or a free-flyer (a floating
    /// base, named root_joint: q gains the base position and quaternion x, y, z, w, nq = nv + 1,
    /// q̇ the base's linear and angular velocity in its own frame). URDF, TOML (native and DH),
    /// the built-in arms, puma560 and the planar arms take one; MJCF files and random models
    /// refuse it.
    #[arg(long, value_enum, default_value_t = Root::Fixed)]
    pub root: Root,
    /// What a coupled joint (a URDF <mimic>, an MJCF <equality><joint> of degree one, a TOML
    /// joint's mimic) becomes: coupled to the joint it follows (q = multiplier · q_follows +
    /// offset, exactly; q, q̇, τ are then the independent joints', as Pinocchio's mimic=True), or
    /// ignored (an independent joint, with a warning).
    #[arg(long, value_enum, default_value_t = MimicArg::Couple)]
    pub mimic: MimicArg,
}

/// The `--mimic` choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MimicArg {
    /// Coupled joints (the robot as built).
    Couple,
    /// Independent joints, with a warning each.
    Ignore,
}

/// The `--root` choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Root {
    /// No root joint: the model as described.
    Fixed,
    /// A free-flyer (6 dofs, Pinocchio's JointModelFreeFlyer).
    FreeFlyer,
}

impl Root {
    /// The library's joint kind.
    pub fn kind(self) -> armdyn::model::JointKind {
        match self {
            Root::Fixed => armdyn::model::JointKind::Fixed,
            Root::FreeFlyer => armdyn::model::JointKind::FreeFlyer,
        }
    }
}

/// Loads `--model` with `--root`.
pub fn load_model(spec: &str, root: RootArg) -> armdyn::Result<armdyn::Model> {
    use armdyn::loaders::urdf::{LoadOptions, Mimic};
    let mimic = match root.mimic {
        MimicArg::Couple => Mimic::Couple,
        MimicArg::Ignore => Mimic::Ignore,
    };
    armdyn::spec::load_model_with(spec, &LoadOptions { root: root.root.kind(), mimic, ..Default::default() })
}
