//! The radial mean of a spectrum on the integer grid.
//!
//! Binning: frequency ω ≠ 0 falls in bin j = round(|ω|) (half-integers round
//! up), so bin j collects j − 1/2 ≤ |ω| < j + 1/2. Bins run from j = 1 to K;
//! beyond K a bin's shell leaves the grid ‖ω‖∞ ≤ K and is not reported. DC
//! (ω = 0) is excluded. Each bin reports the mean power of its frequencies
//! and their count.

use super::SpectrumGrid;
use serde::Serialize;

/// One radial bin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RadialBin {
    /// The bin centre j: the bin holds j − 1/2 ≤ |ω| < j + 1/2.
    pub frequency: f64,
    /// The mean power of the bin's frequencies.
    pub power: f64,
    /// How many integer frequencies fall in the bin.
    pub count: usize,
}

/// The radial mean power spectrum of `grid`, bins 1..=K.
pub fn radial_mean(grid: &SpectrumGrid) -> Vec<RadialBin> {
    let k = grid.k as usize;
    let mut sum = vec![0.0; k + 1];
    let mut count = vec![0usize; k + 1];
    let mut omega = vec![0i64; grid.dim];
    for (idx, &p) in grid.power.iter().enumerate() {
        grid.omega(idx, &mut omega);
        let r2: i64 = omega.iter().map(|w| w * w).sum();
        if r2 == 0 {
            continue;
        }
        let j = ((r2 as f64).sqrt() + 0.5).floor() as usize;
        if j <= k {
            sum[j] += p;
            count[j] += 1;
        }
    }
    (1..=k)
        .map(|j| RadialBin {
            frequency: j as f64,
            power: if count[j] > 0 {
                sum[j] / count[j] as f64
            } else {
                0.0
            },
            count: count[j],
        })
        .collect()
}
