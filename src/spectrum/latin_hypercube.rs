//! Latin hypercube sampling: ⟨P_S(ω)⟩ = 1 + (N−1) Π_i c_i(ω_i).
//!
//! Derived here (the paper gives no formula). Coordinate i of point k is
//! (π_i(k) + u)/N with independent uniform permutations π_i. For j ≠ k the
//! pair (π_i(j), π_i(k)) is uniform over ordered distinct pairs, so
//! c_i(w) := E e^{−2πiw(x_j − x_k)} = (N[N | w] − 1)/(N − 1)·sinc²(πw/N), which is
//! 1 at w = 0 and −sinc²(πw/N)/(N − 1) otherwise (sinc vanishes when N | w ≠ 0).
//! The coordinates are independent, so ⟨P_S⟩ = 1 + (1/N)Σ_{j≠k}Π_i c_i =
//! 1 + (N − 1)Π_i c_i. On an axis this is 1 − sinc²(πw/N), the 1-D jittered
//! spectrum with N strata; off the axes it is 1 + O(N^{1−j}) for j nonzero
//! components: a constant profile.

use super::{Form, SpectrumModel};
use crate::special::sinc::sinc2;
use std::f64::consts::PI;

/// The Latin hypercube spectrum at N points.
#[derive(Debug, Clone, Copy)]
pub struct LatinHypercubeSpectrum {
    /// The dimension d.
    pub dim: usize,
    /// The number of points N.
    pub n: u64,
}

impl SpectrumModel for LatinHypercubeSpectrum {
    fn describe(&self) -> String {
        format!("Latin hypercube, N = {}", self.n)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn form(&self) -> Form {
        Form::OneMinus
    }
    fn term(&self, omega: &[i64]) -> f64 {
        // G = 1 − ⟨P_S⟩ = −(N − 1) Π c_i.
        if self.n <= 1 {
            return 0.0; // one uniform point: white noise
        }
        let nm1 = (self.n - 1) as f64;
        let mut g = -nm1;
        for &w in omega {
            if w != 0 {
                g *= -sinc2(PI * w as f64 / self.n as f64) / nm1;
            }
        }
        g
    }
    fn term_bound_beyond(&self, k: u64) -> f64 {
        if self.n <= 1 {
            return 0.0;
        }
        // |G| = (N − 1)^{1−j} Π sinc²(πω_i/N) over the j ≥ 1 nonzero components:
        // (N − 1)^{1−j} ≤ 1, and the factor with |ω_i| > K is ≤ min(1, (N/(π(K+1)))²).
        let x = PI * (k + 1) as f64 / self.n as f64;
        (1.0 / (x * x)).min(1.0)
    }
}
