//! The viewer pages in a real browser: `armdyn simulate --html` and `armdyn view` write pages that
//! headless Chromium (Debian's `chromium`) opens from disk, driven by playwright-core
//! (`tests/browser/drive.js`, pinned in `tests/browser/package-lock.json`). The test checks that
//! each page renders with no console error and asks for nothing but itself, that it draws as many
//! moving bodies as the model has (and each mesh file's shape), that clicking the time slider
//! puts the end effector where the library's forward kinematics puts it at the CSV sample of the
//! time shown, that a click on a plot moves the time there, that play plays and pause stops, and
//! that its screenshot shows the arm.
//!
//! Ignored by `cargo test`, since it needs a browser: `scripts/install_browser_test.sh` installs
//! Chromium (apt) and playwright-core (npm ci), then
//! `cargo test --release -p armdyn-cli --test browser -- --ignored` runs it (`.ci/run` does both).
//! Screenshots go to `target/browser-test/`, or to `$ARMDYN_SCREENSHOTS` (e.g. `docs/images`).

mod common;
mod viewer_common;

use armdyn::{forward_kinematics, frame_placement, Data, Model};
use common::{read_csv, temp_dir};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use viewer_common::*;

const DRIVER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/browser");

fn chromium() -> PathBuf {
    let path =
        std::env::var_os("ARMDYN_CHROMIUM").map(PathBuf::from).unwrap_or_else(|| "/usr/bin/chromium".into());
    assert!(
        path.is_file(),
        "no Chromium at {}: run scripts/install_browser_test.sh (or set ARMDYN_CHROMIUM)",
        path.display()
    );
    assert!(
        Path::new(DRIVER).join("node_modules/playwright-core").is_dir(),
        "no playwright-core in {DRIVER}/node_modules: run scripts/install_browser_test.sh"
    );
    path
}

/// Runs the driver on `job`; returns what it saw of each page (within two minutes).
fn drive(dir: &Path, job: &Value) -> Vec<Value> {
    let job_path = dir.join("job.json");
    std::fs::write(&job_path, job.to_string()).unwrap();
    let out_path = dir.join("seen.json");
    let mut child = std::process::Command::new("node")
        .arg(Path::new(DRIVER).join("drive.js"))
        .arg(&job_path)
        .stdout(std::fs::File::create(&out_path).unwrap())
        .spawn()
        .expect("node (Node.js) is needed to drive the browser");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            child.kill().unwrap();
            panic!("the browser driver took more than 120 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "drive.js failed: {status}");
    let seen: Value = serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    seen["pages"].as_array().unwrap().clone()
}

/// The page rendered: ready, no console or page error, no request but the page itself.
fn assert_clean(p: &Value) {
    let name = p["path"].as_str().unwrap();
    assert_eq!(p["ready"], true, "{name}: not ready: {:?}", p["api_errors"]);
    for key in ["console_errors", "page_errors", "api_errors", "requests"] {
        assert_eq!(p[key].as_array().map(Vec::len), Some(0), "{name}: {key}: {}", p[key]);
    }
    assert!(p["renders"].as_u64().unwrap() >= 1, "{name}: never rendered");
}

fn assert_draws_every_body(p: &Value, model: &Model) {
    let drawn: Vec<&str> =
        p["drawn_bodies"].as_array().unwrap().iter().map(|b| b.as_str().unwrap()).collect();
    let links: Vec<&str> = model.joints().iter().map(|j| j.link.as_str()).collect();
    assert_eq!(drawn, links, "{}: the bodies drawn", p["path"]);
}

/// The end effector the page shows at a sample is the library's forward kinematics of the CSV row
/// of that time.
fn assert_end_effector_at(model: &Model, p: &Value, state: &Value, rows: &[Vec<f64>]) {
    let times: Vec<f64> = p["times"].as_array().unwrap().iter().map(|t| t.as_f64().unwrap()).collect();
    let k = state["frame"].as_u64().unwrap() as usize;
    let t = state["t"].as_f64().unwrap();
    assert_eq!(t, times[k]);
    let row = rows.iter().find(|r| r[0] == t).unwrap_or_else(|| panic!("t = {t} is not a sample of the CSV"));
    let frame = model.frame_index(p["end_effector_frame"].as_str().unwrap()).unwrap();
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &row[1..1 + model.nv()]).unwrap();
    let expected = frame_placement(model, &data, frame).unwrap().trans;
    let tip: Vec<f64> = state["tip"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let error = (0..3).map(|c| (tip[c] - expected[c]).abs()).fold(0.0, f64::max);
    assert!(
        error < 1e-5,
        "at t = {t}: the page shows the end effector at {tip:?}, the library at {expected} ({error:e} m)"
    );
}

/// Pixels of the screenshot's 3-D view (`width` px from the left) near the skeleton's blue and the
/// joint axes' orange: the arm is drawn, not only the floor.
fn assert_screenshot_shows_the_arm(path: &Path, width: u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1280, 760));
    let samples = info.color_type.samples();
    let (mut blue, mut orange) = (0, 0);
    for (k, px) in buf[..info.buffer_size()].chunks(samples).enumerate() {
        if (k as u32 % info.width) >= width {
            continue;
        }
        let (r, g, b) = (i32::from(px[0]), i32::from(px[1]), i32::from(px[2]));
        if b > 90 && b > r + 50 && b > g + 20 {
            blue += 1;
        }
        if r > 190 && (90..180).contains(&g) && b < 90 {
            orange += 1;
        }
    }
    assert!(blue > 1500 && orange > 100, "{}: {blue} blue and {orange} orange pixels", path.display());
}

fn screenshot_dir() -> PathBuf {
    let dir = std::env::var_os("ARMDYN_SCREENSHOTS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/browser-test"));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
#[ignore = "needs Chromium and playwright-core: scripts/install_browser_test.sh, then `cargo test --release -p armdyn-cli --test browser -- --ignored`"]
fn the_pages_render_play_scrub_and_plot_in_chromium() {
    let chromium = chromium();
    let dir = temp_dir("browser");
    // the command, a model with meshes of every kind, a model page without plots
    let out = armdyn(&dir, &["simulate", "--model", "panda", "--duration", "5", "--html"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let urdf = write_meshbot(&dir);
    let out = armdyn(&dir, &["simulate", "--model", urdf.to_str().unwrap(), "--duration", "2", "--html"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = armdyn(&dir, &["view", "--model", "ur5", "--q", "0,-1.2,1.5,0,0.8,0"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let shots = screenshot_dir();
    let shot = |name: &str| shots.join(name).display().to_string();
    let page = |name: &str| dir.join(name).display().to_string();
    let job = serde_json::json!({
        "chromium": chromium,
        "pages": [
            {"path": page("panda.html"), "screenshot": shot("viewer_panda.png"), "slider": [0.1, 0.35, 0.6, 0.97],
             "plot_clicks": [["q", 0.25], ["energy", 0.8]], "play_ms": 700},
            {"path": page("meshbot.html"), "screenshot": shot("viewer_meshes.png"), "slider": [0.5]},
            {"path": page("ur5.html"), "screenshot": shot("viewer_ur5.png")},
        ]
    });
    let seen = drive(&dir, &job);
    assert_eq!(seen.len(), 3);

    // the Panda's run
    let panda = armdyn::load_model("panda").unwrap();
    let p = &seen[0];
    assert_clean(p);
    assert_draws_every_body(p, &panda);
    assert_eq!(p["series"], serde_json::json!(["q", "qd", "tau", "energy"]));
    let (_, rows) = read_csv(&dir.join("panda.csv"));
    let slider = p["slider"].as_array().unwrap();
    let frames: Vec<u64> = slider.iter().map(|s| s["frame"].as_u64().unwrap()).collect();
    let count = p["frame_count"].as_u64().unwrap();
    for (s, &k) in slider.iter().zip(&frames) {
        let f = s["fraction"].as_f64().unwrap();
        assert!(
            ((k as f64) / (count - 1) as f64 - f).abs() < 0.03,
            "a click at {f} of the slider shows sample {k} of {count}"
        );
        assert_eq!(s["playing"], false);
        assert_end_effector_at(&panda, p, s, &rows);
    }
    assert!(frames.windows(2).all(|w| w[0] < w[1]), "{frames:?}");
    let tips: Vec<&Value> = slider.iter().map(|s| &s["tip"]).collect();
    assert!(tips.windows(2).all(|w| w[0] != w[1]), "the end effector moves with the slider");
    let times: Vec<f64> = p["times"].as_array().unwrap().iter().map(|t| t.as_f64().unwrap()).collect();
    let gap = times.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    for c in p["plot_clicks"].as_array().unwrap() {
        let wanted = c["fraction"].as_f64().unwrap() * times[times.len() - 1];
        let t = c["t"].as_f64().unwrap();
        assert!(
            (t - wanted).abs() <= gap,
            "a click on the {} plot at t = {wanted} moved the time to {t}",
            c["series"]
        );
        assert_end_effector_at(&panda, p, c, &rows);
    }
    let play = &p["play"];
    assert_eq!(play["during"]["playing"], true);
    assert!(play["during"]["frame"].as_u64().unwrap() > 0, "playing moves the time: {play}");
    assert_eq!(play["paused"]["playing"], false);
    assert_eq!(play["after"]["frame"], play["paused"]["frame"], "pause stops");
    assert_end_effector_at(&panda, p, &p["final"], &rows);
    assert_screenshot_shows_the_arm(&shots.join("viewer_panda.png"), 760);

    // meshes: the OBJ, the binary and the ASCII STL are drawn
    let meshbot = armdyn::load_model(urdf.to_str().unwrap()).unwrap();
    let p = &seen[1];
    assert_clean(p);
    assert_draws_every_body(p, &meshbot);
    assert_eq!(p["meshes"], 3);
    assert_end_effector_at(&meshbot, p, &p["slider"][0], &read_csv(&dir.join("meshbot.csv")).1);

    // a model page: one configuration, no plots
    let ur5 = armdyn::load_model("ur5").unwrap();
    let p = &seen[2];
    assert_clean(p);
    assert_draws_every_body(p, &ur5);
    assert_eq!((p["frame_count"].as_u64(), p["series"].as_array().map(Vec::len)), (Some(1), Some(0)));
    assert_screenshot_shows_the_arm(&shots.join("viewer_ur5.png"), 1280);
    std::fs::remove_dir_all(&dir).unwrap();
}
