//! The regular grid (shifted): ⟨P_S(ω)⟩ = N on kZ^d \ {0}, 0 elsewhere.
//!
//! Σ_c e^{−2πiω·(c+1/2)/k} has modulus N when k | ω_i for all i and is 0
//! otherwise, so P_S(ω) = N·[ω ∈ kZ^d]; a shift changes only the phase.

use super::{Form, SpectrumModel};

/// The regular-grid spectrum at k points per axis.
#[derive(Debug, Clone, Copy)]
pub struct RegularSpectrum {
    /// The dimension d.
    pub dim: usize,
    /// Points per axis, N = k^d.
    pub k: u64,
}

impl SpectrumModel for RegularSpectrum {
    fn describe(&self) -> String {
        format!("regular grid, N on the lattice {}Z^{}", self.k, self.dim)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn form(&self) -> Form {
        Form::Direct
    }
    fn term(&self, omega: &[i64]) -> f64 {
        let k = self.k as i64;
        if omega.iter().all(|w| w % k == 0) {
            (self.k as f64).powi(self.dim as i32)
        } else {
            0.0
        }
    }
    fn term_bound_beyond(&self, _k: u64) -> f64 {
        (self.k as f64).powi(self.dim as i32)
    }
    fn lattice_spacing(&self) -> u64 {
        self.k
    }
}
