//! A rotation motion as a strip of frames of a rotating asymmetric body (a flat box with
//! three coloured axes of different lengths: x red, y green, z blue) in orthographic
//! projection, above a plot of the angular speed |ω|(t) of several methods.

use eells_apps::rotations::{Frame, Rotation3, RotationPath, Vector3};
use image::{Rgb, RgbImage};
use plotters::prelude::*;

use super::canvas::{Area, AreaError, Canvas};
use super::coverage::Mask;
use super::palette::{self, font, CAPTION_PX, LABEL_PX, TITLE_PX};
use super::sphere::SphereView;
use super::text;
use super::ticks::fmt_tick;

const INK: Rgb<u8> = Rgb([30, 30, 40]);
const AXES: [(Rgb<u8>, f64); 3] = [
    (Rgb([215, 40, 35]), 1.0),
    (Rgb([30, 150, 50]), 0.65),
    (Rgb([40, 70, 210]), 0.42),
];
const SERIES: [RGBColor; 3] = [
    RGBColor(25, 55, 160),
    RGBColor(225, 110, 20),
    RGBColor(150, 40, 160),
];

/// Draw the body rotated by `r` centred at `c` with scale `s` (pixels per unit).
pub fn draw_body(
    img: &mut RgbImage,
    mask: &mut Mask,
    r: &Rotation3<f64>,
    c: (f64, f64),
    s: f64,
    view: &SphereView,
) {
    let [right, up, toward] = view.frame();
    let proj = |p: Vector3<f64>| -> (f64, f64, f64) {
        let w = r * p;
        (
            c.0 + s * w.dot(&right),
            c.1 - s * w.dot(&up),
            w.dot(&toward),
        )
    };
    // the box [-0.25, 0.75] × [-0.2, 0.2] × [-0.08, 0.08]: asymmetric along x
    let (bx, by, bz) = ([-0.25, 0.75], [-0.2, 0.2], [-0.08, 0.08]);
    let corner = |i: usize| Vector3::new(bx[i & 1], by[(i >> 1) & 1], bz[(i >> 2) & 1]);
    type Edge = (f64, (f64, f64), (f64, f64));
    let mut edges: Vec<Edge> = Vec::new();
    for i in 0..8 {
        for bit in [1, 2, 4] {
            if i & bit == 0 {
                let (a, b) = (proj(corner(i)), proj(corner(i | bit)));
                edges.push((a.2 + b.2, (a.0, a.1), (b.0, b.1)));
            }
        }
    }
    // axes drawn far to near, the box edges before them, faded by depth
    edges.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (d, a, b) in edges {
        let g = if d < 0.0 { 185 } else { 120 };
        mask.segment(a, b, 0.6);
        mask.composite(img, Rgb([g, g, g + 10]), 1.0);
    }
    let o = proj(Vector3::zeros());
    let mut axes: Vec<(f64, (f64, f64), Rgb<u8>)> = (0..3)
        .map(|a| {
            let mut e = Vector3::zeros();
            e[a] = AXES[a].1;
            let p = proj(e);
            (p.2, (p.0, p.1), AXES[a].0)
        })
        .collect();
    axes.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, tip, col) in axes {
        mask.segment((o.0, o.1), tip, 1.5);
        mask.disc(tip, 3.5);
        mask.composite(img, col, 1.0);
    }
    mask.disc((o.0, o.1), 2.5);
    mask.composite(img, INK, 1.0);
}

/// Width of a frame cell of the strip, in pixels.
const CELL: u32 = 150;
/// Frames per row and rows of the strip.
const COLS: u32 = 8;
const ROWS: u32 = 2;
/// Height of the title band, of a frame's label and of the plot.
const TITLE_BAND: u32 = 44;
const LABEL_BAND: u32 = 18;
const PLOT_HEIGHT: u32 = 380;

/// The figure: `COLS·ROWS` snapshots of the first path over `range`, then the angular speed
/// of every path over `range` with the key times dashed.
pub fn motion_figure(
    paths: &[(&str, RotationPath)],
    key_times: &[f64],
    range: (f64, f64),
    closed: bool,
) -> RgbImage {
    let width = COLS * CELL;
    let strip = TITLE_BAND + ROWS * (CELL + LABEL_BAND);
    let mut img = RgbImage::from_pixel(width, strip + PLOT_HEIGHT, Rgb([255, 255, 255]));
    let (name, first) = &paths[0];
    let title = format!(
        "{}, {name}: body axes x red, y green, z blue",
        if closed {
            "closed motion S¹ → SO(3)"
        } else {
            "open motion"
        }
    );
    let w = f64::from(width);
    text::draw_centred(&mut img, w / 2.0, 10.0, &title, TITLE_PX as f32, INK);
    frame_strip(&mut img, first, key_times, range, closed);
    let series: Vec<(&str, Vec<(f64, f64)>)> = paths
        .iter()
        .map(|(label, p)| {
            let points = p
                .sample(range.0, range.1, 600, Frame::World)
                .expect("a finite range")
                .iter()
                .map(|s| (s.t, s.angular_velocity.norm()))
                .collect();
            (*label, points)
        })
        .collect();
    let root = Canvas::area(&mut img);
    let (_, plot) = root.split_vertically(strip);
    speed_plot(&plot, &series, key_times, range).expect("drawing into memory cannot fail");
    drop(root);
    img
}

/// The snapshots of `path`, each labelled with its time (and "key" at a key time).
fn frame_strip(
    img: &mut RgbImage,
    path: &RotationPath,
    key_times: &[f64],
    (lo, hi): (f64, f64),
    closed: bool,
) {
    let view = SphereView {
        azimuth_deg: 35.0,
        elevation_deg: 25.0,
    };
    let mut mask = Mask::new(img.width(), img.height());
    let n = COLS * ROWS;
    let cell = f64::from(CELL);
    for k in 0..n {
        let t = if closed {
            lo + (hi - lo) * f64::from(k) / f64::from(n)
        } else {
            lo + (hi - lo) * f64::from(k) / f64::from(n - 1)
        };
        let x0 = f64::from(k % COLS) * cell;
        let y0 = f64::from(TITLE_BAND + (k / COLS) * (CELL + LABEL_BAND));
        let is_key = key_times
            .iter()
            .any(|&s| (s - t).abs() < 1e-9 * (hi - lo).max(1.0));
        let label = format!("t = {t:.3}{}", if is_key { " (key)" } else { "" });
        text::draw_centred(
            img,
            x0 + cell / 2.0,
            y0 + cell,
            &label,
            LABEL_PX as f32,
            INK,
        );
        let centre = (x0 + cell / 2.0, y0 + cell / 2.0);
        draw_body(
            img,
            &mut mask,
            &path.rotation(t).expect("a finite time"),
            centre,
            0.42 * cell,
            &view,
        );
    }
}

/// The angular speed of every series over `range`, key times dashed, legend top right.
fn speed_plot(
    area: &Area<'_>,
    series: &[(&str, Vec<(f64, f64)>)],
    key_times: &[f64],
    (lo, hi): (f64, f64),
) -> Result<(), AreaError> {
    let ymax = series
        .iter()
        .flat_map(|(_, s)| s.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-9);
    let ytop = 1.05 * ymax;
    let mut chart = ChartBuilder::on(area)
        .caption(
            "angular speed |ω|(t); key times dashed",
            font(CAPTION_PX, palette::INK),
        )
        .margin_top(12)
        .margin_left(16)
        .margin_right(24)
        .margin_bottom(8)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(lo..hi, 0.0..ytop)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(11)
        .y_labels(6)
        .x_label_formatter(&|v| fmt_tick(*v))
        .y_label_formatter(&|v| fmt_tick(*v))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(215, 218, 225))
        .axis_style(palette::INK.stroke_width(1))
        .label_style(font(LABEL_PX, palette::INK))
        .axis_desc_style(font(LABEL_PX + 1.0, palette::INK))
        .x_desc("t")
        .y_desc("|ω| (rad per unit t)")
        .draw()?;
    for &m in key_times {
        chart.draw_series(DashedLineSeries::new(
            [(m, 0.0), (m, ytop)],
            4,
            4,
            RGBColor(150, 150, 160).stroke_width(1),
        ))?;
    }
    for (i, (label, points)) in series.iter().enumerate() {
        let colour = SERIES[i % SERIES.len()];
        let clipped = points.iter().map(|&(t, v)| (t, v.min(ytop)));
        chart
            .draw_series(LineSeries::new(clipped, colour.stroke_width(2)))?
            .label(*label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 26, y)], colour.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(palette::WHITE.mix(0.85))
        .border_style(palette::GREY)
        .label_font(font(LABEL_PX, palette::INK))
        .draw()?;
    Ok(())
}
