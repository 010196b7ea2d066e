//! `<compiler>` settings, reading numbers from attributes (with the element's default class), and
//! MJCF's orientation forms: `quat`, `axisangle`, `euler` (with `eulerseq`), `xyaxes`, `zaxis`.

use super::xml::El;
use crate::error::{Error, MjcfElement, MjcfProblem, ParseCause, Result};
use crate::spatial::{quaternion_rotation, Mat3, Vec3};

/// What `<compiler>` says that changes the dynamics (MuJoCo's defaults where absent).
#[derive(Clone, Debug)]
pub(crate) struct Compiler {
    /// `angle="degree"` (MuJoCo's default) or `"radian"`.
    pub degrees: bool,
    /// `eulerseq`, three of `xyzXYZ` (lower case: rotating axes, upper case: fixed axes).
    pub eulerseq: [u8; 3],
    /// `autolimits` (default true): a range given means limited, unless `limited` says otherwise.
    pub autolimits: bool,
    /// `inertiafromgeom`: `Some(true)` always from geoms, `Some(false)` never, `None` ("auto")
    /// only for bodies without `<inertial>`.
    pub inertia_from_geom: Option<bool>,
    /// `inertiagrouprange` (default 0 5): the geom groups that count for inertia.
    pub inertia_groups: [i64; 2],
    /// `boundmass`, `boundinertia` (default 0): lower bounds on every moving body's mass and
    /// principal moments.
    pub bound_mass: f64,
    pub bound_inertia: f64,
    /// `balanceinertia`: a triangle-violating inertia made isotropic (the mean moment).
    pub balance_inertia: bool,
    /// `settotalmass` (default −1: off): every mass and inertia scaled to this total.
    pub total_mass: Option<f64>,
}

impl Default for Compiler {
    fn default() -> Self {
        Self {
            degrees: true,
            eulerseq: *b"xyz",
            autolimits: true,
            inertia_from_geom: None,
            inertia_groups: [0, 5],
            bound_mass: 0.0,
            bound_inertia: 0.0,
            balance_inertia: false,
            total_mass: None,
        }
    }
}

/// The file names of the tree, to name the file of an element in errors.
pub(crate) struct Files<'t>(pub &'t [String]);

impl Files<'_> {
    /// An error at `el`, naming it (and the body it is in, when it has no name of its own).
    pub fn fail(&self, el: &El, body: Option<&str>, problem: MjcfProblem) -> Error {
        let element = MjcfElement {
            tag: el.tag.clone(),
            name: el.attr("name").map(Into::into),
            body: body.map(Into::into),
        };
        Error::parse(&self.0[el.file], Some(el.line), ParseCause::Mjcf { element, problem })
    }
}

/// An element's attributes with its default class's behind them.
#[derive(Clone, Copy)]
pub(crate) struct Attrs<'a> {
    pub el: &'a El,
    /// The class's attributes for this tag (MJCF defaults), looked up when the element has none.
    pub class: &'a [(String, String)],
    pub body: Option<&'a str>,
    pub files: &'a Files<'a>,
}

impl<'a> Attrs<'a> {
    pub fn get(&self, name: &str) -> Option<&'a str> {
        self.el.attr(name).or_else(|| self.class.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str()))
    }
    pub fn fail(&self, problem: MjcfProblem) -> Error {
        self.files.fail(self.el, self.body, problem)
    }
    /// The numbers of attribute `name` (none when absent); `counts` the allowed counts.
    pub fn numbers(&self, name: &str, counts: &[usize], expected: &'static str) -> Result<Option<Vec<f64>>> {
        let Some(text) = self.get(name) else { return Ok(None) };
        let v = numbers(text).map_err(|part| {
            self.fail(MjcfProblem::NotANumber { attr: name.into(), text: text.into(), part })
        })?;
        if !counts.contains(&v.len()) {
            let found = v.len();
            return Err(self.fail(MjcfProblem::WrongCount {
                attr: name.into(),
                text: text.into(),
                expected,
                found,
            }));
        }
        Ok(Some(v))
    }
    /// The numbers of attribute `name`, however many.
    pub fn list(&self, name: &str) -> Result<Option<Vec<f64>>> {
        let Some(text) = self.get(name) else { return Ok(None) };
        numbers(text)
            .map(Some)
            .map_err(|part| self.fail(MjcfProblem::NotANumber { attr: name.into(), text: text.into(), part }))
    }
    pub fn number(&self, name: &str) -> Result<Option<f64>> {
        Ok(self.numbers(name, &[1], "1")?.map(|v| v[0]))
    }
    pub fn vec3(&self, name: &str) -> Result<Option<Vec3>> {
        Ok(self.numbers(name, &[3], "3")?.map(|v| Vec3::new(v[0], v[1], v[2])))
    }
    /// A keyword attribute, one of `allowed`.
    pub fn keyword(
        &self,
        name: &str,
        allowed: &[&'static str],
        expected: &'static str,
    ) -> Result<Option<&'static str>> {
        let Some(value) = self.get(name) else { return Ok(None) };
        match allowed.iter().find(|a| **a == value.trim()) {
            Some(a) => Ok(Some(a)),
            None => {
                Err(self.fail(MjcfProblem::BadKeyword { attr: name.into(), value: value.into(), expected }))
            }
        }
    }
    /// A boolean attribute (`true`/`false`).
    pub fn flag(&self, name: &str) -> Result<Option<bool>> {
        Ok(self.keyword(name, &["true", "false"], "true or false")?.map(|v| v == "true"))
    }
    /// `limited`-style attributes: `true`, `false` or `auto` (`None`).
    pub fn tristate(&self, name: &str) -> Result<Option<bool>> {
        Ok(match self.keyword(name, &["true", "false", "auto"], "true, false or auto")? {
            Some("true") => Some(true),
            Some("false") => Some(false),
            _ => None,
        })
    }
    /// A non-negative coefficient, default 0.
    pub fn coefficient(&self, name: &'static str) -> Result<f64> {
        let v = self.number(name)?.unwrap_or(0.0);
        if v < 0.0 {
            return Err(self.fail(MjcfProblem::Negative { attr: name, value: v }));
        }
        Ok(v)
    }
    /// A two-number range attribute with `lower ≤ upper`.
    pub fn range(&self, name: &'static str) -> Result<Option<[f64; 2]>> {
        let Some(v) = self.numbers(name, &[2], "2")? else { return Ok(None) };
        if v[0] > v[1] {
            return Err(self.fail(MjcfProblem::BadRange { attr: name, lower: v[0], upper: v[1] }));
        }
        Ok(Some([v[0], v[1]]))
    }
}

/// The whitespace-separated finite numbers of `text`, or the first part that is not one.
pub(crate) fn numbers(text: &str) -> std::result::Result<Vec<f64>, String> {
    text.split_whitespace()
        .map(|p| p.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| p.to_string()))
        .collect()
}

impl Compiler {
    /// Reads every `<compiler>` element of the model (later ones override earlier ones).
    pub fn read(root: &El, files: &Files) -> Result<Self> {
        let mut c = Compiler::default();
        for el in root.each("compiler") {
            let a = Attrs { el, class: &[], body: None, files };
            if let Some(angle) = a.keyword("angle", &["degree", "radian"], "degree or radian")? {
                c.degrees = angle == "degree";
            }
            if let Some(seq) = a.get("eulerseq") {
                let b = seq.trim().as_bytes();
                if b.len() != 3 || !b.iter().all(|x| b"xyzXYZ".contains(x)) {
                    let problem = MjcfProblem::BadKeyword {
                        attr: "eulerseq".into(),
                        value: seq.into(),
                        expected: "three of x, y, z, X, Y, Z",
                    };
                    return Err(a.fail(problem));
                }
                c.eulerseq = [b[0], b[1], b[2]];
            }
            if let Some(v) = a.flag("autolimits")? {
                c.autolimits = v;
            }
            if let Some(v) =
                a.keyword("inertiafromgeom", &["true", "false", "auto"], "true, false or auto")?
            {
                c.inertia_from_geom = match v {
                    "true" => Some(true),
                    "false" => Some(false),
                    _ => None,
                };
            }
            if let Some(g) = a.numbers("inertiagrouprange", &[2], "2")? {
                c.inertia_groups = [g[0] as i64, g[1] as i64];
            }
            c.bound_mass = a.number("boundmass")?.unwrap_or(c.bound_mass);
            c.bound_inertia = a.number("boundinertia")?.unwrap_or(c.bound_inertia);
            c.balance_inertia = a.flag("balanceinertia")?.unwrap_or(c.balance_inertia);
            if let Some(m) = a.number("settotalmass")? {
                c.total_mass = (m > 0.0).then_some(m);
            }
            a.keyword("coordinate", &["local"], "local (MuJoCo no longer reads global coordinates)")?;
        }
        Ok(c)
    }

    /// An angle of the file in radians (`angle="degree"` converts).
    pub fn angle(&self, x: f64) -> f64 {
        if self.degrees {
            x.to_radians()
        } else {
            x
        }
    }

    /// The orientation an element gives (identity when none), as a rotation matrix: `quat`
    /// (w x y z, normalised), `axisangle`, `euler`, `xyaxes`, `zaxis`; two of them are an error.
    pub fn orientation(&self, a: &Attrs) -> Result<Mat3> {
        let forms = ["quat", "axisangle", "euler", "xyaxes", "zaxis"];
        let given: Vec<&'static str> = forms.into_iter().filter(|f| a.get(f).is_some()).collect();
        if given.len() > 1 {
            // the element's own attribute wins over its class's, as in MuJoCo
            let own: Vec<&'static str> = given.iter().copied().filter(|f| a.el.attr(f).is_some()).collect();
            if own.len() > 1 {
                return Err(a.fail(MjcfProblem::TwoOrientations { first: own[0], second: own[1] }));
            }
            if let [form] = own[..] {
                return self.one_orientation(a, form);
            }
            return Err(a.fail(MjcfProblem::TwoOrientations { first: given[0], second: given[1] }));
        }
        match given.first() {
            Some(form) => self.one_orientation(a, form),
            None => Ok(Mat3::identity()),
        }
    }

    fn one_orientation(&self, a: &Attrs, form: &'static str) -> Result<Mat3> {
        let text = a.get(form).unwrap_or_default().to_string();
        let bad = |why| a.fail(MjcfProblem::BadOrientation { attr: form, text: text.clone(), why });
        let r = match form {
            "quat" => {
                let q = a.numbers(form, &[4], "4")?.unwrap_or_default();
                quat_matrix([q[0], q[1], q[2], q[3]]).ok_or_else(|| bad("zero quaternion"))?
            }
            "axisangle" => {
                let v = a.numbers(form, &[4], "4")?.unwrap_or_default();
                let axis = Vec3::new(v[0], v[1], v[2]);
                let n = axis.norm();
                if n < 1e-12 || !n.is_finite() {
                    return Err(bad("zero axis"));
                }
                axis_angle(&(axis / n), self.angle(v[3]))
            }
            "euler" => {
                let v = a.numbers(form, &[3], "3")?.unwrap_or_default();
                let mut q = [1.0, 0.0, 0.0, 0.0];
                for (k, &axis) in self.eulerseq.iter().enumerate() {
                    let (s, c) = (self.angle(v[k]) / 2.0).sin_cos();
                    let mut r = [c, 0.0, 0.0, 0.0];
                    r[1 + (axis.to_ascii_lowercase() - b'x') as usize] = s;
                    q = if axis.is_ascii_lowercase() { quat_mul(q, r) } else { quat_mul(r, q) };
                }
                quat_matrix(q).ok_or_else(|| bad("zero quaternion"))?
            }
            "xyaxes" => {
                let v = a.numbers(form, &[6], "6")?.unwrap_or_default();
                let x = Vec3::new(v[0], v[1], v[2]);
                let nx = x.norm();
                if nx < 1e-12 {
                    return Err(bad("zero x axis"));
                }
                let x = x / nx;
                let y = Vec3::new(v[3], v[4], v[5]);
                let y = y - x * x.dot(&y);
                let ny = y.norm();
                if ny < 1e-12 {
                    return Err(bad("y axis zero or parallel to x"));
                }
                let y = y / ny;
                Mat3::from_columns(&[x, y, x.cross(&y)])
            }
            _ => {
                let z = a.vec3(form)?.unwrap_or_default();
                let n = z.norm();
                if n < 1e-12 {
                    return Err(bad("zero axis"));
                }
                z_to_matrix(&(z / n))
            }
        };
        Ok(r)
    }
}

/// The rotation matrix of the quaternion `w x y z` after normalising; `None` for a zero one.
pub(crate) fn quat_matrix(q: [f64; 4]) -> Option<Mat3> {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if !(n > 1e-12 && n.is_finite()) {
        return None;
    }
    let [w, x, y, z] = q.map(|c| c / n);
    Some(quaternion_rotation(w, x, y, z))
}

fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// The rotation by `angle` about the unit `axis`.
pub(crate) fn axis_angle(axis: &Vec3, angle: f64) -> Mat3 {
    let (s, c) = (angle / 2.0).sin_cos();
    quat_matrix([c, axis.x * s, axis.y * s, axis.z * s]).unwrap_or_else(Mat3::identity)
}

/// MuJoCo's `zaxis` (and `fromto`) frame: the shortest rotation taking z to the unit `z`, a half
/// turn about x when `z` points down.
pub(crate) fn z_to_matrix(z: &Vec3) -> Mat3 {
    let cross = Vec3::z().cross(z);
    let s = cross.norm();
    let axis = if s < 1e-10 { Vec3::x() } else { cross / s };
    axis_angle(&axis, s.atan2(z.z))
}
