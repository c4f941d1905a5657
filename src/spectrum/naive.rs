//! The periodogram by its definition: one sin/cos per point and frequency.
//! O(N·(2K+1)^d); the oracle for [`periodogram`](super::periodogram).

use super::SpectrumGrid;
use crate::domain::PointSet;
use std::f64::consts::TAU;

/// P_S(ω) = |Σ_k e^{−2πiω·s_k}|²/N on ‖ω‖∞ ≤ k, summed directly.
pub fn periodogram_naive(points: &PointSet, k: u64) -> SpectrumGrid {
    let mut grid = SpectrumGrid::zeros(points.dim, k, points.len());
    grid.realizations = 1;
    let n = points.len();
    if n == 0 {
        return grid;
    }
    let mut omega = vec![0i64; points.dim];
    for idx in 0..grid.power.len() {
        grid.omega(idx, &mut omega);
        let (mut re, mut im) = (0.0, 0.0);
        for p in points.points() {
            let phase: f64 = omega.iter().zip(p).map(|(&w, &x)| w as f64 * x).sum();
            let (s, c) = (TAU * phase).sin_cos();
            re += c;
            im -= s;
        }
        grid.power[idx] = (re * re + im * im) / n as f64;
    }
    grid
}
