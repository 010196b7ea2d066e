//! Denavit–Hartenberg tables (standard and modified), in code and in TOML, and the built-in
//! Puma 560.
//!
//! Each row describes joint i and link i as in Corke's Robotics Toolbox (`Revolute`,
//! `Prismatic`, `Link` objects): kinematic parameters `a`, `alpha`, `d`, `theta`, the joint
//! `offset`, and the dynamics of link i: mass `m`, centre of mass `r` and inertia `I` about the
//! centre of mass, both in the DH frame of link i, motor inertia `Jm`, gear ratio `G`, and motor
//! friction `B` (viscous) and `Tc` (Coulomb), both referred to the motor as in the toolbox.
//!
//! ```text
//! standard (DH):       ⁱ⁻¹T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)        joint i moves about z_{i−1}
//! modified (Craig):    ⁱ⁻¹T_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i)  joint i moves about z_i
//!                      (the row of joint i holds a_{i−1}, α_{i−1}, as in the toolbox)
//! joint variable:      revolute θ_i = q_i + offset_i;  prismatic d_i = q_i + offset_i
//! joint side:          armature = G² J_m,  viscous b = G² B,  Coulomb τ_c⁺ = |G| Tc⁺, τ_c⁻ = |G| Tc⁻
//! world:               0T_n = base · ⁰T_1 ⋯ ⁿ⁻¹T_n · tool
//! ```
//!
//! The friction terms follow `Link.friction` of the toolbox (motor friction scaled up by the
//! gearbox): the Coulomb torque is |G| Tc⁺ while q̇ > 0 and |G| Tc⁻ while q̇ < 0, zero at q̇ = 0,
//! with `Tc⁺ ≥ 0 ≥ Tc⁻` (a single number `Tc = t` means `[t, −t]`). A pair with the wrong signs
//! (friction that would push the joint along its motion) is an error.
//!
//! **Tabulated inertias.** Published parameter sets are often estimates that no rigid body can
//! have: the classic Puma 560 link 3 (`I = diag(0.066, 0.086, 0.0125)`) violates the triangle
//! inequality `I₁ + I₂ ≥ I₃`. A DH table accepts such a tensor with a warning
//! ([`ModelBuilder::allow_triangle_violation`]); a tensor that is not positive semi-definite is
//! still an error. URDF and the native format reject both.
//!
//! **Frames of the built model.** Joints are `joint1..jointN` (or the row's `name`), links
//! `link1..linkN` on a root link `base`, and a massless `tool` link at the end (`tool` pose
//! applied). With the modified convention, link i's frame is DH frame i. With the standard
//! convention, DH frame i−1 moves with joint i, so link i's frame is DH frame i−1 turned by q_i
//! (the joint frame, as URDF requires); the link's inertia is moved there exactly.
//!
//! # TOML
//!
//! A `.toml` file with a `[dh]` table (see [`super::model_file`] for the other dialect):
//!
//! ```toml
//! name = "two-link"              # optional
//! gravity = [0.0, 0.0, -9.81]    # optional, world frame (armdyn's sign, not the toolbox's)
//!
//! [dh]
//! convention = "standard"        # "standard" or "modified"
//! base = { xyz = [0, 0, 0], rpy = [0, 0, 0] }   # optional
//! tool = { xyz = [0, 0, 0], rpy = [0, 0, 0] }   # optional
//!
//! [[dh.link]]
//! type = "revolute"              # or "prismatic"; default revolute
//! a = 1.0                        # m
//! alpha = 0.0                    # rad
//! d = 0.0                        # m (revolute only: for prismatic joints d is the variable)
//! # theta = 0.0                  # rad (prismatic only)
//! offset = 0.0                   # added to q
//! qlim = [-3.14, 3.14]           # optional
//! m = 1.0                        # kg (alias mass)
//! r = [0.0, 0.0, 0.0]            # m, DH frame of this link (alias com)
//! I = [0.0, 0.0, 0.1]            # kg·m² about the COM: [Ixx, Iyy, Izz], Corke's
//!                                # [Ixx, Iyy, Izz, Ixy, Iyz, Ixz], or a 3×3 (alias inertia)
//! Jm = 0.0                       # motor inertia, kg·m²
//! G = 1.0                        # gear ratio (default 1)
//! B = 0.0                        # motor viscous friction
//! Tc = 0.0                       # motor Coulomb friction: t (= [t, -t]) or [Tc+, Tc-], Tc+ ≥ 0 ≥ Tc-
//! ```
//!
//! Every number is SI; angles are radians.

use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::source::{parse_file, stem, SourceMap};
use super::text::LineIndex;
use super::toml_util::{line_of, parse_toml, Coulomb, InertiaEntry, Origin};
use crate::error::{Element, ElementProblem, Error, ModelError, ParseCause, Result};
use crate::model::{Inertial, JointKind, JointSpec, Model, ModelBuilder};
use crate::spatial::{rot_x, rot_z, Mat3, Se3, Vec3};

/// The Denavit–Hartenberg convention of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Convention {
    /// Standard (distal) DH: `Rz(θ) Tz(d) Tx(a) Rx(α)`.
    Standard,
    /// Modified (proximal, Craig) DH: `Rx(α) Tx(a) Rz(θ) Tz(d)`.
    Modified,
}

/// One row of a DH table: joint i and the dynamics of link i (Corke's `Link`).
#[derive(Clone, Debug, PartialEq)]
pub struct DhLink {
    /// Joint name.
    pub name: String,
    /// Whether the joint is prismatic (else revolute).
    pub prismatic: bool,
    /// Link length a (m); `a_{i−1}` in the modified convention.
    pub a: f64,
    /// Link twist α (rad); `α_{i−1}` in the modified convention.
    pub alpha: f64,
    /// Link offset d (m), constant for revolute joints.
    pub d: f64,
    /// Joint angle θ (rad), constant for prismatic joints.
    pub theta: f64,
    /// Added to q: θ = q + offset (revolute) or d = q + offset (prismatic).
    pub offset: f64,
    /// Position limits `[lower, upper]`.
    pub qlim: Option<[f64; 2]>,
    /// Link mass (kg).
    pub mass: f64,
    /// Centre of mass in the link's DH frame (m).
    pub com: Vec3,
    /// Inertia about the centre of mass, DH frame axes (kg·m²).
    pub inertia: Mat3,
    /// Motor inertia J_m (kg·m²).
    pub jm: f64,
    /// Gear ratio G.
    pub gear: f64,
    /// Motor viscous friction B (referred to the motor).
    pub b: f64,
    /// Motor Coulomb friction `[Tc⁺, Tc⁻]` (referred to the motor; the toolbox writes Tc⁻ < 0).
    pub tc: [f64; 2],
}

impl DhLink {
    /// A revolute row with `a`, `alpha`, `d`, no mass, no motor.
    pub fn revolute(name: &str, a: f64, alpha: f64, d: f64) -> Self {
        Self {
            name: name.into(),
            prismatic: false,
            a,
            alpha,
            d,
            theta: 0.0,
            offset: 0.0,
            qlim: None,
            mass: 0.0,
            com: Vec3::zeros(),
            inertia: Mat3::zeros(),
            jm: 0.0,
            gear: 1.0,
            b: 0.0,
            tc: [0.0, 0.0],
        }
    }

    /// The constant part of the row's transform, which follows the joint motion (standard) or
    /// precedes it (modified).
    fn constant_transform(&self, convention: Convention) -> Se3 {
        let tz = |z: f64| Se3::from_translation(Vec3::new(0.0, 0.0, z));
        let tx = Se3::from_translation(Vec3::new(self.a, 0.0, 0.0));
        let rx = Se3::from_rotation(rot_x(self.alpha));
        let (theta, d) = if self.prismatic { (self.theta, self.offset) } else { (self.offset, self.d) };
        let rz = Se3::from_rotation(rot_z(theta));
        match convention {
            // T = Rz(q + off) Tz(d) Tx(a) Rx(α) = Rz(q) · [Rz(off) Tz(d) Tx(a) Rx(α)]
            // T = Rz(θ) Tz(q + off) Tx(a) Rx(α) = Tz(q) · [Rz(θ) Tz(off) Tx(a) Rx(α)]
            Convention::Standard => rz * tz(d) * tx * rx,
            // T = Rx(α) Tx(a) Rz(q + off) Tz(d) = [Rx(α) Tx(a) Tz(d) Rz(off)] · Rz(q)
            // T = Rx(α) Tx(a) Rz(θ) Tz(q + off) = [Rx(α) Tx(a) Rz(θ) Tz(off)] · Tz(q)
            Convention::Modified => rx * tx * tz(d) * rz,
        }
    }
}

/// A DH table with its base and tool transforms and gravity.
#[derive(Clone, Debug, PartialEq)]
pub struct DhTable {
    /// Model name.
    pub name: String,
    /// Standard or modified.
    pub convention: Convention,
    /// The rows, base to tip.
    pub links: Vec<DhLink>,
    /// Pose of DH frame 0 in the world.
    pub base: Se3,
    /// Pose of the tool frame in DH frame n.
    pub tool: Se3,
    /// Gravity (world frame, m/s²).
    pub gravity: Vec3,
}

/// Builds the model of a DH table (see the module docs for frames and friction).
///
/// ```text
/// standard: joint_i origin = base (i = 1) or C_{i−1};  link i inertia moved by C_i
/// modified: joint_i origin = base · C_1 (i = 1) or C_i; link i inertia as given
/// C_i = the constant part of row i's transform;  armature = G² J_m, b = G² B, τ_c± = |G| Tc±
/// ```
///
/// # Errors
/// [`Error::Model`] for a table with no rows or non-physical parameters (naming the joint).
pub fn build(table: &DhTable) -> Result<Model> {
    build_with_root(table, JointKind::Fixed)
}

/// [`build`] with a root joint between the world and the table's base (see
/// [`ModelBuilder::root_joint`]; [`JointKind::Fixed`]: none).
pub(crate) fn build_with_root(table: &DhTable, root: JointKind) -> Result<Model> {
    builder(table)?.root_joint(root).build()
}

fn builder(table: &DhTable) -> Result<ModelBuilder> {
    if table.links.is_empty() {
        return Err(ModelError::EmptyDhTable { table: table.name.clone() }.into());
    }
    let mut b = ModelBuilder::new(&table.name);
    b.gravity(table.gravity).allow_triangle_violation(true);
    b.add_link("base", None);
    let mut previous = "base".to_string();
    let mut next_origin = table.base;
    for (k, row) in table.links.iter().enumerate() {
        for (what, v) in [
            ("a", row.a),
            ("alpha", row.alpha),
            ("d", row.d),
            ("theta", row.theta),
            ("offset", row.offset),
            ("G", row.gear),
            ("Jm", row.jm),
            ("B", row.b),
            ("Tc+", row.tc[0]),
            ("Tc-", row.tc[1]),
        ] {
            if !v.is_finite() {
                return Err(ModelError::DhNotFinite { joint: row.name.clone(), what, value: v }.into());
            }
        }
        for (what, v) in [("Jm", row.jm), ("B", row.b)] {
            if v < 0.0 {
                return Err(ModelError::DhNegative { joint: row.name.clone(), what, value: v }.into());
            }
        }
        let link = format!("link{}", k + 1);
        let c = row.constant_transform(table.convention);
        let (origin, body_pose) = match table.convention {
            Convention::Standard => (next_origin, c),
            Convention::Modified => (next_origin * c, Se3::identity()),
        };
        next_origin = match table.convention {
            Convention::Standard => c,
            Convention::Modified => Se3::identity(),
        };
        let inertial = Inertial {
            mass: row.mass,
            com: body_pose.act_point(&row.com),
            inertia: body_pose.rot * row.inertia * body_pose.rot.transpose(),
        };
        let kind = if row.prismatic { JointKind::Prismatic } else { JointKind::Revolute };
        let g2 = row.gear * row.gear;
        let mut armature = g2 * row.jm;
        if k == 0 && !row.prismatic && row.mass == 0.0 && inertial.inertia.abs().max() > 0.0 {
            // A massless first link that only turns about the fixed axis z of its joint frame:
            // only its moment about that axis enters the dynamics, exactly as an armature.
            let izz = inertial.inertia[(2, 2)];
            armature += izz;
            b.warn(format!(
                "joint '{}': link 1 has no mass but an inertia tensor (not a rigid body); it only turns \
                 about joint 1's fixed axis, so its moment {izz} kg·m² about that axis is added to the \
                 armature (exact for the dynamics)",
                row.name
            ));
            b.add_link(&link, None);
        } else {
            b.add_link(&link, Some(inertial));
        }
        let [tc_pos, tc_neg] = row.tc;
        if tc_pos < 0.0 || tc_neg > 0.0 {
            let (positive, negative) = (tc_pos, tc_neg);
            return Err(ModelError::DhCoulombSigns { joint: row.name.clone(), positive, negative }.into());
        }
        let mut spec = JointSpec::new(&row.name, kind, &previous, &link, Vec3::z())
            .origin(origin)
            .armature(armature)
            .damping(g2 * row.b)
            .coulomb(row.gear.abs() * tc_pos, row.gear.abs() * tc_neg);
        if let Some([lo, hi]) = row.qlim {
            spec = spec.position_limits(lo, hi);
        }
        b.add_joint(spec);
        previous = link;
    }
    b.add_link("tool", None);
    b.add_joint(
        JointSpec::new("tool_joint", JointKind::Fixed, &previous, "tool", Vec3::z())
            .origin(next_origin * table.tool),
    );
    Ok(b)
}

/// Parses a DH table written in TOML (see the module docs); `source` names it in errors.
///
/// # Errors
/// [`Error::Parse`] with the line at fault: TOML syntax, unknown keys, a `d` on a prismatic
/// row or a `theta` on a revolute row, an unknown convention or joint type, and the checks of
/// [`build`] and [`ModelBuilder::build`].
pub fn from_str(text: &str, source: &str) -> Result<Model> {
    from_str_with_root(text, source, JointKind::Fixed)
}

/// [`from_str`] with a root joint between the world and the table's base (see
/// [`ModelBuilder::root_joint`]).
pub(crate) fn from_str_with_root(text: &str, source: &str, root: JointKind) -> Result<Model> {
    let file: DhFile = parse_toml(text, source)?;
    let convention = match file.dh.convention.get_ref().as_str() {
        "standard" => Convention::Standard,
        "modified" => Convention::Modified,
        other => {
            let line = line_of(text, file.dh.convention.span());
            return Err(Error::parse(source, Some(line), ParseCause::DhConvention { found: other.into() }));
        }
    };
    let mut lines = SourceMap::default();
    let mut links = Vec::new();
    let index = LineIndex::new(text);
    for (k, spanned) in file.dh.link.iter().enumerate() {
        let line = index.line_of(spanned.span());
        let row = spanned.get_ref();
        let name = row.name.clone().unwrap_or_else(|| format!("joint{}", k + 1));
        let err = |problem| {
            let element = Element::DhRow { row: k + 1, joint: name.clone() };
            Error::parse(source, Some(line), ParseCause::Element { element, problem })
        };
        let prismatic = match row.kind.as_deref().unwrap_or("revolute") {
            "revolute" => false,
            "prismatic" => true,
            other => {
                let found = other.to_string();
                return Err(err(ElementProblem::UnknownType { found, expected: "revolute or prismatic" }));
            }
        };
        if prismatic && row.d.is_some() {
            return Err(err(ElementProblem::PrismaticWithD));
        }
        if !prismatic && row.theta.is_some() {
            return Err(err(ElementProblem::RevoluteWithTheta));
        }
        if lines.joints.insert(name.clone(), line).is_some() {
            return Err(err(ElementProblem::DuplicateJoint { name: name.clone() }));
        }
        lines.links.insert(format!("link{}", k + 1), line);
        let tc = row.tc.pair();
        links.push(DhLink {
            name,
            prismatic,
            a: row.a,
            alpha: row.alpha,
            d: row.d.unwrap_or(0.0),
            theta: row.theta.unwrap_or(0.0),
            offset: row.offset,
            qlim: row.qlim,
            mass: row.mass.unwrap_or(0.0),
            com: row.com.map(Vec3::from).unwrap_or_else(Vec3::zeros),
            inertia: row.inertia.as_ref().map(InertiaEntry::matrix).unwrap_or_else(Mat3::zeros),
            jm: row.jm,
            gear: row.gear.unwrap_or(1.0),
            b: row.b,
            tc,
        });
    }
    let table = DhTable {
        name: file.name.unwrap_or_else(|| stem(source)),
        convention,
        links,
        base: file.dh.base.unwrap_or_default().se3(),
        tool: file.dh.tool.unwrap_or_default().se3(),
        gravity: file.gravity.map(Vec3::from).unwrap_or(Vec3::new(0.0, 0.0, -crate::model::STANDARD_GRAVITY)),
    };
    let dh_line = line_of(text, file.dh.convention.span());
    builder(&table).and_then(|mut b| b.root_joint(root).build()).map_err(|e| lines.locate(e, source, dh_line))
}

/// Reads and parses a DH table file (see [`from_str`]).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; otherwise as [`from_str`].
pub fn from_file(path: impl AsRef<Path>) -> Result<Model> {
    parse_file(path.as_ref(), from_str)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DhFile {
    name: Option<String>,
    gravity: Option<[f64; 3]>,
    dh: DhSection,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DhSection {
    convention: Spanned<String>,
    base: Option<Origin>,
    tool: Option<Origin>,
    link: Vec<Spanned<DhRow>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DhRow {
    name: Option<String>,
    #[serde(rename = "type")]
    kind: Option<String>,
    #[serde(default)]
    a: f64,
    #[serde(default)]
    alpha: f64,
    d: Option<f64>,
    theta: Option<f64>,
    #[serde(default)]
    offset: f64,
    qlim: Option<[f64; 2]>,
    #[serde(alias = "m")]
    mass: Option<f64>,
    #[serde(alias = "r")]
    com: Option<[f64; 3]>,
    #[serde(alias = "I")]
    inertia: Option<InertiaEntry>,
    #[serde(default, rename = "Jm")]
    jm: f64,
    #[serde(rename = "G")]
    gear: Option<f64>,
    #[serde(default, rename = "B")]
    b: f64,
    #[serde(default, rename = "Tc")]
    tc: Coulomb,
}
