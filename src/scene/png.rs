//! AO images as 8-bit grayscale PNG: linear AO in [0, 1] encoded with the
//! sRGB transfer function (IEC 61966-2-1), missed pixels black.

use super::render::AoImage;
use crate::error::{Error, Result};
use image::ImageEncoder;
use image::codecs::png::PngEncoder;
use std::path::Path;

/// The sRGB encoding of a linear value, clamped to [0, 1]:
/// 12.92·c for c ≤ 0.0031308, else 1.055·c^(1/2.4) − 0.055.
pub fn srgb_encode(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The 8-bit gray level of a linear value: round(255·srgb(c)).
pub fn gray8(c: f64) -> u8 {
    (255.0 * srgb_encode(c)).round() as u8
}

/// `img` as the bytes of a PNG file, encoded in memory (so that writing
/// it is one checked [`crate::io::output`] write).
pub fn encode_png(img: &AoImage) -> Result<Vec<u8>> {
    let bytes: Vec<u8> = img.values.iter().map(|v| v.map_or(0, gray8)).collect();
    encode_gray8(&bytes, img.width, img.height)
}

/// 8-bit gray levels, `width` × `height` row-major from the top-left, as
/// the bytes of a PNG file (color type 0, bit depth 8; no gamma chunk: the
/// levels are written as given).
pub fn encode_gray8(levels: &[u8], width: usize, height: usize) -> Result<Vec<u8>> {
    let mut png = Vec::new();
    PngEncoder::new(&mut png)
        .write_image(
            levels,
            width as u32,
            height as u32,
            image::ExtendedColorType::L8,
        )
        .map_err(|e| Error::InvalidParameter {
            param: crate::Param::ImageSize,
            value: format!("{width}x{height}"),
            allowed: format!("an image PNG can encode ({e})"),
        })?;
    Ok(png)
}

/// Writes `img` as a PNG file at `path`, whole or not at all (see
/// [`crate::io::output`]): a failure is an [`Error::Output`] naming it.
pub fn write_png(img: &AoImage, path: &Path) -> Result<()> {
    crate::io::output::write_file(path, encode_png(img)?)
}
