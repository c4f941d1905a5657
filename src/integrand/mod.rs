//! Integrands with exact integrals and exact Fourier coefficients.

pub mod envelope;
pub mod sphere;
pub mod torus;

use crate::error::{Error, Result};
use crate::params::Spec;
use crate::theory::IntegrandClass;
pub use envelope::Envelope;

/// A complex number (re, im), enough for Fourier coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Complex {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Complex {
    /// |z|².
    pub fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    /// r·e^{iθ}.
    pub fn polar(r: f64, theta: f64) -> Self {
        let (s, c) = theta.sin_cos();
        Complex {
            re: r * c,
            im: r * s,
        }
    }
}

/// A function F on T^d with exact ∫F, ∫|F|² and Fourier coefficients
/// F̂(ω) = ∫ F(x) e^{−2πiω·x} dx, ω ∈ Z^d.
pub trait TorusIntegrand: Send + Sync {
    /// Canonical spec with every parameter, e.g. `disk:r=0.25,cx=0.5,cy=0.5`.
    fn spec(&self) -> String;
    /// The dimension d.
    fn dim(&self) -> usize;
    /// F(x), x ∈ [0, 1)^d.
    fn value(&self, x: &[f64]) -> f64;
    /// ∫F = F̂(0), exact.
    fn integral(&self) -> f64;
    /// ∫|F|² = Σ_ω |F̂(ω)|² (Parseval), exact.
    fn l2_norm_sq(&self) -> f64;
    /// F̂(ω), exact.
    fn fourier(&self, omega: &[i64]) -> Complex;
    /// |F̂(ω)|², the power spectrum P_F(ω).
    fn power(&self, omega: &[i64]) -> f64 {
        self.fourier(omega).norm_sqr()
    }
    /// A radial, decreasing bound on |F̂(ω)|² valid for |ω| ≥ `rho_min` > 0:
    /// the basis of every truncation bound.
    fn envelope(&self, rho_min: f64) -> Envelope;
    /// The integrand's class in §6, which fixes the theoretical rates.
    fn class(&self) -> IntegrandClass;
}

/// What `mcvar list` prints about an integrand.
pub struct IntegrandInfo {
    /// The name used on the command line.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// Its keys with their defaults.
    pub keys: &'static str,
}

/// The torus integrands, in the order `mcvar list` shows them.
pub const TORUS_INTEGRANDS: &[IntegrandInfo] = &[
    IntegrandInfo {
        name: "disk",
        summary: "indicator of a disk of radius r centred at (cx, cy); F^ from r J1(2 pi r |w|)/|w|",
        keys: "r=0.25 (0 < r <= 0.5), cx=0.5, cy=0.5",
    },
    IntegrandInfo {
        name: "gaussian",
        summary: "periodic Gaussian of unit mass, width sigma, centred at (cx, cy); F^ = exp(-2 pi^2 sigma^2 |w|^2)",
        keys: "sigma=0.25 (sigma > 0), cx=0.5, cy=0.5",
    },
    IntegrandInfo {
        name: "image",
        summary: "luminance of an HDR image as pixels on T^2 (top row = largest y); F^ = DFT x sinc",
        keys: "path=builtin:venice_sunset_1k.hdr (a .hdr or .exr file; no ',' in the path)",
    },
];

/// Builds a torus integrand from a `NAME[:key=value,...]` spec.
pub fn torus_integrand(text: &str) -> Result<Box<dyn TorusIntegrand>> {
    let mut spec = Spec::parse("integrand", text)?;
    let f: Box<dyn TorusIntegrand> = match spec.name.as_str() {
        "disk" => {
            let r = spec.f64("r", 0.25)?;
            let c = [spec.f64("cx", 0.5)?, spec.f64("cy", 0.5)?];
            spec.finish(&["r", "cx", "cy"])?;
            Box::new(torus::Disk::new(r, c)?)
        }
        "gaussian" => {
            let sigma = spec.f64("sigma", 0.25)?;
            let c = [spec.f64("cx", 0.5)?, spec.f64("cy", 0.5)?];
            spec.finish(&["sigma", "cx", "cy"])?;
            Box::new(torus::Gaussian::new(sigma, c)?)
        }
        "image" => {
            let path = spec.string("path", crate::io::BUILTIN_NAME)?;
            spec.finish(&["path"])?;
            Box::new(torus::Image::load(&path).map_err(|e| e.in_key("integrand key image:path"))?)
        }
        other => {
            let names: Vec<&str> = TORUS_INTEGRANDS.iter().map(|s| s.name).collect();
            return Err(Error::param(
                "integrand",
                other,
                format!("one of {}", names.join(", ")),
            ));
        }
    };
    Ok(f)
}
