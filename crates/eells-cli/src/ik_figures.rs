//! The figures of `eells ik` (the paper's Fig. 3d, e, f/g, h), laid out by plotters on
//! [`crate::render::canvas::Canvas`].
//!
//! Every figure is titled by what it shows and subtitled by the setup (the arm and its link
//! lengths, the number of training postures, the path); the paper's figure number is kept
//! only for the paper's own setup (the default arm, postures and path).

use std::f64::consts::PI;
use std::ops::Range;

use eells_apps::robotics::PostureModel;
use image::RgbImage;
use plotters::coord::ranged1d::AsRangedCoord;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::ReverseCoordTranslate;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::commands::ik::{training_band, Outcome};
use crate::render::canvas::{Area, AreaError, Canvas};
use crate::render::palette::{
    self, font, BLACK, BLUE, CAPTION_PX, GREEN, GREY, INK, LABEL_PX, LIGHT, ORANGE, RED, WHITE,
    YELLOW,
};
use crate::render::ticks::{fmt_tick, FixedTicks};

/// A chart of task space or of a time series.
type Chart<'a, 'b> = ChartOf<'a, 'b, RangedCoordf64, RangedCoordf64>;

/// A figure's drawing function.
type Figure = fn(&Outcome, &Area<'_>) -> Result<(), AreaError>;

/// A chart on a [`Canvas`] over the axes `X` × `Y`.
type ChartOf<'a, 'b, X, Y> = ChartContext<'a, Canvas<'b>, Cartesian2d<X, Y>>;

/// Render every figure as (file name, picture).
pub fn render_all(o: &Outcome) -> Vec<(String, RgbImage)> {
    let figures: [(&str, Figure, (u32, u32)); 4] = [
        ("fig3d.png", fig3d, (940, 520)),
        ("fig3e.png", fig3e, (920, 560)),
        ("fig3fg.png", fig3fg, (900, 560)),
        ("fig3h.png", fig3h, (900, fig3h_height(o))),
    ];
    figures
        .into_iter()
        .map(|(name, draw, (w, h))| {
            let mut img = RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
            {
                let root = Canvas::area(&mut img);
                draw(o, &root).expect("drawing into memory cannot fail");
            }
            (name.to_string(), img)
        })
        .collect()
}

/// `Fig. N: what` for the paper's setup, else `what`, centred at the top, the setup below.
fn heading(root: &Area<'_>, o: &Outcome, figure: &str, what: &str) -> Result<(), AreaError> {
    let title = if o.setup.paper {
        format!("Fig. {figure}: {what}")
    } else {
        what.to_string()
    };
    let centre = root.dim_in_pixel().0 as i32 / 2;
    let top = Pos::new(HPos::Center, VPos::Top);
    root.draw_text(&title, &font(palette::TITLE_PX, INK).pos(top), (centre, 8))?;
    let sub = font(LABEL_PX, GREY).pos(top);
    root.draw_text(&setup_line(o), &sub, (centre, 36))
}

/// The arm, its link lengths, the training postures and the path, in one line.
fn setup_line(o: &Outcome) -> String {
    let links: Vec<String> = o.arm.links().iter().map(|l| format!("{l}")).collect();
    let path = match o.report["path"]["source"].as_str() {
        Some("default") | None => "the default arc".to_string(),
        Some(file) => file.to_string(),
    };
    format!(
        "{}, links {}; {} training postures; path: {path}, {} steps",
        o.setup.arm,
        links.join(", "),
        o.model.examples().len(),
        o.posture.desired.len()
    )
}

/// A caption centred above the plotting area of `chart`.
fn caption(root: &Area<'_>, chart: &Chart<'_, '_>, text: &str) -> Result<(), AreaError> {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let style = font(CAPTION_PX, INK).pos(Pos::new(HPos::Center, VPos::Bottom));
    root.draw_text(text, &style, ((xr.start + xr.end) / 2, yr.start - 8))
}

/// A note in small type at the left of the plotting area, `dy` pixels below its bottom.
fn note(root: &Area<'_>, chart: &Chart<'_, '_>, dy: i32, text: &str) -> Result<(), AreaError> {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    root.draw_text(text, &font(LABEL_PX, INK), (xr.start, yr.end + dy))
}

/// A one-pixel frame around the plotting area with pixel ranges `(xr, yr)`.
fn frame(root: &Area<'_>, (xr, yr): (Range<i32>, Range<i32>)) -> Result<(), AreaError> {
    let corners = [(xr.start, yr.start), (xr.end - 1, yr.end - 1)];
    root.draw(&Rectangle::new(corners, INK.stroke_width(1)))
}

/// Space left of and below a plotting area for the tick labels and the axis names.
const Y_LABELS: u32 = 52;
const X_LABELS: u32 = 40;

/// The area of a chart whose plotting area is the `w` × `h` pixels from (left, top) of
/// `root`, with room for the tick labels left of and below it.
fn panel<'b>(root: &Area<'b>, (left, top): (u32, u32), (w, h): (u32, u32)) -> Area<'b> {
    root.clone()
        .shrink((left - Y_LABELS, top), (w + Y_LABELS, h + X_LABELS))
}

/// A chart over x × y on an area of [`panel`].
fn build<'a, 'b, X: AsRangedCoord, Y: AsRangedCoord>(
    area: &'a Area<'b>,
    x: X,
    y: Y,
) -> Result<ChartOf<'a, 'b, X::CoordDescType, Y::CoordDescType>, AreaError> {
    ChartBuilder::on(area)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(x, y)
}

/// Axes, ticks and axis names of a task-space chart (no grid).
fn task_mesh(root: &Area<'_>, chart: &mut Chart<'_, '_>) -> Result<(), AreaError> {
    frame(root, chart.plotting_area().get_pixel_range())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&|v| fmt_tick(*v))
        .y_label_formatter(&|v| fmt_tick(*v))
        .label_style(font(LABEL_PX, INK))
        .axis_desc_style(font(LABEL_PX + 1.0, INK))
        .x_desc("x")
        .y_desc("y")
        .draw()
}

/// A square task-space chart of side `size` on `area` (see [`panel`]).
fn task_chart<'a, 'b>(area: &'a Area<'b>, o: &Outcome) -> Result<Chart<'a, 'b>, AreaError> {
    let (lo, hi) = o.model.domain();
    build(area, lo[0]..hi[0], lo[1]..hi[1])
}

/// Pixels per unit of task space along x.
fn pixels_per_unit(chart: &Chart<'_, '_>) -> f64 {
    let (xr, _) = chart.plotting_area().get_pixel_range();
    let r = chart.x_range();
    f64::from(xr.end - xr.start) / (r.end - r.start)
}

fn training_crosses(chart: &mut Chart<'_, '_>, model: &PostureModel) -> Result<(), AreaError> {
    for e in model.examples() {
        let p = (e.x[0], e.x[1]);
        chart.draw_series([Cross::new(p, 5, WHITE.stroke_width(4))])?;
        chart.draw_series([Cross::new(p, 5, BLACK.stroke_width(2))])?;
    }
    Ok(())
}

fn reach_circle(chart: &mut Chart<'_, '_>, o: &Outcome, colour: RGBColor) -> Result<(), AreaError> {
    let r = o.arm.reach();
    let pts = (0..=360).map(|k| {
        let a = f64::from(k) * PI / 180.0;
        (r * a.cos(), r * a.sin())
    });
    chart.draw_series(DashedLineSeries::new(pts, 6, 4, colour.stroke_width(1)))?;
    Ok(())
}

/// The "jet" colour map: t = 0 dark blue, 0.5 green-yellow, 1 dark red (as in Fig. 3d).
pub fn jet(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let ch = |c: f64| ((1.5 - (4.0 * t - c).abs()).clamp(0.0, 1.0) * 255.0).round() as u8;
    RGBColor(ch(3.0), ch(2.0), ch(1.0))
}

/// Fill the plotting area with `f` coded by [`jet`] over [−π, π], one value per pixel.
fn colour_map(
    root: &Area<'_>,
    chart: &Chart<'_, '_>,
    f: impl Fn(f64, f64) -> Option<f64>,
) -> Result<(), AreaError> {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    for py in yr {
        for px in xr.clone() {
            if let Some(v) = chart
                .as_coord_spec()
                .reverse_translate((px, py))
                .and_then(|(x, y)| f(x, y))
            {
                root.draw_pixel((px, py), &jet((v + PI) / (2.0 * PI)))?;
            }
        }
    }
    Ok(())
}

/// Ticks at −π, −π/2, 0, π/2, π, labelled with π.
fn angle_label(v: f64) -> String {
    let k = (2.0 * v / PI).round() as i64;
    match k {
        -2 => "−π".into(),
        -1 => "−π/2".into(),
        0 => "0".into(),
        1 => "π/2".into(),
        2 => "π".into(),
        _ => fmt_tick(v),
    }
}

/// [−π, π] with ticks at multiples of π/2.
fn angle_axis() -> FixedTicks {
    FixedTicks::new(-PI, PI, vec![-PI, -PI / 2.0, 0.0, PI / 2.0, PI])
}

/// The colour bar of [`jet`] over [−π, π], ticks at multiples of π/2 on its right.
fn colour_bar(root: &Area<'_>, at: (u32, u32), h: u32, label: &str) -> Result<(), AreaError> {
    let area = root.clone().shrink(at, (80, h + 2));
    let mut bar = ChartBuilder::on(&area)
        .right_y_label_area_size(50)
        .margin_bottom(1)
        .build_cartesian_2d(0.0..1.0, angle_axis())?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&|v| angle_label(*v))
        .label_style(font(LABEL_PX, INK))
        .draw()?;
    let n = 200;
    bar.draw_series((0..n).map(|k| {
        let (a, b) = (f64::from(k) / f64::from(n), f64::from(k + 1) / f64::from(n));
        let y = |s: f64| -PI + 2.0 * PI * s;
        Rectangle::new([(0.0, y(a)), (1.0, y(b))], jet(a).filled())
    }))?;
    bar.draw_series([Rectangle::new(
        [(0.0, -PI), (1.0, PI)],
        BLACK.stroke_width(1),
    )])?;
    let (xr, yr) = bar.plotting_area().get_pixel_range();
    let style = font(CAPTION_PX, INK).pos(Pos::new(HPos::Center, VPos::Bottom));
    root.draw_text(label, &style, ((xr.start + xr.end) / 2, yr.start - 8))
}

/// Fig. 3d: the first (innermost) joint angle of q_pred over task space, Eells spline on the
/// torus next to the thin-plate spline on raw angles, one colour map (−π dark blue, π dark
/// red).
fn fig3d(o: &Outcome, root: &Area<'_>) -> Result<(), AreaError> {
    heading(root, o, "3d", "innermost joint angle q₁ of q_pred(x, y)")?;
    let (size, top) = (340, 96);
    let torus = format!(
        "Eells spline into the torus (S¹){}",
        superscript(o.arm.joints() as i64)
    );
    let panels = [
        (&o.model, torus.as_str()),
        (&o.raw, "thin-plate spline on raw angles"),
    ];
    let mut last = None;
    for (k, (m, title)) in panels.into_iter().enumerate() {
        let area = panel(root, (64 + k as u32 * (size + 70), top), (size, size));
        let mut chart = task_chart(&area, o)?;
        colour_map(root, &chart, |x, y| {
            m.predict([x, y])
                .ok()
                .map(|q| eells_apps::robotics::wrap(q[0]))
        })?;
        reach_circle(&mut chart, o, WHITE)?;
        training_crosses(&mut chart, m)?;
        chart.draw_series([Circle::new((0.0, 0.0), 4, WHITE.filled())])?;
        task_mesh(root, &mut chart)?;
        caption(root, &chart, title)?;
        last = Some(chart.plotting_area().get_pixel_range());
    }
    colour_bar(root, (64 + 2 * (size + 70) - 30, top), size, "q₁")?;
    if let Some((_, yr)) = last {
        let text = "×: training postures   dashed: reach of the arm   dot: base";
        root.draw_text(text, &font(LABEL_PX, INK), (64, yr.end + 46))?;
    }
    Ok(())
}

/// Ticks of a time axis [0, last] at round multiples.
fn time_label(v: f64) -> String {
    format!("{v:.0}")
}

/// Split a polyline at non-finite points and clip it to y ∈ [lo, hi] (crossings are
/// interpolated), so that nothing is drawn outside a chart's range.
pub fn clipped_runs(points: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let inside = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite() && (lo..=hi).contains(&p.1);
    let cross = |a: (f64, f64), b: (f64, f64)| {
        let y = if (a.1 < lo) != (b.1 < lo) { lo } else { hi };
        let s = (y - a.1) / (b.1 - a.1);
        (a.0 + s * (b.0 - a.0), y)
    };
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        match (inside(&a), inside(&b)) {
            (true, true) => {
                if cur.is_empty() {
                    cur.push(a);
                }
                cur.push(b);
            }
            (true, false) => {
                if cur.is_empty() {
                    cur.push(a);
                }
                if finite(&b) {
                    cur.push(cross(a, b));
                }
                runs.push(std::mem::take(&mut cur));
            }
            (false, true) => {
                if finite(&a) {
                    cur.push(cross(a, b));
                }
                cur.push(b);
            }
            (false, false) => {}
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs.retain(|r| r.len() > 1);
    runs
}

/// `e` in superscript digits, e.g. ⁻³.
fn superscript(e: i64) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let digits: String = e
        .unsigned_abs()
        .to_string()
        .chars()
        .map(|c| DIGITS[c.to_digit(10).unwrap_or(0) as usize])
        .collect();
    format!("{}{digits}", if e < 0 { "⁻" } else { "" })
}

/// `10` with `e` as superscript, e.g. 10⁻³.
fn power_of_ten(e: i64) -> String {
    format!("10{}", superscript(e))
}

/// The posture controller's law as the figures name it.
fn law_name(o: &Outcome) -> &'static str {
    match o.report["controllers"]["posture"]["settings"]["law"].as_str() {
        Some("eq8") => "eq. (8)",
        _ => "null-space law",
    }
}

/// The posture controller's curve label.
fn posture_label(o: &Outcome) -> &'static str {
    match law_name(o) {
        "eq. (8)" => "posture controller (8)",
        _ => "posture controller (null space)",
    }
}

/// The task-space panel of Fig. 3e: reachable workspace, desired path and both tips.
fn tip_paths(root: &Area<'_>, o: &Outcome, size: u32) -> Result<(), AreaError> {
    let area = panel(root, (64, 96), (size, size));
    let mut chart = task_chart(&area, o)?;
    let scale = pixels_per_unit(&chart);
    let disc =
        |r: f64, c: RGBColor| Circle::new((0.0, 0.0), (r * scale).round() as i32, c.filled());
    chart.draw_series([disc(o.arm.reach(), YELLOW)])?;
    if o.arm.inner_reach() > 0.0 {
        chart.draw_series([disc(o.arm.inner_reach(), WHITE)])?;
    }
    let path = |pts: &[[f64; 2]]| pts.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>();
    for (pts, colour, width, label) in [
        (&o.posture.desired, RED, 7, "desired x_d(t)"),
        (&o.rmrc.tip, BLUE, 4, "RMRC"),
        (&o.posture.tip, GREEN, 2, posture_label(o)),
    ] {
        chart
            .draw_series(LineSeries::new(path(pts), colour.stroke_width(width)))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 22, y)], colour.stroke_width(width.min(4)))
            });
    }
    let start = (o.posture.desired[0][0], o.posture.desired[0][1]);
    chart.draw_series([Circle::new(start, 5, BLACK.filled())])?;
    chart.draw_series([Text::new("start", start, font(LABEL_PX, INK))])?;
    chart.draw_series([Circle::new((0.0, 0.0), 4, BLACK.filled())])?;
    training_crosses(&mut chart, &o.model)?;
    task_mesh(root, &mut chart)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(GREY)
        .label_font(font(LABEL_PX, INK))
        .draw()?;
    caption(root, &chart, "tip paths (yellow: reachable)")
}

/// Fig. 3e: desired path and the tips of both controllers over the reachable workspace, and
/// the tracking error over time.
fn fig3e(o: &Outcome, root: &Area<'_>) -> Result<(), AreaError> {
    heading(root, o, "3e", "task-space tracking")?;
    let size = 380;
    tip_paths(root, o, size)?;
    let ep = o.posture.tracking_errors();
    let er = o.rmrc.tracking_errors();
    let steps = ep.len() as f64 - 1.0;
    // eight decades below the largest error; smaller errors (the corrected null-space law
    // tracks to round-off) are left out of the curve, not drawn at a false floor
    let lg = |v: f64| v.max(1e-300).log10();
    let top = ep
        .iter()
        .chain(&er)
        .map(|&v| lg(v))
        .fold(-7.0, f64::max)
        .ceil()
        .max(-6.0);
    let bottom = top - 8.0;
    let area = panel(root, (580, 96), (310, size));
    let ticks: Vec<f64> = (0..=8).map(|i| bottom + f64::from(i)).collect();
    let mut chart = build(&area, 0.0..steps, FixedTicks::new(bottom, top, ticks))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(5)
        .x_label_formatter(&|v| time_label(*v))
        .y_label_formatter(&|v| power_of_ten(v.round() as i64))
        .label_style(font(LABEL_PX, INK))
        .axis_desc_style(font(LABEL_PX + 1.0, INK))
        .x_desc("time step")
        .draw()?;
    for (e, colour) in [(&er, BLUE), (&ep, GREEN)] {
        let pts: Vec<(f64, f64)> = e
            .iter()
            .enumerate()
            .map(|(k, &v)| (k as f64, lg(v)))
            .collect();
        for run in clipped_runs(&pts, (bottom, top)) {
            chart.draw_series(LineSeries::new(run, colour.stroke_width(2)))?;
        }
    }
    frame(root, chart.plotting_area().get_pixel_range())?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let style = font(CAPTION_PX, INK).pos(Pos::new(HPos::Center, VPos::Bottom));
    let title = "tracking error |x − x_d| (log scale)";
    root.draw_text(title, &style, ((xr.start + xr.end) / 2, yr.start - 8))?;
    let rms = format!(
        "RMS: RMRC {:.1e}, posture controller {:.1e}",
        o.rmrc.rms_tracking_error(),
        o.posture.rms_tracking_error(),
    );
    root.draw_text(&rms, &font(LABEL_PX, INK), (xr.start, yr.end + 46))
}

/// Whether every joint after the first is inside the training band of its side.
fn natural(o: &Outcome, q: &[f64], x: [f64; 2]) -> bool {
    (1..q.len()).all(|j| {
        training_band(&o.model, x, j)
            .map(|(a, b)| q[j] >= a - 1e-9 && q[j] <= b + 1e-9)
            .unwrap_or(false)
    })
}

/// Colour of postures outside the training bands (the paper's red boxes).
const OUTSIDE: RGBColor = RGBColor(150, 40, 170);

/// One panel of Fig. 3f/g: the arm's postures along the path under one controller.
fn postures_panel(
    root: &Area<'_>,
    o: &Outcome,
    run: &eells_apps::robotics::control::Run,
    (left, title, colour): (u32, &str, RGBColor),
) -> Result<(), AreaError> {
    let area = panel(root, (left, 96), (380, 380));
    let mut chart = task_chart(&area, o)?;
    let r = (o.arm.reach() * pixels_per_unit(&chart)).round() as i32;
    chart.draw_series([Circle::new((0.0, 0.0), r, RGBColor(253, 248, 215).filled())])?;
    let desired: Vec<(f64, f64)> = run.desired.iter().map(|p| (p[0], p[1])).collect();
    chart.draw_series(LineSeries::new(desired, RED.stroke_width(2)))?;
    let n = run.q.len();
    let mut ks: Vec<usize> = (0..n).step_by((n / 16).max(1)).collect();
    if ks.last() != Some(&(n - 1)) {
        ks.push(n - 1);
    }
    let mut unnatural = 0;
    for &i in &ks {
        let ok = natural(o, &run.q[i], run.desired[i]);
        unnatural += usize::from(!ok);
        let pts: Vec<(f64, f64)> = o
            .arm
            .joint_positions(&run.q[i])
            .iter()
            .map(|p| (p[0], p[1]))
            .collect();
        let c = if ok { colour } else { OUTSIDE };
        chart.draw_series([PathElement::new(pts.clone(), c.stroke_width(2))])?;
        let inner = &pts[1..pts.len() - 1];
        chart.draw_series(inner.iter().map(|&p| Circle::new(p, 3, BLACK.filled())))?;
    }
    chart.draw_series([Circle::new((0.0, 0.0), 5, BLACK.filled())])?;
    task_mesh(root, &mut chart)?;
    caption(root, &chart, title)?;
    let count = format!(
        "{unnatural}/{} postures outside the training bands (purple)",
        ks.len()
    );
    note(root, &chart, 46, &count)
}

/// Fig. 3f/g: arm postures along the path, RMRC and posture controller; postures whose
/// middle/outer angles leave the training range of their side are drawn in purple.
fn fig3fg(o: &Outcome, root: &Area<'_>) -> Result<(), AreaError> {
    heading(root, o, "3f/g", "postures along the path")?;
    postures_panel(
        root,
        o,
        &o.rmrc,
        (64, "(f) RMRC, null-space pull to rest", BLUE),
    )?;
    postures_panel(
        root,
        o,
        &o.posture,
        (
            504,
            &format!("(g) posture controller, {}", law_name(o)),
            GREEN,
        ),
    )
}

/// Height of one joint's plot in Fig. 3h and the gap below it.
const ANGLE_PLOT: u32 = 150;
const ANGLE_GAP: u32 = 52;

fn fig3h_height(o: &Outcome) -> u32 {
    110 + o.arm.joints() as u32 * (ANGLE_PLOT + ANGLE_GAP) + 10
}

/// `q` with the joint number as a subscript, e.g. q₂.
fn joint(j: usize) -> String {
    const DIGITS: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    let digits: String = j
        .to_string()
        .chars()
        .map(|c| DIGITS[c.to_digit(10).unwrap_or(0) as usize])
        .collect();
    format!("q{digits}")
}

/// Split a wrapped-angle series where it jumps through ±π or is not finite, so that no line
/// crosses the plot.
fn angle_runs(v: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (k, &a) in v.iter().enumerate() {
        let jump = k > 0 && (a - v[k - 1]).abs() > PI;
        if jump || !a.is_finite() {
            out.push(Vec::new());
        }
        if a.is_finite() {
            out.last_mut().expect("non-empty").push((k as f64, a));
        }
    }
    out.retain(|r| r.len() > 1);
    out
}

/// One joint's angle over time in Fig. 3h.
fn angle_plot(root: &Area<'_>, o: &Outcome, j: usize, pred: &[Vec<f64>]) -> Result<(), AreaError> {
    let n = o.arm.joints();
    let steps = o.posture.q.len() as f64;
    let top = 110 + j as u32 * (ANGLE_PLOT + ANGLE_GAP);
    let area = panel(root, (70, top), (800, ANGLE_PLOT));
    let mut chart = build(&area, 0.0..steps - 1.0, angle_axis())?;
    if j > 0 {
        let band = o.posture.desired.iter().enumerate().filter_map(|(k, &x)| {
            let (a, b) = training_band(&o.model, x, j)?;
            let k = k as f64;
            Some(Rectangle::new([(k - 0.5, b), (k + 0.5, a)], LIGHT.filled()))
        });
        chart.draw_series(band)?;
    }
    let zero = [(0.0, 0.0), (steps - 1.0, 0.0)];
    chart.draw_series(LineSeries::new(zero, GREY.mix(0.6).stroke_width(1)))?;
    let series = |q: &[Vec<f64>]| q.iter().map(|q| q[j]).collect::<Vec<f64>>();
    for run in angle_runs(&series(pred)) {
        chart.draw_series(DashedLineSeries::new(run, 6, 4, ORANGE.stroke_width(2)))?;
    }
    for (run, colour) in [(&o.rmrc, BLUE), (&o.posture, GREEN)] {
        for seg in angle_runs(&series(&run.q)) {
            chart.draw_series(LineSeries::new(seg, colour.stroke_width(2)))?;
        }
    }
    let mut mesh = chart.configure_mesh();
    mesh.disable_mesh()
        .x_labels(6)
        .x_label_formatter(&|v| time_label(*v))
        .y_label_formatter(&|v| angle_label(*v))
        .label_style(font(LABEL_PX, INK))
        .axis_desc_style(font(LABEL_PX + 1.0, INK));
    if j + 1 == n {
        mesh.x_desc("time step");
    }
    mesh.draw()?;
    frame(root, chart.plotting_area().get_pixel_range())?;
    let name = match (j, n) {
        (0, _) => format!("inner angle {}", joint(1)),
        (j, n) if j + 1 == n => format!("outer angle {}", joint(j + 1)),
        (j, _) => format!("middle angle {}", joint(j + 1)),
    };
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let style = font(LABEL_PX + 1.0, INK).pos(Pos::new(HPos::Left, VPos::Bottom));
    root.draw_text(&name, &style, (xr.start, yr.start - 6))
}

/// Fig. 3h: every joint angle over time for both controllers and q_pred, with the training
/// range of the current side in grey.
fn fig3h(o: &Outcome, root: &Area<'_>) -> Result<(), AreaError> {
    heading(root, o, "3h", "joint angles over time")?;
    let n = o.arm.joints();
    let pred: Vec<Vec<f64>> = o
        .posture
        .desired
        .iter()
        .map(|&x| o.model.predict(x).unwrap_or_else(|_| vec![f64::NAN; n]))
        .collect();
    for j in 0..n {
        angle_plot(root, o, j, &pred)?;
    }
    angle_legend(root, o, 70, 66)
}

/// The legend of Fig. 3h in one row from (x, y).
fn angle_legend(root: &Area<'_>, o: &Outcome, mut x: i32, y: i32) -> Result<(), AreaError> {
    let label = font(LABEL_PX, INK).pos(Pos::new(HPos::Left, VPos::Center));
    let dash = |x: i32| [(x, y), (x + 8, y)];
    root.draw(&PathElement::new(dash(x), ORANGE.stroke_width(2)))?;
    root.draw(&PathElement::new(dash(x + 14), ORANGE.stroke_width(2)))?;
    root.draw_text("q_pred(x_d)", &label, (x + 30, y))?;
    x += 140;
    root.draw(&Rectangle::new(
        [(x, y - 6), (x + 22, y + 6)],
        LIGHT.filled(),
    ))?;
    root.draw_text("training range on the current side", &label, (x + 30, y))?;
    x += 300;
    for (colour, s, w) in [(BLUE, "RMRC", 90), (GREEN, posture_label(o), 0)] {
        root.draw(&PathElement::new(
            [(x, y), (x + 22, y)],
            colour.stroke_width(3),
        ))?;
        root.draw_text(s, &label, (x + 30, y))?;
        x += w;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jet_ends_are_dark_blue_and_dark_red_and_ticks_read_well() {
        let (lo, hi) = (jet(0.0), jet(1.0));
        assert!(lo.2 > 100 && lo.0 == 0 && lo.1 == 0, "{lo:?}");
        assert!(hi.0 > 100 && hi.1 == 0 && hi.2 == 0, "{hi:?}");
        assert_eq!(angle_label(-PI / 2.0), "−π/2");
        assert_eq!(power_of_ten(-3), "10⁻³");
        assert_eq!(power_of_ten(12), "10¹²");
        assert_eq!(joint(12), "q₁₂");
    }

    #[test]
    fn runs_are_clipped_to_the_range_and_split_at_gaps() {
        let pts = [
            (0.0, 0.0),
            (1.0, 2.0),
            (2.0, 0.5),
            (3.0, f64::NAN),
            (4.0, 0.5),
            (5.0, 0.6),
        ];
        let runs = clipped_runs(&pts, (0.0, 1.0));
        assert_eq!(runs.len(), 3, "{runs:?}");
        let close = |a: &[(f64, f64)], b: &[(f64, f64)]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(p, q)| (p.0 - q.0).abs() < 1e-12 && (p.1 - q.1).abs() < 1e-12)
        };
        assert!(close(&runs[0], &[(0.0, 0.0), (0.5, 1.0)]), "{runs:?}");
        assert!(close(&runs[1], &[(5.0 / 3.0, 1.0), (2.0, 0.5)]), "{runs:?}");
        assert!(close(&runs[2], &[(4.0, 0.5), (5.0, 0.6)]), "{runs:?}");
        assert_eq!(angle_runs(&[0.0, 3.0, -3.0, -2.9]).len(), 2);
    }
}
