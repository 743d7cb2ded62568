//! A small 2-D plotting rasteriser: axes with ticks and labels, anti-aliased polylines,
//! markers, filled discs, colour-map images with a colour bar. Text uses the 8×8 bitmap
//! glyphs of [`super::draw_text`], so no system font is needed.
//!
//! Anti-aliasing is analytic: a pixel's coverage of a line of width w is
//! clamp(w/2 + 1/2 − d, 0, 1) for d the distance of the pixel centre from the segment, and
//! the colour is blended with that coverage (times the colour's alpha).

use image::{Rgb, RgbImage};

use super::{draw_text, text_width};

/// Colours used by the figures.
pub mod colours {
    use image::Rgb;
    /// Black.
    pub const BLACK: Rgb<u8> = Rgb([0, 0, 0]);
    /// White.
    pub const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
    /// Mid grey (frames of secondary things).
    pub const GREY: Rgb<u8> = Rgb([128, 128, 128]);
    /// Light grey (bands, grid).
    pub const LIGHT: Rgb<u8> = Rgb([215, 215, 215]);
    /// Desired path.
    pub const RED: Rgb<u8> = Rgb([215, 30, 30]);
    /// RMRC.
    pub const BLUE: Rgb<u8> = Rgb([35, 85, 205]);
    /// Posture controller.
    pub const GREEN: Rgb<u8> = Rgb([20, 150, 50]);
    /// Reachable workspace.
    pub const YELLOW: Rgb<u8> = Rgb([250, 236, 150]);
    /// q_pred.
    pub const ORANGE: Rgb<u8> = Rgb([230, 130, 0]);
}

/// An image to draw on, with an optional clip rectangle.
pub struct Canvas {
    /// The pixels.
    pub img: RgbImage,
    clip: (f64, f64, f64, f64),
}

impl Canvas {
    /// A white canvas.
    pub fn new(width: u32, height: u32) -> Self {
        Canvas {
            img: RgbImage::from_pixel(width, height, colours::WHITE),
            clip: (0.0, 0.0, width as f64, height as f64),
        }
    }

    /// Restrict drawing to the pixel rectangle [x0, x1) × [y0, y1) (`None`: whole image).
    pub fn set_clip(&mut self, rect: Option<(f64, f64, f64, f64)>) {
        let (w, h) = (self.img.width() as f64, self.img.height() as f64);
        self.clip = rect.unwrap_or((0.0, 0.0, w, h));
    }

    /// Blend `colour` into pixel (x, y) with opacity `a` ∈ [0, 1].
    pub fn blend(&mut self, x: i64, y: i64, colour: Rgb<u8>, a: f64) {
        let (cx0, cy0, cx1, cy1) = self.clip;
        let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
        if a <= 0.0 || fx < cx0 || fy < cy0 || fx >= cx1 || fy >= cy1 {
            return;
        }
        if x < 0 || y < 0 || x >= self.img.width() as i64 || y >= self.img.height() as i64 {
            return;
        }
        let a = a.min(1.0);
        let p = self.img.get_pixel_mut(x as u32, y as u32);
        for c in 0..3 {
            p.0[c] = (p.0[c] as f64 * (1.0 - a) + colour.0[c] as f64 * a).round() as u8;
        }
    }

    /// An anti-aliased segment of width `w` pixels.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), w: f64, colour: Rgb<u8>, alpha: f64) {
        let r = w / 2.0 + 1.0;
        let (x0, x1) = ((a.0.min(b.0) - r).floor(), (a.0.max(b.0) + r).ceil());
        let (y0, y1) = ((a.1.min(b.1) - r).floor(), (a.1.max(b.1) + r).ceil());
        let (x0, y0) = (x0.max(self.clip.0 - 1.0), y0.max(self.clip.1 - 1.0));
        let (x1, y1) = (x1.min(self.clip.2 + 1.0), y1.min(self.clip.3 + 1.0));
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let mut y = y0;
        while y <= y1 {
            let mut x = x0;
            while x <= x1 {
                let (px, py) = (x + 0.5, y + 0.5);
                let t = if len2 > 0.0 {
                    (((px - a.0) * dx + (py - a.1) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let d = (px - a.0 - t * dx).hypot(py - a.1 - t * dy);
                let cov = (w / 2.0 + 0.5 - d).clamp(0.0, 1.0);
                if cov > 0.0 {
                    self.blend(x as i64, y as i64, colour, cov * alpha);
                }
                x += 1.0;
            }
            y += 1.0;
        }
    }

    /// A polyline (joints drawn once per segment; use opaque colours for clean joints).
    pub fn polyline(&mut self, pts: &[(f64, f64)], w: f64, colour: Rgb<u8>) {
        for s in pts.windows(2) {
            self.line(s[0], s[1], w, colour, 1.0);
        }
    }

    /// A dashed polyline: `on` pixels drawn, `off` skipped, along the arc length.
    pub fn dashed(&mut self, pts: &[(f64, f64)], w: f64, colour: Rgb<u8>, on: f64, off: f64) {
        let mut phase = 0.0;
        for s in pts.windows(2) {
            let (a, b) = (s[0], s[1]);
            let len = (b.0 - a.0).hypot(b.1 - a.1);
            let mut t = 0.0;
            while t < len {
                let period = on + off;
                let in_on = phase % period < on;
                let rest = if in_on {
                    on - phase % period
                } else {
                    period - phase % period
                };
                let step = rest.min(len - t);
                if in_on {
                    let p = |u: f64| (a.0 + (b.0 - a.0) * u / len, a.1 + (b.1 - a.1) * u / len);
                    self.line(p(t), p(t + step), w, colour, 1.0);
                }
                t += step;
                phase += step;
            }
        }
    }

    /// A filled, anti-aliased disc.
    pub fn disc(&mut self, c: (f64, f64), radius: f64, colour: Rgb<u8>, alpha: f64) {
        let (x0, x1) = ((c.0 - radius - 1.0).floor(), (c.0 + radius + 1.0).ceil());
        let (y0, y1) = ((c.1 - radius - 1.0).floor(), (c.1 + radius + 1.0).ceil());
        for y in y0 as i64..=y1 as i64 {
            for x in x0 as i64..=x1 as i64 {
                let d = (x as f64 + 0.5 - c.0).hypot(y as f64 + 0.5 - c.1);
                let cov = (radius + 0.5 - d).clamp(0.0, 1.0);
                self.blend(x, y, colour, cov * alpha);
            }
        }
    }

    /// A circle outline of line width `w`.
    pub fn ring(&mut self, c: (f64, f64), radius: f64, w: f64, colour: Rgb<u8>) {
        let r = radius + w;
        for y in (c.1 - r - 1.0).floor() as i64..=(c.1 + r + 1.0).ceil() as i64 {
            for x in (c.0 - r - 1.0).floor() as i64..=(c.0 + r + 1.0).ceil() as i64 {
                let d = (x as f64 + 0.5 - c.0).hypot(y as f64 + 0.5 - c.1);
                let cov = (w / 2.0 + 0.5 - (d - radius).abs()).clamp(0.0, 1.0);
                self.blend(x, y, colour, cov);
            }
        }
    }

    /// A diagonal cross marker of half-size `s`.
    pub fn cross(&mut self, c: (f64, f64), s: f64, w: f64, colour: Rgb<u8>) {
        self.line((c.0 - s, c.1 - s), (c.0 + s, c.1 + s), w, colour, 1.0);
        self.line((c.0 - s, c.1 + s), (c.0 + s, c.1 - s), w, colour, 1.0);
    }

    /// Fill the pixel rectangle [x0, x1) × [y0, y1).
    pub fn fill_rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, colour: Rgb<u8>, a: f64) {
        for y in y0.round() as i64..y1.round() as i64 {
            for x in x0.round() as i64..x1.round() as i64 {
                self.blend(x, y, colour, a);
            }
        }
    }

    /// Text with its top-left corner at (x, y) (unclipped).
    pub fn text(&mut self, x: f64, y: f64, s: &str, scale: u32, colour: Rgb<u8>) {
        draw_text(
            &mut self.img,
            x.round() as i64,
            y.round() as i64,
            s,
            scale,
            colour,
        );
    }

    /// Text centred horizontally on x.
    pub fn text_centred(&mut self, x: f64, y: f64, s: &str, scale: u32, colour: Rgb<u8>) {
        let w = text_width(s, scale) as f64;
        self.text(x - w / 2.0, y, s, scale, colour);
    }

    /// Text ending at x.
    pub fn text_right(&mut self, x: f64, y: f64, s: &str, scale: u32, colour: Rgb<u8>) {
        let w = text_width(s, scale) as f64;
        self.text(x - w, y, s, scale, colour);
    }

    /// Save as PNG.
    pub fn save(&self, path: &std::path::Path) -> Result<(), String> {
        self.img
            .save_with_format(path, image::ImageFormat::Png)
            .map_err(|e| format!("cannot write PNG: {e}"))
    }
}

/// A plot area: a pixel rectangle and the data ranges it shows.
#[derive(Debug, Clone, Copy)]
pub struct Axes {
    /// Left edge in pixels.
    pub left: f64,
    /// Top edge in pixels.
    pub top: f64,
    /// Width in pixels.
    pub width: f64,
    /// Height in pixels.
    pub height: f64,
    /// Data range along x.
    pub x: (f64, f64),
    /// Data range along y.
    pub y: (f64, f64),
}

impl Axes {
    /// Pixel position of the data point (x, y) (y grows upwards).
    pub fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.left + (x - self.x.0) / (self.x.1 - self.x.0) * self.width,
            self.top + (self.y.1 - y) / (self.y.1 - self.y.0) * self.height,
        )
    }

    /// Pixels per data unit along x.
    pub fn scale_x(&self) -> f64 {
        self.width / (self.x.1 - self.x.0)
    }

    /// The clip rectangle of the plot area.
    pub fn rect(&self) -> (f64, f64, f64, f64) {
        (
            self.left,
            self.top,
            self.left + self.width,
            self.top + self.height,
        )
    }

    /// Draw frame, ticks, tick labels (`format` turns a tick value into text), title above
    /// the frame and the axis labels (x below, y above the top-left corner).
    pub fn frame(&self, c: &mut Canvas, labels: &FrameLabels<'_>) {
        c.set_clip(None);
        let (l, t, r, b) = self.rect();
        let k = colours::BLACK;
        for (p, q) in [
            ((l, t), (r, t)),
            ((r, t), (r, b)),
            ((r, b), (l, b)),
            ((l, b), (l, t)),
        ] {
            c.line(p, q, 1.0, k, 1.0);
        }
        for &v in labels.xticks {
            let (x, _) = self.px(v, self.y.0);
            c.line((x, b), (x, b + 5.0), 1.0, k, 1.0);
            c.text_centred(x, b + 8.0, &fmt_tick(v), 1, k);
        }
        for &(v, ref s) in labels.yticks {
            let (_, y) = self.px(self.x.0, v);
            c.line((l - 5.0, y), (l, y), 1.0, k, 1.0);
            c.text_right(l - 8.0, y - 4.0, s, 1, k);
        }
        if !labels.xlabel.is_empty() {
            c.text_centred((l + r) / 2.0, b + 22.0, labels.xlabel, 1, k);
        }
        if !labels.ylabel.is_empty() {
            c.text(l - 4.0, t - 12.0, labels.ylabel, 1, k);
        }
        if !labels.title.is_empty() {
            let dy = if labels.ylabel.is_empty() { 14.0 } else { 28.0 };
            c.text_centred((l + r) / 2.0, t - dy, labels.title, 1, k);
        }
    }
}

/// Labels of [`Axes::frame`].
pub struct FrameLabels<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Label under the x axis.
    pub xlabel: &'a str,
    /// Label above the y axis.
    pub ylabel: &'a str,
    /// Tick positions along x (labelled with [`fmt_tick`]).
    pub xticks: &'a [f64],
    /// Tick positions and labels along y.
    pub yticks: &'a [(f64, String)],
}

/// A tick label: at most two decimals, no trailing zeros.
pub fn fmt_tick(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// Ticks labelled with their value.
pub fn value_ticks(values: &[f64]) -> Vec<(f64, String)> {
    values.iter().map(|&v| (v, fmt_tick(v))).collect()
}

/// Ticks at −π, −π/2, 0, π/2, π.
pub fn angle_ticks() -> Vec<(f64, String)> {
    use std::f64::consts::PI;
    vec![
        (-PI, "-π".into()),
        (-PI / 2.0, "-π/2".into()),
        (0.0, "0".into()),
        (PI / 2.0, "π/2".into()),
        (PI, "π".into()),
    ]
}

/// The "jet" colour map: t = 0 dark blue, 0.5 green-yellow, 1 dark red (as in Fig. 3d).
pub fn jet(t: f64) -> Rgb<u8> {
    let t = t.clamp(0.0, 1.0);
    let ch = |c: f64| (1.5 - (4.0 * t - c).abs()).clamp(0.0, 1.0);
    Rgb([
        (255.0 * ch(3.0)).round() as u8,
        (255.0 * ch(2.0)).round() as u8,
        (255.0 * ch(1.0)).round() as u8,
    ])
}

/// Fill the plot area with `f` colour coded by [`jet`] over [vmin, vmax]; pixels where `f`
/// is `None` are left as they are. `f` is evaluated once per pixel centre.
pub fn colour_map(
    c: &mut Canvas,
    ax: &Axes,
    vmin: f64,
    vmax: f64,
    mut f: impl FnMut(f64, f64) -> Option<f64>,
) {
    c.set_clip(Some(ax.rect()));
    for py in ax.top.round() as i64..(ax.top + ax.height).round() as i64 {
        for px in ax.left.round() as i64..(ax.left + ax.width).round() as i64 {
            let x = ax.x.0 + (px as f64 + 0.5 - ax.left) / ax.width * (ax.x.1 - ax.x.0);
            let y = ax.y.1 - (py as f64 + 0.5 - ax.top) / ax.height * (ax.y.1 - ax.y.0);
            if let Some(v) = f(x, y) {
                c.blend(px, py, jet((v - vmin) / (vmax - vmin)), 1.0);
            }
        }
    }
    c.set_clip(None);
}

/// A vertical colour bar at pixel rectangle (left, top, width, height) for [vmin, vmax],
/// with labelled ticks on its right.
pub fn colour_bar(
    c: &mut Canvas,
    rect: (f64, f64, f64, f64),
    vmin: f64,
    vmax: f64,
    ticks: &[(f64, String)],
    label: &str,
) {
    let (l, t, w, h) = rect;
    for py in t.round() as i64..(t + h).round() as i64 {
        let s = 1.0 - (py as f64 + 0.5 - t) / h;
        for px in l.round() as i64..(l + w).round() as i64 {
            c.blend(px, py, jet(s), 1.0);
        }
    }
    let k = colours::BLACK;
    for (p, q) in [
        ((l, t), (l + w, t)),
        ((l + w, t), (l + w, t + h)),
        ((l + w, t + h), (l, t + h)),
        ((l, t + h), (l, t)),
    ] {
        c.line(p, q, 1.0, k, 1.0);
    }
    for (v, s) in ticks {
        let y = t + (vmax - v) / (vmax - vmin) * h;
        c.line((l + w, y), (l + w + 4.0, y), 1.0, k, 1.0);
        c.text(l + w + 7.0, y - 4.0, s, 1, k);
    }
    c.text_centred(l + w / 2.0, t - 14.0, label, 1, k);
}

/// A legend: one line sample and label per entry, stacked from (x, y).
pub fn legend(c: &mut Canvas, x: f64, y: f64, entries: &[(Rgb<u8>, &str)]) {
    let wmax = entries
        .iter()
        .map(|(_, s)| text_width(s, 1))
        .max()
        .unwrap_or(0) as f64;
    let h = entries.len() as f64 * 14.0 + 6.0;
    c.fill_rect(x, y, x + wmax + 38.0, y + h, colours::WHITE, 0.85);
    for (i, (col, s)) in entries.iter().enumerate() {
        let yy = y + 10.0 + 14.0 * i as f64;
        c.line((x + 5.0, yy), (x + 25.0, yy), 2.5, *col, 1.0);
        c.text(x + 31.0, yy - 4.0, s, 1, colours::BLACK);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_anti_aliased_and_clipped() {
        let mut c = Canvas::new(40, 40);
        c.line((5.0, 5.3), (35.0, 20.0), 2.0, colours::BLACK, 1.0);
        let greys = c
            .img
            .pixels()
            .filter(|p| p.0[0] > 0 && p.0[0] < 255)
            .count();
        assert!(greys > 10, "no partial coverage: {greys}");
        let mut c = Canvas::new(40, 40);
        c.set_clip(Some((0.0, 0.0, 20.0, 40.0)));
        c.line((0.0, 10.0), (40.0, 10.0), 3.0, colours::BLACK, 1.0);
        assert_eq!(c.img.get_pixel(30, 10).0, [255, 255, 255]);
        assert_eq!(c.img.get_pixel(10, 10).0, [0, 0, 0]);
    }

    #[test]
    fn jet_ends_are_dark_blue_and_dark_red() {
        let (lo, hi) = (jet(0.0), jet(1.0));
        assert!(lo.0[2] > 100 && lo.0[0] == 0 && lo.0[1] == 0, "{lo:?}");
        assert!(hi.0[0] > 100 && hi.0[1] == 0 && hi.0[2] == 0, "{hi:?}");
        assert_eq!(fmt_tick(0.50), "0.5");
        assert_eq!(fmt_tick(-0.0), "0");
    }

    #[test]
    fn axes_map_data_corners_to_the_frame() {
        let ax = Axes {
            left: 10.0,
            top: 20.0,
            width: 100.0,
            height: 50.0,
            x: (-1.0, 1.0),
            y: (0.0, 1.0),
        };
        assert_eq!(ax.px(-1.0, 1.0), (10.0, 20.0));
        assert_eq!(ax.px(1.0, 0.0), (110.0, 70.0));
    }
}
