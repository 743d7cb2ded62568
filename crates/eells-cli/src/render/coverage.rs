//! The one anti-aliased rasteriser of the CLI's figures: round-capped segments, polylines,
//! discs and rings by exact distance coverage, collected in a [`Mask`] and composited onto an
//! [`RgbImage`] in one go, so that overlapping pieces of one translucent stroke do not darken
//! each other. The plot backend ([`super::canvas`]), the sphere renderer and the mesh
//! renderer all draw through it.
//!
//! Coordinates are continuous: pixel (x, y) covers [x, x+1) × [y, y+1). A pixel's coverage by
//! a shape is clamp(r + 1/2 − d, 0, 1) for d the distance of its centre from the shape's
//! skeleton and r its half-width.

use image::{Rgb, RgbImage};

/// Coverage of the pixels of an image-sized area by the shapes drawn since the last
/// [`Mask::composite`] (the largest coverage wins where shapes overlap).
pub struct Mask {
    /// Image coordinates of the mask's top-left pixel.
    ox: i64,
    oy: i64,
    w: i64,
    h: i64,
    cov: Vec<f32>,
    /// Dirty rectangle [x0, x1) × [y0, y1).
    dirty: Option<(i64, i64, i64, i64)>,
}

impl Mask {
    /// An empty mask of `w` × `h` pixels (a whole image of that size).
    pub fn new(w: u32, h: u32) -> Self {
        Mask::window(0, 0, w, h)
    }

    /// An empty mask of the `w` × `h` pixels from image pixel (x0, y0) on: shapes outside it
    /// are clipped.
    pub fn window(x0: i64, y0: i64, w: u32, h: u32) -> Self {
        Mask {
            ox: x0,
            oy: y0,
            w: i64::from(w),
            h: i64::from(h),
            cov: vec![0.0; w as usize * h as usize],
            dirty: None,
        }
    }

    /// Clip the rectangle [x0, x1) × [y0, y1) to the mask and mark it dirty.
    fn touch(&mut self, x0: f64, x1: f64, y0: f64, y1: f64) -> Option<(i64, i64, i64, i64)> {
        if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
            return None;
        }
        let x0 = (x0.floor().max(-1e15) as i64).max(self.ox);
        let y0 = (y0.floor().max(-1e15) as i64).max(self.oy);
        let x1 = (x1.ceil().min(1e15) as i64).min(self.ox + self.w);
        let y1 = (y1.ceil().min(1e15) as i64).min(self.oy + self.h);
        if x0 >= x1 || y0 >= y1 {
            return None;
        }
        self.dirty = Some(match self.dirty {
            None => (x0, x1, y0, y1),
            Some((a, b, c, d)) => (a.min(x0), b.max(x1), c.min(y0), d.max(y1)),
        });
        Some((x0, x1, y0, y1))
    }

    /// Cover pixel (x, y) by `c` ∈ [0, 1] (pixels outside the mask are ignored).
    pub fn cover(&mut self, x: i64, y: i64, c: f32) {
        let inside =
            (self.ox..self.ox + self.w).contains(&x) && (self.oy..self.oy + self.h).contains(&y);
        if inside && c > 0.0 {
            self.touch(x as f64, x as f64 + 1.0, y as f64, y as f64 + 1.0);
            self.put(x, y, c.min(1.0));
        }
    }

    /// The pixels within `r` of the covered ones get their neighbour's coverage (a halo of
    /// radius `r` pixels around whatever was drawn).
    pub fn dilate(&mut self, r: i64) {
        let Some((x0, x1, y0, y1)) = self.dirty else {
            return;
        };
        let src: Vec<(i64, i64, f32)> = (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter_map(|(x, y)| {
                let c = self.cov[self.index(x, y)];
                (c > 0.0).then_some((x, y, c))
            })
            .collect();
        for (x, y, c) in src {
            for dy in -r..=r {
                for dx in -r..=r {
                    self.cover(x + dx, y + dy, c);
                }
            }
        }
    }

    fn index(&self, x: i64, y: i64) -> usize {
        ((y - self.oy) * self.w + (x - self.ox)) as usize
    }

    fn put(&mut self, x: i64, y: i64, c: f32) {
        let i = self.index(x, y);
        if c > self.cov[i] {
            self.cov[i] = c;
        }
    }

    /// Segment of half-width `hw` with round caps.
    pub fn segment(&mut self, a: (f64, f64), b: (f64, f64), hw: f64) {
        let m = hw + 1.0;
        let Some((x0, x1, y0, y1)) = self.touch(
            a.0.min(b.0) - m,
            a.0.max(b.0) + m,
            a.1.min(b.1) - m,
            a.1.max(b.1) + m,
        ) else {
            return;
        };
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let l2 = dx * dx + dy * dy;
        for y in y0..y1 {
            for x in x0..x1 {
                let (px, py) = (x as f64 + 0.5 - a.0, y as f64 + 0.5 - a.1);
                let t = if l2 > 0.0 {
                    ((px * dx + py * dy) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let d = (px - t * dx).hypot(py - t * dy);
                let c = (hw + 0.5 - d).clamp(0.0, 1.0);
                if c > 0.0 {
                    self.put(x, y, c as f32);
                }
            }
        }
    }

    /// Connected segments of half-width `hw` (a single point draws a dot).
    pub fn polyline(&mut self, line: &[(f64, f64)], hw: f64) {
        if let [p] = line {
            self.segment(*p, *p, hw);
        }
        for w in line.windows(2) {
            self.segment(w[0], w[1], hw);
        }
    }

    /// A dashed polyline: dashes of length `on` and gaps `off` along its length.
    pub fn dashed(&mut self, line: &[(f64, f64)], hw: f64, on: f64, off: f64) {
        for dash in dashes(line, on, off) {
            self.polyline(&dash, hw);
        }
    }

    /// The pixels whose centres lie in [x0, x1) × [y0, y1), fully covered.
    pub fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        let (ix0, ix1) = ((x0 - 0.5).ceil() as i64, (x1 - 0.5).ceil() as i64);
        let (iy0, iy1) = ((y0 - 0.5).ceil() as i64, (y1 - 0.5).ceil() as i64);
        for y in iy0.max(self.oy)..iy1.min(self.oy + self.h) {
            for x in ix0.max(self.ox)..ix1.min(self.ox + self.w) {
                self.cover(x, y, 1.0);
            }
        }
    }

    pub fn disc(&mut self, c: (f64, f64), r: f64) {
        let Some((x0, x1, y0, y1)) =
            self.touch(c.0 - r - 1.0, c.0 + r + 1.0, c.1 - r - 1.0, c.1 + r + 1.0)
        else {
            return;
        };
        for y in y0..y1 {
            for x in x0..x1 {
                let d = (x as f64 + 0.5 - c.0).hypot(y as f64 + 0.5 - c.1);
                let cov = (r + 0.5 - d).clamp(0.0, 1.0);
                if cov > 0.0 {
                    self.put(x, y, cov as f32);
                }
            }
        }
    }

    /// Ring of radius `r` and half-width `hw`.
    pub fn ring(&mut self, c: (f64, f64), r: f64, hw: f64) {
        let m = r + hw + 1.0;
        let Some((x0, x1, y0, y1)) = self.touch(c.0 - m, c.0 + m, c.1 - m, c.1 + m) else {
            return;
        };
        for y in y0..y1 {
            for x in x0..x1 {
                let d = (x as f64 + 0.5 - c.0).hypot(y as f64 + 0.5 - c.1);
                let cov = (hw + 0.5 - (d - r).abs()).clamp(0.0, 1.0);
                if cov > 0.0 {
                    self.put(x, y, cov as f32);
                }
            }
        }
    }

    /// Blend `color` with opacity `alpha`·coverage onto `img`, then clear.
    pub fn composite(&mut self, img: &mut RgbImage, color: Rgb<u8>, alpha: f32) {
        let Some((x0, x1, y0, y1)) = self.dirty.take() else {
            return;
        };
        let (iw, ih) = (i64::from(img.width()), i64::from(img.height()));
        for y in y0..y1 {
            for x in x0..x1 {
                let i = self.index(x, y);
                let c = self.cov[i];
                if c <= 0.0 {
                    continue;
                }
                self.cov[i] = 0.0;
                if !(0..iw).contains(&x) || !(0..ih).contains(&y) {
                    continue;
                }
                let a = (c * alpha).clamp(0.0, 1.0);
                let px = img.get_pixel_mut(x as u32, y as u32);
                for k in 0..3 {
                    let v = f32::from(px.0[k]) * (1.0 - a) + f32::from(color.0[k]) * a;
                    px.0[k] = v.round().clamp(0.0, 255.0) as u8;
                }
            }
        }
    }
}

/// Cut a pixel polyline into dashes of length `on` separated by gaps `off`.
pub fn dashes(line: &[(f64, f64)], on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let Some(&start) = line.first() else {
        return out;
    };
    let period = on + off;
    let mut phase = 0.0_f64; // position within the current period
    let mut cur = vec![start];
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let mut done = 0.0;
        while done < len {
            let drawing = phase < on;
            let to_boundary = if drawing { on - phase } else { period - phase };
            let step = to_boundary.min(len - done);
            done += step;
            phase += step;
            let t = done / len;
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            if drawing {
                cur.push(p);
            }
            if phase >= period - 1e-9 {
                phase = 0.0;
                cur = vec![p];
            } else if drawing && phase >= on - 1e-9 {
                out.push(std::mem::take(&mut cur));
            }
        }
    }
    if cur.len() > 1 && phase < on {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dashes_alternate_and_cover_on_fraction() {
        let line: Vec<(f64, f64)> = (0..=100).map(|i| (f64::from(i), 0.0)).collect();
        let d = dashes(&line, 6.0, 4.0);
        assert_eq!(d.len(), 10);
        let total: f64 = d
            .iter()
            .map(|dash| dash.windows(2).map(|w| w[1].0 - w[0].0).sum::<f64>())
            .sum();
        assert!((total - 60.0).abs() < 1e-9, "{total}");
        assert!((d[1][0].0 - 10.0).abs() < 1e-9);
    }

    #[test]
    fn lines_are_anti_aliased_and_overlaps_do_not_add_up() {
        let mut img = RgbImage::from_pixel(40, 40, Rgb([255, 255, 255]));
        let mut m = Mask::new(40, 40);
        m.segment((5.0, 5.3), (35.0, 20.0), 1.0);
        m.segment((5.0, 5.3), (35.0, 20.0), 1.0);
        m.composite(&mut img, Rgb([0, 0, 0]), 0.5);
        let levels: Vec<u8> = img.pixels().map(|p| p.0[0]).collect();
        assert!(
            levels.iter().all(|&v| v >= 127),
            "a pixel got darker than 50 %"
        );
        assert!(levels.iter().filter(|&&v| v > 127 && v < 255).count() > 10);
        // composite cleared the mask
        m.composite(&mut img, Rgb([0, 0, 0]), 1.0);
        assert!(img.pixels().all(|p| p.0[0] >= 127));
    }

    #[test]
    fn rect_covers_the_pixels_with_centres_inside_and_clips() {
        let mut img = RgbImage::from_pixel(10, 10, Rgb([255, 255, 255]));
        let mut m = Mask::new(10, 10);
        m.rect(2.0, 3.0, 5.0, 4.0);
        m.rect(-5.0, 8.0, 50.0, 50.0);
        m.composite(&mut img, Rgb([0, 0, 0]), 1.0);
        let dark = |x, y| img.get_pixel(x, y).0 == [0, 0, 0];
        assert!(dark(2, 3) && dark(4, 3) && !dark(5, 3) && !dark(2, 4));
        assert!(dark(0, 9) && dark(9, 8) && !dark(0, 7));
    }
}
