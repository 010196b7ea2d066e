//! The model as the engine sees it: every constant either a number or a named parameter.
//!
//! Numeric constants are cleaned first: entries of rotations and axes within 1e-12 of 0 or ±1
//! are set to exactly 0 or ±1 (a DH twist of π/2 gives `cos(π/2) = 6e-17`, which would
//! otherwise leave terms of size 1e-17 in every closed form), and other constants within
//! 1e-15 of zero are set to zero.
//!
//! # Parameter names (`--symbols`)
//! - Built-in planar arms (`planar2`, `planarN`): `m1..mn`, `L1..Ln`, `I1..In` and `g`, the
//!   lecture's names (the mass at the end of link i, its length, its inertia about z), and with
//!   friction `b1..bn`, `fc1..fcn`.
//! - Every other model (DH tables, URDFs, built-in arms), per joint i (1-based): the mass `mi`;
//!   the centre of mass `cxi cyi czi` in the joint frame; the inertia about the centre of mass
//!   `Ixxi Iyyi Izzi Ixyi Ixzi Iyzi`; the joint's offset in its parent frame `pxi pyi pzi`
//!   (for a DH table these are its lengths a and d, as they appear in the parent frame); the
//!   gravity magnitude `g`; with friction `bi`, `fci` (and `fcni` for direction-dependent
//!   Coulomb friction). Only entries that are nonzero in the model become symbols: a zero stays
//!   an exact zero. Rotations (DH twists α, URDF rpy) and axes stay numeric, and so does the
//!   armature.

use nalgebra::{Matrix3, Vector3};

use super::poly::{PMat, PVec, Poly, Ring, Var};
use crate::builtin::PlanarParams;
use crate::model::{JointKind, Model};

/// Constants within this of 0 or ±1 in rotations and axes are snapped to them.
const SNAP_ROTATION: f64 = 1e-12;
/// Other constants within this of zero are set to zero.
const SNAP_ZERO: f64 = 1e-15;

/// How the model's constants enter the closed forms.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Symbols {
    /// Every constant folded in as a number.
    Numeric,
    /// The lecture's names for a built-in planar arm (`m1 m2 L1 L2 I1 I2 g`).
    Planar(PlanarParams),
    /// Per-joint names for any model (see the module docs).
    PerJoint,
}

/// A moving joint with its body, every constant a polynomial in the parameters.
#[derive(Clone, Debug)]
pub struct SymJoint {
    /// The joint's name in the model.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// The parent moving joint.
    pub parent: Option<usize>,
    /// Rotation of the joint frame in the parent frame at q = 0 (numeric, cleaned).
    pub rot: Matrix3<f64>,
    /// Offset of the joint frame in the parent frame.
    pub trans: PVec,
    /// Unit axis in the joint frame (numeric, cleaned).
    pub axis: Vector3<f64>,
    /// Mass.
    pub mass: Poly,
    /// Centre of mass in the joint frame.
    pub com: PVec,
    /// Rotational inertia about the centre of mass, joint-frame axes.
    pub inertia: PMat,
    /// Armature (added to M's diagonal).
    pub armature: Poly,
    /// Viscous friction b.
    pub damping: Poly,
    /// Coulomb friction τ_c⁺ (while q̇ > 0).
    pub coulomb_pos: Poly,
    /// Coulomb friction magnitude τ_c⁻ (the torque is −τ_c⁻ while q̇ < 0).
    pub coulomb_neg: Poly,
    /// The independent coordinate the joint moves with (0-based, into q of length
    /// [`SymModel::nv`]): its own for an independent joint, the one it follows for a coupled joint.
    pub coordinate: usize,
    /// k in `θ = k q[coordinate] + c`, the joint's angle (or displacement): 1 unless coupled.
    pub multiplier: f64,
    /// c in `θ = k q[coordinate] + c`: 0 unless coupled.
    pub offset: f64,
}

impl SymJoint {
    /// Whether the joint rotates (its angle enters as sᵢ, cᵢ).
    pub(crate) fn is_revolute(&self) -> bool {
        self.kind != JointKind::Prismatic
    }
}

/// The model for the symbolic engine: joints, gravity and the parameters' names and values.
#[derive(Clone, Debug)]
pub struct SymModel {
    /// The model's name.
    pub name: String,
    /// The variables and parameter names.
    pub ring: Ring,
    /// The parameters' values in the model, in the order of `ring.params`.
    pub values: Vec<f64>,
    /// The moving joints, in model order.
    pub joints: Vec<SymJoint>,
    /// The gravity vector in the world.
    pub gravity: PVec,
    /// The joint (index into `joints`) of every independent coordinate: the closed forms are
    /// nv × nv in these. Every joint itself without coupled joints.
    pub dofs: Vec<usize>,
}

impl SymModel {
    /// The number of independent coordinates (the size of M).
    pub fn nv(&self) -> usize {
        self.dofs.len()
    }
    /// Whether joint `j` is coupled (its angle a function of another joint's coordinate).
    pub fn is_coupled(&self, j: usize) -> bool {
        self.dofs[self.joints[j].coordinate] != j
    }
    /// Whether a sum of joint angles holds a coupled joint's.
    pub(crate) fn is_coupled_sum(&self, angles: &[usize]) -> bool {
        angles.iter().any(|&i| self.is_coupled(i))
    }
    /// The joints whose angle moves with coordinate `r`, with their multipliers: `(j, k)`.
    pub(crate) fn group(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.joints.iter().enumerate().filter(move |(_, j)| j.coordinate == r).map(|(i, j)| (i, j.multiplier))
    }
    /// `∂p/∂q_r = Σ_j k_j ∂p/∂θ_j` over the joints j that move with coordinate r (the chain rule
    /// through `θ_j = k_j q_r + c_j`; `∂p/∂θ_r` alone without coupled joints).
    pub(crate) fn diff(&self, p: &Poly, r: usize) -> crate::Result<Poly> {
        let mut out = Poly::zero();
        for (j, k) in self.group(r) {
            let d = p.diff_q(&self.ring, j)?;
            out = if k == 1.0 { out.add(&d)? } else { out.add(&d.scale(k))? };
        }
        Ok(out)
    }
}

fn snap_unit(x: f64) -> f64 {
    for target in [0.0, 1.0, -1.0] {
        if (x - target).abs() < SNAP_ROTATION {
            return target;
        }
    }
    x
}

fn snap_zero(x: f64) -> f64 {
    if x.abs() < SNAP_ZERO {
        0.0
    } else {
        x
    }
}

/// `x` to 12 significant digits: the centre of mass and the inertia about it come out of the
/// spatial inertia with rounding noise (an I_xx that should equal I_yy differs by 1e-17), which
/// would otherwise leave terms of size 1e-13 in the closed forms.
fn round12(x: f64) -> f64 {
    format!("{:.11e}", snap_zero(x)).parse().unwrap_or(x)
}

/// Collects named parameters; a zero value stays the constant 0.
struct Namer {
    symbolic: bool,
    params: Vec<String>,
    values: Vec<f64>,
}

impl Namer {
    /// The parameter `name` of value `value` (a constant when numeric or zero).
    fn named(&mut self, name: String, value: f64) -> Named {
        let value = snap_zero(value);
        if value == 0.0 {
            return Named::Const(value);
        }
        self.always(name, value)
    }
    /// The parameter `name` of value `value`, a symbol even when zero (unless numeric).
    fn always(&mut self, name: String, value: f64) -> Named {
        if !self.symbolic {
            return Named::Const(value);
        }
        let k = match self.params.iter().position(|p| *p == name) {
            Some(k) => k,
            None => {
                self.params.push(name);
                self.values.push(value);
                self.params.len() - 1
            }
        };
        Named::Param(k, 1.0)
    }
}

/// A constant of the model before the ring is known: a number or `k · parameter`.
#[derive(Clone, Copy)]
enum Named {
    Const(f64),
    Param(usize, f64),
}

impl Named {
    fn poly(self, ring: &Ring) -> Poly {
        match self {
            Named::Const(c) => Poly::constant(ring, c),
            Named::Param(k, f) => Poly::var(ring, Var::Param(k)).scale(f),
        }
    }
    fn times(self, f: f64) -> Named {
        match self {
            Named::Const(c) => Named::Const(c * f),
            Named::Param(k, g) => Named::Param(k, g * f),
        }
    }
}

/// The constants of one joint before the ring is known.
struct Raw {
    trans: [Named; 3],
    mass: Named,
    com: [Named; 3],
    inertia: [[Named; 3]; 3],
    damping: Named,
    coulomb_pos: Named,
    coulomb_neg: Named,
}

/// Builds the engine's model from `model` with its constants as `symbols` says.
///
/// `Symbols::Planar` is meant for the arm built from the same [`PlanarParams`]: its masses,
/// lengths, inertias and gravity take the lecture's names. With `friction`, the viscous and
/// Coulomb coefficients take names too (`bi`, `fci`); without it they are left out.
pub fn sym_model(model: &Model, symbols: &Symbols, friction: bool) -> SymModel {
    let mut namer = Namer { symbolic: *symbols != Symbols::Numeric, params: Vec::new(), values: Vec::new() };
    if let Symbols::Planar(p) = symbols {
        // the lecture's order: m1 m2 .. L1 L2 .. I1 I2 .. (then g)
        for (what, values) in [("m", &p.masses), ("L", &p.lengths), ("I", &p.inertias)] {
            for (k, v) in values.iter().enumerate() {
                namer.always(format!("{what}{}", k + 1), *v);
            }
        }
    }
    let mut raws = Vec::new();
    for (i, joint) in model.joints().iter().enumerate() {
        let l = i + 1;
        let t = joint.placement.trans;
        let c = joint.body.com().map(round12);
        let ic = joint.body.inertia_com().map(round12);
        let t = t.map(round12);
        let raw = match symbols {
            Symbols::Planar(p) if p.n() == model.joints().len() => {
                let mass = namer.always(format!("m{l}"), p.masses[i]);
                let trans = [
                    if i == 0 { Named::Const(0.0) } else { namer.always(format!("L{i}"), p.lengths[i - 1]) },
                    Named::Const(0.0),
                    Named::Const(0.0),
                ];
                let com = [namer.always(format!("L{l}"), p.lengths[i]), Named::Const(0.0), Named::Const(0.0)];
                let inertia = namer.always(format!("I{l}"), p.inertias[i]);
                let z = Named::Const(0.0);
                Raw {
                    trans,
                    mass,
                    com,
                    inertia: [[inertia.times(0.5), z, z], [z, inertia.times(0.5), z], [z, z, inertia]],
                    damping: Named::Const(0.0),
                    coulomb_pos: Named::Const(0.0),
                    coulomb_neg: Named::Const(0.0),
                }
            }
            _ => {
                let trans = [
                    namer.named(format!("px{l}"), t[0]),
                    namer.named(format!("py{l}"), t[1]),
                    namer.named(format!("pz{l}"), t[2]),
                ];
                let mass = namer.named(format!("m{l}"), round12(joint.body.mass));
                let com = [
                    namer.named(format!("cx{l}"), c[0]),
                    namer.named(format!("cy{l}"), c[1]),
                    namer.named(format!("cz{l}"), c[2]),
                ];
                let axes = ["x", "y", "z"];
                let mut inertia = [[Named::Const(0.0); 3]; 3];
                for a in 0..3 {
                    for b in a..3 {
                        let v = namer.named(format!("I{}{}{l}", axes[a], axes[b]), ic[(a, b)]);
                        inertia[a][b] = v;
                        inertia[b][a] = v;
                    }
                }
                Raw {
                    trans,
                    mass,
                    com,
                    inertia,
                    damping: Named::Const(0.0),
                    coulomb_pos: Named::Const(0.0),
                    coulomb_neg: Named::Const(0.0),
                }
            }
        };
        raws.push(raw);
    }
    // Friction names come after the dynamic parameters.
    if friction {
        for (i, joint) in model.joints().iter().enumerate() {
            let l = i + 1;
            raws[i].damping = namer.named(format!("b{l}"), joint.damping);
            raws[i].coulomb_pos = namer.named(format!("fc{l}"), joint.friction);
            raws[i].coulomb_neg = if joint.friction_negative == joint.friction {
                raws[i].coulomb_pos
            } else {
                namer.named(format!("fcn{l}"), joint.friction_negative)
            };
        }
    }
    let gravity = model.gravity();
    let g_norm = gravity.norm();
    let g_named = namer.named("g".into(), g_norm);
    let ring = Ring::new(model.joints().len(), namer.params);
    let gravity: PVec = match g_named {
        Named::Param(..) => {
            let dir = gravity / g_norm;
            let g = g_named.poly(&ring);
            [g.scale(snap_unit(dir[0])), g.scale(snap_unit(dir[1])), g.scale(snap_unit(dir[2]))]
        }
        Named::Const(_) => [0, 1, 2].map(|k| Poly::constant(&ring, snap_zero(gravity[k]))),
    };
    let joints = model
        .joints()
        .iter()
        .zip(raws)
        .map(|(joint, raw)| SymJoint {
            name: joint.name.clone(),
            kind: joint.kind,
            parent: joint.parent,
            rot: joint.placement.rot.map(snap_unit),
            trans: raw.trans.map(|x| x.poly(&ring)),
            axis: joint.axis.map(snap_unit),
            mass: raw.mass.poly(&ring),
            com: raw.com.map(|x| x.poly(&ring)),
            inertia: raw.inertia.map(|row| row.map(|x| x.poly(&ring))),
            armature: Poly::constant(&ring, snap_zero(joint.armature)),
            damping: raw.damping.poly(&ring),
            coulomb_pos: raw.coulomb_pos.poly(&ring),
            coulomb_neg: raw.coulomb_neg.poly(&ring),
            coordinate: joint.idx_v,
            multiplier: model.coupling_of(&joint.name).map_or(1.0, |c| c.multiplier),
            offset: model.coupling_of(&joint.name).map_or(0.0, |c| c.offset),
        })
        .collect();
    // a coupled joint carries the coordinate of the independent joint it follows
    let dofs = (0..model.nv())
        .map(|r| model.joints().iter().position(|j| j.idx_v == r && model.is_independent(j)).unwrap_or(r))
        .collect();
    SymModel { name: model.name.clone(), ring, values: namer.values, joints, gravity, dofs }
}
