//! `armdyn simulate --controller task-space`: the operational-space impedance controller of
//! `armdyn::simulate::task_space` from the command line, the tracking record of its frame
//! (`PREFIX_task.csv`, every sample), the report of the tracking error and its plot
//! (`PREFIX_task.png`, `.svg` with `--plot`).

use anyhow::Context;
use armdyn::simulate::task_space::{rotation_vector, PoseTarget, PoseTrajectory, TaskSpaceController};
use armdyn::simulate::{Controller, Input, Sample, Sink};
use armdyn::spatial::{quaternion_rotation, Se3, Vec3};
use armdyn::{Data, Model, TaskFrame};
use std::io::Write;

/// The options of the task-space controller (with `--kp`, `--kd` of `armdyn simulate`).
#[derive(clap::Args)]
pub struct TaskOptions {
    /// task-space: the frame driven, a link, fixed joint or joint name (e.g. the Panda's
    /// panda_hand_tcp) [default: the frame of the last moving joint].
    #[arg(long, value_name = "NAME")]
    pub frame: Option<String>,
    /// task-space: a target pose x,y,z (m, world frame) or x,y,z,qw,qx,qy,qz (with a unit
    /// quaternion, w first) [default: the frame's pose at q0; its orientation when only x,y,z
    /// are given].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, conflicts_with = "target_file")]
    pub target: Option<Vec<f64>>,
    /// task-space: a path of poses, CSV with header t,x,y,z,qw,qx,qy,qz (position through a
    /// natural cubic spline, orientation by uniform rotation between rows, held before the first
    /// and after the last row).
    #[arg(long, value_name = "FILE")]
    pub target_file: Option<String>,
    /// task-space: the posture q_n that the null-space torque pulls towards (default q0).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub posture: Option<Vec<f64>>,
    /// task-space: posture gains K_p,n (N·m/rad), one value or one per joint [default 10].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub posture_kp: Option<Vec<f64>>,
    /// task-space: posture gains K_d,n (N·m·s/rad), one value or one per joint [default 5].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub posture_kd: Option<Vec<f64>>,
    /// task-space: the damping δ > 0 of the operational-space inertia, Λ = (Λ⁻¹ + δ² 1)⁻¹, which
    /// keeps it defined through singularities (a steady-state error of order δ² Λ K_p⁻¹ ...).
    #[arg(long, value_name = "DELTA", default_value_t = 1e-3)]
    pub osim_damping: f64,
}

impl TaskOptions {
    /// The first task-space option given, for the message when the controller is another.
    pub fn given(&self) -> Option<&'static str> {
        [
            ("frame", self.frame.is_some()),
            ("target", self.target.is_some()),
            ("target-file", self.target_file.is_some()),
            ("posture", self.posture.is_some()),
            ("posture-kp", self.posture_kp.is_some()),
            ("posture-kd", self.posture_kd.is_some()),
        ]
        .into_iter()
        .find_map(|(name, given)| given.then_some(name))
    }
}

/// One value for all or one per entry (`count` of them, named `names` in messages).
fn expand(what: &str, v: &[f64], count: usize, names: &str) -> anyhow::Result<Vec<f64>> {
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        crate::usage!("--{what}: value {x} is not finite");
    }
    match v.len() {
        1 => Ok(vec![v[0]; count]),
        k if k == count => Ok(v.to_vec()),
        k => crate::usage!("--{what} has {k} values; give one, or {count} ({names})"),
    }
}

/// The frame of `--frame`, or the frame of the last moving joint.
fn frame(model: &Model, name: Option<&str>) -> anyhow::Result<TaskFrame> {
    let Some(name) = name else {
        // every model has a moving joint (the builder refuses one without)
        return TaskFrame::of_joint(model, model.joints().len() - 1).context("the model has no moving joint");
    };
    TaskFrame::by_name(model, name).map_err(|e| {
        let frames: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
        let joints = model.joint_names().join(", ");
        crate::Usage(format!("--frame: {e} (frames: {}; joints: {joints})", frames.join(", "))).into()
    })
}

/// The controller of the options, at the start state q0.
pub fn input(
    task: &TaskOptions,
    kp: Option<&[f64]>,
    kd: Option<&[f64]>,
    model: &Model,
    q0: &[f64],
) -> anyhow::Result<Input> {
    let n = model.nv();
    let joints = model.joint_names().join(", ");
    let frame = frame(model, task.frame.as_deref())?;
    let mut data = Data::new(model);
    armdyn::forward_kinematics(model, &mut data, q0)?;
    let start = frame.placement(&data);
    let target = match (&task.target, &task.target_file) {
        (Some(x), _) => {
            if let Some(v) = x.iter().find(|v| !v.is_finite()) {
                crate::usage!("--target: value {v} is not finite");
            }
            let rot = match x.len() {
                3 => start.rot,
                7 => {
                    let norm = x[3..].iter().map(|v| v * v).sum::<f64>().sqrt();
                    if (norm - 1.0).abs() > 1e-3 {
                        crate::usage!("--target: the quaternion qw,qx,qy,qz has length {norm}, not 1");
                    }
                    let (w, a, b, c) = (x[3] / norm, x[4] / norm, x[5] / norm, x[6] / norm);
                    quaternion_rotation(w, a, b, c)
                }
                k => crate::usage!("--target has {k} values; give x,y,z or x,y,z,qw,qx,qy,qz"),
            };
            PoseTarget::Fixed(Se3::new(rot, Vec3::new(x[0], x[1], x[2])))
        }
        (None, Some(path)) => PoseTarget::Path(PoseTrajectory::from_csv_file(path)?),
        (None, None) => PoseTarget::Fixed(start),
    };
    let rows = "rotation x, y, z, then position x, y, z";
    let posture = match &task.posture {
        Some(p) if p.len() != n => {
            crate::usage!("--posture has {} values, but the model has {n} joints ({joints})", p.len())
        }
        Some(p) => expand("posture", p, n, &joints)?,
        None => q0.to_vec(),
    };
    let c = TaskSpaceController {
        frame,
        target,
        kp: six(&expand("kp", kp.unwrap_or(&[100.0]), 6, rows)?),
        kd: six(&expand("kd", kd.unwrap_or(&[20.0]), 6, rows)?),
        posture,
        posture_kp: expand("posture-kp", task.posture_kp.as_deref().unwrap_or(&[10.0]), n, &joints)?,
        posture_kd: expand("posture-kd", task.posture_kd.as_deref().unwrap_or(&[5.0]), n, &joints)?,
        damping: task.osim_damping,
    };
    if !(c.damping.is_finite() && c.damping > 0.0) {
        crate::usage!("--osim-damping = {} must be a finite number > 0", c.damping);
    }
    Ok(Input::Controller(Controller::TaskSpace(Box::new(c))))
}

fn six(v: &[f64]) -> [f64; 6] {
    std::array::from_fn(|k| v[k])
}

/// The tracking record: every sample to `PREFIX_task.csv`, the error statistics, and at most
/// `plot_every`-th samples kept for the plot.
pub struct Tracking<W: Write> {
    controller: TaskSpaceController,
    model: Model,
    data: Data,
    out: W,
    path: String,
    line: String,
    every: u64,
    seen: u64,
    /// Kept for the plot: t, p, p_d, position error, orientation error, q.
    pub t: Vec<f64>,
    pub p: Vec<[f64; 3]>,
    pub p_d: Vec<[f64; 3]>,
    pub e_pos: Vec<f64>,
    pub e_rot: Vec<f64>,
    pub q: Vec<f64>,
    /// (max, time of the max, sum of squares, count, final) of the position and orientation errors.
    stats: [(f64, f64, f64, u64, f64); 2],
    /// The closest approach of any joint to one of its position limits: (distance, joint).
    margin: (f64, usize),
}

impl Tracking<std::io::BufWriter<std::fs::File>> {
    /// The record of a task-space controller's run, `PREFIX_task.csv` (`rows` samples, about
    /// 4000 of them kept for the plot); `None` for another input.
    pub fn open(input: &Input, model: &Model, prefix: &str, rows: u64) -> anyhow::Result<Option<Self>> {
        let Input::Controller(Controller::TaskSpace(c)) = input else { return Ok(None) };
        let path = format!("{prefix}_task.csv");
        let file = std::fs::File::create(&path).with_context(|| format!("cannot create '{path}'"))?;
        Self::new(c, model, std::io::BufWriter::new(file), &path, rows, 4000).map(Some)
    }
}

impl<W: Write> Tracking<W> {
    /// A record of `input`'s frame (the task-space controller), written to `out`, keeping
    /// about `kept` samples of `total` for the plot.
    fn new(
        c: &TaskSpaceController,
        model: &Model,
        out: W,
        path: &str,
        total: u64,
        kept: u64,
    ) -> anyhow::Result<Self> {
        let mut t = Self {
            controller: c.clone(),
            model: model.clone(),
            data: Data::new(model),
            out,
            path: path.into(),
            line: String::new(),
            every: total.div_ceil(kept.max(1)).max(1),
            seen: 0,
            t: Vec::new(),
            p: Vec::new(),
            p_d: Vec::new(),
            e_pos: Vec::new(),
            e_rot: Vec::new(),
            q: Vec::new(),
            stats: [(0.0, 0.0, 0.0, 0, 0.0); 2],
            margin: (f64::INFINITY, 0),
        };
        writeln!(t.out, "t,x,y,z,x_d,y_d,z_d,position_error,orientation_error")
            .with_context(|| format!("cannot write '{path}'"))?;
        Ok(t)
    }

    /// The frame's name.
    pub fn frame_name(&self) -> &str {
        self.controller.frame.name(&self.model)
    }

    /// Flushes the CSV.
    pub fn flush(&mut self) -> anyhow::Result<()> {
        self.out.flush().with_context(|| format!("cannot write '{}'", self.path))
    }

    /// The report: where the record went, max (with its time), RMS and final of both errors,
    /// and the closest approach of a joint to its limits.
    pub fn report(&self) -> String {
        let [(pm, pt, ps, pn, pf), (rm, rt, rs, rn, rf)] = self.stats;
        let rms = |s: f64, n: u64| (s / n.max(1) as f64).sqrt();
        let margin = match self.margin {
            (d, j) if d.is_finite() => {
                let joint = &self.model.joints()[j];
                let unit = if joint.kind.is_rotational() { "rad" } else { "m" };
                format!("; closest approach to a joint limit {d:.3} {unit} (joint '{}')", joint.name)
            }
            _ => String::new(),
        };
        format!(
            "wrote {} (the frame's pose and its target, {pn} rows)\n\
             tracking error of '{}' ({pn} samples): position max {pm:.3e} m (t = {pt:.3} s), RMS {:.3e} m, final {pf:.3e} m\n\
             orientation max {rm:.3e} rad (t = {rt:.3} s), RMS {:.3e} rad, final {rf:.3e} rad{margin}",
            self.path,
            self.frame_name(),
            rms(ps, pn),
            rms(rs, rn),
        )
    }
}

impl<W: Write> Sink<anyhow::Error> for Tracking<W> {
    fn record(&mut self, s: &Sample<'_>) -> anyhow::Result<()> {
        armdyn::forward_kinematics(&self.model, &mut self.data, s.q)?;
        let x = self.controller.frame.placement(&self.data);
        let target = self.controller.target.eval(s.t).0;
        let e_pos = (target.trans - x.trans).norm();
        let e_rot = rotation_vector(&(target.rot * x.rot.transpose())).norm();
        for (k, j) in self.model.joints().iter().enumerate() {
            let d = j.limits.lower.map_or(f64::INFINITY, |lo| s.q[k] - lo);
            let d = d.min(j.limits.upper.map_or(f64::INFINITY, |hi| hi - s.q[k]));
            if d < self.margin.0 {
                self.margin = (d, k);
            }
        }
        for (k, e) in [e_pos, e_rot].into_iter().enumerate() {
            let st = &mut self.stats[k];
            if e > st.0 {
                (st.0, st.1) = (e, s.t);
            }
            (st.2, st.3, st.4) = (st.2 + e * e, st.3 + 1, e);
        }
        let line = &mut self.line;
        line.clear();
        for v in [
            s.t,
            x.trans.x,
            x.trans.y,
            x.trans.z,
            target.trans.x,
            target.trans.y,
            target.trans.z,
            e_pos,
            e_rot,
        ] {
            if !line.is_empty() {
                line.push(',');
            }
            line.push_str(&crate::simulate::num(v));
        }
        writeln!(self.out, "{line}").with_context(|| format!("cannot write '{}'", self.path))?;
        if self.seen.is_multiple_of(self.every) {
            self.t.push(s.t);
            self.p.push([x.trans.x, x.trans.y, x.trans.z]);
            self.p_d.push([target.trans.x, target.trans.y, target.trans.z]);
            self.e_pos.push(e_pos);
            self.e_rot.push(e_rot);
            self.q.extend_from_slice(s.q);
        }
        self.seen += 1;
        Ok(())
    }
}
