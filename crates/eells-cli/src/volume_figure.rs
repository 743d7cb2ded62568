//! The demo's volume figure: a direction field in a box, [0, 1]³ → S² through 300 scattered
//! directions (`eells_apps::datasets::problems::volume_directions`), shown as three slices
//! x₂ = 0.2, 0.5, 0.8 with each direction d colour-coded as RGB = (d + 1) / 2, the data within
//! half a slice spacing drawn as dots in their own colour inside a black ring.

use eells::solver::{LinearSolver, MultigridOptions};
use eells::{SolverOptions, Spline};
use eells_apps::datasets::problems;
use image::{Rgb, RgbImage};

use crate::commands::CliError;

/// Heights x₂ of the slices.
pub const SLICES: [f64; 3] = [0.2, 0.5, 0.8];

/// Side of a slice's panel in pixels, and the gap between panels.
const PANEL: u32 = 240;
const GAP: u32 = 8;

/// A fitted volume and its data.
pub struct VolumeFit {
    pub spline: Spline,
    pub data: Vec<eells::Sample>,
}

/// Fit the field on n³ nodes through `data` directions, on the multigrid path (a box's direct
/// factorisation grows as N², the multigrid cycle linearly).
pub fn compute(n: usize, data: usize) -> Result<VolumeFit, CliError> {
    let mut options = SolverOptions::default();
    options.advanced.linear_solver = LinearSolver::Multigrid(MultigridOptions::default());
    let problem = problems::volume_directions(n, data).options(options);
    let data = problems::volume_direction_samples(data);
    Ok(VolumeFit {
        spline: problem.fit()?,
        data,
    })
}

/// The colour of a unit direction d: (d + 1) / 2 per channel.
pub fn colour(d: &[f64]) -> Rgb<u8> {
    Rgb(std::array::from_fn(|i| {
        (127.5 * (d[i] + 1.0)).round().clamp(0.0, 255.0) as u8
    }))
}

/// The three slices side by side (x₀ to the right, x₁ up), the spline evaluated at every
/// pixel centre by its C² evaluator.
pub fn draw(fit: &VolumeFit) -> Result<RgbImage, CliError> {
    let width = 3 * PANEL + 2 * GAP;
    let mut img = RgbImage::from_pixel(width, PANEL, Rgb([255, 255, 255]));
    let half_gap = 0.5 * (SLICES[1] - SLICES[0]);
    for (k, &z) in SLICES.iter().enumerate() {
        let left = k as u32 * (PANEL + GAP);
        for py in 0..PANEL {
            for px in 0..PANEL {
                let x = [pixel_coordinate(px), pixel_coordinate(PANEL - 1 - py), z];
                let d = fit.spline.eval(&x)?;
                img.put_pixel(left + px, py, colour(&d));
            }
        }
        for s in fit.data.iter().filter(|s| (s.x[2] - z).abs() < half_gap) {
            let cx = s.x[0] * PANEL as f64;
            let cy = (1.0 - s.x[1]) * PANEL as f64;
            dot(&mut img, left, cx, cy, colour(&s.y));
        }
    }
    Ok(img)
}

/// The coordinate in [0, 1] of pixel `p`'s centre.
fn pixel_coordinate(p: u32) -> f64 {
    (p as f64 + 0.5) / PANEL as f64
}

/// A dot of `fill` with a black ring at (cx, cy) in the panel starting at column `left`.
fn dot(img: &mut RgbImage, left: u32, cx: f64, cy: f64, fill: Rgb<u8>) {
    let (inner, outer) = (3.0, 4.5);
    let lo = |c: f64| (c - outer).floor().max(0.0) as u32;
    let hi = |c: f64| ((c + outer).ceil() as u32).min(PANEL - 1);
    for y in lo(cy)..=hi(cy) {
        for x in lo(cx)..=hi(cx) {
            let r = ((x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2)).sqrt();
            if r <= inner {
                img.put_pixel(left + x, y, fill);
            } else if r <= outer {
                img.put_pixel(left + x, y, Rgb([0, 0, 0]));
            }
        }
    }
}

/// The mean angle in degrees between the spline and the field the data were drawn from
/// (`volume_direction`), over the pixel centres of the three slices' panels, every 8th pixel.
pub fn mean_error_degrees(fit: &VolumeFit) -> Result<f64, CliError> {
    let (mut sum, mut count) = (0.0, 0usize);
    for &z in &SLICES {
        for py in (0..PANEL).step_by(8) {
            for px in (0..PANEL).step_by(8) {
                let x = [pixel_coordinate(px), pixel_coordinate(py), z];
                let d = fit.spline.eval(&x)?;
                let t = problems::volume_direction(x);
                let cos: f64 = d.iter().zip(t).map(|(a, b)| a * b).sum();
                sum += cos.clamp(-1.0, 1.0).acos().to_degrees();
                count += 1;
            }
        }
    }
    Ok(sum / count as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A coarse fit (8³ nodes, 60 data) already follows the smooth field to a few degrees on
    /// average (the field turns by about 100° across the box, so a wrong or unconverged fit is
    /// tens of degrees off); the picture has three panels whose pixels are unit directions'
    /// colours, and the data dots carry the data's colours.
    #[test]
    fn slices_show_the_field_and_the_data() {
        let fit = compute(8, 60).unwrap();
        assert!(fit.spline.report().converged());
        let error = mean_error_degrees(&fit).unwrap();
        assert!(error < 5.0, "{error}");
        let img = draw(&fit).unwrap();
        assert_eq!(img.dimensions(), (3 * PANEL + 2 * GAP, PANEL));
        // a pixel decodes to a direction of norm 1 up to the 8-bit quantisation
        let p = img.get_pixel(PANEL / 2, PANEL / 3).0;
        let norm = p
            .iter()
            .map(|&c| (c as f64 / 127.5 - 1.0).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!((norm - 1.0).abs() < 0.02, "{norm}");
        let s = fit
            .data
            .iter()
            .find(|s| (s.x[2] - SLICES[1]).abs() < 0.1)
            .expect("a datum near the middle slice");
        let (cx, cy) = (s.x[0] * PANEL as f64, (1.0 - s.x[1]) * PANEL as f64);
        let (x, y) = (
            (PANEL + GAP) + cx.floor() as u32,
            (cy.floor() as u32).min(PANEL - 1),
        );
        assert_eq!(*img.get_pixel(x, y), colour(&s.y));
    }
}
