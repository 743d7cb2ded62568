//! A small software rasteriser for shaded 3-D triangle meshes: perspective camera, z-buffer,
//! perspective-correct interpolation of normals and texture coordinates, Lambert shading
//! (two-sided, a light above-left of the viewer), 2 × 2 supersampling.
//!
//! Projection of a point p: with the camera frame (right r, up u, forward f) at the eye e and
//! depth d = (p − e)·f > 0, the pixel is (c_x + F (p − e)·r / d, c_y − F (p − e)·u / d). Screen
//! barycentrics λᵢ of a pixel are affine in the screen, so an attribute a is interpolated as
//! (Σ λᵢ aᵢ/dᵢ) / (Σ λᵢ/dᵢ) and the depth as 1 / Σ λᵢ/dᵢ (perspective-correct).

use image::{Rgb, RgbImage};
use nalgebra::Vector3;

use crate::surface_target::normalize_or;

/// Supersampling factor per axis.
const SUPERSAMPLE: u32 = 2;
/// Ambient part of the shading; the rest is Lambert.
const AMBIENT: f32 = 0.25;

/// A perspective camera looking at a bounding sphere.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    eye: Vector3<f64>,
    right: Vector3<f64>,
    up: Vector3<f64>,
    forward: Vector3<f64>,
    focal: f64,
    cx: f64,
    cy: f64,
    light: Vector3<f64>,
}

impl Camera {
    /// A camera on the side `toward` (a direction from `centre` to the viewer) that sees the
    /// whole sphere of `radius` about `centre` in a `size` × `size` picture, with `up_hint`
    /// pointing up on the screen (another axis is used if it is parallel to `toward`).
    pub fn looking_at(
        centre: [f64; 3],
        radius: f64,
        toward: [f64; 3],
        up_hint: [f64; 3],
        size: u32,
    ) -> Camera {
        let toward = normalize_or(toward.into(), Vector3::z());
        let mut up_hint = normalize_or(up_hint.into(), Vector3::z());
        if up_hint.dot(&toward).abs() > 0.99 {
            up_hint = if toward[2].abs() < 0.9 {
                Vector3::z()
            } else {
                Vector3::y()
            };
        }
        let forward = -toward;
        let right = normalize_or(forward.cross(&up_hint), Vector3::x());
        let up = right.cross(&forward);
        let half_fov = 15f64.to_radians();
        let distance = radius.max(1e-12) / half_fov.sin() * 1.04;
        let eye = Vector3::from(centre) - forward * distance;
        let s = f64::from(size * SUPERSAMPLE);
        let light = normalize_or(toward + up * 0.5 - right * 0.4, toward);
        Camera {
            eye,
            right,
            up,
            forward,
            focal: 0.5 * s / half_fov.tan(),
            cx: 0.5 * s,
            cy: 0.5 * s,
            light,
        }
    }

    /// Supersampled pixel coordinates and depth of `p` (depth ≤ 0: behind the eye).
    fn project(&self, p: [f64; 3]) -> [f64; 3] {
        let q = Vector3::from(p) - self.eye;
        let d = q.dot(&self.forward);
        [
            self.cx + self.focal * q.dot(&self.right) / d,
            self.cy - self.focal * q.dot(&self.up) / d,
            d,
        ]
    }

    /// Lambert brightness of a surface with normal `n` at `p` (two-sided).
    fn shade(&self, p: [f64; 3], n: [f64; 3]) -> f32 {
        let (p, n) = (Vector3::from(p), Vector3::from(n));
        let n = if n.dot(&(self.eye - p)) < 0.0 { -n } else { n };
        let n = normalize_or(n, self.light);
        AMBIENT + (1.0 - AMBIENT) * n.dot(&self.light).max(0.0) as f32
    }
}

/// One vertex: position, normal, texture coordinates (u, v) ∈ [0, 1]², v upwards.
#[derive(Debug, Clone, Copy)]
pub struct Vertex {
    pub position: [f64; 3],
    pub normal: [f64; 3],
    pub uv: [f64; 2],
}

/// What a triangle is painted with.
#[derive(Clone, Copy)]
pub enum Paint<'a> {
    /// One colour (linear 0..1 per channel).
    Flat([f32; 3]),
    /// A texture looked up at the interpolated (u, v), bilinearly.
    Texture(&'a RgbImage),
}

/// Colour and depth buffers at the supersampled resolution.
pub struct Raster {
    size: u32,
    colour: Vec<[f32; 3]>,
    depth: Vec<f64>,
}

impl Raster {
    /// A `size` × `size` picture (before downsampling) filled with `background`.
    pub fn new(size: u32, background: [f32; 3]) -> Raster {
        let s = (size * SUPERSAMPLE) as usize;
        Raster {
            size,
            colour: vec![background; s * s],
            depth: vec![f64::INFINITY; s * s],
        }
    }

    fn side(&self) -> usize {
        (self.size * SUPERSAMPLE) as usize
    }

    /// Draw a triangle. A fragment is kept if its depth minus `bias` is below the z-buffer,
    /// so a layer drawn with a positive bias wins over a coincident surface drawn before.
    pub fn triangle(&mut self, cam: &Camera, v: &[Vertex; 3], paint: Paint<'_>, bias: f64) {
        let s = v.map(|x| cam.project(x.position));
        if s.iter()
            .any(|p| p[2].is_nan() || p[2] <= 1e-9 || !p[0].is_finite() || !p[1].is_finite())
        {
            return;
        }
        let area =
            (s[1][0] - s[0][0]) * (s[2][1] - s[0][1]) - (s[1][1] - s[0][1]) * (s[2][0] - s[0][0]);
        if area.abs() < 1e-12 {
            return;
        }
        let side = self.side() as f64;
        let x0 = s
            .iter()
            .map(|p| p[0])
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0);
        let x1 = s
            .iter()
            .map(|p| p[0])
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(side);
        let y0 = s
            .iter()
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0);
        let y1 = s
            .iter()
            .map(|p| p[1])
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(side);
        if x0 >= x1 || y0 >= y1 {
            return;
        }
        let inv_d = s.map(|p| 1.0 / p[2]);
        let w = self.side();
        for y in y0 as usize..y1 as usize {
            let py = y as f64 + 0.5;
            for x in x0 as usize..x1 as usize {
                let px = x as f64 + 0.5;
                let edge = |a: [f64; 3], b: [f64; 3]| {
                    (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])
                };
                let l = [
                    edge(s[1], s[2]) / area,
                    edge(s[2], s[0]) / area,
                    edge(s[0], s[1]) / area,
                ];
                if l.iter().any(|&b| b < 0.0) {
                    continue;
                }
                let q = [l[0] * inv_d[0], l[1] * inv_d[1], l[2] * inv_d[2]];
                let sum = q[0] + q[1] + q[2];
                let depth = 1.0 / sum;
                let k = y * w + x;
                if depth - bias >= self.depth[k] {
                    continue;
                }
                let wt = [q[0] / sum, q[1] / sum, q[2] / sum];
                let lerp3 = |f: &dyn Fn(&Vertex) -> [f64; 3]| {
                    let (a, b, c) = (f(&v[0]), f(&v[1]), f(&v[2]));
                    [
                        wt[0] * a[0] + wt[1] * b[0] + wt[2] * c[0],
                        wt[0] * a[1] + wt[1] * b[1] + wt[2] * c[1],
                        wt[0] * a[2] + wt[1] * b[2] + wt[2] * c[2],
                    ]
                };
                let pos = lerp3(&|v| v.position);
                let nrm = lerp3(&|v| v.normal);
                let albedo = match paint {
                    Paint::Flat(c) => c,
                    Paint::Texture(img) => {
                        let u = wt[0] * v[0].uv[0] + wt[1] * v[1].uv[0] + wt[2] * v[2].uv[0];
                        let t = wt[0] * v[0].uv[1] + wt[1] * v[1].uv[1] + wt[2] * v[2].uv[1];
                        sample(img, u, t)
                    }
                };
                let b = cam.shade(pos, nrm);
                self.depth[k] = depth;
                self.colour[k] = albedo.map(|c| c * b);
            }
        }
    }

    /// Where `p` appears in the final (downsampled) picture, if it is not hidden by more than
    /// `tolerance` (in depth units) behind what has been drawn there.
    pub fn visible(&self, cam: &Camera, p: [f64; 3], tolerance: f64) -> Option<(f64, f64)> {
        let s = cam.project(p);
        let side = self.side() as f64;
        if s[2].is_nan()
            || s[2] <= 0.0
            || !(0.0..side).contains(&s[0])
            || !(0.0..side).contains(&s[1])
        {
            return None;
        }
        let k = s[1] as usize * self.side() + s[0] as usize;
        (s[2] <= self.depth[k] + tolerance)
            .then(|| (s[0] / f64::from(SUPERSAMPLE), s[1] / f64::from(SUPERSAMPLE)))
    }

    /// The picture, box-filtered down to `size` × `size`.
    pub fn into_image(self) -> RgbImage {
        let (n, f) = (self.size, SUPERSAMPLE);
        let w = self.side();
        RgbImage::from_fn(n, n, |x, y| {
            let mut acc = [0f32; 3];
            for dy in 0..f {
                for dx in 0..f {
                    let c = self.colour[((y * f + dy) as usize) * w + (x * f + dx) as usize];
                    for i in 0..3 {
                        acc[i] += c[i];
                    }
                }
            }
            let k = (f * f) as f32;
            Rgb(acc.map(|a| (a / k * 255.0).round().clamp(0.0, 255.0) as u8))
        })
    }
}

/// Bilinear texture lookup at (u, v) (v upwards: v = 1 is the top row), clamped at the edges.
pub fn sample(img: &RgbImage, u: f64, v: f64) -> [f32; 3] {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let x = (u.clamp(0.0, 1.0) * w - 0.5).clamp(0.0, w - 1.0);
    let y = ((1.0 - v.clamp(0.0, 1.0)) * h - 0.5).clamp(0.0, h - 1.0);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
    let (x0, y0) = (x0 as u32, y0 as u32);
    let (x1, y1) = (
        (x0 + 1).min(img.width() - 1),
        (y0 + 1).min(img.height() - 1),
    );
    let px = |x: u32, y: u32| img.get_pixel(x, y).0.map(|c| f32::from(c) / 255.0);
    let (a, b, c, d) = (px(x0, y0), px(x1, y0), px(x0, y1), px(x1, y1));
    let mut out = [0f32; 3];
    for i in 0..3 {
        out[i] =
            (a[i] * (1.0 - fx) + b[i] * fx) * (1.0 - fy) + (c[i] * (1.0 - fx) + d[i] * fx) * fy;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(z: f64) -> [[Vertex; 3]; 2] {
        let v = |x: f64, y: f64| Vertex {
            position: [x, y, z],
            normal: [0.0, 0.0, 1.0],
            uv: [(x + 1.0) / 2.0, (y + 1.0) / 2.0],
        };
        [
            [v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0)],
            [v(-1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)],
        ]
    }

    #[test]
    fn nearer_triangles_hide_farther_ones_and_bias_lets_a_coincident_layer_win() {
        let cam = Camera::looking_at([0.0; 3], 1.5, [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], 40);
        let mut r = Raster::new(40, [1.0; 3]);
        for t in quad(0.5) {
            r.triangle(&cam, &t, Paint::Flat([1.0, 0.0, 0.0]), 0.0);
        }
        for t in quad(0.0) {
            r.triangle(&cam, &t, Paint::Flat([0.0, 1.0, 0.0]), 0.0);
        }
        let img = r.into_image();
        let c = img.get_pixel(20, 20).0;
        assert!(
            c[0] > 100 && c[1] == 0,
            "the nearer red quad must be in front: {c:?}"
        );

        let mut r = Raster::new(40, [1.0; 3]);
        for t in quad(0.0) {
            r.triangle(&cam, &t, Paint::Flat([1.0, 0.0, 0.0]), 0.0);
        }
        for t in quad(0.0) {
            r.triangle(&cam, &t, Paint::Flat([0.0, 1.0, 0.0]), 1e-6);
        }
        let c = r.into_image().get_pixel(20, 20).0;
        assert!(c[1] > 100 && c[0] == 0, "the biased layer must win: {c:?}");
    }

    #[test]
    fn texture_lookup_is_upright_and_perspective_correct() {
        // a 2 × 2 texture: top row red | green, bottom row blue | white
        let mut tex = RgbImage::new(2, 2);
        tex.put_pixel(0, 0, Rgb([255, 0, 0]));
        tex.put_pixel(1, 0, Rgb([0, 255, 0]));
        tex.put_pixel(0, 1, Rgb([0, 0, 255]));
        tex.put_pixel(1, 1, Rgb([255, 255, 255]));
        assert_eq!(sample(&tex, 0.0, 1.0), [1.0, 0.0, 0.0]);
        assert_eq!(sample(&tex, 1.0, 0.0), [1.0, 1.0, 1.0]);
        // a quad tilted away from the camera: with perspective-correct interpolation, the
        // texture midline u = 1/2 lies on the 3-D midline x = 0, i.e. the screen centre column
        let cam = Camera::looking_at([0.0; 3], 1.5, [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], 200);
        let v = |x: f64, y: f64| Vertex {
            position: [x, y, 0.8 * x],
            normal: [0.0, 0.0, 1.0],
            uv: [(x + 1.0) / 2.0, (y + 1.0) / 2.0],
        };
        let mut r = Raster::new(200, [0.0; 3]);
        for t in [
            [v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0)],
            [v(-1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)],
        ] {
            r.triangle(&cam, &t, Paint::Texture(&tex), 0.0);
        }
        let img = r.into_image();
        // upper half: red left of the centre, green right of it (within a pixel or two)
        let left = img.get_pixel(97, 60).0;
        let right = img.get_pixel(103, 60).0;
        assert!(left[0] > left[1], "left of centre {left:?}");
        assert!(right[1] > right[0], "right of centre {right:?}");
    }
}
