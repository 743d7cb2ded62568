//! A plotters drawing backend on an [`RgbImage`] that draws lines, paths and circles through
//! the shared anti-aliased rasteriser ([`super::coverage`]) and text with the embedded font
//! ([`super::text`]), so that plotters' charts and the custom renderers look alike.
//!
//! plotters lays out the charts (axes, ticks, labels, legends, series) and hands the backend
//! integer pixel coordinates; a coordinate means the pixel's centre, so a one-pixel line on
//! it covers exactly one pixel row or column.

use std::convert::Infallible;

use image::{Rgb, RgbImage};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, IntoDrawingArea};
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::FontTransform;
use plotters_backend::{
    BackendColor, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

use super::coverage::Mask;
use super::text;

/// A drawing error of [`Canvas`] (it has none of its own).
pub type DrawError = DrawingErrorKind<Infallible>;

/// A plotters drawing area on a [`Canvas`].
pub type Area<'a> = DrawingArea<Canvas<'a>, Shift>;

/// A drawing error of plotters on a [`Canvas`]: never happens, as nothing but memory is
/// written.
pub type AreaError = plotters::drawing::DrawingAreaErrorKind<Infallible>;

/// The backend: the image being drawn and a coverage mask of its size.
pub struct Canvas<'a> {
    img: &'a mut RgbImage,
    mask: Mask,
}

impl<'a> Canvas<'a> {
    /// A backend drawing onto `img`.
    pub fn new(img: &'a mut RgbImage) -> Self {
        text::register_with_plotters();
        let mask = Mask::new(img.width(), img.height());
        Canvas { img, mask }
    }

    /// The root drawing area of plotters on `img`.
    pub fn area(img: &'a mut RgbImage) -> Area<'a> {
        Canvas::new(img).into_drawing_area()
    }

    fn paint(&mut self, color: BackendColor) {
        let (r, g, b) = color.rgb;
        self.mask
            .composite(self.img, Rgb([r, g, b]), color.alpha as f32);
    }
}

/// The centre of pixel `p`.
fn centre(p: (i32, i32)) -> (f64, f64) {
    (f64::from(p.0) + 0.5, f64::from(p.1) + 0.5)
}

/// Half the stroke width of `style`, at least half a pixel.
fn half_width<S: BackendStyle>(style: &S) -> f64 {
    f64::from(style.stroke_width().max(1)) / 2.0
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.img.dimensions()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawError> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawError> {
        Ok(())
    }

    fn draw_pixel(&mut self, point: (i32, i32), color: BackendColor) -> Result<(), DrawError> {
        self.mask.cover(i64::from(point.0), i64::from(point.1), 1.0);
        self.paint(color);
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: (i32, i32),
        to: (i32, i32),
        style: &S,
    ) -> Result<(), DrawError> {
        self.mask
            .segment(centre(from), centre(to), half_width(style));
        self.paint(style.color());
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: (i32, i32),
        bottom_right: (i32, i32),
        style: &S,
        fill: bool,
    ) -> Result<(), DrawError> {
        let (l, t) = (f64::from(upper_left.0), f64::from(upper_left.1));
        let (r, b) = (f64::from(bottom_right.0), f64::from(bottom_right.1));
        if fill {
            // both corners inclusive, as in plotters' bitmap backend
            self.mask.rect(l, t, r + 1.0, b + 1.0);
        } else {
            let (l, t, r, b) = (l + 0.5, t + 0.5, r + 0.5, b + 0.5);
            let ring = [(l, t), (r, t), (r, b), (l, b), (l, t)];
            self.mask.polyline(&ring, half_width(style));
        }
        self.paint(style.color());
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = (i32, i32)>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawError> {
        let points: Vec<(f64, f64)> = path.into_iter().map(centre).collect();
        self.mask.polyline(&points, half_width(style));
        self.paint(style.color());
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: (i32, i32),
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawError> {
        let (c, r) = (centre(center), f64::from(radius));
        if fill {
            self.mask.disc(c, r);
        } else {
            self.mask.ring(c, r, half_width(style));
        }
        self.paint(style.color());
        Ok(())
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        s: &str,
        style: &T,
        pos: (i32, i32),
    ) -> Result<(), DrawError> {
        let px = style.size() as f32;
        let (w, h) = (f64::from(text::width(s, px)), f64::from(px));
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -w / 2.0,
            HPos::Right => -w,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0.0,
            VPos::Center => -h / 2.0,
            VPos::Bottom => -h,
        };
        let (dx, dy) = (dx.round() as i64, dy.round() as i64);
        let transform = style.transform();
        let (px0, py0) = (i64::from(pos.0), i64::from(pos.1));
        let mask = &mut self.mask;
        text::rasterise(s, px, |x, y, c| {
            let (x, y) = (x + dx, y + dy);
            let (x, y) = match transform {
                FontTransform::None => (x, y),
                FontTransform::Rotate90 => (-y, x),
                FontTransform::Rotate180 => (-x, -y),
                FontTransform::Rotate270 => (y, -x),
            };
            mask.cover(px0 + x, py0 + y, c);
        });
        self.paint(style.color());
        Ok(())
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        s: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawError> {
        let px = style.size() as f32;
        Ok((text::width(s, px).ceil() as u32, px.ceil() as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    #[test]
    fn a_chart_draws_anti_aliased_lines_and_text() {
        let mut img = RgbImage::from_pixel(200, 120, Rgb([255, 255, 255]));
        {
            let root = Canvas::area(&mut img);
            let mut chart = ChartBuilder::on(&root)
                .margin(5)
                .x_label_area_size(20)
                .y_label_area_size(30)
                .caption("|ω|(t), θ in °", (text::FAMILY, 14))
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)
                .unwrap();
            chart
                .configure_mesh()
                .label_style((text::FAMILY, 11))
                .draw()
                .unwrap();
            chart
                .draw_series(LineSeries::new(
                    (0..=50).map(|i| (f64::from(i) / 50.0, (f64::from(i) / 8.0).sin().abs())),
                    ShapeStyle::from(RGBColor(200, 0, 0)).stroke_width(2),
                ))
                .unwrap();
            root.present().unwrap();
        }
        let rgb = |p: &Rgb<u8>| p.0.map(i32::from);
        let reddish = img
            .pixels()
            .map(rgb)
            .filter(|[r, g, b]| *r > g + 40 && g == b)
            .count();
        let partial = img
            .pixels()
            .map(rgb)
            .filter(|[r, g, _]| *r > g + 20 && (60..230).contains(g))
            .count();
        assert!(
            reddish > 80 && partial > 20,
            "{reddish} red, {partial} partial"
        );
        // the caption is drawn in the top rows
        let dark_top = (0..200)
            .flat_map(|x| (0..20).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0[0] < 100)
            .count();
        assert!(dark_top > 30, "{dark_top}");
    }
}
