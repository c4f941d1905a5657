//! AO images as 8-bit grayscale PNG: linear AO in [0, 1] encoded with the
//! sRGB transfer function (IEC 61966-2-1), missed pixels black.

use super::render::AoImage;
use crate::error::{Error, Result};
use image::ImageEncoder;
use image::codecs::png::PngEncoder;
use std::io::Write;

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

/// Writes `img` as a PNG to `out`; `path` names it in errors.
pub fn write_png(img: &AoImage, out: impl Write, path: &str) -> Result<()> {
    let bytes: Vec<u8> = img.values.iter().map(|v| v.map_or(0, gray8)).collect();
    PngEncoder::new(out)
        .write_image(
            &bytes,
            img.width as u32,
            img.height as u32,
            image::ExtendedColorType::L8,
        )
        .map_err(|e| Error::Output {
            path: path.to_string(),
            message: e.to_string(),
        })
}
