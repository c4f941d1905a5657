//! Integrands on S² and H², one file each, behind [`SphereIntegrand`].
//!
//! On H² an integrand F is handled through its even extension F_e(x) = F(x)
//! for z ≥ 0, F(−x) below (paper/hemisphere.md): its angular spectrum is
//! that of F_e, which has even degrees only.

mod cap;
mod envmap;
mod sh;

pub use cap::{Cap, HemiCap};
pub use envmap::{Envmap, EnvmapGrid, nodes_per_row};
pub use sh::{HemiSh, Sh};

use crate::error::{Error, Result};
use crate::params::Spec;
use crate::sampler::sphere::SphereDomain;
use crate::theory::IntegrandClass;

use super::IntegrandInfo;

/// A function on S² (or H²) with exact integral and exact angular spectrum.
pub trait SphereIntegrand: Send + Sync {
    /// Canonical spec with every parameter.
    fn spec(&self) -> String;
    /// The domain it is defined on.
    fn domain(&self) -> SphereDomain;
    /// F(p) at a unit vector p (on H², z ≥ 0).
    fn value(&self, p: &[f64]) -> f64;
    /// ∫F over its domain, exact.
    fn integral(&self) -> f64;
    /// The angular power spectrum P_F(l) = (1/(2l+1))Σ_m |⟨F, Y_l^m⟩|² for
    /// l = 0..=lmax (of F_e on H²), exact.
    fn angular_power(&self, lmax: usize) -> Vec<f64>;
    /// Σ_{l≥1} (2l+1) P_F(l) = ∫F² − (∫F)²/(4π) over S² (of F_e on H²), exact.
    fn spectral_energy(&self) -> f64;
    /// An upper bound on Σ_{l>lmax} (2l+1) P_F(l).
    fn tail_bound(&self, lmax: usize) -> f64;
    /// The class of §6.
    fn class(&self) -> IntegrandClass;
    /// The largest l with P_F(l) ≠ 0, for band-limited integrands.
    fn band_limit(&self) -> Option<usize> {
        None
    }
    /// Where its energy concentrates, for tabulated integrands (see
    /// [`crate::integrand::Concentration`]); None for the analytic ones.
    fn concentration(&self) -> Option<crate::integrand::Concentration> {
        None
    }
}

/// The sphere integrands, in the order `mcvar list` shows them.
pub const SPHERE_INTEGRANDS: &[IntegrandInfo] = &[
    IntegrandInfo {
        name: "sh",
        summary: "real spherical harmonic Y_lm (band-limited); on the hemisphere l must be even",
        keys: "l=4, m=0 (|m| <= l)",
    },
    IntegrandInfo {
        name: "cap",
        summary: "indicator of the cap theta < theta0 about +z; zonal coefficients from P_{l-1} - P_{l+1}",
        keys: "theta=60 (degrees, 0 < theta < 180; on the hemisphere at most 90)",
    },
    IntegrandInfo {
        name: "envmap",
        summary: "luminance of an equirectangular HDR map (+z up = top row, phi from +x to +y); on H^2 the sky; exact SH spectrum by per-pixel quadrature",
        keys: "path=builtin:venice_sunset_1k.hdr (a .hdr or .exr file; no ',' in the path)",
    },
];

/// Builds a sphere or hemisphere integrand from a `NAME[:key=value,...]` spec.
pub fn sphere_integrand(text: &str, domain: SphereDomain) -> Result<Box<dyn SphereIntegrand>> {
    let mut spec = Spec::parse("integrand", text)?;
    let name = spec.name.clone();
    match name.as_str() {
        "sh" => {
            let l = spec.f64("l", 4.0)?;
            let m = spec.f64("m", 0.0)?;
            spec.finish(&["l", "m"])?;
            if !((0.0..=2048.0).contains(&l) && l.fract() == 0.0) {
                return Err(Error::param(
                    "integrand key sh:l",
                    l,
                    "an integer from 0 to 2048",
                ));
            }
            if !(m.fract() == 0.0 && m.abs() <= l) {
                return Err(Error::param(
                    "integrand key sh:m",
                    m,
                    format!("an integer with |m| <= l = {l}"),
                ));
            }
            let (l, m) = (l as usize, m as i64);
            Ok(match domain {
                SphereDomain::Sphere => Box::new(Sh { l, m }),
                SphereDomain::Hemisphere => Box::new(HemiSh::new(l, m)?),
            })
        }
        "cap" => {
            let theta = spec.f64("theta", 60.0)?;
            spec.finish(&["theta"])?;
            Ok(match domain {
                SphereDomain::Sphere => Box::new(Cap::new(theta)?),
                SphereDomain::Hemisphere => Box::new(HemiCap::new(theta)?),
            })
        }
        "envmap" => {
            let path = spec.string("path", crate::io::BUILTIN_NAME)?;
            spec.finish(&["path"])?;
            Ok(Box::new(
                Envmap::load(&path, domain).map_err(|e| e.in_key("integrand key envmap:path"))?,
            ))
        }
        other => {
            let names: Vec<&str> = SPHERE_INTEGRANDS.iter().map(|s| s.name).collect();
            Err(Error::param(
                "integrand",
                other,
                format!("one of {} on the sphere", names.join(", ")),
            ))
        }
    }
}
