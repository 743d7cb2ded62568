//! Raster figures for the `eells` CLI.
//!
//! Everything is drawn in software onto an [`image::RgbImage`]; text uses the
//! public-domain 8×8 bitmap glyphs embedded in the `font8x8` crate, so no
//! system font, fontconfig or freetype is ever needed.

pub mod coverage;
pub mod frames;
pub mod plot;
pub mod plot2d;
pub mod raster;
pub mod sphere;
pub mod text;

use font8x8::UnicodeFonts;
use font8x8::{BASIC_FONTS, BLOCK_FONTS, BOX_FONTS, GREEK_FONTS, LATIN_FONTS, MISC_FONTS};
use image::{Rgb, RgbImage};

/// Width and height of one unscaled glyph cell, in pixels.
pub const GLYPH_PX: u32 = 8;

/// The 8×8 bitmap of `c` (one byte per row, bit 0 = leftmost pixel).
/// Characters the font lacks are drawn as `?`.
fn glyph(c: char) -> [u8; 8] {
    BASIC_FONTS
        .get(c)
        .or_else(|| LATIN_FONTS.get(c))
        .or_else(|| GREEK_FONTS.get(c))
        .or_else(|| BOX_FONTS.get(c))
        .or_else(|| BLOCK_FONTS.get(c))
        .or_else(|| MISC_FONTS.get(c))
        .or_else(|| BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

/// Width in pixels of `text` drawn at integer `scale` (8·scale per character).
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = u32::try_from(text.chars().count()).unwrap_or(u32::MAX);
    n.saturating_mul(GLYPH_PX.saturating_mul(scale.max(1)))
}

/// Draw `text` with its top-left corner at (`x`, `y`), each glyph pixel
/// becoming a `scale`×`scale` block. Pixels outside the image are clipped.
pub fn draw_text(img: &mut RgbImage, x: i64, y: i64, text: &str, scale: u32, color: Rgb<u8>) {
    let s = i64::from(scale.max(1));
    let (w, h) = (i64::from(img.width()), i64::from(img.height()));
    for (i, c) in text.chars().enumerate() {
        let gx = x + (i as i64) * 8 * s;
        if gx >= w {
            break;
        }
        if gx + 8 * s <= 0 {
            continue;
        }
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) == 0 {
                    continue;
                }
                for dy in 0..s {
                    for dx in 0..s {
                        let px = gx + col * s + dx;
                        let py = y + row as i64 * s + dy;
                        if (0..w).contains(&px) && (0..h).contains(&py) {
                            img.put_pixel(px as u32, py as u32, color);
                        }
                    }
                }
            }
        }
    }
}

/// Like [`draw_text`], but first draws a one-pixel `halo` around every glyph so
/// the text stays legible on top of lines and shading.
pub fn draw_text_halo(
    img: &mut RgbImage,
    x: i64,
    y: i64,
    text: &str,
    scale: u32,
    color: Rgb<u8>,
    halo: Rgb<u8>,
) {
    for (dx, dy) in [
        (-1, 0),
        (1, 0),
        (0, -1),
        (0, 1),
        (-1, -1),
        (1, 1),
        (-1, 1),
        (1, -1),
    ] {
        draw_text(img, x + dx, y + dy, text, scale, halo);
    }
    draw_text(img, x, y, text, scale, color);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_width_counts_chars_not_bytes() {
        assert_eq!(text_width("abc", 1), 24);
        assert_eq!(text_width("Ψ0.2", 2), 64);
        assert_eq!(text_width("", 2), 0);
    }

    #[test]
    fn draw_text_sets_pixels_inside_its_box_only() {
        let mut img = RgbImage::from_pixel(40, 20, Rgb([255, 255, 255]));
        draw_text(&mut img, 2, 3, "A", 2, Rgb([0, 0, 0]));
        let mut dark = 0;
        for (x, y, p) in img.enumerate_pixels() {
            if p.0 == [0, 0, 0] {
                dark += 1;
                assert!((2..18).contains(&x) && (3..19).contains(&y), "({x},{y})");
            }
        }
        assert!(dark > 20, "glyph drew {dark} pixels");
        // 'A' in font8x8 has its apex at the top centre: row 0 is 0x0C (cols 2,3).
        assert_eq!(img.get_pixel(2 + 2 * 2, 3).0, [0, 0, 0]);
        assert_eq!(img.get_pixel(2, 3).0, [255, 255, 255]);
    }

    #[test]
    fn draw_text_clips_without_panicking() {
        let mut img = RgbImage::new(10, 10);
        draw_text(&mut img, -30, -5, "hello world", 3, Rgb([255, 0, 0]));
        draw_text(&mut img, 8, 8, "xyz", 1, Rgb([255, 0, 0]));
        draw_text_halo(
            &mut img,
            i64::MAX / 4,
            0,
            "far",
            1,
            Rgb([1, 1, 1]),
            Rgb([2, 2, 2]),
        );
    }
}
