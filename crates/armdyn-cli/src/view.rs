//! `armdyn view`: a 3-D page (one self-contained HTML file) of a model at a configuration, or of
//! a trajectory CSV that `armdyn simulate` wrote; `armdyn simulate --html` writes the page of its
//! run through [`write_trajectory_page`]. The page itself is `armdyn_view`'s.

use anyhow::Context;
use armdyn::simulate::Trajectory;
use armdyn::Model;
use armdyn_view::{Motion, Page, PageOptions};
use std::path::Path;

const EXAMPLES: &str = "\
The page opens from disk in a browser, with no server and no network: the arm in 3-D (drag to turn,
right-drag to pan, wheel to zoom), and for a trajectory play/pause, speed, a time slider, the plots
of q, dq/dt, tau and the energies (click a plot to move the time) and the end effector's path.
Visual meshes (STL, OBJ) of a URDF are read from beside it (package:// names: the folders above it
and ROS_PACKAGE_PATH); links without them are drawn from the kinematics.

Examples:
  armdyn view --model panda                                   the Panda at q = 0 (or its nearest limits)
  armdyn view --model ur5 --q 0,-1.2,1.5,0,0.8,0 --output ur5.html
  armdyn simulate --model panda --duration 5 && armdyn view --model panda --trajectory panda.csv
  armdyn view --model robot.urdf --trajectory run.csv --max-frames 2000";

/// Arguments of `armdyn view`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES, allow_negative_numbers = true)]
pub struct Args {
    #[command(flatten)]
    pub model: crate::args::ModelArg,
    /// A trajectory CSV as `armdyn simulate` writes it: t and q_<joint> for every joint; its
    /// qd_<joint>, tau_<joint> and energy columns are plotted when present.
    #[arg(long, conflicts_with = "q")]
    pub trajectory: Option<String>,
    /// Joint positions, comma separated [default: 0 for every joint, or its nearest limit].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q: Option<Vec<f64>>,
    /// The page to write [default: the trajectory's path with .html, or MODEL.html].
    #[arg(long, short)]
    pub output: Option<String>,
    /// The most samples of a trajectory the page shows (evenly spaced, and the last).
    #[arg(long, default_value_t = armdyn_view::MAX_FRAMES)]
    pub max_frames: usize,
}

/// The most samples `--max-frames` may ask for.
const MAX_FRAMES_LIMIT: usize = 100_000;

/// Runs `armdyn view`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(1..=MAX_FRAMES_LIMIT).contains(&args.max_frames) {
        crate::usage!("--max-frames = {} must be in 1..={MAX_FRAMES_LIMIT}", args.max_frames);
    }
    let model = args.model.load()?;
    // the page's poses and trajectories are read as one coordinate per joint
    model.require_one_axis("the 3-D page")?;
    let options = PageOptions { max_frames: args.max_frames, ..options() };
    let (page, output) = match &args.trajectory {
        Some(csv) => {
            let motion = armdyn_view::read_trajectory(Path::new(csv), &model, args.max_frames)
                .with_context(|| format!("reading a trajectory of model '{}'", model.name))?;
            let output = args
                .output
                .clone()
                .unwrap_or_else(|| Path::new(csv).with_extension("html").display().to_string());
            (Page::of_motion(&model, &motion, &options)?, output)
        }
        None => {
            let q = match &args.q {
                Some(q) => crate::simulate::joint_vector("q", q, &model)?,
                None => rest_pose(&model),
            };
            (
                Page::of_pose(&model, &q, &options)?,
                args.output.clone().unwrap_or_else(|| format!("{}.html", file_name(&model))),
            )
        }
    };
    write(&page, &output)
}

/// Writes the page of a simulated run (the samples `recorded` kept of its `samples` rows) to
/// `path`, for `armdyn simulate --html`.
pub fn write_trajectory_page(
    model: &Model,
    recorded: &Trajectory,
    samples: u64,
    title: &str,
    path: &str,
) -> anyhow::Result<()> {
    let motion = Motion::from_trajectory(recorded, armdyn_view::MAX_FRAMES)?;
    let motion = Motion { samples: samples as usize, ..motion };
    let options = PageOptions { title: Some(title.into()), ..options() };
    write(&Page::of_motion(model, &motion, &options)?, path)
}

fn options() -> PageOptions {
    PageOptions { package_path: armdyn_view::package_path_from_env(), ..PageOptions::default() }
}

/// Prints the page's notes, writes it (whole or not at all) and says so.
fn write(page: &Page, path: &str) -> anyhow::Result<()> {
    for note in page.notes() {
        eprintln!("note: {}", armdyn::error::one_line(note));
    }
    page.write(Path::new(path))?;
    let shown = if page.samples() > 1 {
        format!("{} of {} samples", page.frames(), page.samples())
    } else {
        "one configuration".to_string()
    };
    crate::outln!("wrote {path} (3-D view: {shown}, {:.2} MB)", page.html().len() as f64 / 1e6);
    Ok(())
}

/// The model's name as a file name (as `armdyn simulate` names its outputs).
pub fn file_name(model: &Model) -> String {
    model
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' })
        .collect()
}

/// q = 0, or the nearest limit of a joint whose range excludes 0.
fn rest_pose(model: &Model) -> Vec<f64> {
    model.joints().iter().map(|j| j.limits.clamp_position(0.0)).collect()
}
