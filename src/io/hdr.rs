//! Radiance RGBE (.hdr) and OpenEXR images as linear RGB in f32, through the
//! `image` crate, with every failure an [`Error::Input`] naming the file.
//!
//! Radiance pixels decode as m · 2^(e − 136) (mantissa m, exponent byte e;
//! 0 when e = 0): the `image` crate's and stb_image's convention (Radiance's
//! own tools add 0.5 to m first). `paper/data/hdr_stats.py` is an
//! independent decoder of the same convention, the oracle of tests/hdr.rs.
//!
//! The path `builtin` (or `builtin:venice_sunset_1k.hdr`) selects the map
//! compiled into the binary, [`BUILTIN`]: Poly Haven's "Venice Sunset",
//! 1024 × 512 equirectangular, CC0 (paper/data/README.md).

use crate::error::{Error, Result};
use image::ImageFormat;
use std::io::Cursor;
use std::path::Path;

/// The bytes of paper/data/venice_sunset_1k.hdr.
pub const BUILTIN: &[u8] = include_bytes!("../../paper/data/venice_sunset_1k.hdr");
/// The canonical path of the built-in map: `builtin:venice_sunset_1k.hdr`.
pub const BUILTIN_NAME: &str = "builtin:venice_sunset_1k.hdr";

/// A decoded image: linear RGB, row-major, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct HdrImage {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// width × height pixels; pixel (x, y) (y from the top) at y·width + x.
    pub rgb: Vec<[f32; 3]>,
}

impl HdrImage {
    /// Rec. 709 / sRGB-primaries luminance 0.2126 R + 0.7152 G + 0.0722 B of
    /// every pixel (linear RGB, in f64), same layout as `rgb`.
    pub fn luminance(&self) -> Vec<f64> {
        self.rgb
            .iter()
            .map(|p| 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64)
            .collect()
    }

    /// Pixel (x, y), y from the top.
    pub fn pixel(&self, x: usize, y: usize) -> [f32; 3] {
        self.rgb[y * self.width + x]
    }
}

/// Whether `path` names the built-in map.
pub fn is_builtin(path: &str) -> bool {
    path == "builtin" || path == BUILTIN_NAME
}

/// Loads `path`: a Radiance .hdr or OpenEXR file (format from its first
/// bytes, else its extension), or the built-in map (see [`is_builtin`]).
pub fn load_image(path: &str) -> Result<HdrImage> {
    if is_builtin(path) {
        return decode(BUILTIN, BUILTIN_NAME);
    }
    if path.starts_with("builtin:") {
        return Err(Error::Input {
            path: path.to_string(),
            message: format!("the only built-in image is {BUILTIN_NAME}"),
        });
    }
    let bytes = std::fs::read(Path::new(path)).map_err(|e| Error::Input {
        path: path.to_string(),
        message: e.to_string(),
    })?;
    decode(&bytes, path)
}

/// Decodes `bytes`; `path` names them in errors and, when the content does
/// not say, its extension gives the format.
pub fn decode(bytes: &[u8], path: &str) -> Result<HdrImage> {
    let fail = |message: String| Error::Input {
        path: path.to_string(),
        message,
    };
    let format = match image::guess_format(bytes) {
        Ok(f) => f,
        Err(_) => ImageFormat::from_path(path).map_err(|_| {
            fail("unsupported format: mcvar reads Radiance .hdr and OpenEXR .exr".into())
        })?,
    };
    if !matches!(format, ImageFormat::Hdr | ImageFormat::OpenExr) {
        return Err(fail(format!(
            "unsupported format {format:?}: mcvar reads Radiance .hdr and OpenEXR .exr \
             (linear radiance)"
        )));
    }
    // The decoders return errors on bad input; catch_unwind is a second line
    // of defence so that no malformed file can abort the process.
    let decoded = std::panic::catch_unwind(|| {
        let mut reader = image::ImageReader::new(Cursor::new(bytes));
        reader.set_format(format);
        reader.decode().map(|img| img.into_rgb32f())
    })
    .map_err(|_| fail(format!("the {format:?} decoder failed on this file")))?
    .map_err(|e| fail(format!("corrupt or truncated {format:?} file: {e}")))?;
    let (width, height) = (decoded.width() as usize, decoded.height() as usize);
    if width == 0 || height == 0 {
        return Err(fail(format!(
            "the image is {width} x {height}: it has no pixels"
        )));
    }
    let rgb: Vec<[f32; 3]> = decoded.pixels().map(|p| p.0).collect();
    if let Some(k) = rgb.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(fail(format!(
            "pixel (x = {}, y = {}) is not finite: {:?}",
            k % width,
            k / width,
            rgb[k]
        )));
    }
    Ok(HdrImage { width, height, rgb })
}
