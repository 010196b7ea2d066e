//! An animated GIF of the arm: a planar arm drawn in its plane, a 3-D arm as a stick figure
//! projected on two views (front x–z, side y–z). Fixed axes, a trail of the tip, a time stamp.

use crate::plot::{register_fonts, FONT};
use anyhow::anyhow;
use armdyn::simulate::Trajectory;
use armdyn::{forward_kinematics, frame_placement, joint_placement, Data, Model};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::HashMap;

const LINK: RGBColor = RGBColor(31, 78, 140);
const TRAIL: RGBColor = RGBColor(255, 127, 14);
const TIP: RGBColor = RGBColor(214, 39, 40);
const GRID: RGBColor = RGBColor(225, 225, 225);
const TEXT: RGBColor = RGBColor(30, 30, 30);

/// Stick-figure geometry at one instant: segments and joint positions in the world (m).
struct Pose {
    segments: Vec<([f64; 3], [f64; 3])>,
    joints: Vec<[f64; 3]>,
    tip: [f64; 3],
}

fn arr(v: &armdyn::spatial::Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Segments: parent joint (or the world origin) → joint, and joint → each frame fixed to it
/// away from its origin (e.g. the tip). The tip is the frame farthest out on the last joint.
fn pose(model: &Model, data: &mut Data, q: &[f64]) -> anyhow::Result<Pose> {
    forward_kinematics(model, data, q)?;
    let n = model.nv();
    let origins: Vec<[f64; 3]> =
        (0..n).map(|i| joint_placement(model, data, i).map(|x| arr(&x.trans))).collect::<Result<_, _>>()?;
    let mut segments = Vec::new();
    for (i, j) in model.joints().iter().enumerate() {
        let from = j.parent.map(|p| origins[p]).unwrap_or([0.0; 3]);
        segments.push((from, origins[i]));
    }
    let mut tip = (origins[n - 1], 0.0);
    for (f, frame) in model.frames().iter().enumerate() {
        let Some(j) = frame.joint else { continue };
        let reach = frame.placement.trans.norm();
        if reach > 1e-9 {
            let p = arr(&frame_placement(model, data, f)?.trans);
            segments.push((origins[j], p));
            if j == n - 1 && reach > tip.1 {
                tip = (p, reach);
            }
        }
    }
    Ok(Pose { segments, joints: origins, tip: tip.0 })
}

/// A view: which world axes go right and up, and their labels.
struct View {
    axes: (usize, usize),
    name: &'static str,
}

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// The palette: every colour drawn, blended in 16 steps towards white (antialiasing), plus
/// black-to-white greys.
fn palette() -> Vec<[u8; 3]> {
    let mut p = Vec::with_capacity(256);
    let bases = [LINK, TRAIL, TIP, RGBColor(0, 0, 0), RGBColor(120, 120, 120), RGBColor(44, 160, 44)];
    for b in bases {
        for k in 0..32u32 {
            let a = k as f64 / 32.0;
            let mix = |c: u8| (c as f64 * (1.0 - a) + 255.0 * a).round() as u8;
            p.push([mix(b.0), mix(b.1), mix(b.2)]);
        }
    }
    p.push([GRID.0, GRID.1, GRID.2]);
    p.push([255, 255, 255]);
    p.truncate(256);
    p
}

/// Maps RGB pixels to the nearest palette entry (memoised: frames have few distinct colours).
struct Quantizer {
    palette: Vec<[u8; 3]>,
    memo: HashMap<[u8; 3], u8>,
}

impl Quantizer {
    fn index(&mut self, c: [u8; 3]) -> u8 {
        if let Some(&i) = self.memo.get(&c) {
            return i;
        }
        let d = |p: &[u8; 3]| (0..3).map(|k| (p[k] as i32 - c[k] as i32).pow(2)).sum::<i32>();
        let i = (0..self.palette.len()).min_by_key(|&i| d(&self.palette[i])).unwrap_or(0) as u8;
        self.memo.insert(c, i);
        i
    }
    fn frame(&mut self, rgb: &[u8], out: &mut Vec<u8>) {
        out.clear();
        let mut last = ([0u8; 3], 0u8, false);
        for px in rgb.chunks_exact(3) {
            let c = [px[0], px[1], px[2]];
            if !(last.2 && last.0 == c) {
                last = (c, self.index(c), true);
            }
            out.push(last.1);
        }
    }
}

/// The most frames an animation gets; longer runs are shown at a lower frame rate.
pub const MAX_FRAMES: usize = 750;

/// Writes the animation at `fps` frames per second of simulated time (lowered so that there are
/// at most [`MAX_FRAMES`]; GIF delays are whole hundredths of a second). Returns the number of
/// frames and the frame rate used.
pub fn write_gif(
    model: &Model,
    rec: &Trajectory,
    title: &str,
    fps: f64,
    path: &str,
) -> anyhow::Result<(usize, f64)> {
    register_fonts();
    if rec.t.is_empty() {
        return Err(anyhow!("nothing to animate"));
    }
    let mut data = Data::new(model);
    let poses: Vec<Pose> =
        (0..rec.len()).map(|r| pose(model, &mut data, rec.q_at(r))).collect::<anyhow::Result<_>>()?;
    // Fixed axes: the bounding box of every point over the whole run.
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &poses {
        for s in &p.segments {
            for pt in [s.0, s.1] {
                for k in 0..3 {
                    lo[k] = lo[k].min(pt[k]);
                    hi[k] = hi[k].max(pt[k]);
                }
            }
        }
    }
    let extent: Vec<f64> = (0..3).map(|k| hi[k] - lo[k]).collect();
    let size = extent.iter().cloned().fold(0.0, f64::max).max(1e-3);
    let flat = (0..3).find(|&k| extent[k] < 1e-6 * size);
    let views: Vec<View> = match flat {
        Some(k) => {
            let axes = match k {
                0 => (1, 2),
                1 => (0, 2),
                _ => (0, 1),
            };
            vec![View { axes, name: "" }]
        }
        None => vec![View { axes: (0, 2), name: "front (x–z)" }, View { axes: (1, 2), name: "side (y–z)" }],
    };
    let (view_w, h) = (600u32, 640u32);
    let w = view_w * views.len() as u32;
    let file = std::fs::File::create(path).map_err(|e| anyhow!("cannot create '{path}': {e}"))?;
    let mut quant = Quantizer { palette: palette(), memo: HashMap::new() };
    let flat_palette: Vec<u8> = quant.palette.iter().flatten().copied().collect();
    let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &flat_palette)
        .map_err(|e| anyhow!("writing '{path}': {e}"))?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(|e| anyhow!("writing '{path}': {e}"))?;
    let t0 = rec.t[0];
    let t_end = *rec.t.last().unwrap_or(&t0);
    let fps = fps.min((MAX_FRAMES - 1) as f64 / (t_end - t0).max(f64::MIN_POSITIVE));
    let frames = ((t_end - t0) * fps + 1e-9).floor() as usize + 1;
    let delay = (100.0 / fps).round().max(1.0) as u16;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    let mut indices = Vec::with_capacity((w * h) as usize);
    for f in 0..frames {
        let t = t0 + f as f64 / fps;
        // The recorded row nearest to t.
        let r = rec.t.partition_point(|&x| x < t).min(rec.t.len() - 1);
        let r = if r > 0 && (rec.t[r - 1] - t).abs() < (rec.t[r] - t).abs() { r - 1 } else { r };
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            draw_frame(&root, &views, &poses, r, rec.t[r], title, (lo, hi), size)
                .map_err(|e| anyhow!("drawing frame {f}: {e:?}"))?;
            root.present().map_err(|e| anyhow!("drawing frame {f}: {e:?}"))?;
        }
        quant.frame(&rgb, &mut indices);
        let frame = gif::Frame {
            width: w as u16,
            height: h as u16,
            delay: if f + 1 == frames { delay.max(150) } else { delay },
            buffer: std::borrow::Cow::Borrowed(&indices),
            ..Default::default()
        };
        enc.write_frame(&frame).map_err(|e| anyhow!("writing '{path}': {e}"))?;
    }
    Ok((frames, fps))
}

/// Axis tick labels with one decimal and no "-0.0".
fn tick(v: &f64) -> String {
    let s = format!("{v:.1}");
    if s == "-0.0" {
        "0.0".into()
    } else {
        s
    }
}

fn draw_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    views: &[View],
    poses: &[Pose],
    r: usize,
    t: f64,
    title: &str,
    (lo, hi): ([f64; 3], [f64; 3]),
    size: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(44);
    let (w, _) = top.dim_in_pixel();
    let centre = plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Center,
    );
    top.draw_text(
        title,
        &TextStyle::from((FONT, 20).into_font().style(FontStyle::Bold)).color(&TEXT).pos(centre),
        (w as i32 / 2, 24),
    )?;
    let areas = body.split_evenly((1, views.len()));
    for (view, area) in views.iter().zip(areas.iter()) {
        let (a, b) = view.axes;
        let margin = 0.12 * size;
        let (cx, cy) = (0.5 * (lo[a] + hi[a]), 0.5 * (lo[b] + hi[b]));
        // Equal scales on both axes: the plotting area is square, so are the ranges.
        let half = 0.5 * (hi[a] - lo[a]).max(hi[b] - lo[b]) + margin;
        let mut chart = ChartBuilder::on(area)
            .caption(view.name, (FONT, 16))
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(54)
            .build_cartesian_2d((cx - half)..(cx + half), (cy - half)..(cy + half))?;
        chart
            .configure_mesh()
            .x_desc(format!("{} (m)", AXIS_NAMES[a]))
            .y_desc(format!("{} (m)", AXIS_NAMES[b]))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .bold_line_style(GRID)
            .light_line_style(RGBColor(244, 244, 244))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .draw()?;
        let p2 = |p: &[f64; 3]| (p[a], p[b]);
        // Tip trail: the whole past faint, the last second strong.
        let trail: Vec<(f64, f64)> = poses[..=r].iter().map(|p| p2(&p.tip)).collect();
        let recent = trail.len().saturating_sub(((trail.len() as f64) * 1.0 / t.max(1.0)).ceil() as usize);
        chart.draw_series(LineSeries::new(trail.iter().copied(), TRAIL.mix(0.35).stroke_width(2)))?;
        chart.draw_series(LineSeries::new(trail[recent..].iter().copied(), TRAIL.stroke_width(3)))?;
        let pose = &poses[r];
        for s in &pose.segments {
            chart.draw_series(LineSeries::new([p2(&s.0), p2(&s.1)], LINK.stroke_width(7)))?;
        }
        // Base: a black square at the world origin.
        chart.draw_series(std::iter::once(Rectangle::new(
            [(-0.03 * size, -0.03 * size), (0.03 * size, 0.03 * size)],
            BLACK.filled(),
        )))?;
        for j in &pose.joints {
            chart.draw_series(std::iter::once(Circle::new(p2(j), 7, WHITE.filled())))?;
            chart.draw_series(std::iter::once(Circle::new(p2(j), 7, BLACK.stroke_width(2))))?;
        }
        chart.draw_series(std::iter::once(Circle::new(p2(&pose.tip), 7, TIP.filled())))?;
        let stamp = TextStyle::from((FONT, 18).into_font()).color(&TEXT);
        area.draw_text(&format!("t = {t:.2} s"), &stamp, (74, 44))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use armdyn::simulate::{Input, Settings, Simulator};
    use armdyn::testing::{random_model, RandomModelOptions};

    /// A 3-D arm (random axes) is drawn on two views side by side.
    #[test]
    fn three_dimensional_arm_gets_two_views() {
        let model = random_model(&RandomModelOptions::chain(4, 3)).unwrap();
        let settings = Settings { dt: 0.01, ..Settings::default() };
        let mut sim = Simulator::new(&model, settings, Input::Zero, &[0.3; 4], &[0.0; 4]).unwrap();
        let (rec, r) = sim.run_collect(0.4);
        r.unwrap();
        let path = std::env::temp_dir().join(format!("armdyn-3d-{}.gif", std::process::id()));
        let path = path.to_str().unwrap();
        let (frames, fps) = write_gif(&model, &rec, "random 3-D chain", 25.0, path).unwrap();
        assert_eq!((frames, fps), (11, 25.0));
        let dec = gif::DecodeOptions::new().read_info(std::fs::File::open(path).unwrap()).unwrap();
        assert_eq!((dec.width(), dec.height()), (1200, 640));
        if std::env::var_os("ARMDYN_KEEP_GIF").is_none() {
            let _ = std::fs::remove_file(path);
        }
    }
}
