//! Colours and text sizes shared by the plotters figures.

use plotters::style::{IntoFont, RGBColor, TextStyle};

use super::text::FAMILY;

/// Black.
pub const BLACK: RGBColor = RGBColor(0, 0, 0);
/// Dark ink of titles and labels.
pub const INK: RGBColor = RGBColor(30, 30, 40);
/// White.
pub const WHITE: RGBColor = RGBColor(255, 255, 255);
/// Mid grey (frames of secondary things).
pub const GREY: RGBColor = RGBColor(128, 128, 128);
/// Light grey (bands, grid).
pub const LIGHT: RGBColor = RGBColor(215, 215, 215);
/// Desired path.
pub const RED: RGBColor = RGBColor(215, 30, 30);
/// RMRC.
pub const BLUE: RGBColor = RGBColor(35, 85, 205);
/// Posture controller.
pub const GREEN: RGBColor = RGBColor(20, 150, 50);
/// Reachable workspace.
pub const YELLOW: RGBColor = RGBColor(250, 236, 150);
/// q_pred.
pub const ORANGE: RGBColor = RGBColor(230, 130, 0);

/// Size of figure titles.
pub const TITLE_PX: f64 = 22.0;
/// Size of panel captions.
pub const CAPTION_PX: f64 = 16.0;
/// Size of tick labels, legends and notes.
pub const LABEL_PX: f64 = 13.0;

/// The embedded font at size `px` in `color`.
pub fn font(px: f64, color: RGBColor) -> TextStyle<'static> {
    super::text::register_with_plotters();
    (FAMILY, px).into_font().color(&color)
}
