//! The plot of a task-space run (`PREFIX_task.png`, `.svg`): the frame's path and its target seen
//! from above, the position against time, the tracking errors, and the joint angles (the
//! null-space motion of the posture shows there).

use armdyn::Model;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{chart, legend, line_key, panel, titled, write_png_and_svg, Line, PALETTE};
use crate::simulate_task::Tracking;

/// Writes the plot as `PREFIX_task.png` and `PREFIX_task.svg`, and says so.
pub fn write_plots<W: std::io::Write>(
    model: &Model,
    rec: &Tracking<W>,
    title: &str,
    prefix: &str,
) -> anyhow::Result<()> {
    let (png_path, svg_path) = (&format!("{prefix}_task.png"), &format!("{prefix}_task.svg"));
    write_png_and_svg(
        png_path,
        svg_path,
        |root| draw(root, model, rec, title),
        |root| draw(root, model, rec, title),
    )?;
    crate::outln!("wrote {png_path}, {svg_path} (plot of the tracking)");
    Ok(())
}

fn draw<DB: DrawingBackend, W: std::io::Write>(
    root: &DrawingArea<DB, Shift>,
    model: &Model,
    rec: &Tracking<W>,
    title: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let title = format!("{title}: task-space control of {}", rec.frame_name());
    let panels = titled(root, &title, 28)?.split_evenly((2, 2));
    path_panel(&panels[0], rec)?;
    let axis = |v: &[[f64; 3]], k: usize| v.iter().map(|p| p[k]).collect::<Vec<f64>>();
    let mut lines: Vec<Line> = Vec::new();
    // the targets first and lighter (halfway to white), the frame's lines over them
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        let RGBColor(r, g, b) = PALETTE[k];
        let light = RGBColor(r / 2 + 127, g / 2 + 127, b / 2 + 127);
        lines.push((format!("{name} target"), axis(&rec.p_d, k), light, 6));
    }
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        lines.push((name.to_string(), axis(&rec.p, k), PALETTE[k], 2));
    }
    panel(&panels[1], "Frame position and target", "position (m)", &rec.t, &lines)?;
    let errors = vec![
        (
            "position error (mm)".to_string(),
            rec.e_pos.iter().map(|e| 1e3 * e).collect(),
            RGBColor(214, 39, 40),
            2,
        ),
        (
            "orientation error (mrad)".to_string(),
            rec.e_rot.iter().map(|e| 1e3 * e).collect(),
            RGBColor(31, 119, 180),
            2,
        ),
    ];
    panel(&panels[2], "Tracking error", "error (mm, mrad)", &rec.t, &errors)?;
    let names = model.joint_names();
    let n = names.len();
    let joints: Vec<Line> = (0..n)
        .map(|j| {
            (
                names[j].to_string(),
                rec.q.iter().skip(j).step_by(n).copied().collect(),
                PALETTE[j % PALETTE.len()],
                2,
            )
        })
        .collect();
    panel(&panels[3], "Joint angles (the posture moves the null space)", "q (rad)", &rec.t, &joints)?;
    Ok(())
}

/// The frame's path and its target's in the horizontal plane (x, y), equal scales.
fn path_panel<DB: DrawingBackend, W: std::io::Write>(
    area: &DrawingArea<DB, Shift>,
    rec: &Tracking<W>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let all = rec.p.iter().chain(&rec.p_d);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in all {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if !(lo[0].is_finite() && lo[1].is_finite()) {
        (lo, hi) = ([-1.0; 2], [1.0; 2]);
    }
    // equal scales, a square with a margin
    let half = 0.5 * (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-3) * 1.15;
    let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let square = ((c[0] - half)..(c[0] + half), (c[1] - half)..(c[1] + half));
    let mut chart = chart(area, "Path seen from above (x, y)", square, ("x (m)", "y (m)"), None)?;
    // the target's dots: points at least 1/50 of the half range apart
    let thin = |v: &[[f64; 3]]| -> Vec<(f64, f64)> {
        let mut out: Vec<(f64, f64)> = Vec::new();
        for p in v {
            let far = out.last().is_none_or(|l| (l.0 - p[0]).hypot(l.1 - p[1]) >= half / 50.0);
            if far {
                out.push((p[0], p[1]));
            }
        }
        if let (Some(p), Some(l)) = (v.last(), out.last_mut()) {
            *l = (p[0], p[1]);
        }
        out
    };
    // (plotters draws steep thick polylines hollow: the target as dots, the frame one pixel wide)
    let grey = RGBColor(150, 150, 150);
    chart
        .draw_series(thin(&rec.p_d).into_iter().map(|p| Circle::new(p, 4, grey.filled())))?
        .label("target")
        .legend(move |(x, y)| Circle::new((x + 12, y), 4, grey.filled()));
    let actual = RGBColor(214, 39, 40).stroke_width(1);
    chart
        .draw_series(LineSeries::new(rec.p.iter().map(|p| (p[0], p[1])), actual))?
        .label("frame")
        .legend(line_key(actual));
    legend(&mut chart)
}
