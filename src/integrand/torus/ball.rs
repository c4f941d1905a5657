//! The indicator of a ball on T^d (d = 1…4): the worst-case integrand of §6 in d dimensions.

use crate::domain::torus::torus_delta;
use crate::error::{Error, Param, Result};
use crate::integrand::TorusIntegrandDescriptor;
use crate::integrand::{Concentration, Envelope, TorusIntegrand};
use crate::params::Key;
use crate::special::bessel::{j_half_order, j_half_order_squared_envelope};
use crate::theory::IntegrandClass;
use rustfft::num_complex::Complex64;
use std::f64::consts::{PI, TAU};

/// V_d r^d, the volume of a ball of radius r in R^d: V_d = π^{d/2}/Γ(d/2 + 1)
/// = 2, π, 4π/3, π²/2 for d = 1…4.
pub fn ball_volume(dim: usize, r: f64) -> f64 {
    let v = match dim {
        1 => 2.0,
        2 => PI,
        3 => 4.0 * PI / 3.0,
        4 => 0.5 * PI * PI,
        _ => f64::NAN,
    };
    v * r.powi(dim as i32)
}

/// F(x) = 1 when the toroidal distance from x to c is below r, else 0, on
/// T^d with d = 1…4 and 0 < r ≤ 1/2 (a larger ball would overlap its own
/// periodic copies); in d = 1 the interval (c − r, c + r).
///
/// F̂(0) = V_d r^d, and for ω ≠ 0
/// F̂(ω) = e^{−2πiω·c}·r^{d/2} J_{d/2}(2πr|ω|)/|ω|^{d/2}
/// (the Fourier transform of a radial function, Stein & Weiss,
/// *Introduction to Fourier Analysis on Euclidean Spaces*, Thm. IV.3.3,
/// applied to the indicator: ∫_0^r J_{d/2−1}(2πρs)s^{d/2}ds = r^{d/2}J_{d/2}(2πρr)/(2πρ)).
/// In d = 1, sin(2πrω)/(πω); in d = 2, the disk's r J_1(2πr|ω|)/|ω|.
/// ∫|F|² = V_d r^d. |F̂|² decays as ρ^{−(d+1)} (E–26).
#[derive(Debug, Clone, Copy)]
pub struct Ball {
    r: f64,
    c: [f64; 4],
    dim: usize,
}

impl Ball {
    /// A ball of radius `r` centred at `c`, in d = `c.len()` dimensions.
    pub fn new(r: f64, c: &[f64]) -> Result<Self> {
        let dim = c.len();
        super::check_dim("ball", dim)?;
        if !(r > 0.0 && r <= 0.5) {
            return Err(Error::param(
                Param::integrand_key("ball", "r"),
                crate::params::num(r),
                "a radius with 0 < r <= 0.5",
            ));
        }
        let mut centre = [0.5; 4];
        centre[..dim].copy_from_slice(c);
        Ok(Ball { r, c: centre, dim })
    }

    fn centre(&self) -> &[f64] {
        &self.c[..self.dim]
    }

    /// |F̂(ω)| without its phase, at ρ = |ω| > 0.
    fn amplitude(&self, rho: f64) -> f64 {
        let nu = 0.5 * self.dim as f64;
        (self.r / rho).powf(nu) * j_half_order(self.dim, TAU * self.r * rho)
    }
}

fn norm2(omega: &[i64]) -> f64 {
    omega.iter().map(|&w| w * w).sum::<i64>() as f64
}

impl TorusIntegrand for Ball {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        let mut out = format!("ball:r={}", crate::params::num(self.r));
        for (key, c) in super::CENTRE_KEYS.iter().zip(self.centre()) {
            out.push_str(&format!(",{}={}", key.name, crate::params::num(*c)));
        }
        out
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn value(&self, x: &[f64]) -> f64 {
        let d2: f64 = x
            .iter()
            .zip(self.centre())
            .map(|(&x, &c)| torus_delta(x, c).powi(2))
            .sum();
        if d2 < self.r * self.r { 1.0 } else { 0.0 }
    }
    fn integral(&self) -> f64 {
        ball_volume(self.dim, self.r)
    }
    fn l2_norm_sq(&self) -> f64 {
        ball_volume(self.dim, self.r)
    }
    fn fourier(&self, omega: &[i64]) -> Complex64 {
        let rho2 = norm2(omega);
        if rho2 == 0.0 {
            return Complex64 {
                re: self.integral(),
                im: 0.0,
            };
        }
        let phase: f64 = omega
            .iter()
            .zip(self.centre())
            .map(|(&w, c)| w as f64 * c)
            .sum();
        Complex64::from_polar(self.amplitude(rho2.sqrt()), -TAU * phase)
    }
    fn power(&self, omega: &[i64]) -> f64 {
        let rho2 = norm2(omega);
        if rho2 == 0.0 {
            return self.integral().powi(2);
        }
        self.amplitude(rho2.sqrt()).powi(2)
    }
    fn envelope(&self, rho_min: f64) -> Envelope {
        // J_ν(x)² ≤ C/x for x ≥ x0 = 2πr·ρ_min (Nicholson, ν = d/2), so
        // |F̂|² = r^d J_ν(2πrρ)²/ρ^d ≤ r^d C/(2πrρ·ρ^d) = (r^{d−1}C/2π)·ρ^{−(d+1)}.
        let x0 = TAU * self.r * rho_min.max(1e-300);
        Envelope::PowerLaw {
            a: self.r.powi(self.dim as i32 - 1) * j_half_order_squared_envelope(self.dim, x0) / TAU,
            p: self.dim as f64 + 1.0,
        }
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::WorstCase
    }
    /// F² = F is 1 on the ball, of measure V_d r^d (no overlap with its
    /// copies for r ≤ ½): any half of it holds half of ∫F², and no smaller
    /// set can (F² ≤ 1).
    fn concentration(&self) -> Option<Concentration> {
        Some(Concentration::of_indicator(self.integral()))
    }
    fn tabulated(&self) -> bool {
        false
    }
}

/// The default radius.
pub const DEFAULT_R: f64 = 0.25;

/// The registry entry: §6's worst case in d = 1…4.
pub const DESCRIPTOR: TorusIntegrandDescriptor = TorusIntegrandDescriptor {
    name: "ball",
    summary: "indicator of a ball of radius r centred at (cx[, cy, cz, cw]) on T^d, d = 1..4 (an interval in d = 1); F^ from J_(d/2)",
    keys: &[
        Key {
            name: "r",
            default: "0.25",
            allowed: "0 < r <= 0.5",
        },
        super::CX,
        super::CY,
        super::CZ,
        super::CW,
    ],
    build: |spec, dim| {
        super::check_dim("ball", dim)?;
        let r = spec.f64("r", DEFAULT_R)?;
        let c = super::centre(spec, dim)?;
        Ok(Box::new(Ball::new(r, &c[..dim])?))
    },
};
