//! A power spectrum sampled on the integer grid ‖ω‖∞ ≤ K of Z^d.

use crate::error::{Error, Param, Result};

/// The largest grid mcvar allocates: (2K+1)^d ≤ 2^26 values (512 MiB).
pub const MAX_GRID: usize = 1 << 26;

/// Checks that a grid of side 2K+1 in dimension d is allowed.
pub fn check_grid(dim: usize, k: u64) -> Result<()> {
    if k == 0 {
        return Err(Error::param(Param::MaxFreq, 0, "K must be at least 1"));
    }
    let side = 2 * k as u128 + 1;
    if side
        .checked_pow(dim as u32)
        .is_none_or(|s| s > MAX_GRID as u128)
    {
        return Err(Error::param(
            Param::MaxFreq,
            k,
            format!("(2K+1)^{dim} must be at most {MAX_GRID}"),
        ));
    }
    Ok(())
}

/// Power values on the grid {−K..K}^d, row-major with the first coordinate
/// slowest: ω is stored at Σ_i (ω_i + K)(2K+1)^{d−1−i}. The DC entry holds
/// P_S(0) = N, kept as computed; every use of the spectrum excludes it.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumGrid {
    /// The dimension d.
    pub dim: usize,
    /// The largest frequency K per axis.
    pub k: u64,
    /// The number of points of each realization.
    pub n: usize,
    /// How many realizations were averaged.
    pub realizations: usize,
    /// (2K+1)^d values.
    pub power: Vec<f64>,
}

impl SpectrumGrid {
    /// A zero grid.
    pub fn zeros(dim: usize, k: u64, n: usize) -> Self {
        let side = 2 * k as usize + 1;
        SpectrumGrid {
            dim,
            k,
            n,
            realizations: 0,
            power: vec![0.0; side.pow(dim as u32)],
        }
    }

    /// 2K + 1.
    pub fn side(&self) -> usize {
        2 * self.k as usize + 1
    }

    /// The flat index of ω, or None outside the grid.
    pub fn index(&self, omega: &[i64]) -> Option<usize> {
        let k = self.k as i64;
        let mut idx = 0usize;
        for &w in omega {
            if w < -k || w > k {
                return None;
            }
            idx = idx * self.side() + (w + k) as usize;
        }
        Some(idx)
    }

    /// P at ω, or None outside the grid.
    pub fn get(&self, omega: &[i64]) -> Option<f64> {
        self.index(omega).map(|i| self.power[i])
    }

    /// The frequency vector of flat index `idx`.
    pub fn omega(&self, mut idx: usize, out: &mut [i64]) {
        let side = self.side();
        for w in out.iter_mut().rev() {
            *w = (idx % side) as i64 - self.k as i64;
            idx /= side;
        }
    }

    /// Adds `other` into `self` (same shape), counting its realizations.
    pub fn accumulate(&mut self, other: &SpectrumGrid) {
        debug_assert_eq!(self.power.len(), other.power.len());
        for (a, b) in self.power.iter_mut().zip(&other.power) {
            *a += b;
        }
        self.realizations += other.realizations;
    }

    /// Divides by the number of realizations: the mean periodogram.
    pub fn into_mean(mut self) -> Self {
        if self.realizations > 1 {
            let m = self.realizations as f64;
            for p in &mut self.power {
                *p /= m;
            }
        }
        self
    }

    /// The largest value off DC.
    pub fn max_off_dc(&self) -> f64 {
        let dc = self.index(&vec![0; self.dim]).unwrap_or(usize::MAX);
        self.power
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != dc)
            .map(|(_, p)| *p)
            .fold(0.0, f64::max)
    }
}
