//! The spherical cap: the worst-case integrand of §6 on S² (and on H²).

use super::SphereIntegrand;
use super::SphereIntegrandDescriptor;
use crate::domain::SphereDomain;
use crate::error::{Error, Param, Result};
use crate::integrand::Concentration;
use crate::params::Key;
use crate::special::legendre::legendre_p_all;
use crate::theory::IntegrandClass;
use std::f64::consts::PI;

/// F = 1 on the cap θ < θ0 about +z. With x0 = cos θ0 and A = 2π(1 − x0):
/// ∫F = A; F is zonal, with ⟨F, Y_l^0⟩ = 2π√((2l+1)/4π) ∫_{x0}^1 P_l, and
/// ∫_{x0}^1 P_l = (P_{l−1}(x0) − P_{l+1}(x0))/(2l+1) (from (2l+1)P_l = P'_{l+1} − P'_{l−1}),
/// so (2l+1)P_F(l) = π(P_{l−1}(x0) − P_{l+1}(x0))²/(2l+1) for l ≥ 1.
///
/// Tail: Bernstein's inequality |P_n(cos θ)| < √(2/(πn sin θ)) (Szegő,
/// *Orthogonal Polynomials*, Thm. 7.3.3) gives (2l+1)P_F(l) ≤ 8/((2l+1)(l−1) sin θ0)
/// ≤ 4/((l−1)² sin θ0), so Σ_{l>L} ≤ 4/(sin θ0 (L − 1)).
#[derive(Debug, Clone, Copy)]
pub struct Cap {
    theta_deg: f64,
    x0: f64,
}

impl Cap {
    /// A cap of half-angle `theta_deg` degrees, 0 < θ0 < 180.
    pub fn new(theta_deg: f64) -> Result<Self> {
        if !(theta_deg > 0.0 && theta_deg < 180.0) {
            return Err(Error::param(
                Param::integrand_key("cap", "theta"),
                crate::params::num(theta_deg),
                "a half-angle in degrees with 0 < theta < 180",
            ));
        }
        Ok(Cap {
            theta_deg,
            x0: theta_deg.to_radians().cos(),
        })
    }

    fn area(&self) -> f64 {
        2.0 * PI * (1.0 - self.x0)
    }

    /// ⟨F, Y_l^0⟩² for l = 0..=lmax.
    fn zonal_sq(&self, lmax: usize) -> Vec<f64> {
        let mut p = vec![0.0; lmax + 2];
        legendre_p_all(lmax + 1, self.x0, &mut p);
        (0..=lmax)
            .map(|l| {
                if l == 0 {
                    self.area().powi(2) / (4.0 * PI)
                } else {
                    let d = p[l - 1] - p[l + 1];
                    PI * d * d / (2 * l + 1) as f64
                }
            })
            .collect()
    }

    fn tail(&self, lmax: usize) -> f64 {
        if lmax < 2 {
            return self.spectral_energy_sphere();
        }
        4.0 / (self.theta_deg.to_radians().sin() * (lmax - 1) as f64)
    }

    fn spectral_energy_sphere(&self) -> f64 {
        let a = self.area();
        a - a * a / (4.0 * PI)
    }
}

impl SphereIntegrand for Cap {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("cap:theta={}", crate::params::num(self.theta_deg))
    }
    fn domain(&self) -> SphereDomain {
        SphereDomain::Sphere
    }
    fn value(&self, p: &[f64]) -> f64 {
        if p[2] > self.x0 { 1.0 } else { 0.0 }
    }
    fn integral(&self) -> f64 {
        self.area()
    }
    fn angular_power(&self, lmax: usize) -> Vec<f64> {
        self.zonal_sq(lmax)
            .iter()
            .enumerate()
            .map(|(l, c)| c / (2 * l + 1) as f64)
            .collect()
    }
    fn spectral_energy(&self) -> f64 {
        self.spectral_energy_sphere()
    }
    fn tail_bound(&self, lmax: usize) -> f64 {
        self.tail(lmax)
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::WorstCase
    }
    /// F² = F: half the cap, 2π(1 − x0)/2 of 4π, i.e. (1 − x0)/4 (as for the
    /// disk, any half of an indicator's support holds half of ∫F²).
    fn concentration(&self) -> Option<Concentration> {
        Some(Concentration::of_indicator(0.5 * (1.0 - self.x0)))
    }
    fn tabulated(&self) -> bool {
        false
    }
}

/// The cap θ < θ0 ≤ 90° on H². Its even extension is the cap plus its
/// antipodal copy, with coefficients (1 + (−1)^l)⟨cap, Y_l^m⟩: P_{F_e}(l) =
/// 4P_cap(l) at even l and 0 at odd l; Σ_{l≥1}(2l+1)P_{F_e} = 2A − A²/π.
#[derive(Debug, Clone, Copy)]
pub struct HemiCap {
    cap: Cap,
}

impl HemiCap {
    /// A cap of half-angle `theta_deg`, 0 < θ0 ≤ 90°, on H².
    pub fn new(theta_deg: f64) -> Result<Self> {
        if !(theta_deg > 0.0 && theta_deg <= 90.0) {
            return Err(Error::param(
                Param::integrand_key("cap", "theta"),
                crate::params::num(theta_deg),
                "a half-angle in degrees with 0 < theta <= 90 on the hemisphere",
            ));
        }
        Ok(HemiCap {
            cap: Cap::new(theta_deg)?,
        })
    }
}

impl SphereIntegrand for HemiCap {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        self.cap.spec()
    }
    fn domain(&self) -> SphereDomain {
        SphereDomain::Hemisphere
    }
    fn value(&self, p: &[f64]) -> f64 {
        self.cap.value(p)
    }
    fn integral(&self) -> f64 {
        self.cap.area()
    }
    fn angular_power(&self, lmax: usize) -> Vec<f64> {
        let mut p = self.cap.angular_power(lmax);
        for (l, v) in p.iter_mut().enumerate() {
            *v = if l % 2 == 0 { 4.0 * *v } else { 0.0 };
        }
        p
    }
    fn spectral_energy(&self) -> f64 {
        let a = self.cap.area();
        2.0 * a - a * a / PI
    }
    fn tail_bound(&self, lmax: usize) -> f64 {
        4.0 * self.cap.tail(lmax)
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::WorstCase
    }
    /// Half the cap, as a fraction of H²'s 2π (the sampling measure on H²):
    /// π(1 − x0)/2π = (1 − x0)/2.
    fn concentration(&self) -> Option<Concentration> {
        Some(Concentration::of_indicator(1.0 - self.cap.x0))
    }
    fn tabulated(&self) -> bool {
        false
    }
}

/// The registry entry: Fig. 5's and 6(e)'s cap, the worst case of §6.
pub const DESCRIPTOR: SphereIntegrandDescriptor = SphereIntegrandDescriptor {
    name: "cap",
    summary: "indicator of the cap theta < theta0 about +z; zonal coefficients from P_{l-1} - P_{l+1}",
    keys: &[Key {
        name: "theta",
        default: "60",
        allowed: "degrees, 0 < theta < 180; on the hemisphere at most 90",
    }],
    build: |spec, domain| {
        let theta = spec.f64("theta", 60.0)?;
        Ok(match domain {
            SphereDomain::Sphere => Box::new(Cap::new(theta)?),
            SphereDomain::Hemisphere => Box::new(HemiCap::new(theta)?),
        })
    },
};
