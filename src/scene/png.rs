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
    encode(levels, width, height, image::ExtendedColorType::L8)
}

/// `bytes` as a PNG of `width` × `height` pixels of `color`.
fn encode(
    bytes: &[u8],
    width: usize,
    height: usize,
    color: image::ExtendedColorType,
) -> Result<Vec<u8>> {
    let mut png = Vec::new();
    PngEncoder::new(&mut png)
        .write_image(bytes, width as u32, height as u32, color)
        .map_err(|e| Error::InvalidParameter {
            param: crate::Param::ImageSize,
            value: format!("{width}x{height}"),
            allowed: format!("an image PNG can encode ({e})"),
        })?;
    Ok(png)
}

/// 8-bit RGB triples, `width` × `height` row-major from the top-left, as
/// the bytes of a PNG file (color type 2, bit depth 8; no gamma chunk).
pub fn encode_rgb8(rgb: &[u8], width: usize, height: usize) -> Result<Vec<u8>> {
    encode(rgb, width, height, image::ExtendedColorType::Rgb8)
}

/// The standard base64 alphabet of RFC 4648, section 4.
const BASE64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// `bytes` in base64 (RFC 4648 section 4, `=`-padded, no line breaks).
pub fn base64(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let v = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(BASE64[(v >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// PNG bytes as a `data:image/png;base64,…` URI (RFC 2397), to embed in SVG.
pub fn png_data_uri(png: &[u8]) -> String {
    format!("data:image/png;base64,{}", base64(png))
}

/// Writes `img` as a PNG file at `path`, whole or not at all (see
/// [`crate::io::output`]): a failure is an [`Error::Output`] naming it.
pub fn write_png(img: &AoImage, path: &Path) -> Result<()> {
    crate::io::output::write_file(path, encode_png(img)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The test vectors of RFC 4648, section 10.
    #[test]
    fn base64_matches_the_rfc_4648_test_vectors() {
        for (input, want) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), want, "{input:?}");
        }
        // Every 6-bit value once: 0x00 0x10 0x83 … is "ABCD…" by the alphabet.
        assert_eq!(base64(&[0x00, 0x10, 0x83]), "ABCD");
        assert_eq!(base64(&[0xff, 0xff, 0xff]), "////");
        assert_eq!(base64(&[0xfb, 0xef, 0xbe]), "++++");
    }

    #[test]
    fn rgb_png_round_trips_through_the_decoder() {
        let rgb: Vec<u8> = (0..2 * 3 * 3).map(|i| (i * 13) as u8).collect();
        let png = encode_rgb8(&rgb, 3, 2).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!((img.width(), img.height()), (3, 2));
        assert_eq!(img.into_raw(), rgb);
        assert!(png_data_uri(&png).starts_with("data:image/png;base64,iVBORw0KGgo"));
    }
}
