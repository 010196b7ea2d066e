//! Building a [`Model`]: the bounds on physical values, the checks, and [`ModelBuilder`].

use std::collections::HashMap;

use super::dofs::finish;
use super::*;
use crate::error::{
    InertiaProblem, LinkRole, ModelError, NameKind, OriginProblem, VectorProblem, VisualProblem,
};

/// The largest length a model may hold (m): every coordinate of a joint origin or centre of
/// mass, every position limit (m or rad). Bounds like these keep every derived quantity (poses,
/// inertias, M, energies) far from floating-point overflow, even on a chain of [`MAX_JOINTS`].
pub const MAX_LENGTH: f64 = 1e6;
/// The largest mass of a link (kg).
pub const MAX_MASS: f64 = 1e9;
/// The largest entry of an inertia tensor (kg·m²): [`MAX_MASS`] · [`MAX_LENGTH`]².
pub const MAX_INERTIA: f64 = 1e21;
/// The largest friction coefficient or armature (SI units of each).
pub const MAX_COEFFICIENT: f64 = 1e21;
/// The largest gravity component (m/s²).
pub const MAX_GRAVITY: f64 = 1e6;
/// The most links (and so joints) a description may have.
pub const MAX_JOINTS: usize = 1_000_000;

pub(super) fn check_coefficient(joint: &str, what: &'static str, v: f64) -> Result<()> {
    if !v.is_finite() || v < 0.0 {
        return Err(ModelError::Coefficient { joint: joint.into(), what, value: v }.into());
    }
    if v > MAX_COEFFICIENT {
        return Err(ModelError::CoefficientTooLarge {
            joint: joint.into(),
            what,
            value: v,
            limit: MAX_COEFFICIENT,
        }
        .into());
    }
    Ok(())
}

/// Gravity must be finite, every component within ±[`MAX_GRAVITY`].
pub(crate) fn check_gravity(gravity: &Vec3) -> Result<()> {
    let problem = if !gravity.iter().all(|x| x.is_finite()) {
        VectorProblem::NotFinite
    } else if gravity.amax() > MAX_GRAVITY {
        VectorProblem::TooLarge { limit: MAX_GRAVITY }
    } else {
        return Ok(());
    };
    Err(ModelError::Gravity { gravity: (*gravity).into(), problem }.into())
}

impl Model {
    /// Returns a copy with another gravity vector (world frame, m/s²), checked as
    /// [`ModelBuilder::build`] checks it: finite, every component within ±[`MAX_GRAVITY`].
    ///
    /// # Errors
    /// [`Error::Model`] with [`ModelError::Gravity`] naming the vector.
    ///
    /// ```
    /// use armdyn::spatial::Vec3;
    /// let model = armdyn::builtin::planar2(&Default::default()).unwrap();
    /// let moon = model.clone().with_gravity(Vec3::new(0.0, -1.62, 0.0)).unwrap();
    /// assert_eq!(moon.gravity(), Vec3::new(0.0, -1.62, 0.0));
    /// assert!(model.with_gravity(Vec3::new(0.0, f64::NAN, 0.0)).is_err());
    /// ```
    pub fn with_gravity(mut self, gravity: Vec3) -> Result<Self> {
        check_gravity(&gravity)?;
        self.gravity = gravity;
        Ok(self)
    }

    /// [`Model::with_gravity`] (which checks its vector now).
    ///
    /// # Errors
    /// As [`Model::with_gravity`].
    #[deprecated(since = "0.2.0", note = "use `with_gravity`, which checks the vector")]
    pub fn with_gravity_checked(self, gravity: Vec3) -> Result<Self> {
        self.with_gravity(gravity)
    }
}

/// Names are printed in tables and messages: no control characters (newline, CR, ESC, ...),
/// which could break a line or drive a terminal.
pub(super) fn check_name(kind: NameKind, name: &str) -> Result<()> {
    match name.chars().find(|c| c.is_control()) {
        Some(character) => Err(ModelError::ControlCharacter { kind, name: name.into(), character }.into()),
        None => Ok(()),
    }
}

/// Every limit given must be finite (omit it for no limit); position limits within
/// ±[`MAX_LENGTH`].
pub(super) fn check_limits(joint: &str, l: &Limits) -> Result<()> {
    let given = [("lower", l.lower), ("upper", l.upper), ("velocity", l.velocity), ("effort", l.effort)];
    for (what, v) in given.into_iter().filter_map(|(w, v)| v.map(|v| (w, v))) {
        if !v.is_finite() {
            return Err(ModelError::LimitNotFinite { joint: joint.into(), which: what, value: v }.into());
        }
        if (what == "lower" || what == "upper") && v.abs() > MAX_LENGTH {
            return Err(ModelError::LimitTooLarge {
                joint: joint.into(),
                which: what,
                value: v,
                limit: MAX_LENGTH,
            }
            .into());
        }
    }
    Ok(())
}

/// Checks that a link's mass properties describe a physical rigid body.
///
/// Mass finite, ≥ 0 and ≤ [`MAX_MASS`]; centre of mass finite, within [`MAX_LENGTH`]; inertia
/// entries within [`MAX_INERTIA`]; inertia symmetric, positive semi-definite, and its
/// principal moments obey the triangle inequality `I₁ + I₂ ≥ I₃` (relative tolerance 1e-6).
pub fn check_inertial(link: &str, i: &Inertial) -> Result<()> {
    check_inertial_allowing(link, i, false).map(|_| ())
}

/// [`check_inertial`], but with `allow_triangle` a violated triangle inequality is returned as a
/// warning (`Ok(Some(message))`) instead of an error.
pub(crate) fn check_inertial_allowing(
    link: &str,
    i: &Inertial,
    allow_triangle: bool,
) -> Result<Option<String>> {
    use InertiaProblem as P;
    let bad = |problem: InertiaProblem| Err(ModelError::Inertia { link: link.into(), problem }.into());
    if !i.mass.is_finite() {
        return bad(P::MassNotFinite(i.mass));
    }
    if i.mass < 0.0 {
        return bad(P::NegativeMass(i.mass));
    }
    if !i.com.iter().all(|x| x.is_finite()) || !i.inertia.iter().all(|x| x.is_finite()) {
        return bad(P::NotFinite);
    }
    if i.mass > MAX_MASS {
        return bad(P::MassTooLarge { mass: i.mass, limit: MAX_MASS });
    }
    if i.com.amax() > MAX_LENGTH {
        return bad(P::ComTooFar { com: i.com.into(), limit: MAX_LENGTH });
    }
    if i.inertia.amax() > MAX_INERTIA {
        return bad(P::EntryTooLarge { entry: i.inertia.amax(), limit: MAX_INERTIA });
    }
    let scale = i.inertia.abs().max().max(f64::MIN_POSITIVE);
    if (i.inertia - i.inertia.transpose()).abs().max() > 1e-9 * scale {
        return bad(P::NotSymmetric(i.inertia));
    }
    let ev = i.inertia.symmetric_eigenvalues();
    let mut e = [ev[0], ev[1], ev[2]];
    e.sort_by(|a, b| a.total_cmp(b));
    let tol = 1e-6 * scale;
    if e[0] < -tol {
        return bad(P::NotPositiveSemiDefinite(e));
    }
    if i.mass == 0.0 && scale > f64::MIN_POSITIVE && e[2] > 0.0 {
        return bad(P::ZeroMassWithInertia);
    }
    if e[0] + e[1] < e[2] - tol {
        if allow_triangle {
            return Ok(Some(format!(
                "link '{link}': {}: no rigid body has this inertia (accepted as tabulated data; \
                 M stays positive definite)",
                P::Triangle(e)
            )));
        }
        return bad(P::Triangle(e));
    }
    Ok(None)
}

/// Builds a [`Model`] from links and joints (the URDF view), checking everything once.
///
/// ```
/// use armdyn::model::{ModelBuilder, JointSpec, JointKind, Inertial};
/// use armdyn::spatial::{Vec3, Mat3, Se3};
/// let mut b = ModelBuilder::new("pendulum");
/// b.add_link("base", None);
/// b.add_link("arm", Some(Inertial { mass: 1.0, com: Vec3::new(1.0, 0.0, 0.0), inertia: Mat3::zeros() }));
/// b.add_joint(JointSpec::new("hinge", JointKind::Continuous, "base", "arm", Vec3::y()));
/// let model = b.build().unwrap();
/// assert_eq!(model.nv(), 1);
/// ```
#[derive(Clone, Debug, Default)]
pub struct ModelBuilder {
    name: String,
    links: Vec<LinkSpec>,
    joints: Vec<JointSpec>,
    gravity: Option<Vec3>,
    warnings: Vec<String>,
    allow_triangle_violation: bool,
    visuals: Vec<Visual>,
    root_joint: Option<JointKind>,
    pub(super) couplings: Vec<super::coupling::CouplingSpec>,
}

impl ModelBuilder {
    /// An empty description named `name`.
    pub fn new(name: &str) -> Self {
        Self { name: name.into(), ..Default::default() }
    }
    /// Adds a link (inertia `None`: massless).
    pub fn add_link(&mut self, name: &str, inertial: Option<Inertial>) -> &mut Self {
        self.links.push(LinkSpec { name: name.into(), inertial });
        self
    }
    /// Adds a joint.
    pub fn add_joint(&mut self, joint: JointSpec) -> &mut Self {
        self.joints.push(joint);
        self
    }
    /// Adds a visual shape to a link (checked at build: the link must exist, see
    /// [`check_visual`] for the shape).
    pub fn add_visual(&mut self, visual: Visual) -> &mut Self {
        self.visuals.push(visual);
        self
    }
    /// The visual shapes added so far.
    pub fn visuals(&self) -> &[Visual] {
        &self.visuals
    }
    /// Sets gravity (world frame, m/s²); default `(0, 0, −9.81)`.
    pub fn gravity(&mut self, g: Vec3) -> &mut Self {
        self.gravity = Some(g);
        self
    }
    /// Records a warning (e.g. from a loader: an element it ignored) that the built model carries
    /// in [`Model::warnings`], before the builder's own warnings.
    pub fn warn(&mut self, message: impl Into<String>) -> &mut Self {
        self.warnings.push(message.into());
        self
    }
    /// Puts the description on a root joint of `kind` between the world and its root link (a
    /// [`JointKind::FreeFlyer`] for a floating base, as Pinocchio's `root_joint` argument), named
    /// `root_joint`; the world is a new link `world` (`world_` … if that name is taken), and the
    /// former root link becomes a moving body. [`JointKind::Fixed`]: no root joint (the default).
    pub fn root_joint(&mut self, kind: JointKind) -> &mut Self {
        self.root_joint = (kind != JointKind::Fixed).then_some(kind);
        self
    }
    /// Accepts inertia tensors whose principal moments violate the triangle inequality
    /// `I₁ + I₂ ≥ I₃`, with a warning each instead of an error.
    ///
    /// No rigid body has such a tensor, but published parameter sets obtained by identification
    /// do (the classic Puma 560 link 3: 0.0125 + 0.066 < 0.086 kg·m²); as long as the tensor is
    /// positive semi-definite the dynamics stay well defined (M positive definite). Used by the DH
    /// loader for tabulated data; URDF and the native format keep the strict check.
    pub fn allow_triangle_violation(&mut self, allow: bool) -> &mut Self {
        self.allow_triangle_violation = allow;
        self
    }
    /// The links added so far.
    pub fn links(&self) -> &[LinkSpec] {
        &self.links
    }
    /// The joints added so far.
    pub fn joint_specs(&self) -> &[JointSpec] {
        &self.joints
    }

    /// Validates the description and builds the model.
    ///
    /// # Errors
    /// [`Error::Model`] naming the culprit: duplicate link or joint names, a joint whose parent or
    /// child link does not exist, a link with two parents, several roots, a kinematic loop, a zero
    /// or non-finite axis, a non-physical inertia, negative friction or armature, or no moving joint;
    /// a name with a control character; a value past its physical bound ([`MAX_LENGTH`],
    /// [`MAX_MASS`], [`MAX_INERTIA`], [`MAX_COEFFICIENT`], [`MAX_GRAVITY`], [`MAX_JOINTS`]) or a
    /// non-finite limit; a visual shape on a link that does not exist, or that [`check_visual`]
    /// rejects.
    pub fn build(&self) -> Result<Model> {
        if let Some(kind) = self.root_joint {
            return self.with_root_joint(kind)?.build();
        }
        let mut warnings = Vec::new();
        let (link_of, off_triangle) = self.check_links()?;
        let graph = self.check_joints(&link_of)?;
        let root = self.root(&graph)?;
        let (joints, frames, link_frame) = self.traverse(root, &link_of, &graph, &mut warnings)?;
        self.check_bodies(&off_triangle, &joints, &frames, &link_frame, &mut warnings)?;
        let visual_frames = self.check_visuals(&link_of, &link_frame)?;
        let is_fixed = |name: &str| self.joints.iter().any(|j| j.name == name && j.kind == JointKind::Fixed);
        let mut model = finish(
            self.name.clone(),
            joints,
            frames,
            self.gravity,
            self.links[root].name.clone(),
            (&self.couplings, &is_fixed),
        )?;
        model.visuals = self.visuals.clone();
        model.visual_frames = visual_frames;
        let found = std::mem::take(&mut model.warnings);
        model.warnings = self.warnings.iter().cloned().chain(warnings).chain(found).collect();
        Ok(model)
    }

    /// The description with its root joint added (see [`ModelBuilder::root_joint`]).
    fn with_root_joint(&self, kind: JointKind) -> Result<ModelBuilder> {
        let (link_of, _) = self.check_links()?;
        let root = self.root(&self.check_joints(&link_of)?)?;
        let unused = |base: &str, taken: &dyn Fn(&str) -> bool| {
            let mut name = base.to_string();
            while taken(&name) {
                name.push('_');
            }
            name
        };
        let world = unused("world", &|n| link_of.contains_key(n));
        let joint = unused("root_joint", &|n| self.joints.iter().any(|j| j.name == n));
        let mut b = self.clone();
        b.root_joint = None;
        b.links.insert(0, LinkSpec { name: world.clone(), inertial: None });
        let root_name = self.links[root].name.clone();
        b.joints.insert(0, JointSpec::new(&joint, kind, &world, &root_name, Vec3::z()));
        Ok(b)
    }

    /// Build phase 1: sizes, names (no control characters, no duplicate link) and every link's
    /// inertia; the index of each link by name, and the links whose own inertia breaks the
    /// triangle inequality (judged on the bodies they end up in, [`ModelBuilder::check_bodies`]).
    #[allow(clippy::type_complexity)]
    fn check_links(&self) -> Result<(HashMap<&str, usize>, Vec<(usize, String)>)> {
        if self.links.len() > MAX_JOINTS || self.joints.len() > MAX_JOINTS {
            let (links, joints) = (self.links.len(), self.joints.len());
            return Err(ModelError::TooLarge { links, joints, limit: MAX_JOINTS }.into());
        }
        check_name(NameKind::Model, &self.name)?;
        for l in &self.links {
            check_name(NameKind::Link, &l.name)?;
        }
        for j in &self.joints {
            check_name(NameKind::Joint, &j.name)?;
        }
        let mut link_of: HashMap<&str, usize> = HashMap::new();
        let mut off_triangle = Vec::new();
        for (k, l) in self.links.iter().enumerate() {
            if link_of.insert(l.name.as_str(), k).is_some() {
                return Err(ModelError::DuplicateName { kind: NameKind::Link, name: l.name.clone() }.into());
            }
            if let Some(i) = &l.inertial {
                if let Some(message) = check_inertial_allowing(&l.name, i, true)? {
                    off_triangle.push((k, message));
                }
            }
        }
        Ok((link_of, off_triangle))
    }

    /// Build phase 4b: the triangle inequality, judged where the dynamics sees it. A link whose
    /// own inertia breaks it (`off_triangle`, from [`ModelBuilder::check_links`]) is an error
    /// (a warning with [`ModelBuilder::allow_triangle_violation`]) only when the moving body it
    /// is merged into breaks it too; merged into a physical body (as the 1 µg placeholder links
    /// of example-robot-data's URDFs are) or fixed to the world (no dynamics), it is a warning
    /// naming where it went.
    fn check_bodies(
        &self,
        off_triangle: &[(usize, String)],
        joints: &[Joint],
        frames: &[Frame],
        link_frame: &[usize],
        warnings: &mut Vec<String>,
    ) -> Result<()> {
        for (link, message) in off_triangle {
            let name = &self.links[*link].name;
            let Some(j) = frames[link_frame[*link]].joint else {
                warnings.push(format!("{message}; the link is fixed to the world and carries no dynamics"));
                continue;
            };
            let body = &joints[j].body;
            let check = Inertial { mass: body.mass, com: body.com(), inertia: body.inertia_com() };
            match check_inertial_allowing(name, &check, self.allow_triangle_violation)? {
                None => warnings.push(format!(
                    "{message}; the link is merged into the body of joint '{}', whose inertia is physical",
                    joints[j].name
                )),
                Some(_) => warnings.push(message.clone()),
            }
        }
        Ok(())
    }

    /// Build phase 2: the graph (no duplicate joint, links that exist, no self loop, one parent
    /// per link) and every joint's own values ([`check_joint_spec`]).
    fn check_joints(&self, link_of: &HashMap<&str, usize>) -> Result<Graph> {
        let mut seen_joint: HashMap<&str, ()> = HashMap::new();
        let mut graph = Graph {
            parent_joint: vec![None; self.links.len()],
            children: vec![Vec::new(); self.links.len()],
        };
        for (k, j) in self.joints.iter().enumerate() {
            if seen_joint.insert(j.name.as_str(), ()).is_some() {
                return Err(ModelError::DuplicateName { kind: NameKind::Joint, name: j.name.clone() }.into());
            }
            let missing = |role, link: &str| {
                Error::from(ModelError::MissingLink { joint: j.name.clone(), role, link: link.into() })
            };
            let p = *link_of.get(j.parent.as_str()).ok_or_else(|| missing(LinkRole::Parent, &j.parent))?;
            let c = *link_of.get(j.child.as_str()).ok_or_else(|| missing(LinkRole::Child, &j.child))?;
            if p == c {
                return Err(ModelError::SelfLoop { joint: j.name.clone(), link: j.parent.clone() }.into());
            }
            if let Some(other) = graph.parent_joint[c] {
                let (link, first, second) =
                    (j.child.clone(), self.joints[other].name.clone(), j.name.clone());
                return Err(ModelError::TwoParents { link, first, second }.into());
            }
            graph.parent_joint[c] = Some(k);
            graph.children[p].push(k);
            check_joint_spec(j)?;
        }
        Ok(graph)
    }

    /// Build phase 3: the one link without a parent joint.
    fn root(&self, graph: &Graph) -> Result<usize> {
        if self.links.is_empty() {
            return Err(ModelError::NoLinks.into());
        }
        let roots: Vec<usize> = (0..self.links.len()).filter(|&l| graph.parent_joint[l].is_none()).collect();
        match roots.as_slice() {
            [] => Err(ModelError::NoRoot.into()),
            [root] => Ok(*root),
            _ => Err(ModelError::SeveralRoots {
                roots: roots.iter().map(|&l| self.links[l].name.clone()).collect(),
            }
            .into()),
        }
    }

    /// Build phase 4: the depth-first traversal from the root, children in insertion order:
    /// every moving joint in model order with its body (the links rigidly attached to it merged
    /// in), and a frame for every link and fixed joint. Every link must be reached.
    fn traverse(
        &self,
        root: usize,
        link_of: &HashMap<&str, usize>,
        graph: &Graph,
        warnings: &mut Vec<String>,
    ) -> Result<(Vec<Joint>, Vec<Frame>, Vec<usize>)> {
        let (mut joints, mut frames) = (Vec::new(), Vec::new());
        let mut visited = vec![false; self.links.len()];
        let mut link_frame = vec![0; self.links.len()];
        // a stack entry: the joint that leads to a link (None for the root), the moving joint
        // the parent link is attached to and the parent link's pose in that joint's frame
        let mut stack: Vec<(Option<usize>, Option<usize>, Se3)> = vec![(None, None, Se3::identity())];
        while let Some((via, parent_attach, parent_pose)) = stack.pop() {
            let (link, attach, pose) = match via {
                None => (root, None, Se3::identity()),
                Some(k) => {
                    let j = &self.joints[k];
                    let (child, pose) = (link_of[j.child.as_str()], parent_pose * j.origin);
                    if j.kind == JointKind::Fixed {
                        frames.push(Frame { name: j.name.clone(), joint: parent_attach, placement: pose });
                        (child, parent_attach, pose)
                    } else {
                        joints.push(moving_joint(j, parent_attach, pose, warnings));
                        (child, Some(joints.len() - 1), Se3::identity())
                    }
                }
            };
            visited[link] = true;
            let spec = &self.links[link];
            if let (Some(i), Some(a)) = (&spec.inertial, attach) {
                joints[a].body += Inertia::from_com(i.mass, i.com, i.inertia).transformed(&pose);
            }
            link_frame[link] = frames.len();
            link_frame[link] = frames.len();
            frames.push(Frame { name: spec.name.clone(), joint: attach, placement: pose });
            for &k in graph.children[link].iter().rev() {
                stack.push((Some(k), attach, pose));
            }
        }
        let unreached: Vec<String> =
            (0..self.links.len()).filter(|&l| !visited[l]).map(|l| self.links[l].name.clone()).collect();
        if !unreached.is_empty() {
            let root = self.links[root].name.clone();
            return Err(ModelError::Disconnected { links: unreached, root, via: None }.into());
        }
        if joints.is_empty() {
            return Err(ModelError::NoMovingJoints.into());
        }
        Ok((joints, frames, link_frame))
    }

    /// Build phase 5: every visual shape on a link that exists, and a shape [`check_visual`]
    /// accepts; the frame of each shape's link.
    fn check_visuals(&self, link_of: &HashMap<&str, usize>, link_frame: &[usize]) -> Result<Vec<usize>> {
        let mut visual_frames = Vec::with_capacity(self.visuals.len());
        for v in &self.visuals {
            let Some(&link) = link_of.get(v.link.as_str()) else {
                let (link, geometry) = (v.link.clone(), v.geometry.kind());
                return Err(ModelError::Visual { link, geometry, problem: VisualProblem::UnknownLink }.into());
            };
            check_visual(v)?;
            visual_frames.push(link_frame[link]);
        }
        Ok(visual_frames)
    }
}

/// The links' graph: each link's parent joint and each link's child joints (insertion order).
struct Graph {
    parent_joint: Vec<Option<usize>>,
    children: Vec<Vec<usize>>,
}

/// One joint's own values: a finite origin within ±[`MAX_LENGTH`] whose rotation is one, a
/// finite axis of non-zero length (moving joints), coefficients ≥ 0 and finite limits.
fn check_joint_spec(j: &JointSpec) -> Result<()> {
    let finite = j.origin.rot.iter().chain(j.origin.trans.iter()).all(|x| x.is_finite());
    let origin = |problem| Err(ModelError::Origin { joint: j.name.clone(), problem }.into());
    if !finite {
        return origin(OriginProblem::NotFinite);
    }
    if j.origin.trans.amax() > MAX_LENGTH {
        return origin(OriginProblem::TooFar { translation: j.origin.trans.into(), limit: MAX_LENGTH });
    }
    if (j.origin.rot.transpose() * j.origin.rot - Mat3::identity()).amax() > 1e-6 {
        return origin(OriginProblem::NotRotation);
    }
    let axis = |problem| Err(ModelError::Axis { joint: j.name.clone(), axis: j.axis.into(), problem }.into());
    if !j.axis.iter().all(|x| x.is_finite()) {
        return axis(VectorProblem::NotFinite);
    }
    if !matches!(j.kind, JointKind::Fixed | JointKind::Spherical | JointKind::FreeFlyer) {
        let n = j.axis.norm();
        if !n.is_finite() || n < 1e-12 {
            return axis(VectorProblem::Zero);
        }
    }
    check_coefficient(&j.name, "damping", j.damping)?;
    check_coefficient(&j.name, "friction", j.friction)?;
    if let Some(negative) = j.friction_negative {
        check_coefficient(&j.name, "friction (q̇ < 0)", negative)?;
    }
    check_coefficient(&j.name, "armature", j.armature)?;
    check_limits(&j.name, &j.limits)
}

/// The [`Joint`] of a moving joint spec at `pose` in its parent joint's frame (its body still
/// empty). An empty position range (lower ≥ upper, as URDF files carry on joints meant to be
/// free) cannot be a real limit: the joint is unlimited, with a warning.
fn moving_joint(j: &JointSpec, parent: Option<usize>, pose: Se3, warnings: &mut Vec<String>) -> Joint {
    let mut lim = j.limits;
    let continuous = j.kind == JointKind::Continuous;
    if let (false, Some(lo), Some(hi)) = (continuous, lim.lower, lim.upper) {
        if hi <= lo {
            warnings.push(format!(
                "joint '{}': position limits [{lo}, {hi}] are empty; the joint is treated as unlimited",
                j.name
            ));
            lim.lower = None;
            lim.upper = None;
        }
    }
    let axis = match j.kind {
        JointKind::Spherical | JointKind::FreeFlyer => Vec3::z(),
        _ => j.axis.normalize(),
    };
    Joint {
        name: j.name.clone(),
        kind: j.kind,
        parent,
        idx_q: 0,
        idx_v: 0,
        placement: pose,
        axis,
        limits: Limits {
            lower: if continuous { None } else { lim.lower },
            upper: if continuous { None } else { lim.upper },
            ..lim
        },
        damping: j.damping,
        friction: j.friction,
        friction_negative: j.friction_negative.unwrap_or(j.friction),
        armature: j.armature,
        body: Inertia::zero(),
        link: j.child.clone(),
    }
}
