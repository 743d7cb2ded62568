//! Figure 6 of the paper on generated data: colouring a black disc on white from a few hue
//! hints, with the uniform metric (bleeds across the edge) and the edge metric (does not).

use image::{Rgb, RgbImage};

use crate::commands::colorize::{colorize, render, Gray, MetricKind, ValueMode};
use crate::commands::CliError;
use crate::hue::{
    hsv_to_rgb, hue_distance, HueSample, DEFAULT_EDGE_BLUR, DEFAULT_EDGE_GAIN, DEFAULT_WEIGHT,
};
use crate::render::text;

/// Image side in pixels.
pub const SIZE: usize = 96;
/// Disc centre and radius.
const CENTRE: (f64, f64) = (48.0, 48.0);
const RADIUS: f64 = 28.0;
/// Hue inside (red) and outside (blue), in turns.
pub const HUE_IN: f64 = 0.0;
pub const HUE_OUT: f64 = 0.62;

fn inside(x: usize, y: usize) -> bool {
    let (dx, dy) = (x as f64 - CENTRE.0, y as f64 - CENTRE.1);
    dx * dx + dy * dy <= RADIUS * RADIUS
}

/// The black disc on white (grey values in [0, 1]).
pub fn disc() -> Gray {
    Gray {
        width: SIZE,
        height: SIZE,
        values: (0..SIZE * SIZE)
            .map(|k| if inside(k % SIZE, k / SIZE) { 0.0 } else { 1.0 })
            .collect(),
    }
}

/// One hint inside the disc near its left edge, five outside.
pub fn hints() -> Vec<HueSample> {
    let h = HueSample::pure;
    vec![
        h(30.0, 48.0, HUE_IN),
        h(90.0, 48.0, HUE_OUT),
        h(6.0, 6.0, HUE_OUT),
        h(90.0, 6.0, HUE_OUT),
        h(6.0, 90.0, HUE_OUT),
        h(90.0, 90.0, HUE_OUT),
    ]
}

/// Mean hue error (turns) inside and outside the disc against red inside / blue outside.
pub fn hue_errors(hue: &[f64]) -> (f64, f64) {
    let (mut e_in, mut n_in, mut e_out, mut n_out) = (0.0, 0, 0.0, 0);
    for (k, &h) in hue.iter().enumerate() {
        if inside(k % SIZE, k / SIZE) {
            e_in += hue_distance(h, HUE_IN);
            n_in += 1;
        } else {
            e_out += hue_distance(h, HUE_OUT);
            n_out += 1;
        }
    }
    (e_in / n_in as f64, e_out / n_out as f64)
}

/// Result of the figure: hue per pixel for both metrics.
pub struct Figure6 {
    pub uniform: Vec<f64>,
    pub edges: Vec<f64>,
}

/// Solve both problems.
pub fn compute() -> Result<Figure6, CliError> {
    let (gray, hints) = (disc(), hints());
    let (g, b, c) = (DEFAULT_EDGE_GAIN, DEFAULT_EDGE_BLUR, DEFAULT_WEIGHT);
    Ok(Figure6 {
        uniform: colorize(&gray, &hints, MetricKind::Uniform, 0.0, 0.0, c)?,
        edges: colorize(&gray, &hints, MetricKind::Edges, g, b, c)?,
    })
}

/// Panels (a) image, (b) hints, (c) uniform, (d) metric Ω, (e) edge metric, scaled ×2.
pub fn draw(fig: &Figure6) -> RgbImage {
    let gray = disc();
    let n = SIZE as u32;
    let (scale, pad, label) = (2u32, 8u32, 20u32);
    let panel = n * scale;
    let mut out = RgbImage::from_pixel(
        5 * panel + 6 * pad,
        panel + 2 * pad + label,
        Rgb([255, 255, 255]),
    );
    let mut hint_img = RgbImage::from_pixel(n, n, Rgb([255, 255, 255]));
    for (x, y, p) in hint_img.enumerate_pixels_mut() {
        if gray.values[(x + n * y) as usize] < 0.5 {
            *p = Rgb([200, 200, 200]);
        }
    }
    for h in hints() {
        let (r, g, b) = hsv_to_rgb(h.hue, 1.0, 1.0);
        let c = Rgb([(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]);
        for dy in -2i64..=2 {
            for dx in -2i64..=2 {
                let (x, y) = (h.x as i64 + dx, h.y as i64 + dy);
                if (0..n as i64).contains(&x) && (0..n as i64).contains(&y) {
                    hint_img.put_pixel(x as u32, y as u32, c);
                }
            }
        }
    }
    let omega = eells::Metric::from_gradients(
        SIZE,
        SIZE,
        &[&gray.values],
        DEFAULT_EDGE_GAIN,
        DEFAULT_EDGE_BLUR,
    )
    .expect("valid metric");
    let max = omega.values().iter().cloned().fold(1.0, f64::max).ln();
    let mut omega_img = RgbImage::new(n, n);
    for (k, p) in omega_img.pixels_mut().enumerate() {
        let t = 1.0 - omega.values()[k].ln() / max;
        let v = (255.0 * t) as u8;
        *p = Rgb([v, v, v]);
    }
    let mut disc_img = RgbImage::new(n, n);
    for (k, p) in disc_img.pixels_mut().enumerate() {
        let v = (255.0 * gray.values[k]) as u8;
        *p = Rgb([v, v, v]);
    }
    let panels = [
        ("(a) image", disc_img),
        ("(b) hints", hint_img),
        (
            "(c) uniform",
            render(&gray, &fig.uniform, None, ValueMode::One),
        ),
        ("(d) log metric", omega_img),
        (
            "(e) edge metric",
            render(&gray, &fig.edges, None, ValueMode::One),
        ),
    ];
    for (i, (name, img)) in panels.iter().enumerate() {
        let x0 = pad + i as u32 * (panel + pad);
        for y in 0..panel {
            for x in 0..panel {
                out.put_pixel(x0 + x, pad + y, *img.get_pixel(x / scale, y / scale));
            }
        }
        let (x, y) = (f64::from(x0), f64::from(pad + panel + 3));
        text::draw(&mut out, x, y, name, 14.0, Rgb([0, 0, 0]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The uniform metric bleeds blue into the disc; the edge metric keeps both regions.
    #[test]
    fn edge_metric_does_not_bleed_across_the_disc_edge() {
        let fig = compute().unwrap();
        let (u_in, u_out) = hue_errors(&fig.uniform);
        let (e_in, e_out) = hue_errors(&fig.edges);
        eprintln!(
            "mean hue error in degrees: uniform inside {:.1} outside {:.1}; edges inside {:.1} outside {:.1}",
            360.0 * u_in,
            360.0 * u_out,
            360.0 * e_in,
            360.0 * e_out
        );
        assert!(e_in < 0.25 * u_in, "inside: edges {e_in}, uniform {u_in}");
        assert!(e_out <= u_out, "outside: edges {e_out}, uniform {u_out}");
        assert!(360.0 * e_in < 10.0 && 360.0 * e_out < 10.0);
    }
}
