//! The plot of a task-space run (`PREFIX_task.png`, `.svg`): the frame's path and its target seen
//! from above, the position against time, the tracking errors, and the joint angles (the
//! null-space motion of the posture shows there).

use armdyn::Model;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plot::{panel, write_png_and_svg, Line, FONT, PALETTE, SIZE};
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
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(60);
    let style = TextStyle::from((FONT, 28).into_font().style(FontStyle::Bold))
        .color(&RGBColor(30, 30, 30))
        .pos(Pos::new(HPos::Center, VPos::Center));
    top.draw_text(
        &format!("{title}: task-space control of {}", rec.frame_name()),
        &style,
        (SIZE.0 as i32 / 2, 32),
    )?;
    let panels = body.split_evenly((2, 2));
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
    let mut chart = ChartBuilder::on(area)
        .caption("Path seen from above (x, y)", (FONT, 22).into_font().style(FontStyle::Bold))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d((c[0] - half)..(c[0] + half), (c[1] - half)..(c[1] + half))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()?;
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
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], actual.stroke_width(3)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(190, 190, 190))
        .label_font((FONT, 15))
        .draw()?;
    Ok(())
}
