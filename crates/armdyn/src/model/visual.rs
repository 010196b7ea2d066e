//! The visual geometry of a model: the shapes a viewer draws for each link (`armdyn view`, the
//! page of `armdyn simulate --html`). They have no effect on the dynamics.
//!
//! A [`Visual`] is a [`Geometry`] placed in a link's frame, with an optional colour. Loaders fill
//! them from the description: the URDF loader from every `<link><visual>` (`<origin>`,
//! `<geometry>` with `<box>`, `<cylinder>`, `<sphere>`, `<capsule>` or `<mesh>`, and the colour of
//! its `<material>`); an MJCF loader would fill them from its `<geom>`s (a capsule's `fromto`
//! becomes an origin and a length). The library reads no mesh file: a [`Geometry::Mesh`] keeps the
//! file name as the description wrote it and the folder of the description, and the viewer
//! resolves and reads it.
//!
//! ```text
//! pose of a shape in the world:  world_M_shape = world_M_link(q) · origin
//! Box: centred, edges size.x, size.y, size.z along the axes of the shape frame
//! Cylinder, Capsule: axis z, centred; a capsule's length is that of its cylindrical part
//! Mesh: vertices in the shape frame, each coordinate multiplied by scale
//! ```

use std::path::PathBuf;

use crate::error::{ModelError, Result, VisualProblem};
use crate::spatial::{Se3, Vec3};

use super::MAX_LENGTH;

/// A shape drawn for a link: a [`Geometry`] placed in the link's frame, with an optional colour.
///
/// Loaders fill them from the description: the URDF loader from every `<link><visual>`; an MJCF
/// loader would fill them from its `<geom>`s (a capsule's `fromto` becomes an origin and a
/// length). The library reads no mesh file: a [`Geometry::Mesh`] keeps the file name as the
/// description wrote it and the folder of the description; the viewer resolves and reads it.
///
/// ```text
/// pose of a shape in the world:  world_M_shape = world_M_link(q) · origin
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// The link the shape moves with.
    pub link: String,
    /// The shape frame's pose in the link frame.
    pub origin: Se3,
    /// The shape.
    pub geometry: Geometry,
    /// Red, green, blue and opacity in [0, 1], when the description gives a colour.
    pub color: Option<[f64; 4]>,
}

/// The shape of a [`Visual`], in its own frame (lengths in m).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Geometry {
    /// A box centred on the origin with edge lengths `size` along x, y, z.
    Box {
        /// Edge lengths (m).
        size: Vec3,
    },
    /// A cylinder centred on the origin, its axis on z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along z (m).
        length: f64,
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A capsule centred on the origin, its axis on z: a cylinder of `length` closed by two
    /// half-spheres of `radius` (total extent `length + 2 radius`).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part (m).
        length: f64,
    },
    /// A triangle mesh in a file (STL, OBJ, …), read by the viewer, not by the library.
    Mesh {
        /// The file name as the description gives it: a path relative to `directory`, an absolute
        /// path, a `file://` URI or a ROS `package://PACKAGE/PATH` URI.
        filename: String,
        /// The folder of the description file (`None`: the description was not read from a file,
        /// e.g. a built-in model), against which a relative `filename` is resolved.
        directory: Option<PathBuf>,
        /// Scale of each coordinate of the mesh's vertices.
        scale: Vec3,
    },
}

impl Geometry {
    /// The shape's name as the messages write it (`box`, `cylinder`, `sphere`, `capsule`, `mesh`).
    pub fn kind(&self) -> &'static str {
        match self {
            Geometry::Box { .. } => "box",
            Geometry::Cylinder { .. } => "cylinder",
            Geometry::Sphere { .. } => "sphere",
            Geometry::Capsule { .. } => "capsule",
            Geometry::Mesh { .. } => "mesh",
        }
    }
}

/// Checks a visual's shape and colour: every length finite, > 0 and ≤ [`MAX_LENGTH`] (a box edge,
/// a capsule's or cylinder's length may be 0), a mesh scale finite, non-zero and within
/// ±[`MAX_LENGTH`], a non-empty mesh file name, an origin with finite entries within
/// [`MAX_LENGTH`], colour components in [0, 1].
///
/// # Errors
/// [`crate::Error::Model`] with [`ModelError::Visual`] naming the link and the problem.
///
/// ```
/// use armdyn::model::{check_visual, Geometry, Visual};
/// use armdyn::spatial::{Se3, Vec3};
/// let ball = Visual { link: "hand".into(), origin: Se3::identity(), geometry: Geometry::Sphere { radius: -0.1 }, color: None };
/// let e = check_visual(&ball).unwrap_err();
/// assert_eq!(e.to_string(), "invalid model: link 'hand': <visual> sphere: radius -0.1 must be finite and > 0");
/// ```
pub fn check_visual(v: &Visual) -> Result<()> {
    let bad = |problem: VisualProblem| -> Result<()> {
        Err(ModelError::Visual { link: v.link.clone(), geometry: v.geometry.kind(), problem }.into())
    };
    let length = |what: &'static str, value: f64, zero_ok: bool| -> Option<VisualProblem> {
        if !value.is_finite() || value < 0.0 || (value == 0.0 && !zero_ok) {
            Some(VisualProblem::Length { what, value, zero_allowed: zero_ok })
        } else if value > MAX_LENGTH {
            Some(VisualProblem::TooLarge { what, value, limit: MAX_LENGTH })
        } else {
            None
        }
    };
    let origin = &v.origin;
    if !origin.rot.iter().chain(origin.trans.iter()).all(|x| x.is_finite()) {
        return bad(VisualProblem::OriginNotFinite);
    }
    if origin.trans.amax() > MAX_LENGTH {
        return bad(VisualProblem::TooLarge {
            what: "origin",
            value: origin.trans.amax(),
            limit: MAX_LENGTH,
        });
    }
    let problem = match &v.geometry {
        Geometry::Box { size } => {
            (0..3).find_map(|k| length(["size x", "size y", "size z"][k], size[k], true))
        }
        Geometry::Cylinder { radius, length: l } | Geometry::Capsule { radius, length: l } => {
            length("radius", *radius, false).or_else(|| length("length", *l, true))
        }
        Geometry::Sphere { radius } => length("radius", *radius, false),
        Geometry::Mesh { filename, scale, .. } => {
            if filename.trim().is_empty() {
                Some(VisualProblem::NoFilename)
            } else {
                (0..3)
                    .find(|&k| !scale[k].is_finite() || scale[k] == 0.0 || scale[k].abs() > MAX_LENGTH)
                    .map(|k| VisualProblem::Scale { value: scale[k] })
            }
        }
    };
    if let Some(p) = problem {
        return bad(p);
    }
    if let Some(c) = v.color {
        if let Some(&value) = c.iter().find(|x| !(0.0..=1.0).contains(*x)) {
            return bad(VisualProblem::Color { value });
        }
    }
    Ok(())
}
