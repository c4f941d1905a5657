//! A Gaussian made periodic on T²: smooth, with super-exponential spectral decay.

use crate::error::{Error, Param, Result};
use crate::integrand::TorusIntegrandDescriptor;
use crate::integrand::{Envelope, TorusIntegrand};
use crate::params::Key;
use crate::theory::IntegrandClass;
use rustfft::num_complex::Complex64;
use std::f64::consts::{PI, TAU};

/// F(x) = Σ_{n∈Z²} g(x − c − n), g the unit-mass Gaussian of standard deviation σ:
/// F̂(ω) = exp(−2π²σ²|ω|²)·e^{−2πiω·c}, ∫F = 1, and ∫|F|² = θ(4π²σ²)² with
/// θ(a) = Σ_m e^{−am²} (Parseval).
///
/// F factors as g₁(x − cx)·g₁(y − cy), with g₁ the 1-D periodic Gaussian,
/// evaluated by whichever series converges faster: the image sum
/// Σ_n e^{−(t−n)²/2σ²}/(σ√2π) (terms decay like e^{−n²/2σ²}) or the Fourier
/// series 1 + 2Σ_m e^{−2π²σ²m²}cos 2πmt (terms decay like e^{−2π²σ²m²}).
#[derive(Debug, Clone, Copy)]
pub struct Gaussian {
    sigma: f64,
    c: [f64; 2],
    terms: i64,
    real_space: bool,
}

/// Terms of a series e^{−a n²} until they fall below 1e-18 of the first.
fn terms_for(a: f64) -> i64 {
    ((18.0 * std::f64::consts::LN_10 / a).sqrt().ceil() as i64).max(1) + 1
}

/// θ(a) = Σ_{m∈Z} e^{−am²}, a > 0, summed from the smallest terms up; when a is
/// small, through the Poisson dual √(π/a)·θ(π²/a).
pub fn theta(a: f64) -> f64 {
    if a < PI {
        return (PI / a).sqrt() * theta(PI * PI / a);
    }
    let m = terms_for(a);
    (1..=m)
        .rev()
        .map(|k| 2.0 * (-a * (k * k) as f64).exp())
        .sum::<f64>()
        + 1.0
}

impl Gaussian {
    /// A unit-mass periodic Gaussian of width `sigma` > 0 centred at `c`.
    pub fn new(sigma: f64, c: [f64; 2]) -> Result<Self> {
        if !(sigma > 0.0 && sigma.is_finite()) {
            return Err(Error::param(
                Param::integrand_key("gaussian", "sigma"),
                crate::params::num(sigma),
                "a width with sigma > 0",
            ));
        }
        // Image terms decay as e^{−n²/(2σ²)}, Fourier terms as e^{−2π²σ²m²}.
        let a_real = 1.0 / (2.0 * sigma * sigma);
        let a_fourier = 2.0 * PI * PI * sigma * sigma;
        let real_space = a_real >= a_fourier;
        let terms = terms_for(if real_space { a_real } else { a_fourier });
        Ok(Gaussian {
            sigma,
            c,
            terms,
            real_space,
        })
    }

    /// The 1-D periodic unit-mass Gaussian at offset t.
    fn g1(&self, t: f64) -> f64 {
        let s = self.sigma;
        if self.real_space {
            let t = t - t.round(); // nearest image first
            let norm = 1.0 / (s * TAU.sqrt());
            let mut sum = (-t * t / (2.0 * s * s)).exp();
            for n in 1..=self.terms {
                let (a, b) = (t - n as f64, t + n as f64);
                sum += (-a * a / (2.0 * s * s)).exp() + (-b * b / (2.0 * s * s)).exp();
            }
            norm * sum
        } else {
            let mut sum = 0.0;
            for m in (1..=self.terms).rev() {
                let m = m as f64;
                sum += 2.0 * (-2.0 * PI * PI * s * s * m * m).exp() * (TAU * m * t).cos();
            }
            1.0 + sum
        }
    }
}

impl TorusIntegrand for Gaussian {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!(
            "gaussian:sigma={},cx={},cy={}",
            crate::params::num(self.sigma),
            crate::params::num(self.c[0]),
            crate::params::num(self.c[1])
        )
    }
    fn dim(&self) -> usize {
        2
    }
    fn value(&self, x: &[f64]) -> f64 {
        self.g1(x[0] - self.c[0]) * self.g1(x[1] - self.c[1])
    }
    fn integral(&self) -> f64 {
        1.0
    }
    fn l2_norm_sq(&self) -> f64 {
        theta(4.0 * PI * PI * self.sigma * self.sigma).powi(2)
    }
    fn fourier(&self, omega: &[i64]) -> Complex64 {
        let rho2 = (omega[0] * omega[0] + omega[1] * omega[1]) as f64;
        let amp = (-2.0 * PI * PI * self.sigma * self.sigma * rho2).exp();
        Complex64::from_polar(
            amp,
            -TAU * (omega[0] as f64 * self.c[0] + omega[1] as f64 * self.c[1]),
        )
    }
    fn power(&self, omega: &[i64]) -> f64 {
        let rho2 = (omega[0] * omega[0] + omega[1] * omega[1]) as f64;
        (-4.0 * PI * PI * self.sigma * self.sigma * rho2).exp()
    }
    fn envelope(&self, _rho_min: f64) -> Envelope {
        Envelope::Gaussian {
            a: 1.0,
            b: 4.0 * PI * PI * self.sigma * self.sigma,
        }
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::Smooth
    }
}

/// The default width.
pub const DEFAULT_SIGMA: f64 = 0.25;

/// The registry entry: Fig. 6(a), smooth (§6).
pub const DESCRIPTOR: TorusIntegrandDescriptor = TorusIntegrandDescriptor {
    name: "gaussian",
    summary: "periodic Gaussian of unit mass, width sigma, centred at (cx, cy); F^ = exp(-2 pi^2 sigma^2 |w|^2)",
    keys: &[
        Key {
            name: "sigma",
            default: "0.25",
            allowed: "sigma > 0",
        },
        super::CX,
        super::CY,
    ],
    build: |spec| {
        let sigma = spec.f64("sigma", DEFAULT_SIGMA)?;
        let c = [spec.f64("cx", 0.5)?, spec.f64("cy", 0.5)?];
        Ok(Box::new(Gaussian::new(sigma, c)?))
    },
};
