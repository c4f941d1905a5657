//! A measured mean periodogram used as a spectrum model for E–10.

use super::{Form, SpectrumGrid, SpectrumModel};

/// ⟨P_S(ω)⟩ read from a measured grid on ‖ω‖∞ ≤ K, in the
/// [`Form::OneMinus`] (G = 1 − ⟨P_S⟩).
///
/// Beyond K nothing is known. A prediction *assumes* the spectrum flat there
/// at its plateau p̄, the mean over the outer half K/2 < ‖ω‖∞ ≤ K of the grid
/// (1 for patterns that decorrelate at high frequency), and bounds the error
/// by max |⟨P_S⟩ − p̄| over that half times the integrand's tail; it says so
/// (`bound_is_rigorous` is false).
#[derive(Debug, Clone)]
pub struct MeasuredSpectrum {
    /// The measured mean periodogram.
    pub grid: SpectrumGrid,
    plateau: f64,
    spread: f64,
}

impl MeasuredSpectrum {
    /// Wraps a measured grid.
    pub fn new(grid: SpectrumGrid) -> Self {
        let k = grid.k as i64;
        let mut omega = vec![0i64; grid.dim];
        let mut outer = Vec::new();
        for (i, &p) in grid.power.iter().enumerate() {
            grid.omega(i, &mut omega);
            let norm = omega.iter().map(|w| w.abs()).max().unwrap_or(0);
            if 2 * norm > k {
                outer.push(p);
            }
        }
        let plateau = if outer.is_empty() {
            1.0
        } else {
            outer.iter().sum::<f64>() / outer.len() as f64
        };
        let spread = outer
            .iter()
            .map(|p| (p - plateau).abs())
            .fold(0.0, f64::max);
        MeasuredSpectrum {
            grid,
            plateau,
            spread,
        }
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
        Form::OneMinus
    }
    fn term(&self, omega: &[i64]) -> f64 {
        1.0 - self.grid.get(omega).unwrap_or(self.plateau)
    }
    fn mean_power(&self, omega: &[i64]) -> f64 {
        self.grid.get(omega).unwrap_or(self.plateau)
    }
    fn term_bound_beyond(&self, _k: u64) -> f64 {
        self.spread
    }
    fn plateau(&self) -> f64 {
        self.plateau
    }
    fn max_freq(&self) -> Option<u64> {
        Some(self.grid.k)
    }
    fn bound_is_rigorous(&self) -> bool {
        false
    }
}
