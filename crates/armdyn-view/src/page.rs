//! The page: one HTML file holding the style, the data (scene, poses, series; JSON with the number
//! arrays in base64), three.js and the viewer script, so it opens from disk with no server and no
//! network.

use std::io::Write;
use std::path::{Path, PathBuf};

use armdyn::model::JointKind;
use armdyn::Model;
use serde::Serialize;

use crate::encode;
use crate::error::ViewError;
use crate::motion::{Motion, MAX_FRAMES};
use crate::poses::{self, View};
use crate::scene::{self, Scene};

const TEMPLATE: &str = include_str!("../assets/page.html");
const STYLE: &str = include_str!("../assets/viewer.css");
const VIEWER: &str = include_str!("../assets/viewer.js");
/// three.js 0.187.0 with OrbitControls, bundled (vendor/three/README.md).
const THREE: &str = include_str!("../vendor/three/three.min.js");

/// How a page is made.
#[derive(Clone, Debug)]
pub struct PageOptions {
    /// The page's title (default: the model's name, and the time span of a trajectory).
    pub title: Option<String>,
    /// The most samples shown (see [`crate::display_rows`]); [`MAX_FRAMES`] by default.
    pub max_frames: usize,
    /// Folders holding ROS packages, for `package://` mesh names (see
    /// [`crate::package_path_from_env`]); empty by default.
    pub package_path: Vec<PathBuf>,
}

impl Default for PageOptions {
    fn default() -> Self {
        PageOptions { title: None, max_frames: MAX_FRAMES, package_path: Vec::new() }
    }
}

/// A page made by [`Page::of_pose`] or [`Page::of_motion`].
#[derive(Clone, Debug)]
pub struct Page {
    html: String,
    notes: Vec<String>,
    frames: usize,
    samples: usize,
}

/// One plotted quantity: per displayed sample, one value per label.
#[derive(Serialize)]
struct Series {
    name: &'static str,
    title: &'static str,
    unit: String,
    labels: Vec<String>,
    values: String,
}

#[derive(Serialize)]
struct Frames {
    count: usize,
    samples: usize,
    t: String,
    bodies: String,
    tip: String,
}

#[derive(Serialize)]
struct Data<'a> {
    generator: String,
    title: &'a str,
    model: &'a str,
    joints: Vec<&'a str>,
    scene: &'a Scene,
    view: View,
    frames: Frames,
    series: Vec<Series>,
}

impl Page {
    /// A page of the model at one configuration `q` (no time controls, no plots).
    ///
    /// # Errors
    /// A `q` of the wrong length or not finite ([`ViewError::Armdyn`]); a mesh file that is found
    /// but cannot be read ([`ViewError::Mesh`]).
    pub fn of_pose(model: &Model, q: &[f64], options: &PageOptions) -> Result<Page, ViewError> {
        Page::of_motion(model, &Motion::pose(q), options)
    }

    /// A page of a trajectory: the arm moving, time controls, the plots of the series `motion`
    /// has, the end effector's path.
    ///
    /// # Errors
    /// As [`Page::of_pose`]; a motion of another number of joints than the model's; a model with
    /// multi-dof joints ([`armdyn::AlgorithmError::Unsupported`], naming the joint: the page
    /// draws one coordinate per joint).
    pub fn of_motion(model: &Model, motion: &Motion, options: &PageOptions) -> Result<Page, ViewError> {
        model.require_one_axis("the 3-D page").map_err(armdyn::Error::from)?;
        if motion.nv != model.nv() {
            let reason = format!("model '{}' has {} joints", model.name, model.nv());
            return Err(ViewError::TrajectoryShape {
                what: "q",
                got: motion.nv,
                expected: model.nv(),
                reason,
            });
        }
        let thinned;
        let motion = if motion.len() > options.max_frames + 1 {
            thinned = Motion {
                samples: motion.samples,
                ..Motion::from_columns(motion.nv, &motion.columns(), options.max_frames)?
            };
            &thinned
        } else {
            motion
        };
        let scene = scene::build(model, &options.package_path)?;
        let poses = poses::compute(model, motion, &scene)?;
        let view = poses::view(model, &poses);
        let title = match &options.title {
            Some(t) => t.clone(),
            None if motion.len() == 1 => model.name.clone(),
            None => format!("{} — t = 0 … {} s", model.name, motion.t[motion.len() - 1]),
        };
        let data = Data {
            generator: format!("armdyn {}", env!("CARGO_PKG_VERSION")),
            title: &title,
            model: &model.name,
            joints: model.joint_names(),
            scene: &scene,
            view,
            frames: Frames {
                count: motion.len(),
                samples: motion.samples,
                t: encode::f64s(&motion.t),
                bodies: encode::f32s(poses.bodies.iter().copied()),
                tip: encode::f32s(poses.tip.iter().copied()),
            },
            series: series(model, motion),
        };
        let json = serde_json::to_string(&data).expect("the page data serialises");
        // inside <script>: no "</script" nor "<!--" can appear once every < is escaped
        let json = json.replace('<', "\\u003c");
        let html = fill(
            TEMPLATE,
            &[
                ("title", &escape_html(&title)),
                ("style", STYLE),
                ("data", &json),
                ("three", THREE),
                ("viewer", VIEWER),
            ],
        );
        Ok(Page { html, notes: scene.notes.clone(), frames: motion.len(), samples: motion.samples })
    }

    /// The HTML text.
    pub fn html(&self) -> &str {
        &self.html
    }
    /// The HTML text, taken.
    pub fn into_html(self) -> String {
        self.html
    }
    /// What the page could not draw as the description asks (meshes not found, formats not
    /// read), one line each; the page also shows them.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }
    /// The number of samples shown.
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// The number of samples of the trajectory the page was made from.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Writes the page to `path`, whole or not at all: into a temporary file beside it, then
    /// renamed over it.
    ///
    /// # Errors
    /// [`ViewError::Write`] naming the path.
    pub fn write(&self, path: &Path) -> Result<(), ViewError> {
        let fail = |e: std::io::Error| ViewError::Write { path: path.to_path_buf(), message: e.to_string() };
        let name = path.file_name().ok_or_else(|| fail(std::io::Error::other("not a file name")))?;
        let tmp = path.with_file_name(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
        let written = std::fs::File::create(&tmp).and_then(|mut f| {
            f.write_all(self.html.as_bytes())?;
            f.sync_all()
        });
        if let Err(e) = written.and_then(|()| std::fs::rename(&tmp, path)) {
            let _ = std::fs::remove_file(&tmp);
            return Err(fail(e));
        }
        Ok(())
    }

    /// The page inside an `<iframe srcdoc>`, for a notebook's HTML output (Jupyter's
    /// `_repr_html_`), `height` pixels high.
    pub fn iframe(&self, height: u32) -> String {
        format!(
            "<iframe srcdoc=\"{}\" style=\"width: 100%; height: {height}px; border: 1px solid #ddd;\" \
             sandbox=\"allow-scripts\" title=\"armdyn viewer\"></iframe>",
            escape_html(&self.html)
        )
    }
}

/// The plotted series: q, q̇, τ per joint and the energies, those the motion has (none for one pose).
fn series(model: &Model, m: &Motion) -> Vec<Series> {
    if m.len() < 2 {
        return Vec::new();
    }
    let names: Vec<String> = model.joint_names().iter().map(|s| s.to_string()).collect();
    let mut out = vec![Series {
        name: "q",
        title: "Joint angles q",
        unit: unit(model, "rad", "m"),
        labels: names.clone(),
        values: encode::f32s(m.q.iter().copied()),
    }];
    if let Some(qd) = &m.qd {
        out.push(Series {
            name: "qd",
            title: "Joint velocities dq/dt",
            unit: unit(model, "rad/s", "m/s"),
            labels: names.clone(),
            values: encode::f32s(qd.iter().copied()),
        });
    }
    if let Some(tau) = &m.tau {
        out.push(Series {
            name: "tau",
            title: "Joint torques τ",
            unit: unit(model, "N·m", "N"),
            labels: names,
            values: encode::f32s(tau.iter().copied()),
        });
    }
    if let (Some(k), Some(p)) = (&m.kinetic_energy, &m.potential_energy) {
        let rows = (0..m.len()).flat_map(|r| [k[r], p[r], k[r] + p[r]]);
        out.push(Series {
            name: "energy",
            title: "Energy",
            unit: "J".into(),
            labels: vec!["kinetic T".into(), "potential P".into(), "total E = T + P".into()],
            values: encode::f32s(rows),
        });
    }
    out
}

/// A joint quantity's unit: rotational, linear, or both for a model with both kinds of joints.
fn unit(model: &Model, rotational: &str, linear: &str) -> String {
    let prismatic = |j: &armdyn::model::Joint| j.kind == JointKind::Prismatic;
    let (any, all) = (model.joints().iter().any(prismatic), model.joints().iter().all(prismatic));
    match (any, all) {
        (_, true) => linear.into(),
        (true, false) => format!("{rotational} or {linear}"),
        _ => rotational.into(),
    }
}

/// Replaces each `{{key}}` of the template by its value, in one pass over the template (so a value
/// holding `{{` is left as it is).
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        let Some(len) = rest[start..].find("}}") else { break };
        let key = &rest[start + 2..start + len];
        out.push_str(&rest[..start]);
        match values.iter().find(|(k, _)| *k == key) {
            Some((_, v)) => out.push_str(v),
            None => out.push_str(&rest[start..start + len + 2]),
        }
        rest = &rest[start + len + 2..];
    }
    out.push_str(rest);
    out
}

/// Text safe inside HTML text and double-quoted attributes.
pub(crate) fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scripts go into the page as they are: none may end its `<script>` element early.
    #[test]
    fn no_embedded_script_can_close_its_element() {
        for (name, text) in [("three.min.js", THREE), ("viewer.js", VIEWER)] {
            let lower = text.to_ascii_lowercase();
            assert!(!lower.contains("</script") && !lower.contains("<!--"), "{name}");
        }
        assert!(THREE.starts_with("/* three.js 0.187.0 "), "the vendored bundle names its version");
    }

    #[test]
    fn the_template_is_filled_in_one_pass() {
        assert_eq!(fill("a{{x}}b{{y}}c{{z}}", &[("x", "{{y}}"), ("y", "2")]), "a{{y}}b2c{{z}}");
    }

    #[test]
    fn titles_and_names_are_escaped() {
        let model = armdyn::load_model("planar2").unwrap();
        let options = PageOptions { title: Some("<b>\"x\" & 'y'</b></script>".into()), ..Default::default() };
        let page = Page::of_pose(&model, &[0.1, 0.2], &options).unwrap();
        assert!(page
            .html()
            .contains("<title>&lt;b&gt;&quot;x&quot; &amp; &#39;y&#39;&lt;/b&gt;&lt;/script&gt;</title>"));
        assert!(
            page.html().contains("\\u003cb>\\\"x\\\" & 'y'\\u003c/b>\\u003c/script>"),
            "JSON with < escaped"
        );
        assert_eq!(page.html().matches("</script>").count(), 3, "the data, three.js and the viewer");
    }
}
