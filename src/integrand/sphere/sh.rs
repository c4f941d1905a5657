//! A real spherical harmonic Y_{l,m} as an integrand: band-limited (§8 uses Y_4^0).

use super::SphereIntegrand;
use super::SphereIntegrandDescriptor;
use crate::domain::SphereDomain;
use crate::error::{Error, Param, Result};
use crate::params::Key;
use crate::special::sph_harm::ylm_real;
use crate::theory::IntegrandClass;
use std::f64::consts::PI;

/// F = Y_{l,m} (real, orthonormal) on S²: ∫F = √(4π)·δ_l0, P_F(l') = δ_ll'/(2l+1).
#[derive(Debug, Clone, Copy)]
pub struct Sh {
    /// Degree.
    pub l: usize,
    /// Order.
    pub m: i64,
}

fn spectrum(l: usize, lmax: usize) -> Vec<f64> {
    let mut p = vec![0.0; lmax + 1];
    if l <= lmax {
        p[l] = 1.0 / (2 * l + 1) as f64;
    }
    p
}

impl SphereIntegrand for Sh {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("sh:l={},m={}", self.l, self.m)
    }
    fn domain(&self) -> SphereDomain {
        SphereDomain::Sphere
    }
    fn value(&self, p: &[f64]) -> f64 {
        ylm_real(self.l, self.m, p)
    }
    fn integral(&self) -> f64 {
        if self.l == 0 { (4.0 * PI).sqrt() } else { 0.0 }
    }
    fn angular_power(&self, lmax: usize) -> Vec<f64> {
        spectrum(self.l, lmax)
    }
    fn spectral_energy(&self) -> f64 {
        if self.l == 0 { 0.0 } else { 1.0 }
    }
    fn tail_bound(&self, lmax: usize) -> f64 {
        if lmax >= self.l { 0.0 } else { 1.0 }
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::BandLimited
    }
    fn band_limit(&self) -> Option<usize> {
        Some(self.l)
    }
}

/// Y_{l,m} with l even, restricted to H². It is its own even extension, since
/// Y_l(−x) = (−1)^l Y_l(x): ∫_{H²}F = ½∫_{S²}Y, and P_{F_e} = P_Y.
#[derive(Debug, Clone, Copy)]
pub struct HemiSh {
    sh: Sh,
}

impl HemiSh {
    /// Y_{l,m} on H²; l must be even.
    pub fn new(l: usize, m: i64) -> Result<Self> {
        if l % 2 == 1 {
            return Err(Error::param(
                Param::integrand_key("sh", "l"),
                l,
                "an even degree on the hemisphere (odd harmonics are not even functions)",
            ));
        }
        Ok(HemiSh { sh: Sh { l, m } })
    }
}

impl SphereIntegrand for HemiSh {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        self.sh.spec()
    }
    fn domain(&self) -> SphereDomain {
        SphereDomain::Hemisphere
    }
    fn value(&self, p: &[f64]) -> f64 {
        self.sh.value(p)
    }
    fn integral(&self) -> f64 {
        self.sh.integral() / 2.0
    }
    fn angular_power(&self, lmax: usize) -> Vec<f64> {
        self.sh.angular_power(lmax)
    }
    fn spectral_energy(&self) -> f64 {
        self.sh.spectral_energy()
    }
    fn tail_bound(&self, lmax: usize) -> f64 {
        self.sh.tail_bound(lmax)
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::BandLimited
    }
    fn band_limit(&self) -> Option<usize> {
        Some(self.sh.l)
    }
}

/// The registry entry: Fig. 5's and 6(d)'s Y_4^0, band-limited (§6).
pub const DESCRIPTOR: SphereIntegrandDescriptor = SphereIntegrandDescriptor {
    name: "sh",
    summary: "real spherical harmonic Y_lm (band-limited); on the hemisphere l must be even",
    keys: &[
        Key {
            name: "l",
            default: "4",
            allowed: "",
        },
        Key {
            name: "m",
            default: "0",
            allowed: "|m| <= l",
        },
    ],
    build: |spec, domain| {
        let l = spec.f64("l", 4.0)?;
        let m = spec.f64("m", 0.0)?;
        if !((0.0..=2048.0).contains(&l) && l.fract() == 0.0) {
            return Err(Error::param(
                Param::integrand_key("sh", "l"),
                crate::params::num(l),
                "an integer from 0 to 2048",
            ));
        }
        if !(m.fract() == 0.0 && m.abs() <= l) {
            return Err(Error::param(
                Param::integrand_key("sh", "m"),
                crate::params::num(m),
                format!("an integer with |m| <= l = {l}"),
            ));
        }
        let (l, m) = (l as usize, m as i64);
        Ok(match domain {
            SphereDomain::Sphere => Box::new(Sh { l, m }),
            SphereDomain::Hemisphere => Box::new(HemiSh::new(l, m)?),
        })
    },
};
