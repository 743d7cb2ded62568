//! Orthographic pictures of curves and points on the unit sphere S², in the
//! style of Fig. 2 of Steinke, Hein & Schölkopf (2008), "Manifold-valued
//! thin-plate splines": a Lambert-shaded sphere with a faint graticule, the
//! spline curve, green data points y_i, red fitted values Ψ(x_i) and small
//! yellow equally spaced samples.
//!
//! Everything on the far hemisphere is drawn first, faded (and the curve
//! dashed), so the viewer sees what is behind; the rim and the near side are
//! drawn on top. Lines and dots are anti-aliased by exact pixel coverage.

mod paint;
mod view;

use image::RgbImage;

pub use view::SphereView;

use paint::{render_panel, WHITE};

/// One sphere picture.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SpherePanel {
    /// Drawn above the sphere, e.g. `"(d) Eells"`.
    pub title: String,
    /// Densely sampled polyline on S² (unit vectors), drawn as a line.
    /// A point that is not a unit vector breaks the line in two.
    pub curve: Vec<[f64; 3]>,
    /// Equally spaced samples: small yellow dots with a dark outline.
    pub samples: Vec<[f64; 3]>,
    /// Fitted values Ψ(x_i): red dots.
    pub fitted: Vec<[f64; 3]>,
    /// Data points y_i: larger green dots.
    pub markers: Vec<[f64; 3]>,
    /// Optional text next to each marker (e.g. the time x_i, `"0.2"`); the
    /// i-th label belongs to the i-th marker, missing labels are not drawn.
    pub labels: Vec<String>,
}

/// Smallest and largest accepted panel size in pixels; other sizes are clamped.
pub const MIN_PANEL_SIZE: u32 = 32;
pub const MAX_PANEL_SIZE: u32 = 4096;
/// Pixel budget of a whole figure; larger grids get smaller cells.
pub const MAX_PIXELS: u64 = 1 << 28;

/// Where things go inside one panel cell of `size` × (`size` + `band`) pixels.
/// Coordinates are continuous: pixel (x, y) covers [x, x+1) × [y, y+1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelLayout {
    /// Side of the square sphere area (after clamping).
    pub size: u32,
    /// Height of the title band above the sphere area.
    pub band: u32,
    /// Size of the title font (see [`text`](super::text)).
    pub title_px: f32,
    /// Size of the label font.
    pub label_px: f32,
    /// Sphere centre, in cell pixel coordinates.
    pub cx: f64,
    pub cy: f64,
    /// Sphere radius in pixels.
    pub radius: f64,
}

impl PanelLayout {
    pub fn new(size: u32) -> Self {
        let size = size.clamp(MIN_PANEL_SIZE, MAX_PANEL_SIZE);
        let band = title_band_height(size);
        let title_px = 0.7 * band as f32;
        let label_px = if size >= 640 { 24.0 } else { 13.0 };
        let s = f64::from(size);
        PanelLayout {
            size,
            band,
            title_px,
            label_px,
            cx: s / 2.0,
            cy: f64::from(band) + s / 2.0,
            radius: 0.44 * s,
        }
    }

    /// Pixel position of the projected point (u, v).
    pub fn pixel(&self, u: f64, v: f64) -> (f64, f64) {
        (self.cx + u * self.radius, self.cy - v * self.radius)
    }

    /// Cell width and height.
    pub fn cell(&self) -> (u32, u32) {
        (self.size, self.size + self.band)
    }
}

/// Height of the title band that [`render_sphere_panels`] puts above each
/// sphere of the given size.
pub fn title_band_height(size: u32) -> u32 {
    if size.clamp(MIN_PANEL_SIZE, MAX_PANEL_SIZE) >= 240 {
        32
    } else {
        16
    }
}

/// Render panels side by side, each `size` pixels square plus a title band
/// ([`title_band_height`]) above it, `columns` per row (0 or more than the
/// number of panels means one row). The image is `columns·size` wide and
/// `rows·(size + band)` high. Zero panels give one blank cell. `size` is
/// clamped to [`MIN_PANEL_SIZE`, `MAX_PANEL_SIZE`], and halved while the
/// whole figure would exceed [`MAX_PIXELS`].
pub fn render_sphere_panels(
    panels: &[SpherePanel],
    view: &SphereView,
    size: u32,
    columns: usize,
) -> RgbImage {
    let (layout, cols, rows) = grid(panels.len(), size, columns);
    let (cw, ch) = layout.cell();
    let mut img = RgbImage::from_pixel(cw * cols as u32, ch * rows as u32, WHITE);
    for (i, panel) in panels.iter().enumerate().take(cols * rows) {
        let cell = render_panel(panel, view, &layout);
        let (x, y) = (
            (i % cols) as i64 * i64::from(cw),
            (i / cols) as i64 * i64::from(ch),
        );
        image::imageops::replace(&mut img, &cell, x, y);
    }
    img
}

/// Cell layout, columns and rows for `n` panels. Absurdly large grids get
/// smaller cells (and, at the smallest cell size, lose their last rows)
/// rather than failing to allocate.
fn grid(n: usize, size: u32, columns: usize) -> (PanelLayout, usize, usize) {
    let cols = if columns == 0 || columns > n {
        n
    } else {
        columns
    }
    .max(1);
    let rows = n.div_ceil(cols).max(1);
    let area = |l: &PanelLayout, c: usize, r: usize| {
        let (cw, ch) = l.cell();
        u64::from(cw) * u64::from(ch) * c as u64 * r as u64
    };
    let mut layout = PanelLayout::new(size);
    while layout.size > MIN_PANEL_SIZE && area(&layout, cols, rows) > MAX_PIXELS {
        layout = PanelLayout::new(layout.size / 2);
    }
    let cols = cols.min((MAX_PIXELS / area(&layout, 1, 1)) as usize).max(1);
    let rows = rows
        .min((MAX_PIXELS / area(&layout, cols, 1)) as usize)
        .max(1);
    (layout, cols, rows)
}

/// Pixel tests shared by the submodules' tests.
#[cfg(test)]
mod test_support {
    use image::Rgb;
    use nalgebra::Vector3;

    use super::SpherePanel;

    pub(super) fn is_green(p: &Rgb<u8>) -> bool {
        let [r, g, b] = p.0.map(i32::from);
        g > r + 50 && g > b + 50
    }

    pub(super) fn brightness(p: &Rgb<u8>) -> i32 {
        p.0.iter().map(|&c| i32::from(c)).sum()
    }

    pub(super) fn marker_panel(m: [f64; 3]) -> SpherePanel {
        SpherePanel {
            markers: vec![m],
            ..SpherePanel::default()
        }
    }

    pub(super) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        Vector3::from(a).dot(&Vector3::from(b))
    }

    pub(super) fn sph(lon_deg: f64, lat_deg: f64) -> [f64; 3] {
        let (so, co) = lon_deg.to_radians().sin_cos();
        let (sl, cl) = lat_deg.to_radians().sin_cos();
        [cl * co, cl * so, sl]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_size_is_columns_by_rows_of_cells() {
        let view = SphereView::default();
        let size = 120;
        let band = title_band_height(size);
        let panels: Vec<SpherePanel> = (0..5)
            .map(|i| SpherePanel {
                title: format!("({i})"),
                ..SpherePanel::default()
            })
            .collect();
        let img = render_sphere_panels(&panels, &view, size, 2);
        assert_eq!(img.dimensions(), (2 * size, 3 * (size + band)));
        let img = render_sphere_panels(&panels, &view, size, 5);
        assert_eq!(img.dimensions(), (5 * size, size + band));
        // 0 and too many columns mean one row.
        for cols in [0, 9] {
            let img = render_sphere_panels(&panels[..3], &view, size, cols);
            assert_eq!(img.dimensions(), (3 * size, size + band));
        }
        let img = render_sphere_panels(&panels[..1], &view, size, 1);
        assert_eq!(img.dimensions(), (size, size + band));
        assert!(band >= 16);
        assert_eq!(title_band_height(400), 32);
    }

    #[test]
    fn zero_panels_and_tiny_sizes_do_not_panic() {
        let view = SphereView::default();
        let img = render_sphere_panels(&[], &view, 100, 3);
        assert_eq!(img.dimensions(), (100, 100 + title_band_height(100)));
        assert!(img.pixels().all(|p| p.0 == [255, 255, 255]));
        let img = render_sphere_panels(&[SpherePanel::default()], &view, 0, 0);
        assert_eq!(img.width(), MIN_PANEL_SIZE);
        // A huge grid is shrunk to the pixel budget instead of aborting.
        for (n, size, cols) in [
            (64, u32::MAX, 0),
            (1_000_000, 400, 0),
            (1_000_000, 400, 1000),
        ] {
            let (l, c, r) = grid(n, size, cols);
            let (cw, ch) = l.cell();
            let px = u64::from(cw) * u64::from(ch) * c as u64 * r as u64;
            assert!(
                px <= MAX_PIXELS && px > MAX_PIXELS / 8,
                "{n} {size} {cols}: {px}"
            );
        }
        assert_eq!(grid(5, 400, 2).1, 2);
        assert_eq!(grid(5, 400, 2).2, 3);
    }
}
