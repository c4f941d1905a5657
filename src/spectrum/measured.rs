//! A measured mean periodogram used as a spectrum model for E–10.

use super::{Form, SpectrumGrid, SpectrumModel};

/// ⟨P_S(ω)⟩ read from a measured grid on ‖ω‖∞ ≤ K.
///
/// Beyond K nothing is known. The truncation bound of a prediction then
/// *assumes* ⟨P_S(ω)⟩ ≤ the largest measured value off DC, and says so
/// (`bound_is_rigorous` is false).
#[derive(Debug, Clone)]
pub struct MeasuredSpectrum {
    /// The measured mean periodogram.
    pub grid: SpectrumGrid,
    max: f64,
}

impl MeasuredSpectrum {
    /// Wraps a measured grid.
    pub fn new(grid: SpectrumGrid) -> Self {
        let max = grid.max_off_dc();
        MeasuredSpectrum { grid, max }
    }
}

impl SpectrumModel for MeasuredSpectrum {
    fn describe(&self) -> String {
        format!(
            "measured mean periodogram, {} realizations, K = {}",
            self.grid.realizations, self.grid.k
        )
    }
    fn dim(&self) -> usize {
        self.grid.dim
    }
    fn form(&self) -> Form {
        Form::Direct
    }
    fn term(&self, omega: &[i64]) -> f64 {
        self.grid.get(omega).unwrap_or(self.max)
    }
    fn term_bound_beyond(&self, _k: u64) -> f64 {
        self.max
    }
    fn max_freq(&self) -> Option<u64> {
        Some(self.grid.k)
    }
    fn bound_is_rigorous(&self) -> bool {
        false
    }
}
