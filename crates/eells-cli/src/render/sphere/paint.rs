//! Painting one panel: the shaded sphere with its graticule and rim, the curve, the dots and
//! their labels, far hemisphere first and faded.

use image::{Rgb, RgbImage};
use nalgebra::Vector3;

use super::super::coverage::{dashes, Mask};
use super::super::text;
use super::view::curve_runs;
use super::{PanelLayout, SpherePanel, SphereView};

// ---------------------------------------------------------------------------
// Style

pub(super) const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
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

pub(super) fn render_panel(
    panel: &SpherePanel,
    view: &SphereView,
    layout: &PanelLayout,
) -> RgbImage {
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
    use super::super::test_support::{brightness, is_green, marker_panel, sph};
    use super::super::{render_sphere_panels, title_band_height};
    use super::*;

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
}
