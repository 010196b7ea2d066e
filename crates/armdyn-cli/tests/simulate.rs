//! `armdyn simulate` end to end: run the binary in a temporary folder and check what it wrote.

use std::collections::HashSet;
use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{read_csv, temp_dir};

fn armdyn(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armdyn")).arg("simulate").args(args).current_dir(dir).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const HEADER: &str =
    "t,q_joint1,q_joint2,qd_joint1,qd_joint2,tau_joint1,tau_joint2,kinetic_energy,potential_energy,energy";

#[test]
fn main_job_writes_csv_plot_and_animation() {
    let dir = temp_dir("main");
    let out = armdyn(&dir, &[]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        text(&out.stderr).is_empty(),
        "no progress bar when stderr is not a terminal: {}",
        text(&out.stderr)
    );
    for f in ["planar2.csv", "planar2.png", "planar2.svg", "planar2.gif", "planar2.html"] {
        assert!(stdout.contains(f), "{f} not reported: {stdout}");
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    assert!(stdout.contains("energy drift"), "{stdout}");

    let (header, rows) = read_csv(&dir.join("planar2.csv"));
    assert_eq!(header.join(","), HEADER);
    assert_eq!(rows.len(), 5001, "t = 0, 1 ms, ..., 5 s");
    assert_eq!(&rows[0][..7], &[0.0, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0]);
    assert!((rows[1][0] - 0.001).abs() < 1e-15 && rows[5000][0] == 5.0);
    for r in &rows {
        assert_eq!(r.len(), 10);
        assert!((r[7] + r[8] - r[9]).abs() < 1e-9, "energy = kinetic + potential");
        assert!((r[9] - rows[0][9]).abs() < 1e-6, "rk4 at 1 ms conserves energy");
    }
    // The arm falls: q1 decreases at first.
    assert!(rows[200][1] < 0.45);

    // PNG: decodes, has the plot's size and is not blank.
    let decoder =
        png::Decoder::new(std::io::BufReader::new(std::fs::File::open(dir.join("planar2.png")).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1400, 1000));
    let bytes = &buf[..info.buffer_size()];
    let colours: HashSet<&[u8]> = bytes.chunks(info.color_type.samples()).collect();
    assert!(colours.len() > 100, "only {} colours", colours.len());
    let white = bytes.chunks(3).filter(|p| p == &[255, 255, 255]).count();
    assert!(white < bytes.len() / 3 * 97 / 100, "mostly blank");

    // GIF: decodes, one frame per 40 ms, the arm moves between frames.
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(dir.join("planar2.gif")).unwrap()).unwrap();
    let (w, h) = (dec.width(), dec.height());
    assert_eq!((w, h), (600, 640));
    let mut frames = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        frames.push(f.buffer.to_vec());
    }
    assert_eq!(frames.len(), 126, "25 fps over 5 s");
    let colours: HashSet<&[u8]> = frames[60].chunks(4).collect();
    assert!(colours.len() > 20, "frame 60 has only {} colours", colours.len());
    assert_ne!(frames[0], frames[60]);

    let svg = std::fs::read_to_string(dir.join("planar2.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("Joint angles") && svg.contains("joint2"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn options_select_integrator_controller_and_output() {
    let dir = temp_dir("options");
    let out = armdyn(&dir, &["--integrator", "dopri5", "--dt", "0.01", "--duration", "0.5", "--out", "run"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("accepted") && stdout.contains("rejected"), "{stdout}");
    assert!(!dir.join("run.png").exists() && !dir.join("run.gif").exists(), "no plot unless asked");
    let (_, rows) = read_csv(&dir.join("run.csv"));
    assert_eq!(rows.len(), 51);

    // PD + gravity compensation at the start pose holds it.
    let args =
        ["--controller", "pd-gravity", "--setpoint", "0.5,0.5", "--duration", "1", "--out", "hold", "--plot"];
    let out = armdyn(&dir, &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(dir.join("hold.png").exists() && dir.join("hold.svg").exists() && !dir.join("hold.gif").exists());
    let (_, rows) = read_csv(&dir.join("hold.csv"));
    let last = rows.last().unwrap();
    assert!((last[1] - 0.5).abs() < 1e-12 && (last[2] - 0.5).abs() < 1e-12, "{last:?}");
    assert!(last[5] > 1.0, "the torque holds the arm against gravity: {last:?}");

    // A torque file drives the arm like the constant torque it holds.
    std::fs::write(dir.join("tau.csv"), "t,tau_joint2,tau_joint1\n0,1.5,3\n1,1.5,3\n").unwrap();
    let a = armdyn(&dir, &["--tau-file", "tau.csv", "--duration", "0.2", "--out", "a"]);
    let b = armdyn(&dir, &["--tau", "3,1.5", "--duration", "0.2", "--out", "b", "--animate"]);
    assert!(a.status.success() && b.status.success(), "{}{}", text(&a.stderr), text(&b.stderr));
    assert_eq!(std::fs::read(dir.join("a.csv")).unwrap(), std::fs::read(dir.join("b.csv")).unwrap());
    assert!(dir.join("b.gif").exists());
    assert!(text(&b.stdout).contains("work of the torques"), "{}", text(&b.stdout));

    // Computed torque on a sinusoid starting on it.
    let args = [
        "--controller",
        "computed-torque",
        "--amplitude",
        "0.3",
        "--frequency",
        "1",
        "--qd0",
        "1.884955592153876,1.884955592153876",
        "--duration",
        "1",
        "--out",
        "ct",
    ];
    let out = armdyn(&dir, &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (_, rows) = read_csv(&dir.join("ct.csv"));
    for r in &rows {
        let expected = 0.5 + 0.3 * (std::f64::consts::TAU * r[0]).sin();
        assert!((r[1] - expected).abs() < 1e-8 && (r[2] - expected).abs() < 1e-8, "{r:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_flag_values_are_rejected_with_the_culprit() {
    let dir = temp_dir("bad");
    let cases: [(&[&str], &[&str]); 8] = [
        (&["--integrator", "rk5"], &["rk5", "dopri5"]),
        (&["--q0", "1,2,3"], &["--q0", "3 values", "joint1, joint2"]),
        (&["--dt", "0"], &["--dt", "> 0"]),
        (&["--duration=-1"], &["--duration"]),
        (&["--tau-file", "missing.csv"], &["missing.csv"]),
        (&["--controller", "pd", "--kp", "1,2,3"], &["--kp", "3 values"]),
        (&["--kp", "5"], &["--kp", "--controller"]),
        (&["--model", "planar0"], &["planar0"]),
    ];
    for (args, needles) in cases {
        let out = armdyn(&dir, args);
        let stderr = text(&out.stderr);
        assert!(!out.status.success(), "{args:?} should fail");
        for n in needles {
            assert!(stderr.contains(n), "{args:?}: '{n}' not in: {stderr}");
        }
    }
    std::fs::write(dir.join("bad.csv"), "t,tau_joint1,tau_joint3\n0,1,2\n").unwrap();
    let out = armdyn(&dir, &["--tau-file", "bad.csv"]);
    let stderr = text(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("bad.csv:1") && stderr.contains("tau_joint3"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn diverging_run_keeps_its_rows_and_names_step_time_and_joint() {
    let dir = temp_dir("diverge");
    let args = [
        "--controller",
        "pd",
        "--kp",
        "1e6",
        "--kd",
        "0",
        "--integrator",
        "euler",
        "--dt",
        "0.01",
        "--duration",
        "10",
        "--out",
        "div",
    ];
    let out = armdyn(&dir, &args);
    let stderr = text(&out.stderr);
    assert!(!out.status.success(), "should diverge");
    let (header, rows) = read_csv(&dir.join("div.csv"));
    assert_eq!(header.join(","), HEADER);
    let k = rows.len();
    assert!(k > 2 && rows.iter().all(|r| r.iter().all(|v| v.is_finite())));
    assert!(stderr.contains(&format!("diverged at step {k} ")), "{stderr} ({k} rows)");
    assert!(stderr.contains(&format!("t = {:.6} s", k as f64 * 0.01)), "{stderr}");
    assert!(stderr.contains("joint 'joint"), "{stderr}");
    assert!(stderr.contains(&format!("{k} rows")) && stderr.contains("div.csv"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `simulate --duration 20 --dt 0.001` takes exactly 20 000 steps with every fixed-step
/// integrator (it used to take 25 120 with rk4).
#[test]
fn a_20_second_run_takes_20000_steps_with_every_fixed_step_integrator() {
    let dir = temp_dir("steps");
    for integrator in ["euler", "semi-implicit-euler", "rk4"] {
        let out = armdyn(&dir, &["--duration", "20", "--dt", "0.001", "--integrator", integrator]);
        let stdout = text(&out.stdout);
        assert!(out.status.success(), "{integrator}: {stdout}{}", text(&out.stderr));
        assert!(stdout.contains("20 s simulated: 20000 steps,"), "{integrator}: {stdout}");
    }
}

/// The energy report names what the joint-limit stops removed, so the balance closes.
#[test]
fn the_energy_report_counts_the_joint_limit_stops() {
    let dir = temp_dir("stops");
    let out = armdyn(&dir, &["--model", "panda", "--duration", "1"]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    let line = stdout.lines().find(|l| l.starts_with("energy:")).unwrap_or_else(|| panic!("{stdout}"));
    assert!(line.contains("removed by joint-limit stops"), "{line}");
    let balance: f64 = line.rsplit("balance error ").next().unwrap().trim_end_matches(" J").parse().unwrap();
    assert!(balance.abs() < 1e-5, "{line}");
    // the Panda falls onto its limits and then rests there, held: few stops, most evaluations held
    let limits =
        stdout.lines().find(|l| l.starts_with("joint limits:")).unwrap_or_else(|| panic!("{stdout}"));
    let numbers: Vec<u64> = limits.split(' ').filter_map(|w| w.trim_end_matches(';').parse().ok()).collect();
    assert!(numbers.len() == 2 && numbers[0] > 0 && numbers[0] < 100 && numbers[1] > 2000, "{limits}");
}
