//! Line plots and anti-aliased primitives (lines, discs) on an [`RgbImage`].

use image::{Rgb, RgbImage};

use super::{draw_text, text_width};

/// Blend `color` into pixel (x, y) with opacity `a` ∈ [0, 1] (clipped outside the image).
pub fn blend(img: &mut RgbImage, x: i64, y: i64, color: Rgb<u8>, a: f64) {
    if x < 0 || y < 0 || x >= i64::from(img.width()) || y >= i64::from(img.height()) || a <= 0.0 {
        return;
    }
    let a = a.min(1.0);
    let p = img.get_pixel_mut(x as u32, y as u32);
    for c in 0..3 {
        p.0[c] = (f64::from(p.0[c]) * (1.0 - a) + f64::from(color.0[c]) * a).round() as u8;
    }
}

/// A segment of width `width` pixels from a to b, anti-aliased by distance.
pub fn line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), width: f64, color: Rgb<u8>) {
    if ![a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite()) {
        return;
    }
    let r = width / 2.0 + 1.0;
    let (x0, x1) = ((a.0.min(b.0) - r).floor(), (a.0.max(b.0) + r).ceil());
    let (y0, y1) = ((a.1.min(b.1) - r).floor(), (a.1.max(b.1) + r).ceil());
    let (w, h) = (f64::from(img.width()), f64::from(img.height()));
    let (x0, x1, y0, y1) = (x0.max(0.0), x1.min(w), y0.max(0.0), y1.min(h));
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let mut y = y0;
    while y < y1 {
        let mut x = x0;
        while x < x1 {
            let (px, py) = (x + 0.5, y + 0.5);
            let s = if len2 > 0.0 {
                (((px - a.0) * dx + (py - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (qx, qy) = (a.0 + s * dx - px, a.1 + s * dy - py);
            let d = (qx * qx + qy * qy).sqrt();
            blend(img, x as i64, y as i64, color, width / 2.0 + 0.5 - d);
            x += 1.0;
        }
        y += 1.0;
    }
}

/// A filled disc of radius r.
pub fn disc(img: &mut RgbImage, c: (f64, f64), r: f64, color: Rgb<u8>) {
    line(img, c, c, 2.0 * r, color);
}

/// A polyline.
pub fn polyline(img: &mut RgbImage, pts: &[(f64, f64)], width: f64, color: Rgb<u8>) {
    for w in pts.windows(2) {
        line(img, w[0], w[1], width, color);
    }
}

/// One curve of a plot.
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub color: Rgb<u8>,
    pub points: Vec<(f64, f64)>,
}

/// A "nice" tick step near range/5.
fn nice_step(range: f64) -> f64 {
    let raw = (range / 5.0).max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.0 {
        2.0
    } else if m < 7.0 {
        5.0
    } else {
        10.0
    }
}

fn fmt_tick(v: f64, step: f64) -> String {
    let digits = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.digits$}")
}

/// Draw a line plot into the rectangle (x, y, w, h) of `img`: axes with ticks, the series,
/// dashed vertical lines at `marks` (e.g. key times), a title and a legend (top right).
#[allow(clippy::too_many_arguments)]
pub fn line_plot(
    img: &mut RgbImage,
    rect: (i64, i64, i64, i64),
    x_range: (f64, f64),
    series: &[Series],
    marks: &[f64],
    title: &str,
    x_label: &str,
    y_label: &str,
) {
    let ink = Rgb([30, 30, 40]);
    let grid = Rgb([215, 218, 225]);
    let (x, y, w, h) = rect;
    let (left, right, top, bottom) = (x + 70, x + w - 20, y + 34, y + h - 46);
    let ymax = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-9);
    let step = nice_step(ymax * 1.05);
    let ytop = (ymax * 1.05 / step).ceil() * step;
    let (x0, x1) = x_range;
    let px = |t: f64| left as f64 + (t - x0) / (x1 - x0) * (right - left) as f64;
    let py = |v: f64| bottom as f64 - v / ytop * (bottom - top) as f64;
    // grid and y ticks
    let mut v = 0.0;
    while v <= ytop + 1e-9 * step {
        line(img, (left as f64, py(v)), (right as f64, py(v)), 1.0, grid);
        let label = fmt_tick(v, step);
        draw_text(
            img,
            left - 8 - i64::from(text_width(&label, 1)),
            py(v) as i64 - 4,
            &label,
            1,
            ink,
        );
        v += step;
    }
    let xstep = nice_step(x1 - x0);
    let mut t = (x0 / xstep).ceil() * xstep;
    while t <= x1 + 1e-9 * xstep {
        line(
            img,
            (px(t), bottom as f64),
            (px(t), bottom as f64 + 5.0),
            1.0,
            ink,
        );
        let label = fmt_tick(t, xstep);
        let tw = i64::from(text_width(&label, 1));
        draw_text(img, px(t) as i64 - tw / 2, bottom + 9, &label, 1, ink);
        t += xstep;
    }
    // key marks, dashed
    for &m in marks {
        let mut yy = top as f64;
        while yy < bottom as f64 {
            line(
                img,
                (px(m), yy),
                (px(m), (yy + 4.0).min(bottom as f64)),
                1.0,
                Rgb([150, 150, 160]),
            );
            yy += 8.0;
        }
    }
    // axes
    line(
        img,
        (left as f64, top as f64),
        (left as f64, bottom as f64),
        1.5,
        ink,
    );
    line(
        img,
        (left as f64, bottom as f64),
        (right as f64, bottom as f64),
        1.5,
        ink,
    );
    for s in series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|&(t, v)| (px(t), py(v.min(ytop))))
            .collect();
        polyline(img, &pts, 2.0, s.color);
    }
    let tw = i64::from(text_width(title, 2));
    draw_text(img, x + (w - tw) / 2, y + 8, title, 2, ink);
    let xw = i64::from(text_width(x_label, 1));
    draw_text(
        img,
        (left + right) / 2 - xw / 2,
        bottom + 26,
        x_label,
        1,
        ink,
    );
    draw_text(img, x + 6, top - 14, y_label, 1, ink);
    // legend
    let mut ly = top + 8;
    for s in series {
        let lw = i64::from(text_width(&s.label, 1));
        let lx = right - lw - 10;
        line(
            img,
            ((lx - 34) as f64, (ly + 4) as f64),
            ((lx - 8) as f64, (ly + 4) as f64),
            3.0,
            s.color,
        );
        draw_text(img, lx, ly, &s.label, 1, ink);
        ly += 16;
    }
}
