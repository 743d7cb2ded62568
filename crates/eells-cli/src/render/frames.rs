//! A rotation motion as a strip of frames of a rotating asymmetric body (a flat box with
//! three coloured axes of different lengths: x red, y green, z blue) in orthographic
//! projection, above a plot of the angular speed |ω|(t) of several methods.

use std::io::Cursor;

use eells_apps::rotations::{Frame, Rotation3, RotationPath, Vector3};
use image::{ImageFormat, Rgb, RgbImage};

use super::plot::{disc, line, line_plot, Series};
use super::sphere::SphereView;
use super::{draw_text, text_width};

const INK: Rgb<u8> = Rgb([30, 30, 40]);
const AXES: [(Rgb<u8>, f64); 3] = [
    (Rgb([215, 40, 35]), 1.0),
    (Rgb([30, 150, 50]), 0.65),
    (Rgb([40, 70, 210]), 0.42),
];
const SERIES: [Rgb<u8>; 3] = [Rgb([25, 55, 160]), Rgb([225, 110, 20]), Rgb([150, 40, 160])];

/// Encode an image as PNG bytes.
pub fn png_bytes(img: &RgbImage) -> Result<Vec<u8>, String> {
    let mut buf = Cursor::new(Vec::new());
    img.write_to(&mut buf, ImageFormat::Png)
        .map_err(|e| format!("cannot encode PNG: {e}"))?;
    Ok(buf.into_inner())
}

/// Draw the body rotated by `r` centred at `c` with scale `s` (pixels per unit).
pub fn draw_body(img: &mut RgbImage, r: &Rotation3<f64>, c: (f64, f64), s: f64, view: &SphereView) {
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
        line(img, a, b, 1.2, Rgb([g, g, g + 10]));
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
        line(img, (o.0, o.1), tip, 3.0, col);
        disc(img, tip, 3.5, col);
    }
    disc(img, (o.0, o.1), 2.5, INK);
}

/// The figure: `frames` snapshots of the first path over `range`, then the angular speed of
/// every path over `range` with the key times dashed. Returns PNG bytes.
pub fn motion_figure(
    paths: &[(&str, RotationPath)],
    key_times: &[f64],
    range: (f64, f64),
    closed: bool,
) -> Result<Vec<u8>, String> {
    let (cols, rows) = (8usize, 2usize);
    let cell = 150i64;
    let width = cols as i64 * cell;
    let strip = 40 + rows as i64 * (cell + 16);
    let plot_h = 360i64;
    let mut img = RgbImage::from_pixel(width as u32, (strip + plot_h) as u32, Rgb([255, 255, 255]));
    let view = SphereView {
        azimuth_deg: 35.0,
        elevation_deg: 25.0,
    };
    let (name, first) = &paths[0];
    let title = format!(
        "{}, {name}: body axes x red, y green, z blue",
        if closed {
            "closed S^1 -> SO(3)"
        } else {
            "open motion"
        }
    );
    let tw = i64::from(text_width(&title, 2));
    draw_text(&mut img, (width - tw) / 2, 12, &title, 2, INK);
    let n = cols * rows;
    let (lo, hi) = range;
    for k in 0..n {
        let t = if closed {
            lo + (hi - lo) * k as f64 / n as f64
        } else {
            lo + (hi - lo) * k as f64 / (n - 1) as f64
        };
        let (cx, cy) = (
            (k % cols) as i64 * cell,
            40 + (k / cols) as i64 * (cell + 16),
        );
        let is_key = key_times
            .iter()
            .any(|&s| (s - t).abs() < 1e-9 * (hi - lo).max(1.0));
        let label = format!("t={t:.3}{}", if is_key { " key" } else { "" });
        let lw = i64::from(text_width(&label, 1));
        draw_text(
            &mut img,
            cx + (cell - lw) / 2,
            cy + cell + 2,
            &label,
            1,
            INK,
        );
        let r = first.rotation(t);
        draw_body(
            &mut img,
            &r,
            ((cx + cell / 2) as f64, (cy + cell / 2) as f64),
            0.42 * cell as f64,
            &view,
        );
    }
    let samples = 600;
    let series: Vec<Series> = paths
        .iter()
        .enumerate()
        .map(|(i, (label, p))| Series {
            label: label.to_string(),
            color: SERIES[i % SERIES.len()],
            points: p
                .sample(lo, hi, samples, Frame::World)
                .iter()
                .map(|s| (s.t, s.angular_velocity.norm()))
                .collect(),
        })
        .collect();
    line_plot(
        &mut img,
        (0, strip, width, plot_h),
        (lo, hi),
        &series,
        key_times,
        "angular speed |w|(t), keys dashed",
        "t",
        "rad per unit t",
    );
    png_bytes(&img)
}
