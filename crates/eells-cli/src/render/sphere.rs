//! Orthographic pictures of curves and points on the unit sphere S², in the
//! style of Fig. 2 of Steinke, Hein & Schölkopf (2008), "Manifold-valued
//! thin-plate splines": a Lambert-shaded sphere with a faint graticule, the
//! spline curve, green data points y_i, red fitted values Ψ(x_i) and small
//! yellow equally spaced samples.
//!
//! Everything on the far hemisphere is drawn first, faded (and the curve
//! dashed), so the viewer sees what is behind; the rim and the near side are
//! drawn on top. Lines and dots are anti-aliased by exact pixel coverage.

use image::{Rgb, RgbImage};

use nalgebra::Vector3;

use super::coverage::{dashes, Mask};
use super::text;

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

/// Camera direction: the viewer looks at the sphere's centre from the unit
/// vector `(cos e cos a, cos e sin a, sin e)` with a = azimuth, e = elevation;
/// the projection of +z points up on the screen (unless looking along ±z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereView {
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
}

impl Default for SphereView {
    fn default() -> Self {
        SphereView {
            azimuth_deg: 30.0,
            elevation_deg: 25.0,
        }
    }
}

impl SphereView {
    /// Orthonormal camera frame `[right, up, toward_viewer]` (right-handed:
    /// right × up = toward_viewer). Non-finite angles count as 0.
    pub fn frame(&self) -> [Vector3<f64>; 3] {
        let finite_or_zero = |x: f64| if x.is_finite() { x } else { 0.0 };
        let a = finite_or_zero(self.azimuth_deg).to_radians();
        let e = finite_or_zero(self.elevation_deg).to_radians();
        let (sa, ca) = a.sin_cos();
        let (se, ce) = e.sin_cos();
        let toward = Vector3::new(ce * ca, ce * sa, se);
        let right = Vector3::new(-sa, ca, 0.0);
        let up = Vector3::new(-se * ca, -se * sa, ce);
        [right, up, toward]
    }

    /// Orthographic projection of a point of S² to `[u, v, depth]`: (u, v) in
    /// the unit disc (u to the right, v up), depth > 0 on the near hemisphere.
    /// Returns `None` for points that are not (within 1e-3) unit vectors,
    /// including NaN or infinite coordinates; near-unit points are normalised.
    pub fn project(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        let p = unit(p)?;
        let [r, u, t] = self.frame();
        Some([p.dot(&r), p.dot(&u), p.dot(&t)])
    }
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
    /// Size of the title font (see [`text`]).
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

// ---------------------------------------------------------------------------
// Style

const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
const TITLE: Rgb<u8> = Rgb([20, 20, 28]);
const LABEL: Rgb<u8> = Rgb([25, 25, 35]);
const LABEL_BACK: Rgb<u8> = Rgb([120, 126, 140]);
const LABEL_HALO: Rgb<u8> = Rgb([250, 250, 252]);
/// Far-side label halo: close to the sphere colour so it barely shows.
const LABEL_BACK_HALO: Rgb<u8> = Rgb([224, 230, 242]);
const SPHERE_LIT: [f32; 3] = [236.0, 240.0, 248.0];
const SPHERE_DARK: [f32; 3] = [150.0, 164.0, 192.0];
const RIM: Rgb<u8> = Rgb([110, 120, 145]);
const GRID: Rgb<u8> = Rgb([95, 110, 145]);
const GRID_ALPHA: f32 = 0.33;
const CURVE: Rgb<u8> = Rgb([25, 55, 160]);
/// Opacity of everything on the far hemisphere.
const BACK_ALPHA: f32 = 0.45;
const GREEN: Rgb<u8> = Rgb([40, 175, 60]);
const GREEN_EDGE: Rgb<u8> = Rgb([10, 75, 25]);
const RED: Rgb<u8> = Rgb([225, 35, 30]);
const RED_EDGE: Rgb<u8> = Rgb([105, 10, 10]);
const YELLOW: Rgb<u8> = Rgb([255, 220, 30]);
const YELLOW_EDGE: Rgb<u8> = Rgb([70, 55, 10]);
/// Light direction in camera coordinates (right, up, toward viewer).
const LIGHT: [f64; 3] = [-0.38, 0.52, 0.765];

/// Pixel sizes derived from the panel size.
struct Style {
    curve_hw: f64,
    back_curve_hw: f64,
    grid_hw: f64,
    dash_on: f64,
    dash_off: f64,
    marker_r: f64,
    fitted_r: f64,
    sample_r: f64,
    edge: f64,
    sample_edge: f64,
}

impl Style {
    fn new(layout: &PanelLayout) -> Self {
        let s = f64::from(layout.size) / 400.0;
        Style {
            curve_hw: (1.3 * s).max(0.7),
            back_curve_hw: (0.9 * s).max(0.5),
            grid_hw: (0.45 * s).max(0.4),
            dash_on: (6.0 * s).max(2.0),
            dash_off: (4.0 * s).max(2.0),
            marker_r: (6.5 * s).max(2.5),
            fitted_r: (4.2 * s).max(1.8),
            sample_r: (2.6 * s).max(1.2),
            edge: (1.4 * s).max(0.7),
            sample_edge: (0.9 * s).max(0.5),
        }
    }
}

// ---------------------------------------------------------------------------
// Geometry

/// `p` normalised if it is finite and within 1e-3 of unit length.
fn unit(p: [f64; 3]) -> Option<Vector3<f64>> {
    let p = Vector3::from(p);
    let n = p.norm();
    if n.is_finite() && (n - 1.0).abs() <= 1e-3 {
        Some(p / n)
    } else {
        None
    }
}

/// Largest angle between consecutive points after densification.
const MAX_STEP_RAD: f64 = 0.75 * std::f64::consts::PI / 180.0;

/// Split a polyline into runs of valid points and subdivide each step along
/// the great circle so no step exceeds [`MAX_STEP_RAD`]. Invalid points and
/// (near-)antipodal steps, whose geodesic is undefined, break the line.
fn densify(points: &[[f64; 3]]) -> Vec<Vec<[f64; 3]>> {
    let mut pieces = Vec::new();
    let mut cur: Vec<[f64; 3]> = Vec::new();
    for &p in points {
        let Some(b) = unit(p) else {
            if cur.len() > 1 {
                pieces.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        };
        if let Some(&a) = cur.last() {
            let a = Vector3::from(a);
            let theta = a.dot(&b).clamp(-1.0, 1.0).acos();
            if theta > std::f64::consts::PI - 1e-3 {
                if cur.len() > 1 {
                    pieces.push(std::mem::take(&mut cur));
                }
                cur.clear();
            } else if theta > MAX_STEP_RAD {
                let n = (theta / MAX_STEP_RAD).ceil() as usize;
                let st = theta.sin();
                for k in 1..n {
                    let t = k as f64 / n as f64;
                    let wa = ((1.0 - t) * theta).sin() / st;
                    let wb = (t * theta).sin() / st;
                    cur.push((a * wa + b * wb).into());
                }
            }
        }
        cur.push(b.into());
    }
    if cur.len() > 1 {
        pieces.push(cur);
    }
    pieces
}

/// A polyline in camera coordinates, split at the horizon into runs that lie
/// on the near (depth ≥ 0) and far hemisphere; crossings are put on the rim.
#[derive(Default)]
struct Runs {
    front: Vec<Vec<[f64; 2]>>,
    back: Vec<Vec<[f64; 2]>>,
}

fn split_at_horizon(view: &SphereView, piece: &[[f64; 3]], runs: &mut Runs) {
    let [r, u, t] = view.frame();
    let cam: Vec<[f64; 3]> = piece
        .iter()
        .map(|&p| {
            let p = Vector3::from(p);
            [p.dot(&r), p.dot(&u), p.dot(&t)]
        })
        .collect();
    let Some(first) = cam.first() else { return };
    let mut front = first[2] >= 0.0;
    let mut cur = vec![[first[0], first[1]]];
    for w in cam.windows(2) {
        let (a, b) = (w[0], w[1]);
        let b_front = b[2] >= 0.0;
        if b_front != front {
            let s = a[2] / (a[2] - b[2]);
            let (x, y) = (a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]));
            let n = x.hypot(y);
            let c = if n > 1e-12 { [x / n, y / n] } else { [x, y] };
            cur.push(c);
            let done = std::mem::replace(&mut cur, vec![c]);
            if front {
                runs.front.push(done);
            } else {
                runs.back.push(done);
            }
            front = b_front;
        }
        cur.push([b[0], b[1]]);
    }
    if cur.len() > 1 {
        if front {
            runs.front.push(cur);
        } else {
            runs.back.push(cur);
        }
    }
}

fn curve_runs(view: &SphereView, points: &[[f64; 3]]) -> Runs {
    let mut runs = Runs::default();
    for piece in densify(points) {
        split_at_horizon(view, &piece, &mut runs);
    }
    runs
}

// ---------------------------------------------------------------------------
// One panel

#[derive(Clone, Copy)]
struct Dot {
    r: f64,
    edge: f64,
    fill: Rgb<u8>,
    ring: Rgb<u8>,
}

impl Dot {
    fn new(r: f64, edge: f64, fill: Rgb<u8>, ring: Rgb<u8>) -> Self {
        Dot {
            r,
            edge,
            fill,
            ring,
        }
    }
}

struct Painter<'a> {
    view: &'a SphereView,
    layout: &'a PanelLayout,
    img: RgbImage,
    mask: Mask,
}

impl Painter<'_> {
    fn px(&self, uv: [f64; 2]) -> (f64, f64) {
        self.layout.pixel(uv[0], uv[1])
    }

    fn title(&mut self, title: &str) {
        if title.is_empty() {
            return;
        }
        let room = self.layout.size.saturating_sub(4) as f32;
        let mut px = self.layout.title_px;
        while px > 8.0 && text::width(title, px) > room {
            px -= 1.0;
        }
        let w = f64::from(text::width(title, px));
        let x = ((f64::from(self.layout.size) - w) / 2.0).max(2.0);
        let y = (f64::from(self.layout.band) - f64::from(px)) / 2.0 + 1.0;
        text::draw(&mut self.img, x, y, title, px, TITLE);
    }

    fn sphere(&mut self) {
        let (cx, cy, r) = (self.layout.cx, self.layout.cy, self.layout.radius);
        let x0 = (cx - r - 1.0).floor().max(0.0) as u32;
        let x1 = ((cx + r + 1.0).ceil() as u32).min(self.img.width());
        let y0 = (cy - r - 1.0).floor().max(0.0) as u32;
        let y1 = ((cy + r + 1.0).ceil() as u32).min(self.img.height());
        for y in y0..y1 {
            for x in x0..x1 {
                let u = (f64::from(x) + 0.5 - cx) / r;
                let v = (cy - f64::from(y) - 0.5) / r;
                let rho2 = u * u + v * v;
                let cov = (r + 0.5 - rho2.sqrt() * r).clamp(0.0, 1.0);
                if cov <= 0.0 {
                    continue;
                }
                let n = Vector3::new(u, v, (1.0 - rho2).max(0.0).sqrt());
                let light = Vector3::from(LIGHT);
                let lambert = n.dot(&light).max(0.0) / light.norm();
                let shade = (0.25 + 0.75 * lambert) as f32;
                let px = self.img.get_pixel_mut(x, y);
                for k in 0..3 {
                    let col = SPHERE_DARK[k] + (SPHERE_LIT[k] - SPHERE_DARK[k]) * shade;
                    let bg = f32::from(px.0[k]);
                    px.0[k] = (bg + (col - bg) * cov as f32).round().clamp(0.0, 255.0) as u8;
                }
            }
        }
    }

    fn rim(&mut self) {
        let c = (self.layout.cx, self.layout.cy);
        self.mask.ring(c, self.layout.radius, 0.6);
        self.mask.composite(&mut self.img, RIM, 0.9);
    }

    fn graticule(&mut self, st: &Style) {
        let mut lines: Vec<Vec<[f64; 3]>> = Vec::new();
        for lat in [-60.0_f64, -30.0, 0.0, 30.0, 60.0] {
            let (sl, cl) = lat.to_radians().sin_cos();
            lines.push(
                (0..=120)
                    .map(|i| {
                        let lon = (f64::from(i) * 3.0).to_radians();
                        [cl * lon.cos(), cl * lon.sin(), sl]
                    })
                    .collect(),
            );
        }
        for k in 0..12 {
            let (so, co) = (f64::from(k) * 30.0).to_radians().sin_cos();
            lines.push(
                (0..=60)
                    .map(|i| {
                        let (sl, cl) = (-90.0 + f64::from(i) * 3.0_f64).to_radians().sin_cos();
                        [cl * co, cl * so, sl]
                    })
                    .collect(),
            );
        }
        let hw = st.grid_hw;
        for line in &lines {
            for run in curve_runs(self.view, line).front {
                let pts: Vec<(f64, f64)> = run.iter().map(|&uv| self.px(uv)).collect();
                self.mask.polyline(&pts, hw);
            }
        }
        self.mask.composite(&mut self.img, GRID, GRID_ALPHA);
    }

    fn curve(&mut self, runs: &[Vec<[f64; 2]>], back: bool, st: &Style) {
        for run in runs {
            let pts: Vec<(f64, f64)> = run.iter().map(|&uv| self.px(uv)).collect();
            if back {
                for dash in dashes(&pts, st.dash_on, st.dash_off) {
                    self.mask.polyline(&dash, st.back_curve_hw);
                }
            } else {
                self.mask.polyline(&pts, st.curve_hw);
            }
        }
        self.mask.composite(&mut self.img, CURVE, 1.0);
    }

    /// Dots on one hemisphere (`back` selects which): a dark disc, then the
    /// fill on top.
    fn dots(&mut self, points: &[[f64; 3]], back: bool, dot: Dot) {
        for &p in points {
            let Some([u, v, depth]) = self.view.project(p) else {
                continue;
            };
            if (depth < 0.0) != back {
                continue;
            }
            let c = self.px([u, v]);
            self.mask.disc(c, dot.r + dot.edge);
            self.mask.composite(&mut self.img, dot.ring, 1.0);
            self.mask.disc(c, dot.r);
            self.mask.composite(&mut self.img, dot.fill, 1.0);
        }
    }

    /// Samples, then data markers, then fitted values (smallest on top, so a
    /// fit close to its data point shows as red inside a green ring).
    fn points(&mut self, panel: &SpherePanel, back: bool, st: &Style) {
        let (r, e) = (st.sample_r, st.sample_edge);
        self.dots(&panel.samples, back, Dot::new(r, e, YELLOW, YELLOW_EDGE));
        let (r, e) = (st.marker_r, st.edge);
        self.dots(&panel.markers, back, Dot::new(r, e, GREEN, GREEN_EDGE));
        let (r, e) = (st.fitted_r, st.edge);
        self.dots(&panel.fitted, back, Dot::new(r, e, RED, RED_EDGE));
    }

    fn labels(&mut self, markers: &[[f64; 3]], labels: &[String], back: bool, st: &Style) {
        let px = self.layout.label_px;
        let gap = st.marker_r + st.edge + 2.0;
        for (p, label) in markers.iter().zip(labels) {
            if label.is_empty() {
                continue;
            }
            let Some([u, v, depth]) = self.view.project(*p) else {
                continue;
            };
            if (depth < 0.0) != back {
                continue;
            }
            let (x, y) = self.px([u, v]);
            let w = f64::from(text::width(label, px));
            let h = f64::from(px);
            // Right of the marker, or left of it when that would leave the panel.
            let lx = if x + gap + w <= f64::from(self.layout.size) - 2.0 || x - gap - w < 2.0 {
                x + gap
            } else {
                x - gap - w
            };
            let ly = y - gap * 0.6 - h;
            let (color, halo) = if back {
                (LABEL_BACK, LABEL_BACK_HALO)
            } else {
                (LABEL, LABEL_HALO)
            };
            text::draw_with_halo(&mut self.img, (lx, ly), label, px, color, halo);
        }
    }
}

fn render_panel(panel: &SpherePanel, view: &SphereView, layout: &PanelLayout) -> RgbImage {
    let (w, h) = layout.cell();
    let st = Style::new(layout);
    let mut p = Painter {
        view,
        layout,
        img: RgbImage::from_pixel(w, h, WHITE),
        mask: Mask::new(w, h),
    };
    let runs = curve_runs(view, &panel.curve);
    p.title(&panel.title);
    p.sphere();
    p.graticule(&st);

    // Far hemisphere: painted opaque onto a copy of the sphere, which is then
    // mixed in at BACK_ALPHA, as if seen through a translucent globe. Doing it
    // as one layer keeps coincident far-side dots from adding up to full colour.
    let copy = p.img.clone();
    let front = std::mem::replace(&mut p.img, copy);
    p.curve(&runs.back, true, &st);
    p.points(panel, true, &st);
    let back = std::mem::replace(&mut p.img, front);
    mix(&mut p.img, &back, BACK_ALPHA);
    p.labels(&panel.markers, &panel.labels, true, &st);
    p.rim();

    // Near hemisphere on top.
    p.curve(&runs.front, false, &st);
    p.points(panel, false, &st);
    p.labels(&panel.markers, &panel.labels, false, &st);
    p.img
}

/// `img = (1 - alpha)·img + alpha·layer`, pixel by pixel (same sizes).
fn mix(img: &mut RgbImage, layer: &RgbImage, alpha: f32) {
    for (dst, src) in img.pixels_mut().zip(layer.pixels()) {
        if dst == src {
            continue;
        }
        for k in 0..3 {
            let v = f32::from(dst.0[k]) * (1.0 - alpha) + f32::from(src.0[k]) * alpha;
            dst.0[k] = v.round().clamp(0.0, 255.0) as u8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-12;

    fn is_green(p: &Rgb<u8>) -> bool {
        let [r, g, b] = p.0.map(i32::from);
        g > r + 50 && g > b + 50
    }

    fn brightness(p: &Rgb<u8>) -> i32 {
        p.0.iter().map(|&c| i32::from(c)).sum()
    }

    fn marker_panel(m: [f64; 3]) -> SpherePanel {
        SpherePanel {
            markers: vec![m],
            ..SpherePanel::default()
        }
    }

    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        Vector3::from(a).dot(&Vector3::from(b))
    }

    fn sph(lon_deg: f64, lat_deg: f64) -> [f64; 3] {
        let (so, co) = lon_deg.to_radians().sin_cos();
        let (sl, cl) = lat_deg.to_radians().sin_cos();
        [cl * co, cl * so, sl]
    }

    #[test]
    fn frame_is_orthonormal_and_right_handed() {
        for (a, e) in [(0.0, 0.0), (30.0, 25.0), (-120.0, 89.0), (400.0, -90.0)] {
            let [r, u, t] = SphereView {
                azimuth_deg: a,
                elevation_deg: e,
            }
            .frame();
            for (x, y, want) in [
                (r, r, 1.0),
                (u, u, 1.0),
                (t, t, 1.0),
                (r, u, 0.0),
                (r, t, 0.0),
                (u, t, 0.0),
            ] {
                assert!((x.dot(&y) - want).abs() < 1e-12, "az {a} el {e}");
            }
            assert!((r.cross(&u).dot(&t) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn projection_maps_view_direction_to_centre_and_90_degrees_to_rim() {
        // Camera on +x: the view direction goes to the centre, +y to the right
        // rim, +z to the top rim.
        let v = SphereView {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
        };
        let c = v.project([1.0, 0.0, 0.0]).unwrap();
        assert!(c[0].abs() < EPS && c[1].abs() < EPS && (c[2] - 1.0).abs() < EPS);
        let right = v.project([0.0, 1.0, 0.0]).unwrap();
        assert!((right[0] - 1.0).abs() < EPS && right[1].abs() < EPS && right[2].abs() < EPS);
        let top = v.project([0.0, 0.0, 1.0]).unwrap();
        assert!(top[0].abs() < EPS && (top[1] - 1.0).abs() < EPS && top[2].abs() < EPS);
        let behind = v.project([-1.0, 0.0, 0.0]).unwrap();
        assert!(behind[0].abs() < EPS && behind[1].abs() < EPS && (behind[2] + 1.0).abs() < EPS);

        // A general view: the camera direction is the centre, and every point
        // 90° away from it (a great circle) lands on the rim at depth 0.
        let v = SphereView {
            azimuth_deg: 35.0,
            elevation_deg: 20.0,
        };
        let d = sph(35.0, 20.0);
        let c = v.project(d).unwrap();
        assert!(c[0].abs() < 1e-12 && c[1].abs() < 1e-12 && (c[2] - 1.0).abs() < 1e-12);
        let e1 = sph(35.0 + 90.0, 0.0); // horizontal, perpendicular to d
        let e2 = sph(35.0 + 180.0, 70.0); // "up" in the camera plane
        assert!(dot(d, e1).abs() < 1e-12 && dot(d, e2).abs() < 1e-12);
        for k in 0..12 {
            let (s, co) = (f64::from(k) * 30.0_f64).to_radians().sin_cos();
            let p = [
                co * e1[0] + s * e2[0],
                co * e1[1] + s * e2[1],
                co * e1[2] + s * e2[2],
            ];
            let q = v.project(p).unwrap();
            assert!((q[0].hypot(q[1]) - 1.0).abs() < 1e-12 && q[2].abs() < 1e-12);
        }
        // And in pixels: centre of the sphere area, and radius away.
        let l = PanelLayout::new(300);
        assert_eq!(l.pixel(0.0, 0.0), (150.0, f64::from(l.band) + 150.0));
        let (x, y) = l.pixel(0.0, 1.0);
        assert!((x - 150.0).abs() < EPS && (f64::from(l.band) + 150.0 - y - l.radius).abs() < EPS);
    }

    #[test]
    fn shaded_disc_has_the_layout_radius() {
        let size = 300;
        let l = PanelLayout::new(size);
        let img = render_sphere_panels(&[SpherePanel::default()], &SphereView::default(), size, 1);
        let y = l.cy as u32;
        let inside = img.get_pixel((l.cx + 0.97 * l.radius) as u32, y);
        let outside = img.get_pixel((l.cx + 1.03 * l.radius) as u32, y);
        assert!(brightness(inside) < 3 * 235, "{inside:?}");
        assert_eq!(outside.0, [255, 255, 255]);
        assert_eq!(
            img.get_pixel(l.cx as u32, (l.cy - 1.03 * l.radius) as u32)
                .0,
            [255, 255, 255]
        );
        assert_ne!(
            img.get_pixel(l.cx as u32, (l.cy - 0.97 * l.radius) as u32)
                .0,
            [255, 255, 255]
        );
    }

    #[test]
    fn invalid_points_do_not_project() {
        let v = SphereView::default();
        for p in [
            [f64::NAN, 0.0, 1.0],
            [f64::INFINITY, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.5, 0.0, 0.0],
        ] {
            assert!(v.project(p).is_none(), "{p:?}");
        }
        assert!(v.project([1.0 + 1e-4, 0.0, 0.0]).is_some());
    }

    #[test]
    fn marker_is_green_at_its_pixel_and_nowhere_else() {
        let size = 300;
        let view = SphereView {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
        };
        let l = PanelLayout::new(size);
        let r = Style::new(&l).marker_r + Style::new(&l).edge;
        // Longitude 30°, latitude 20°, seen from +x: u = y, v = z.
        let m = sph(30.0, 20.0);
        let (ex, ey) = (l.cx + m[1] * l.radius, l.cy - m[2] * l.radius);
        assert!(
            ex > l.cx + 30.0 && ey < l.cy - 30.0,
            "not trivially at the centre"
        );
        let img = render_sphere_panels(&[marker_panel(m)], &view, size, 1);
        assert!(is_green(img.get_pixel(ex as u32, ey as u32)));
        let mut n = 0;
        for (x, y, p) in img.enumerate_pixels() {
            if is_green(p) {
                n += 1;
                let d = (f64::from(x) + 0.5 - ex).hypot(f64::from(y) + 0.5 - ey);
                assert!(
                    d <= r + 1.5,
                    "green pixel ({x},{y}) is {d:.1}px from the marker"
                );
            }
        }
        assert!(
            f64::from(n) > 0.5 * std::f64::consts::PI * r * r,
            "only {n} green pixels"
        );

        // The same image without the marker has no green at all.
        let empty = render_sphere_panels(&[SpherePanel::default()], &view, size, 1);
        assert!(!empty.pixels().any(is_green));
    }

    #[test]
    fn far_side_marker_is_lighter_than_near_side() {
        let size = 200;
        let view = SphereView {
            azimuth_deg: 50.0,
            elevation_deg: -15.0,
        };
        let d = sph(50.0, -15.0);
        let back = [-d[0], -d[1], -d[2]]; // projects to the same pixel
        let l = PanelLayout::new(size);
        let (x, y) = (l.cx as u32, l.cy as u32);
        let front_img = render_sphere_panels(&[marker_panel(d)], &view, size, 1);
        let back_img = render_sphere_panels(&[marker_panel(back)], &view, size, 1);
        let none_img = render_sphere_panels(&[SpherePanel::default()], &view, size, 1);
        let (f, b, n) = (
            front_img.get_pixel(x, y),
            back_img.get_pixel(x, y),
            none_img.get_pixel(x, y),
        );
        assert!(is_green(f), "{f:?}");
        assert!(
            brightness(b) > brightness(f) + 100,
            "front {f:?} back {b:?}"
        );
        // ... but still visibly tinted green compared with the bare sphere.
        assert!(
            b.0[1] as i32 - b.0[0] as i32 > n.0[1] as i32 - n.0[0] as i32 + 20,
            "{b:?} vs {n:?}"
        );
    }

    #[test]
    fn curve_is_drawn_solid_in_front_and_fainter_behind() {
        let size = 300;
        let view = SphereView {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
        };
        // Meridian through the view direction (+x) and the back (-x): it projects
        // onto the vertical diameter, front and back coinciding.
        let front: Vec<[f64; 3]> = (-60..=60).map(|i| sph(0.0, f64::from(i))).collect();
        let back: Vec<[f64; 3]> = (-60..=60).map(|i| sph(180.0, f64::from(i))).collect();
        let l = PanelLayout::new(size);
        let darkest_on_axis = |img: &RgbImage| {
            (0..40)
                .map(|k| {
                    let y = (l.cy - 40.0 + 2.0 * f64::from(k)) as u32;
                    brightness(img.get_pixel(l.cx as u32, y))
                })
                .min()
                .unwrap()
        };
        let mk = |curve| {
            render_sphere_panels(
                &[SpherePanel {
                    curve,
                    ..SpherePanel::default()
                }],
                &view,
                size,
                1,
            )
        };
        let (fi, bi, ni) = (mk(front), mk(back), mk(Vec::new()));
        let (f, b, n) = (
            darkest_on_axis(&fi),
            darkest_on_axis(&bi),
            darkest_on_axis(&ni),
        );
        assert!(f < b - 100, "front {f} back {b}");
        assert!(b < n - 30, "back {b} bare {n}");
        // The far side is dashed: along the axis some pixels are untouched
        // sphere, others clearly darker; the near side has no gaps.
        let gaps_and_ink = |img: &RgbImage| {
            let (mut gaps, mut inked) = (0, 0);
            for y in (l.cy - 80.0) as u32..(l.cy + 80.0) as u32 {
                let (x, bare) = (l.cx as u32, brightness(ni.get_pixel(l.cx as u32, y)));
                let d = bare - brightness(img.get_pixel(x, y));
                if d.abs() <= 3 {
                    gaps += 1;
                } else if d > 30 {
                    inked += 1;
                }
            }
            (gaps, inked)
        };
        let (bg, bk) = gaps_and_ink(&bi);
        assert!(bg >= 20 && bk >= 40, "back: {bg} gap px, {bk} inked px");
        let (fg, fk) = gaps_and_ink(&fi);
        assert!(fg == 0 && fk == 160, "front: {fg} gap px, {fk} inked px");
    }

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

    #[test]
    fn garbage_input_is_skipped_without_panicking() {
        let nan = f64::NAN;
        let bad = vec![
            [nan, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
            [f64::INFINITY, f64::NEG_INFINITY, 0.0],
            [1e300, 1e300, 1e300],
        ];
        let mut curve = bad.clone();
        curve.extend([
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [nan, 1.0, 0.0],
        ]);
        let panel = SpherePanel {
            title: "ü Ψ € \u{1F600} a very long title that cannot possibly fit into the panel"
                .into(),
            curve,
            samples: bad.clone(),
            fitted: bad.clone(),
            markers: bad.clone(),
            labels: vec!["only one".into()],
        };
        let view = SphereView {
            azimuth_deg: nan,
            elevation_deg: f64::INFINITY,
        };
        let img = render_sphere_panels(&[panel.clone(), panel], &view, 64, 1);
        assert_eq!(img.dimensions(), (64, 2 * (64 + title_band_height(64))));
        assert!(!img.pixels().any(is_green), "an invalid marker was drawn");
    }

    #[test]
    fn title_and_labels_are_drawn() {
        let size = 300;
        let band = title_band_height(size);
        let view = SphereView {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
        };
        let plain = SpherePanel {
            markers: vec![[1.0, 0.0, 0.0]],
            ..SpherePanel::default()
        };
        let with_text = SpherePanel {
            title: "(d) Eells".into(),
            labels: vec!["0.2".into()],
            ..plain.clone()
        };
        let a = render_sphere_panels(&[plain], &view, size, 1);
        let b = render_sphere_panels(&[with_text], &view, size, 1);
        let dark_in_band = |img: &RgbImage| {
            img.enumerate_pixels()
                .filter(|(_, y, p)| *y < band && brightness(p) < 200)
                .count()
        };
        assert_eq!(dark_in_band(&a), 0);
        assert!(dark_in_band(&b) > 50);
        // Label: dark pixels up and to the right of the marker at the centre (anti-aliased
        // glyphs: "dark" is well below the sphere's brightness, not black).
        let l = PanelLayout::new(size);
        let dark_near_label = |img: &RgbImage| {
            let mut n = 0;
            for y in (l.cy as u32 - 30)..(l.cy as u32 - 2) {
                for x in (l.cx as u32 + 8)..(l.cx as u32 + 50) {
                    if brightness(img.get_pixel(x, y)) < 400 {
                        n += 1;
                    }
                }
            }
            n
        };
        assert_eq!(dark_near_label(&a), 0);
        assert!(dark_near_label(&b) > 15);
    }

    #[test]
    fn densify_breaks_at_invalid_and_antipodal_points_and_bounds_steps() {
        let pieces = densify(&[
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [f64::NAN, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
        ]);
        assert_eq!(pieces.len(), 2);
        for piece in &pieces {
            for w in piece.windows(2) {
                assert!(dot(w[0], w[1]).clamp(-1.0, 1.0).acos() <= MAX_STEP_RAD + 1e-12);
            }
            for p in piece {
                assert!((dot(*p, *p) - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn horizon_split_puts_crossings_on_the_rim() {
        let view = SphereView {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
        };
        // Equator seen from +x: front half y∈[-1,1] through +x, back half through -x.
        let eq: Vec<[f64; 3]> = (0..=360).map(|i| sph(f64::from(i), 0.0)).collect();
        let runs = curve_runs(&view, &eq);
        assert_eq!(runs.back.len(), 1);
        assert_eq!(runs.front.len(), 2); // starts and ends in front, at lon 0
        for run in runs.front.iter().chain(&runs.back) {
            for &[u, v] in run {
                assert!(u.hypot(v) <= 1.0 + 1e-12);
            }
        }
        let b = &runs.back[0];
        for end in [b[0], b[b.len() - 1]] {
            assert!(
                (end[0].abs() - 1.0).abs() < 1e-9 && end[1].abs() < 1e-9,
                "{end:?}"
            );
        }
    }
}
