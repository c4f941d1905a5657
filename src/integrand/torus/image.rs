//! An HDR image as an integrand on T² (issue 7): its luminance as
//! piecewise-constant pixels, built on [`Pixels`] (exact integral = pixel
//! mean, exact Fourier coefficients = DFT × sinc factors, exact separable
//! envelope tail).
//!
//! Orientation: column i (from the left) covers x ∈ [i/W, (i+1)/W); the top
//! row covers the largest y, [(H−1)/H, 1), so the picture appears upright in
//! the (x, y) plane. Luminance is Rec. 709, 0.2126 R + 0.7152 G + 0.0722 B of
//! linear RGB ([`crate::io::HdrImage::luminance`]).

use super::Pixels;
use crate::error::Result;
use crate::integrand::TorusIntegrandDescriptor;
use crate::integrand::{Envelope, TorusIntegrand};
use crate::io::hdr::{BUILTIN_NAME, is_builtin, load_image};
use crate::theory::IntegrandClass;
use rustfft::num_complex::Complex64;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// The luminance of an image file as a function on T².
#[derive(Debug, Clone)]
pub struct Image {
    path: String,
    pixels: Arc<Pixels>,
}

fn loaded() -> &'static Mutex<HashMap<String, Arc<Pixels>>> {
    static LOADED: OnceLock<Mutex<HashMap<String, Arc<Pixels>>>> = OnceLock::new();
    LOADED.get_or_init(|| Mutex::new(HashMap::new()))
}

impl Image {
    /// The image at `path` (Radiance .hdr, OpenEXR, or `builtin` /
    /// [`BUILTIN_NAME`]). Decoded and transformed once per path per process
    /// and shared (a file changed while mcvar runs is not re-read).
    pub fn load(path: &str) -> Result<Self> {
        let key = if is_builtin(path) { BUILTIN_NAME } else { path };
        let mut map = loaded().lock().unwrap_or_else(|e| e.into_inner());
        let pixels = match map.get(key) {
            Some(p) => p.clone(),
            None => {
                let img = load_image(key)?;
                let lum = img.luminance();
                let (w, h) = (img.width, img.height);
                // Pixels' row j is y ∈ [j/H, (j+1)/H): the image's row H−1−j.
                let values: Vec<f64> = (0..h)
                    .rev()
                    .flat_map(|r| lum[r * w..(r + 1) * w].iter().copied())
                    .collect();
                let p = Arc::new(Pixels::new(w, h, values, key)?);
                map.insert(key.to_string(), p.clone());
                p
            }
        };
        Ok(Image {
            path: key.to_string(),
            pixels,
        })
    }

    /// The underlying pixel grid (row j = y ∈ [j/H, (j+1)/H), bottom row first).
    pub fn pixels(&self) -> &Pixels {
        &self.pixels
    }
}

impl TorusIntegrand for Image {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("image:path={}", self.path)
    }
    fn dim(&self) -> usize {
        2
    }
    fn value(&self, x: &[f64]) -> f64 {
        self.pixels.value(x)
    }
    fn integral(&self) -> f64 {
        self.pixels.integral()
    }
    fn l2_norm_sq(&self) -> f64 {
        self.pixels.l2_norm_sq()
    }
    fn fourier(&self, omega: &[i64]) -> Complex64 {
        self.pixels.fourier(omega)
    }
    fn envelope(&self, rho_min: f64) -> Envelope {
        self.pixels.envelope(rho_min)
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::WorstCase
    }
    fn concentration(&self) -> Option<crate::integrand::Concentration> {
        self.pixels.concentration()
    }
    fn box_integral(&self, lo: &[f64], hi: &[f64]) -> Option<f64> {
        self.pixels.box_integral(lo, hi)
    }
    fn tabulated(&self) -> bool {
        true
    }
}

/// The registry entry: Fig. 6(c), a real integrand.
pub const DESCRIPTOR: TorusIntegrandDescriptor = TorusIntegrandDescriptor {
    name: "image",
    summary: "luminance of an HDR image as pixels on T^2 (top row = largest y); F^ = DFT x sinc",
    keys: &[crate::io::PATH_KEY],
    build: |spec, dim| {
        super::only_2d("image", dim)?;
        let path = spec.string("path", crate::io::BUILTIN_NAME)?;
        Ok(Box::new(
            Image::load(&path).map_err(|e| e.in_key("integrand key image:path"))?,
        ))
    },
};
