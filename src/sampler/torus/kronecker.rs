//! The R_d Kronecker sequence of Roberts (2018, "The unreasonable
//! effectiveness of quasirandom sequences"): x_i = frac(s + i·α), α_j =
//! φ_d^{−j} (j = 1..d), φ_d the unique positive root of x^{d+1} = x + 1 (the
//! golden ratio for d = 1, the plastic number for d = 2), with Roberts'
//! offset s = 1/2 and his indices i = 1, 2, …, N (his published code draws
//! `(seed + alpha*(i+1)) % 1` for i in range(N), seed = 0.5).
//!
//! The points are computed in 64-bit fixed point: α_j as the integer
//! α_j·2^64 (exact: each α_j ≥ 1/2 is an f64 with 53 significant bits), the
//! sum wrapping mod 2^64, so frac is exact and no rounding accumulates with i;
//! the top 53 bits give the f64 in [0, 1). Deterministic and not homogeneous;
//! shifted studies homogenize it.

use super::halton::QMC_SLOPE;
use crate::domain::PointSet;
use crate::error::Result;
use crate::rng::Stream;
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, TorusDescriptor};
use crate::sampler::{TorusSampler, check_positive};

/// φ_d, the positive root of x^{d+1} = x + 1, by Newton's method from 2
/// (f(x) = x^{d+1} − x − 1 is convex on x > 0 with f(1) < 0 < f(2), so the
/// iterates decrease monotonically to the root).
pub fn phi(d: usize) -> f64 {
    let e = d as i32 + 1;
    let mut x = 2.0f64;
    for _ in 0..200 {
        let f = x.powi(e) - x - 1.0;
        let df = f64::from(e) * x.powi(e - 1) - 1.0;
        let next = x - f / df;
        if next >= x {
            break;
        }
        x = next;
    }
    x
}

/// α_j = φ_d^{−j}, j = 1..d.
pub fn alphas(d: usize) -> Vec<f64> {
    let g = phi(d);
    (1..=d as i32).map(|j| g.powi(-j)).collect()
}

/// The R_d sequence, d ≤ 16.
#[derive(Debug, Clone, Copy)]
pub struct Kronecker {
    /// The dimension d.
    pub dim: usize,
}

impl TorusSampler for Kronecker {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("kronecker:dim={}", self.dim)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, _rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        // α·2^64 as an integer: α ∈ (1/2, 1) has 53 significant bits.
        let steps: Vec<u64> = alphas(self.dim)
            .iter()
            .map(|&a| (a * 2f64.powi(64)) as u64)
            .collect();
        let mut p = PointSet::with_capacity(self.dim, n);
        let mut x = vec![1u64 << 63; self.dim];
        for _ in 0..n {
            for (x, &s) in x.iter_mut().zip(&steps) {
                *x = x.wrapping_add(s);
                p.coords
                    .push((*x >> 11) as f64 * (1.0 / (1u64 << 53) as f64));
            }
        }
        Ok(p)
    }
    fn deterministic(&self) -> bool {
        true
    }
    fn homogeneous(&self) -> bool {
        false
    }
}

/// The registry entry.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "kronecker",
    summary: "R_d Kronecker sequence (Roberts 2018): frac(1/2 + i*alpha), alpha_j = phi_d^-j, i = 1..N, d <= 16",
    keys: &[],
    valid_n: "any N >= 1",
    dims: Dims::Any,
    cost: Cost::Fast,
    family: Family::Qmc,
    cache: None,
    paper: None,
    slope: QMC_SLOPE,
    build: |_, dim| Ok(Box::new(Kronecker { dim })),
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    #[test]
    fn phi_is_the_root_and_the_known_constants() {
        // The golden ratio (1 + √5)/2 for d = 1; the plastic number, the
        // real root of x³ = x + 1, for d = 2: 1.324717957244746025960908854…
        // (OEIS A060006).
        assert!((phi(1) - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-15);
        assert!((phi(2) - 1.324_717_957_244_746).abs() < 1e-15);
        for d in 1..=16 {
            let g = phi(d);
            let residual = g.powi(d as i32 + 1) - g - 1.0;
            assert!(residual.abs() < 1e-13, "d = {d}: residual {residual}");
            assert!(g > 1.0 && g < 2.0);
        }
        // Roberts (2018) tabulates α for d = 2: 0.7548776662466927, 0.5698402909980532.
        let a = alphas(2);
        assert!((a[0] - 0.754_877_666_246_692_7).abs() < 1e-15);
        assert!((a[1] - 0.569_840_290_998_053_2).abs() < 1e-15);
    }

    #[test]
    fn points_are_frac_of_half_plus_i_alpha() {
        // Oracle: the same formula in floating point, frac(0.5 + i·α), which
        // is within i·2^-53 of the fixed-point value.
        let s = Kronecker { dim: 3 };
        let p = s.sample(1000, &mut stream(1, "k", 1000, 0)).unwrap();
        let a = alphas(3);
        for i in 1..=1000usize {
            for (j, &aj) in a.iter().enumerate() {
                let want = (0.5 + i as f64 * aj).fract();
                let got = p.coords[(i - 1) * 3 + j];
                let diff = (got - want).abs();
                assert!(diff.min(1.0 - diff) < 1e-12, "i = {i}, j = {j}");
            }
        }
    }
}
