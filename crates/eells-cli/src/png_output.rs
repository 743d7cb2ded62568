//! The one PNG writer of the CLI: every picture a command writes is encoded by [`encode`]
//! and reaches its file through [`write()`] (or, for a whole output directory, through
//! [`crate::output_dir::OutputDir`]), so that a file is either complete or untouched.

use std::path::Path;

use image::RgbImage;

use crate::commands::{write_atomically, CliError};

/// `img` as PNG bytes.
pub fn encode(img: &RgbImage) -> Vec<u8> {
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .expect("PNG encoding into memory cannot fail");
    bytes
}

/// Encode `img` as PNG and write it atomically to `path` (a temporary file in the same
/// directory, renamed into place).
pub fn write(path: &Path, img: &RgbImage) -> Result<(), CliError> {
    write_atomically(path, &encode(img))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_readable_png_and_names_unwritable_paths() {
        let dir = tempfile::tempdir().unwrap();
        let img = RgbImage::from_fn(7, 5, |x, y| image::Rgb([x as u8 * 30, y as u8 * 40, 9]));
        let path = dir.path().join("a.png");
        write(&path, &img).unwrap();
        assert_eq!(image::open(&path).unwrap().to_rgb8(), img);
        // nothing else is left in the directory
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

        let bad = dir.path().join("no/such/dir/a.png");
        let err = write(&bad, &img).unwrap_err().to_string();
        assert!(
            err.starts_with(&format!("{}: cannot write:", bad.display())),
            "{err}"
        );
        assert!(!bad.exists());
    }
}
