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

/// Where an integrand's energy sits: the smallest set of its pieces (pixels)
/// holding at least half of ∫F² (largest |F| first), its measure as a
/// fraction of the domain, and the share of ∫F² it holds. A Monte Carlo
/// trial of N points lands in it about N·`measure` times; when the trials
/// of a study together expect few such hits, their sample variance misses
/// most of the true variance (a heavy tail), and its z-score is meaningless:
/// the HDR map's sun is one such set (a pixel of 1024 × 512 with 75% of ∫F²).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Concentration {
    /// The set's measure, as a fraction of the domain's.
    pub measure: f64,
    /// The share of ∫F² in it (≥ 1/2).
    pub share: f64,
}

impl Concentration {
    /// From pieces (value, measure as a fraction of the domain): the
    /// largest |value| first until half of Σ value²·measure is held. None
    /// when F² integrates to 0.
    pub fn of_pieces(pieces: impl Iterator<Item = (f64, f64)>) -> Option<Self> {
        let mut p: Vec<(f64, f64)> = pieces.map(|(v, m)| (v * v, m)).collect();
        let total: f64 = p.iter().map(|(e, m)| e * m).sum();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        p.sort_by(|a, b| b.0.total_cmp(&a.0));
        let (mut held, mut measure) = (0.0, 0.0);
        for (e, m) in p {
            held += e * m;
            measure += m;
            if held >= 0.5 * total {
                break;
            }
        }
        Some(Concentration {
            measure,
            share: held / total,
        })
    }
}

/// Checks a W × H grid of pixel values (row-major): nonempty, W·H values,
/// all finite. The image integrands on T² and S² share it.
pub fn check_pixel_grid(w: usize, h: usize, values: &[f64]) -> Result<()> {
    if w == 0 || h == 0 || w.checked_mul(h) != Some(values.len()) {
        return Err(Error::param(
            "image size",
            format!("{w} x {h} with {} values", values.len()),
            "a nonempty grid with W·H values",
        ));
    }
    if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(Error::param("pixel value", bad, "finite numbers"));
    }
    Ok(())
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
    /// Where its energy concentrates, for tabulated integrands (see
    /// [`Concentration`]); None for the analytic ones.
    fn concentration(&self) -> Option<Concentration> {
        None
    }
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

#[cfg(test)]
mod tests {
    use super::Concentration;

    #[test]
    fn concentration_takes_the_largest_pieces_until_half_the_energy() {
        // By hand: pieces (value, measure) (10, 0.01), (1, 0.49), (1, 0.5):
        // energies 1, 0.49, 0.5 of 1.99; the first alone holds 1/1.99 > 1/2.
        let c =
            Concentration::of_pieces([(1.0, 0.49), (10.0, 0.01), (-1.0, 0.5)].into_iter()).unwrap();
        assert_eq!(c.measure, 0.01);
        assert!((c.share - 1.0 / 1.99).abs() < 1e-15);
        // A constant: half the energy needs half the measure (0.25 + 0.25).
        let c = Concentration::of_pieces([(2.0, 0.25); 4].into_iter()).unwrap();
        assert_eq!((c.measure, c.share), (0.5, 0.5));
        assert!(Concentration::of_pieces([(0.0, 1.0)].into_iter()).is_none());
    }
}
