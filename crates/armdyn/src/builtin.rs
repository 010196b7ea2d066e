//! Built-in models: the textbook planar arms, and the real arms of [`robots`].
//!
//! `planar2` is the two-link planar arm of the textbooks (Spong, Hutchinson & Vidyasagar,
//! *Robot Modeling and Control*, §7.4; Lynch & Park, *Modern Robotics*, §8.1): point masses at
//! the **end** of each link, link inertias I_i about the z axis through the centre of mass,
//! gravity along −y, q1 measured from the x axis, q2 relative to link 1. `planarN` is the same
//! arm with N links.
//!
//! Each link is a body of mass m_i at `(L_i, 0, 0)` of its joint frame with inertia
//! `diag(I_i/2, I_i/2, I_i)` about its centre of mass (a planar lamina; only I_zz acts in the
//! plane). Joints are named `joint1..jointN`, links `link1..linkN`, the base `base` and the end
//! point `tip`.

mod puma560;
pub mod robots;

pub(crate) use puma560::puma560_with_root;
pub use puma560::{puma560, puma560_table};

use crate::error::{ModelSpecError, Result};
use crate::model::{Inertial, JointKind, JointSpec, Model, ModelBuilder};
use crate::spatial::{Mat3, Se3, Vec3};

/// Parameters of a planar N-link arm. Defaults: m = 1 kg, L = 1 m, I = 0, b = 0, g = 9.81.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarParams {
    /// Link masses m_i (kg), at the end of each link.
    pub masses: Vec<f64>,
    /// Link lengths L_i (m).
    pub lengths: Vec<f64>,
    /// Link inertias I_i about z through the centre of mass (kg·m²).
    pub inertias: Vec<f64>,
    /// Viscous friction b_i per joint (N·m·s/rad).
    pub damping: Vec<f64>,
    /// Coulomb friction per joint (N·m).
    pub coulomb: Vec<f64>,
    /// Gravity magnitude along −y (m/s²).
    pub g: f64,
}

impl PlanarParams {
    /// Default parameters for `n` links.
    pub fn new(n: usize) -> Self {
        Self {
            masses: vec![1.0; n],
            lengths: vec![1.0; n],
            inertias: vec![0.0; n],
            damping: vec![0.0; n],
            coulomb: vec![0.0; n],
            g: crate::model::STANDARD_GRAVITY,
        }
    }
    /// Number of links.
    pub fn n(&self) -> usize {
        self.masses.len()
    }
}

impl Default for PlanarParams {
    fn default() -> Self {
        Self::new(2)
    }
}

/// The two-link planar arm (see the module docs) with `params` (2 links).
///
/// # Errors
/// Parameters that are not 2 links or not physical.
pub fn planar2(params: &PlanarParams) -> Result<Model> {
    if params.n() != 2 {
        return Err(ModelSpecError::Planar2Links { links: params.n() }.into());
    }
    planar(params)
}

/// The N-link planar arm (see the module docs).
///
/// # Errors
/// Negative or non-finite parameters, or no links.
pub fn planar(params: &PlanarParams) -> Result<Model> {
    planar_with_root(params, JointKind::Fixed)
}

/// [`planar`] with a root joint between the world and the base (see
/// [`ModelBuilder::root_joint`]; [`JointKind::Fixed`]: none).
pub(crate) fn planar_with_root(params: &PlanarParams, root: JointKind) -> Result<Model> {
    let n = params.n();
    if n == 0 {
        return Err(ModelSpecError::PlanarNoLinks.into());
    }
    for (what, v) in [
        ("m", &params.masses),
        ("L", &params.lengths),
        ("I", &params.inertias),
        ("b", &params.damping),
        ("fc", &params.coulomb),
    ] {
        if v.len() != n {
            return Err(ModelSpecError::PlanarParameterCount { what, got: v.len(), links: n }.into());
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite() || *x < 0.0) {
            return Err(ModelSpecError::PlanarParameter { what, link: k + 1, value: v[k] }.into());
        }
    }
    if !params.g.is_finite() {
        return Err(ModelSpecError::PlanarGravity(params.g).into());
    }
    let name = if n == 2 { "planar2".to_string() } else { format!("planar{n}") };
    let mut b = ModelBuilder::new(&name);
    b.gravity(Vec3::new(0.0, -params.g, 0.0));
    b.add_link("base", None);
    for k in 0..n {
        let i = params.inertias[k];
        let inertial = Inertial {
            mass: params.masses[k],
            com: Vec3::new(params.lengths[k], 0.0, 0.0),
            inertia: Mat3::from_diagonal(&Vec3::new(0.5 * i, 0.5 * i, i)),
        };
        let link = format!("link{}", k + 1);
        b.add_link(&link, Some(inertial));
        let parent = if k == 0 { "base".to_string() } else { format!("link{k}") };
        let origin = if k == 0 { Vec3::zeros() } else { Vec3::new(params.lengths[k - 1], 0.0, 0.0) };
        b.add_joint(
            JointSpec::new(&format!("joint{}", k + 1), JointKind::Continuous, &parent, &link, Vec3::z())
                .origin(Se3::from_translation(origin))
                .damping(params.damping[k])
                .friction(params.coulomb[k]),
        );
    }
    b.add_link("tip", None);
    b.add_joint(
        JointSpec::new("tip_joint", JointKind::Fixed, &format!("link{n}"), "tip", Vec3::z())
            .origin(Se3::from_translation(Vec3::new(params.lengths[n - 1], 0.0, 0.0))),
    );
    b.root_joint(root);
    b.build()
}

/// The planar arms with their parameters, for help texts and error messages.
pub const PLANAR_HELP: &str = "planar2[:m1=..,m2=..,L1=..,L2=..,I1=..,I2=..,b=..,fc=..,g=..], \
planarN (e.g. planar3, planar7; same keys, m=/L=/I= set every link)";

/// Every built-in model, for help texts and error messages: the real arms of [`robots`], the
/// Puma 560 and the planar arms with their parameters.
pub fn help() -> String {
    format!("{}, puma560, {PLANAR_HELP}, random:N[:SEED], random-tree:N[:SEED]", robots::names())
}

/// Parses `planar2`, `planar2:m1=2,L2=0.5`, `planar7:b=0.1` into a planar arm, or `None` when
/// `spec` names no planar arm.
///
/// Keys: `m`, `L`, `I`, `b` (viscous friction), `fc` (Coulomb friction) for every link at once,
/// `m1`, `L2`, `b3`, … for one link, and `g` (gravity magnitude along −y).
///
/// # Errors
/// An unknown key, a bad number, an index out of range.
pub fn parse_planar(spec: &str) -> Option<Result<Model>> {
    parse_planar_params(spec).map(|p| p.and_then(|p| planar(&p)))
}

/// Parses the parameters of `planar2`, `planar2:m1=2,L2=0.5`, `planar7:b=0.1` (see
/// [`parse_planar`]), or `None` when `spec` names no planar arm. The parameters are checked
/// when the arm is built ([`planar`]).
///
/// # Errors
/// An unknown key, a bad number, an index out of range.
pub fn parse_planar_params(spec: &str) -> Option<Result<PlanarParams>> {
    let (name, args) = match spec.split_once(':') {
        Some((n, a)) => (n, a),
        None => (spec, ""),
    };
    let n: usize = name.strip_prefix("planar")?.parse().ok()?;
    Some(parse_planar_args(n, args))
}

fn parse_planar_args(n: usize, args: &str) -> Result<PlanarParams> {
    if n == 0 || n > 1000 {
        return Err(ModelSpecError::PlanarSize { links: n }.into());
    }
    let mut p = PlanarParams::new(n);
    for kv in args.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (key, value) = kv
            .split_once('=')
            .ok_or_else(|| ModelSpecError::PlanarNotKeyValue { links: n, text: kv.into() })?;
        let value: f64 = value.trim().parse().map_err(|_| ModelSpecError::PlanarNotANumber {
            links: n,
            key: key.into(),
            value: value.into(),
        })?;
        let key = key.trim();
        if key == "g" {
            p.g = value;
            continue;
        }
        let split = key.find(|c: char| c.is_ascii_digit()).unwrap_or(key.len());
        let (base, index) = key.split_at(split);
        let target = match base {
            "m" => &mut p.masses,
            "L" | "l" => &mut p.lengths,
            "I" => &mut p.inertias,
            "b" => &mut p.damping,
            "fc" => &mut p.coulomb,
            _ => return Err(ModelSpecError::PlanarUnknownKey { links: n, key: key.into() }.into()),
        };
        if index.is_empty() {
            target.fill(value);
        } else {
            let k: usize =
                index.parse().map_err(|_| ModelSpecError::PlanarBadKey { links: n, key: key.into() })?;
            if k == 0 || k > n {
                return Err(
                    ModelSpecError::PlanarLinkOutOfRange { links: n, key: key.into(), link: k }.into()
                );
            }
            target[k - 1] = value;
        }
    }
    Ok(p)
}
