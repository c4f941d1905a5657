//! White noise: ⟨P_S(ω)⟩ = 1 for every ω ≠ 0 (§7.3).

use super::{Form, SpectrumModel};

/// The white-noise spectrum: E|Σ_k e^{−2πiω·s_k}|²/N = 1 + (N−1)|E e^{−2πiω·s}|² = 1
/// for independent uniform s_k and ω ≠ 0.
#[derive(Debug, Clone, Copy)]
pub struct WhiteSpectrum {
    /// The dimension d.
    pub dim: usize,
}

impl SpectrumModel for WhiteSpectrum {
    fn describe(&self) -> String {
        "white noise, <P_S> = 1".to_string()
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn form(&self) -> Form {
        Form::OneMinus
    }
    fn term(&self, _omega: &[i64]) -> f64 {
        0.0
    }
    fn term_bound_beyond(&self, _k: u64) -> f64 {
        0.0
    }
}
