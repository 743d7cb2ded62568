//! The one font of the CLI's figures: DejaVu Sans (`assets/fonts/`, see `assets/README.md`),
//! embedded so that no system font, fontconfig or freetype is ever needed, and rasterised with
//! `ab_glyph`, anti-aliased and with the whole of the font's Unicode (|ω|, °, θ, ², α, Ψ,
//! σ₁/σ₂, π …).
//!
//! Sizes are `ab_glyph` pixel scales, as in plotters' font sizes: the height from the font's
//! descent to its ascent (about 1.16 em for this font). A text's box is its advance width by
//! that height; its top edge is the ascent line.

use std::sync::{Once, OnceLock};

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use image::{Rgb, RgbImage};

use super::coverage::Mask;

/// DejaVu Sans 2.37.
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name under which the font is registered with plotters.
pub const FAMILY: &str = "DejaVu Sans";

/// The parsed font.
fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("the embedded font is valid"))
}

/// Register the font with plotters as [`FAMILY`] (once; later calls do nothing), so that
/// plotters' text styles resolve to it.
pub fn register_with_plotters() {
    static DONE: Once = Once::new();
    DONE.call_once(|| {
        let registered =
            plotters::style::register_font(FAMILY, plotters::style::FontStyle::Normal, FONT_BYTES);
        assert!(registered.is_ok(), "the embedded font is valid");
    });
}

/// Advance width of `text` at size `px`, in pixels (kerning included).
pub fn width(text: &str, px: f32) -> f32 {
    let f = font().as_scaled(PxScale::from(px));
    let mut caret = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        caret += f.h_advance(id);
        prev = Some(id);
    }
    caret
}

/// Coverage of `text` at size `px` with its box's top-left corner at (0, 0): calls `put`
/// with each covered pixel (relative to that corner) and its coverage in (0, 1].
pub fn rasterise(text: &str, px: f32, mut put: impl FnMut(i64, i64, f32)) {
    let scale = PxScale::from(px);
    let f = font().as_scaled(scale);
    let ascent = f.ascent();
    let mut caret = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scale, point(caret, ascent));
        if let Some(outline) = font().outline_glyph(glyph) {
            let b = outline.px_bounds();
            let (x0, y0) = (b.min.x as i64, b.min.y as i64);
            outline.draw(|x, y, cov| {
                if cov > 0.0 {
                    put(x0 + i64::from(x), y0 + i64::from(y), cov);
                }
            });
        }
        caret += f.h_advance(id);
        prev = Some(id);
    }
}

/// A mask around the box of `text` at (x, y) with `margin` pixels to spare on every side.
fn mask_for(x: i64, y: i64, text: &str, px: f32, margin: i64) -> Mask {
    let slack = (px * 0.3).ceil() as i64 + margin + 1;
    let w = width(text, px).ceil() as i64 + 2 * slack;
    let h = px.ceil() as i64 + 2 * slack;
    let clamp = |v: i64| u32::try_from(v.clamp(1, 1 << 14)).unwrap_or(1);
    Mask::window(x - slack, y - slack, clamp(w), clamp(h))
}

/// Draw `text` at size `px` with its box's top-left corner at (x, y) (pixels outside the image
/// are clipped).
pub fn draw(img: &mut RgbImage, x: f64, y: f64, text: &str, px: f32, color: Rgb<u8>) {
    let (x, y) = (x.round() as i64, y.round() as i64);
    let mut mask = mask_for(x, y, text, px, 0);
    rasterise(text, px, |dx, dy, c| mask.cover(x + dx, y + dy, c));
    mask.composite(img, color, 1.0);
}

/// Like [`draw`], on a one-pixel `halo` around every glyph, so that the text stays legible on
/// top of lines and shading.
pub fn draw_with_halo(
    img: &mut RgbImage,
    at: (f64, f64),
    text: &str,
    px: f32,
    color: Rgb<u8>,
    halo: Rgb<u8>,
) {
    let (x, y) = (at.0.round() as i64, at.1.round() as i64);
    let mut mask = mask_for(x, y, text, px, 1);
    rasterise(text, px, |dx, dy, c| mask.cover(x + dx, y + dy, c));
    mask.dilate(1);
    mask.composite(img, halo, 1.0);
    draw(img, x as f64, y as f64, text, px, color);
}

/// Draw `text` centred horizontally on x, top at y.
pub fn draw_centred(img: &mut RgbImage, x: f64, y: f64, text: &str, px: f32, color: Rgb<u8>) {
    draw(
        img,
        x - f64::from(width(text, px)) / 2.0,
        y,
        text,
        px,
        color,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_grow_with_text_and_size() {
        assert_eq!(width("", 14.0), 0.0);
        let (a, ab) = (width("a", 14.0), width("ab", 14.0));
        assert!(a > 4.0 && ab > a + 4.0, "{a} {ab}");
        assert!((width("ab", 28.0) - 2.0 * ab).abs() < 0.5);
    }

    #[test]
    fn unicode_labels_have_glyphs() {
        let f = font();
        for c in "|ω|°θ²αΨσ₁₂πΩ×≥…–".chars() {
            assert_ne!(f.glyph_id(c).0, 0, "no glyph for {c:?}");
        }
    }

    #[test]
    fn text_is_anti_aliased_and_inside_its_box() {
        let mut img = RgbImage::from_pixel(80, 30, Rgb([255, 255, 255]));
        draw(&mut img, 5.0, 4.0, "Ag|ω|", 16.0, Rgb([0, 0, 0]));
        let w = width("Ag|ω|", 16.0);
        let (mut dark, mut grey) = (0, 0);
        for (x, y, p) in img.enumerate_pixels() {
            if p.0[0] < 255 {
                let (x, y) = (f64::from(x), f64::from(y));
                assert!(x >= 4.0 && x <= 6.0 + f64::from(w) && (3.0..22.0).contains(&y));
                if p.0[0] < 60 {
                    dark += 1;
                } else {
                    grey += 1;
                }
            }
        }
        assert!(dark > 30 && grey > 20, "{dark} dark, {grey} grey pixels");
    }

    #[test]
    fn halo_surrounds_the_glyphs_and_far_text_is_clipped() {
        let mut img = RgbImage::from_pixel(40, 20, Rgb([0, 0, 255]));
        let (ink, halo) = (Rgb([0, 0, 0]), Rgb([255, 255, 255]));
        draw_with_halo(&mut img, (2.0, 2.0), "l", 14.0, ink, halo);
        // halo pixels turn the blue background light, glyph pixels dark
        assert!(img.pixels().filter(|p| p.0[0] > 200).count() > 10);
        assert!(img.pixels().filter(|p| p.0[2] < 80).count() > 5);
        draw(&mut img, -500.0, 1e9, "far away", 14.0, ink);
        draw_with_halo(&mut img, (1e12, 3.0), "far", 14.0, ink, halo);
    }
}
