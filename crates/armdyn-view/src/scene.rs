//! What a page draws, fixed in each body's frame: per moving body (a joint and every link fixed
//! to it) the segments of its skeleton, its joint axis, its centre of mass and mass, and its
//! visual shapes (meshes read from disk, primitives); the same for the fixed base; the named
//! frames; the end effector. Only the bodies' poses change in time (`poses.rs`).
//!
//! ```text
//! skeleton of body i: a segment from its joint origin to each child joint's origin and to each
//!                     frame fixed to it away from the origin (else to its centre of mass)
//! shape pose in body i:  i_M_shape = i_M_link · origin      (i_M_link: the link's Frame::placement)
//! end effector: the frame of the last joint farthest from that joint's origin
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use armdyn::model::{Frame, Geometry};
use armdyn::spatial::{Se3, Vec3};
use armdyn::Model;
use serde::Serialize;

use crate::error::ViewError;
use crate::{encode, mesh, resolve};

/// A pose: position and unit quaternion (x, y, z, w), as three.js takes them.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub(crate) struct Pose {
    pub p: [f64; 3],
    pub q: [f64; 4],
}

impl Pose {
    pub fn of(x: &Se3) -> Pose {
        let r = nalgebra::Rotation3::from_matrix_unchecked(x.rot);
        let c = nalgebra::UnitQuaternion::from_rotation_matrix(&r).into_inner().coords;
        Pose { p: arr(&x.trans), q: [c[0], c[1], c[2], c[3]] }
    }
}

pub(crate) fn arr(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A visual shape in its body's frame. `size`: a box's edges; a cylinder's or capsule's radius and
/// length; a sphere's radius; a mesh's scale.
#[derive(Debug, Serialize)]
pub(crate) struct Shape {
    pub kind: &'static str,
    pub pose: Pose,
    pub size: [f64; 3],
    pub mesh: Option<usize>,
    pub color: Option<[f64; 4]>,
    pub link: String,
}

/// A rigid body as drawn: the fixed base, or a moving joint with every link fixed to it.
#[derive(Debug, Serialize)]
pub(crate) struct Body {
    /// The joint's child link (the base link for the base).
    pub name: String,
    pub joint: Option<String>,
    /// `revolute`, `continuous`, `prismatic`.
    pub kind: Option<&'static str>,
    pub axis: [f64; 3],
    pub mass: f64,
    pub com: [f64; 3],
    pub segments: Vec<[[f64; 3]; 2]>,
    pub shapes: Vec<Shape>,
}

/// A named frame (link or fixed joint) in its body's frame (`body` None: the base).
#[derive(Debug, Serialize)]
pub(crate) struct FrameMark {
    pub name: String,
    pub body: Option<usize>,
    pub pose: Pose,
}

/// A mesh read from disk, encoded for the page.
#[derive(Debug, Serialize)]
pub(crate) struct MeshData {
    pub file: String,
    pub positions: String,
    pub indices: String,
    pub triangles: usize,
    /// The bounding box of the vertices (lowest, highest corner).
    #[serde(skip)]
    pub extent: (Vec3, Vec3),
}

/// The end effector: a frame of the last body, its offset from that body's origin.
#[derive(Debug, Serialize)]
pub(crate) struct EndEffector {
    pub frame: String,
    #[serde(skip)]
    pub frame_index: usize,
    pub body: usize,
    pub offset: [f64; 3],
}

#[derive(Debug, Serialize)]
pub(crate) struct Scene {
    pub base: Body,
    pub bodies: Vec<Body>,
    pub frames: Vec<FrameMark>,
    pub meshes: Vec<MeshData>,
    pub end_effector: EndEffector,
    /// What was not drawn as the description asks, and why (one line each).
    pub notes: Vec<String>,
    /// A sphere around each shape in its body's frame (centre, radius), per body (the base last),
    /// for the view to frame them.
    #[serde(skip)]
    pub bounds: Vec<Vec<(Vec3, f64)>>,
}

/// Meshes that are not drawn, by reason, for the notes.
#[derive(Default)]
struct Missing {
    no_folder: Vec<String>,
    not_found: Vec<(String, Vec<PathBuf>)>,
    unsupported: Vec<String>,
}

const FAR: f64 = 1e-9;

/// Builds the scene of `model`, reading the mesh files of its visuals.
///
/// # Errors
/// [`ViewError::Mesh`] for a mesh file that is found but cannot be read.
pub(crate) fn build(model: &Model, package_path: &[PathBuf]) -> Result<Scene, ViewError> {
    let n = model.nv();
    let joints = model.joints();
    let mut bodies: Vec<Body> = joints
        .iter()
        .map(|j| Body {
            name: j.link.clone(),
            joint: Some(j.name.clone()),
            kind: Some(j.kind.as_str()),
            axis: arr(&j.axis),
            mass: j.body.mass,
            com: arr(&j.body.com()),
            segments: Vec::new(),
            shapes: Vec::new(),
        })
        .collect();
    let mut base = Body {
        name: model.base_link().into(),
        joint: None,
        kind: None,
        axis: [0.0; 3],
        mass: 0.0,
        com: [0.0; 3],
        segments: Vec::new(),
        shapes: Vec::new(),
    };
    // skeleton: to each child joint, to each frame away from the origin
    let mut ends: Vec<Vec<Vec3>> = vec![Vec::new(); n + 1]; // index n: the base
    for j in joints {
        ends[j.parent.unwrap_or(n)].push(j.placement.trans);
    }
    for f in model.frames() {
        ends[f.joint.unwrap_or(n)].push(f.placement.trans);
    }
    for (k, list) in ends.iter().enumerate() {
        let mut segments: Vec<[[f64; 3]; 2]> = Vec::new();
        for e in list.iter().filter(|e| e.norm() > FAR) {
            let s = [[0.0; 3], arr(e)];
            if !segments.contains(&s) {
                segments.push(s);
            }
        }
        let body = if k == n { &mut base } else { &mut bodies[k] };
        if segments.is_empty() && k < n {
            let com = Vec3::from(body.com);
            if com.norm() > FAR {
                segments.push([[0.0; 3], body.com]);
            }
        }
        body.segments = segments;
    }
    let frames = model
        .frames()
        .iter()
        .map(|f| FrameMark { name: f.name.clone(), body: f.joint, pose: Pose::of(&f.placement) })
        .collect();
    let (meshes, missing) = shapes(model, package_path, &mut bodies, &mut base)?;
    let bounds = bodies
        .iter()
        .chain(std::iter::once(&base))
        .map(|b| b.shapes.iter().map(|s| bound(s, &meshes)).collect())
        .collect();
    Ok(Scene {
        base,
        bodies,
        frames,
        meshes,
        end_effector: end_effector(model),
        notes: notes(model, &missing),
        bounds,
    })
}

/// Puts every visual shape into its body, reading each mesh file once.
fn shapes(
    model: &Model,
    package_path: &[PathBuf],
    bodies: &mut [Body],
    base: &mut Body,
) -> Result<(Vec<MeshData>, Missing), ViewError> {
    let mut meshes = Vec::new();
    let mut read: HashMap<PathBuf, usize> = HashMap::new();
    let mut missing = Missing::default();
    for (k, v) in model.visuals().iter().enumerate() {
        let frame: &Frame = &model.frames()[model.visual_frame(k)];
        let pose = Pose::of(&(frame.placement * v.origin));
        let (kind, size, mesh) = match &v.geometry {
            Geometry::Box { size } => ("box", arr(size), None),
            Geometry::Cylinder { radius, length } => ("cylinder", [*radius, *length, 0.0], None),
            Geometry::Capsule { radius, length } => ("capsule", [*radius, *length, 0.0], None),
            Geometry::Sphere { radius } => ("sphere", [*radius, 0.0, 0.0], None),
            Geometry::Mesh { filename, directory, scale } => {
                let ext = Path::new(filename).extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
                if !matches!(ext.as_deref(), Some("stl" | "obj")) {
                    missing.unsupported.push(filename.clone());
                    continue;
                }
                if directory.is_none() && !Path::new(filename.trim_start_matches("file://")).is_absolute() {
                    missing.no_folder.push(filename.clone());
                    continue;
                }
                let tried = resolve::candidates(filename, directory.as_deref(), package_path);
                let Some(path) = resolve::find(&tried).cloned() else {
                    missing.not_found.push((filename.clone(), tried));
                    continue;
                };
                let index = match read.get(&path) {
                    Some(&i) => i,
                    None => {
                        let m = mesh::read(&path).map_err(|problem| ViewError::Mesh {
                            path: path.clone(),
                            link: v.link.clone(),
                            problem,
                        })?;
                        meshes.push(MeshData {
                            file: path
                                .file_name()
                                .map(|f| f.to_string_lossy().into_owned())
                                .unwrap_or_default(),
                            positions: encode::raw_f32s(&m.positions),
                            indices: encode::u32s(&m.indices),
                            triangles: m.triangles(),
                            extent: m.extent(),
                        });
                        read.insert(path, meshes.len() - 1);
                        meshes.len() - 1
                    }
                };
                ("mesh", arr(scale), Some(index))
            }
            _ => continue, // a shape kind added to the library after this viewer
        };
        let shape = Shape { kind, pose, size, mesh, color: v.color, link: v.link.clone() };
        match frame.joint {
            Some(j) => bodies[j].shapes.push(shape),
            None => base.shapes.push(shape),
        }
    }
    Ok((meshes, missing))
}

/// A sphere around a shape, in its body's frame: centre and radius.
fn bound(s: &Shape, meshes: &[MeshData]) -> (Vec3, f64) {
    let [a, b, c] = s.size;
    let (local, radius) = match s.kind {
        "box" => (Vec3::zeros(), Vec3::new(a, b, c).norm() / 2.0),
        "sphere" => (Vec3::zeros(), a),
        "cylinder" => (Vec3::zeros(), a.hypot(b / 2.0)),
        "capsule" => (Vec3::zeros(), a + b / 2.0),
        _ => {
            let (lo, hi) = s.mesh.map_or((Vec3::zeros(), Vec3::zeros()), |m| meshes[m].extent);
            let scale = Vec3::from(s.size);
            ((lo + hi).component_mul(&scale) / 2.0, (hi - lo).component_mul(&scale).norm() / 2.0)
        }
    };
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        s.pose.q[3],
        s.pose.q[0],
        s.pose.q[1],
        s.pose.q[2],
    ));
    (q * local + Vec3::from(s.pose.p), radius)
}

/// The frame of the last joint farthest from its origin (the joint's own link frame if none is;
/// of frames equally far, the last: a link rather than the fixed joint into it).
fn end_effector(model: &Model) -> EndEffector {
    let last = model.nv() - 1;
    let link = &model.joints()[last].link;
    let mut best = (model.frame_index(link).unwrap_or(0), 0.0);
    for (k, f) in model.frames().iter().enumerate() {
        let reach = f.placement.trans.norm();
        if f.joint == Some(last) && reach >= best.1 - FAR {
            best = (k, reach);
        }
    }
    let f = &model.frames()[best.0];
    EndEffector { frame: f.name.clone(), frame_index: best.0, body: last, offset: arr(&f.placement.trans) }
}

fn notes(model: &Model, m: &Missing) -> Vec<String> {
    let mut out = Vec::new();
    let first = |list: &[String]| armdyn::error::one_line(&list[0]).into_owned();
    if !m.no_folder.is_empty() {
        out.push(format!(
            "{} visual mesh{} of {} not drawn (e.g. '{}'): the model was not read from a file, so there is no folder to find them in; those links are drawn from the kinematics",
            m.no_folder.len(),
            if m.no_folder.len() == 1 { " is" } else { "es are" },
            model.name,
            first(&m.no_folder)
        ));
    }
    if !m.unsupported.is_empty() {
        out.push(format!(
            "{} visual mesh{} not drawn (e.g. '{}'): only STL and OBJ files are read; those links are drawn from the kinematics",
            m.unsupported.len(),
            if m.unsupported.len() == 1 { " is" } else { "es are" },
            first(&m.unsupported)
        ));
    }
    if let Some((name, tried)) = m.not_found.first() {
        let looked: Vec<String> = tried.iter().take(3).map(|p| p.display().to_string()).collect();
        let more = if tried.len() > 3 { format!(" and {} more", tried.len() - 3) } else { String::new() };
        out.push(format!(
            "{} visual mesh{} not found (e.g. '{}', looked for at {}{more}); those links are drawn from the kinematics",
            m.not_found.len(),
            if m.not_found.len() == 1 { " was" } else { "es were" },
            armdyn::error::one_line(name),
            if looked.is_empty() { "no place".to_string() } else { looked.join(", ") }
        ));
    }
    out
}
