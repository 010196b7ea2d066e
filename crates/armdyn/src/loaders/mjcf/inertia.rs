//! Mass properties as MuJoCo's compiler makes them: primitive geoms (volume, mass from `mass` or
//! `density`, inertia about the geom centre) summed into a body without `<inertial>`, and the
//! compiler's `boundmass`, `boundinertia`, `balanceinertia`.
//!
//! ```text
//! sphere r:            V = 4/3 π r³               I = 2/5 m r² (each axis)
//! capsule r, half h:   V = π r² 2h + 4/3 π r³     cylinder part m_c = ρ π r² 2h, two hemispheres m_s = ρ 4/3 π r³:
//!                      I_xx = m_c (3r² + (2h)²)/12 + 2/5 m_s r² + m_s 2h (3r + 4h)/8,  I_zz = m_c r²/2 + 2/5 m_s r²
//! cylinder r, half h:  V = π r² 2h                I_xx = m (3r² + (2h)²)/12, I_zz = m r²/2
//! ellipsoid a, b, c:   V = 4/3 π a b c            I_xx = m (b² + c²)/5, …
//! box half a, b, c:    V = 8 a b c                I_xx = m (b² + c²)/3, …
//! body: m = Σ m_g, c = Σ m_g p_g / m, I = Σ R_g I_g R_gᵀ + m_g (|d|² 1 − d dᵀ), d = p_g − c
//! ```
//! (`fromto` places a capsule, cylinder, box or ellipsoid between two points: centre at the
//! midpoint, z along the segment, half length |to − from|/2.)

use super::compiler::{z_to_matrix, Attrs, Compiler};
use crate::error::{MjcfProblem, Result};
use crate::spatial::{Mat3, Se3, Vec3};

/// The inertia of a body in its frame: mass, centre of mass, rotational inertia about it.
#[derive(Clone, Copy, Debug)]
pub struct MassIr {
    pub mass: f64,
    pub com: Vec3,
    pub inertia: Mat3,
}

/// A primitive geom's mass and inertia, placed in the body frame.
#[derive(Clone, Copy, Debug)]
pub struct Geom {
    pub mass: f64,
    /// Centre (m, body frame).
    pub pos: Vec3,
    /// Orientation in the body frame.
    pub rot: Mat3,
    /// Principal moments about the centre, geom axes (kg·m²).
    pub inertia: Vec3,
}

/// Reads a geom: `Some` with its mass properties, `None` for a geom whose shape armdyn does not
/// compute (a mesh that would carry mass).
pub(crate) fn geom(a: &Attrs, compiler: &Compiler, frame: Se3) -> Result<Option<Geom>> {
    let kind = match a.get("type").map(str::trim) {
        Some(t) => t,
        None if a.get("mesh").is_some() => "mesh",
        None => "sphere",
    };
    let mass = a.number("mass")?;
    if let Some(m) = mass.filter(|m| *m < 0.0) {
        return Err(a.fail(MjcfProblem::NonPositiveMass { mass: m }));
    }
    let density = a.number("density")?.unwrap_or(1000.0);
    if density < 0.0 {
        return Err(a.fail(MjcfProblem::Negative { attr: "density", value: density }));
    }
    let massless = mass.map_or(density == 0.0, |m| m == 0.0);
    let (mut size, mut pose) =
        (a.numbers("size", &[1, 2, 3], "1 to 3")?.unwrap_or_default(), Se3::identity());
    let from_to = a.numbers("fromto", &[6], "6")?;
    if from_to.is_none() {
        pose = Se3::new(compiler.orientation(a)?, a.vec3("pos")?.unwrap_or_default());
    }
    let solid = match kind {
        "sphere" => "sphere",
        "capsule" => "capsule",
        "cylinder" => "cylinder",
        "ellipsoid" => "ellipsoid",
        "box" => "box",
        "mesh" | "sdf" => return Ok(if massless { Some(zero()) } else { None }),
        "plane" | "hfield" => return Ok(Some(zero())),
        other => {
            let problem = MjcfProblem::BadKeyword {
                attr: "type".into(),
                value: other.into(),
                expected: "plane, hfield, sphere, capsule, ellipsoid, cylinder, box, mesh or sdf",
            };
            return Err(a.fail(problem));
        }
    };
    if let (Some(f), "capsule" | "cylinder" | "box" | "ellipsoid") = (&from_to, solid) {
        let (from, to) = (Vec3::new(f[0], f[1], f[2]), Vec3::new(f[3], f[4], f[5]));
        let d = from - to;
        let half = d.norm() / 2.0;
        size.resize(3, 0.0);
        if matches!(solid, "box" | "ellipsoid") {
            (size[2], size[1]) = (half, size[0]);
        } else {
            size[1] = half;
        }
        let rot = if half > 0.0 { z_to_matrix(&(d / (2.0 * half))) } else { Mat3::identity() };
        pose = Se3::new(rot, (from + to) / 2.0);
    }
    let needed = match solid {
        "sphere" => 1,
        "capsule" | "cylinder" => 2,
        _ => 3,
    };
    let text = a.get("size").unwrap_or_default().to_string();
    if size.len() < needed || size[..needed].iter().any(|s| *s <= 0.0) {
        if massless {
            return Ok(Some(zero()));
        }
        return Err(a.fail(MjcfProblem::BadGeomSize { text, kind: solid }));
    }
    let pi = std::f64::consts::PI;
    let (r, h) = (size[0], size.get(1).copied().unwrap_or(0.0));
    let volume = match solid {
        "sphere" => 4.0 / 3.0 * pi * r.powi(3),
        "capsule" => pi * r * r * 2.0 * h + 4.0 / 3.0 * pi * r.powi(3),
        "cylinder" => pi * r * r * 2.0 * h,
        "ellipsoid" => 4.0 / 3.0 * pi * size[0] * size[1] * size[2],
        _ => 8.0 * size[0] * size[1] * size[2],
    };
    let m = mass.unwrap_or(density * volume);
    let rho = m / volume;
    let inertia = match solid {
        "sphere" => Vec3::repeat(2.0 / 5.0 * m * r * r),
        "capsule" => {
            let height = 2.0 * h;
            let sphere_mass = rho * 4.0 * pi * r * r * r / 3.0;
            let cylinder_mass = rho * pi * r * r * height;
            let sphere_inertia = 2.0 * sphere_mass * r * r / 5.0;
            let side = cylinder_mass * (3.0 * r * r + height * height) / 12.0
                + sphere_inertia
                + sphere_mass * height * (3.0 * r + 2.0 * height) / 8.0;
            Vec3::new(side, side, cylinder_mass * r * r / 2.0 + sphere_inertia)
        }
        "cylinder" => {
            let side = m * (3.0 * r * r + 4.0 * h * h) / 12.0;
            Vec3::new(side, side, m * r * r / 2.0)
        }
        "ellipsoid" => {
            let [a2, b2, c2] = [size[0] * size[0], size[1] * size[1], size[2] * size[2]];
            Vec3::new(m * (b2 + c2) / 5.0, m * (a2 + c2) / 5.0, m * (a2 + b2) / 5.0)
        }
        _ => {
            let [a2, b2, c2] = [size[0] * size[0], size[1] * size[1], size[2] * size[2]];
            Vec3::new(m * (b2 + c2) / 3.0, m * (a2 + c2) / 3.0, m * (a2 + b2) / 3.0)
        }
    };
    let placed = frame * pose;
    Ok(Some(Geom { mass: m, pos: placed.trans, rot: placed.rot, inertia }))
}

fn zero() -> Geom {
    Geom { mass: 0.0, pos: Vec3::zeros(), rot: Mat3::identity(), inertia: Vec3::zeros() }
}

/// The body's mass properties from its geoms (`None` when they carry no mass).
pub(crate) fn from_geoms(geoms: &[Geom]) -> Option<MassIr> {
    let mass: f64 = geoms.iter().map(|g| g.mass).sum();
    if mass <= 0.0 {
        return None;
    }
    let com = geoms.iter().map(|g| g.pos * g.mass).sum::<Vec3>() / mass;
    let mut inertia = Mat3::zeros();
    for g in geoms {
        let d = g.pos - com;
        inertia += g.rot * Mat3::from_diagonal(&g.inertia) * g.rot.transpose()
            + (Mat3::identity() * d.norm_squared() - d * d.transpose()) * g.mass;
    }
    Some(MassIr { mass, com, inertia: (inertia + inertia.transpose()) / 2.0 })
}

/// Applies `boundmass`, `boundinertia` (on the principal moments) and `balanceinertia` (a
/// triangle-violating body made isotropic), as MuJoCo's compiler does.
pub(crate) fn bound(m: &mut MassIr, compiler: &Compiler) {
    if compiler.bound_mass > 0.0 {
        m.mass = m.mass.max(compiler.bound_mass);
    }
    if compiler.bound_inertia <= 0.0 && !compiler.balance_inertia {
        return;
    }
    let eig = m.inertia.symmetric_eigen();
    let mut d = eig.eigenvalues;
    for x in d.iter_mut() {
        *x = x.max(compiler.bound_inertia);
    }
    if compiler.balance_inertia && (d[0] + d[1] < d[2] || d[0] + d[2] < d[1] || d[1] + d[2] < d[0]) {
        d = Vec3::repeat(d.sum() / 3.0);
    }
    let v = eig.eigenvectors;
    m.inertia = v * Mat3::from_diagonal(&d) * v.transpose();
}
