//! armdyn's 3-D viewer: one self-contained HTML page of a model at a configuration, or of a
//! trajectory (the arm moving, with play, pause, speed and a time slider, the plots of q, q̇, τ
//! and the energies, the end effector's path), that opens from disk in a current browser with no
//! server and no network. `armdyn view` and `armdyn simulate --html` write it; the Python
//! package's `Trajectory.to_html`, `Trajectory._repr_html_` and `Model.view` too.
//!
//! ```text
//! Model ─► scene (fixed in each body's frame: skeleton, joint axes, centres of mass, visual
//!          shapes, meshes read from STL/OBJ files, frames, the end effector)
//! Motion (≤ max_frames samples of a trajectory) ─► poses (forward kinematics of each sample:
//!          every body's pose, the end effector's position) and the plotted series
//! both + three.js (vendored) + viewer.js ─► Page (one HTML file)
//! ```
//!
//! The page does no kinematics: every pose it shows is the library's forward kinematics,
//! computed here (one source of truth); the page only places the bodies. Its script exposes
//! `window.armdyn` for tests (the bodies drawn, the shown sample, the end effector's position
//! read back from the scene).
//!
//! ```
//! use armdyn_view::{Motion, Page, PageOptions};
//! let model = armdyn::load_model("planar2").unwrap();
//! let page = Page::of_pose(&model, &[0.5, 0.5], &PageOptions::default()).unwrap();
//! assert!(page.html().starts_with("<!DOCTYPE html>"));
//!
//! let settings = armdyn::simulate::Settings::default();
//! let mut sim = armdyn::simulate::Simulator::new(&model, settings, armdyn::simulate::Input::Zero, &[0.5, 0.5], &[0.0, 0.0]).unwrap();
//! let (trajectory, result) = sim.run_collect(2.0);
//! result.unwrap();
//! let motion = Motion::from_trajectory(&trajectory, 100).unwrap();
//! let page = Page::of_motion(&model, &motion, &PageOptions::default()).unwrap();
//! assert_eq!((page.frames(), page.samples()), (97, 2001)); // every 21st sample and the last
//! ```

mod csv;
mod encode;
mod error;
pub mod mesh;
mod motion;
mod page;
mod poses;
mod resolve;
mod scene;

pub use csv::read_trajectory;
pub use error::{MeshProblem, ViewError};
pub use motion::{display_rows, Columns, Motion, MAX_FRAMES};
pub use page::{Page, PageOptions};
pub use resolve::package_path_from_env;
