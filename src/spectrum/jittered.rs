//! Jittered sampling, E–40: ⟨P_S(ω)⟩ = 1 − Π_i sinc²(πω_i/k), N = k^d.
//!
//! Derivation (after Gabrielli & Torquato 2004): with one uniform point per
//! cell c/k + [0, 1/k)^d, ⟨P_S(ω)⟩ = 1 + (1/N)(|Σ_c e^{−2πiω·c/k}|² − N)|φ(ω)|²,
//! φ(ω) = Π e^{−iπω_i/k} sinc(πω_i/k). For integer ω ≠ 0 the cell sum vanishes
//! unless k | ω_i for all i, and then some sinc(πω_i/k) = 0: so E–40 is exact
//! on the whole integer lattice.

use super::{Form, SpectrumModel};
use crate::special::sinc::{one_minus_sinc2, sinc2};
use std::f64::consts::PI;

/// The jittered spectrum at k strata per axis.
#[derive(Debug, Clone, Copy)]
pub struct JitteredSpectrum {
    /// The dimension d.
    pub dim: usize,
    /// Strata per axis, N = k^d.
    pub k: u64,
}

impl JitteredSpectrum {
    /// E–40 at real ω, with no cancellation as ω → 0:
    /// 1 − Π(1 − a_i) = −expm1(Σ ln1p(−a_i)), a_i = 1 − sinc²(πω_i/k).
    pub fn at(&self, omega: &[f64]) -> f64 {
        let s: f64 = omega
            .iter()
            .map(|&w| (-one_minus_sinc2(PI * w / self.k as f64)).ln_1p())
            .sum();
        -s.exp_m1()
    }
}

impl SpectrumModel for JitteredSpectrum {
    fn describe(&self) -> String {
        format!("jittered (E-40), k = {}", self.k)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn form(&self) -> Form {
        Form::OneMinus
    }
    fn term(&self, omega: &[i64]) -> f64 {
        omega
            .iter()
            .map(|&w| sinc2(PI * w as f64 / self.k as f64))
            .product()
    }
    fn mean_power(&self, omega: &[i64]) -> f64 {
        let w: Vec<f64> = omega.iter().map(|&w| w as f64).collect();
        self.at(&w)
    }
    fn term_bound_beyond(&self, k: u64) -> f64 {
        // Some |ω_i| > K, and sinc²(x) ≤ min(1, 1/x²), every other factor ≤ 1.
        let x = PI * (k + 1) as f64 / self.k as f64;
        (1.0 / (x * x)).min(1.0)
    }
}
