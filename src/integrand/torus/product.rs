//! F(x) = Π_i 2x_i on [0, 1)^d: smooth inside the unit cube, discontinuous
//! on the torus (it jumps from 2 back to 0 on every face x_i = 0). The
//! integrand that separates a sampler's two estimators: a nested uniform
//! scramble integrates it as a smooth function of [0, 1)^d (Owen 1997,
//! "Scrambled net variance for integrals of smooth functions", Ann. Statist.
//! 25: O(N^−3 (log N)^{d−1}) variance), while a toroidal (Cranley–Patterson)
//! shift moves the faces' jump into the cube, where it costs what §6's
//! worst case costs. Renderers' integrands are of this kind, not periodic.

use crate::error::Result;
use crate::integrand::TorusIntegrandDescriptor;
use crate::integrand::{Concentration, Envelope, TorusIntegrand};
use crate::theory::IntegrandClass;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// F(x) = Π_i 2x_i, x ∈ [0, 1)^d, d = 1…4; ∫F = 1, ∫F² = (4/3)^d.
///
/// Per axis ∫_0^1 2x e^{−2πiωx} dx = i/(πω) for ω ≠ 0 (by parts: the
/// boundary term at x = 1 is 2/(−2πiω), the rest integrates e^{−2πiωx} over
/// a period, 0) and 1 at ω = 0, so F̂(ω) = Π_i c(ω_i) and
/// |F̂(ω)|² = Π_{i: ω_i ≠ 0} 1/(πω_i)² ≤ Π_i min(1, (1/(πω_i))²): the
/// separable envelope of the box ([`Envelope::SincProduct`], a = 1, w = 1).
/// On the axes |F̂|² falls as ρ^−2, so the radial mean falls as ρ^−(d+1):
/// §6's worst case (E–26), as for the disk and the box.
#[derive(Debug, Clone, Copy)]
pub struct Product {
    dim: usize,
}

impl Product {
    /// The product in `dim` dimensions.
    pub fn new(dim: usize) -> Result<Self> {
        super::check_dim("product", dim)?;
        Ok(Product { dim })
    }

    fn factor(w: i64) -> Complex64 {
        if w == 0 {
            Complex64::new(1.0, 0.0)
        } else {
            Complex64::new(0.0, 1.0 / (PI * w as f64))
        }
    }
}

impl TorusIntegrand for Product {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        "product".to_string()
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn value(&self, x: &[f64]) -> f64 {
        x.iter().map(|&t| 2.0 * t.rem_euclid(1.0)).product()
    }
    fn integral(&self) -> f64 {
        1.0
    }
    fn l2_norm_sq(&self) -> f64 {
        (4.0f64 / 3.0).powi(self.dim as i32)
    }
    fn fourier(&self, omega: &[i64]) -> Complex64 {
        omega.iter().map(|&w| Self::factor(w)).product()
    }
    fn power(&self, omega: &[i64]) -> f64 {
        omega
            .iter()
            .map(|&w| {
                if w == 0 {
                    1.0
                } else {
                    1.0 / (PI * w as f64).powi(2)
                }
            })
            .product()
    }
    fn envelope(&self, _rho_min: f64) -> Envelope {
        Envelope::SincProduct {
            a: 1.0,
            w: 1.0,
            dim: self.dim,
        }
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::WorstCase
    }
    /// The set {F² > t} = {Π x_i > e^{−L}} holding half of ∫F², in closed
    /// form: with X_i uniform, S = −ln Π X_i is Gamma(d, 1), so the set's
    /// measure is P(S < L) = 1 − e^{−L} Σ_{k<d} L^k/k!, and its share of ∫F²
    /// is E[e^{−2S}; S < L]/E[e^{−2S}] = 1 − e^{−3L} Σ_{k<d} (3L)^k/k!, ½ at
    /// the L found by bisection.
    fn concentration(&self) -> Option<Concentration> {
        // 1 − e^{−x} Σ_{k<d} x^k/k!: the Gamma(d, 1) distribution function.
        let gamma_cdf = |x: f64| {
            let (mut term, mut sum) = (1.0, 0.0);
            for k in 0..self.dim {
                if k > 0 {
                    term *= x / k as f64;
                }
                sum += term;
            }
            1.0 - (-x).exp() * sum
        };
        let (mut lo, mut hi) = (0.0f64, 64.0f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if gamma_cdf(3.0 * mid) < 0.5 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(Concentration {
            measure: gamma_cdf(hi),
            share: 0.5,
        })
    }
    /// C(δ) = Π_i c(t_i), t_i = δ_i mod 1 ∈ [0, 1): per axis
    /// ∫_0^1 2x·2((x + t) mod 1) dx = 4[∫_0^1 x(x + t) dx − ∫_{1−t}^1 x dx]
    /// = 4(1/3 − t/2 + t²/2) (the wrap subtracts 1 from x + t on
    /// [1 − t, 1)); c(0) = 4/3 = ∫(2x)², and c(t) = c(1 − t).
    /// ∫_lo^hi 2x dx = hi² − lo² per axis, so the box integral is
    /// Π_j (hi_j² − lo_j²) (exact in floating point for b-adic boxes of
    /// base 2 at moderate depth: the squares of dyadic numbers are dyadic).
    fn box_integral(&self, lo: &[f64], hi: &[f64]) -> Option<f64> {
        Some(
            lo.iter()
                .zip(hi)
                .map(|(&a, &b)| (b - a) * (b + a))
                .product(),
        )
    }
    /// ∫_lo^hi 2x dx = (hi − lo)(hi + lo): the factors of
    /// [`TorusIntegrand::box_integral`], bit for bit.
    fn axis_integral(&self, axis: usize, lo: f64, hi: f64) -> Option<f64> {
        (axis < self.dim).then_some((hi - lo) * (hi + lo))
    }
    fn autocorrelation(&self, delta: &[f64]) -> Option<f64> {
        Some(
            delta
                .iter()
                .map(|&d| {
                    let t = d.rem_euclid(1.0);
                    4.0 * (1.0 / 3.0 - 0.5 * t + 0.5 * t * t)
                })
                .product(),
        )
    }
    fn tabulated(&self) -> bool {
        false
    }
}

/// The registry entry.
pub const DESCRIPTOR: TorusIntegrandDescriptor = TorusIntegrandDescriptor {
    name: "product",
    summary: "F(x) = product of 2 x_i on [0,1)^d, d = 1..4: smooth in the cube, a jump on the torus; F^ = product of i/(pi w)",
    keys: &[],
    build: |_spec, dim| Ok(Box::new(Product::new(dim)?)),
};
