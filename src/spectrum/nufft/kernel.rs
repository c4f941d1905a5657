//! The "exponential of semicircle" kernel of the NUFFT (Barnett, Magland &
//! af Klinteberg 2019, \[Barnett2019\]; see [`super`]): φ (N2), its width w and
//! β, the fine grid size n, the deconvolution factors c(ω) = 1/(n ψ̂(ω)) (N3)
//! by Gauss–Legendre quadrature, the piecewise polynomials that evaluate the
//! w weights of a point, and the measured per-point error η (N4).

use crate::spectrum::periodogram::phases;
use std::f64::consts::{PI, TAU};

/// The upsampling factor σ: the fine grid has at least σ(2K+1) points per axis.
pub const SIGMA: f64 = 2.0;
/// The smaller factor a plan may be made with ([`super::Nufft::with_upsampling`]):
/// (1.5/2)² = 0.56 of σ = 2's cells, for a kernel about 1.22 times wider at
/// equal ε (FINUFFT's w ≈ ln(10/ε)/(π√(1 − 1/σ)): √(1/2)/√(1/3)), so it
/// pays where the FFT outweighs the spreading.
pub const LOW_SIGMA: f64 = 1.5;
/// The widest kernel tried.
pub(super) const MAX_WIDTH: usize = 16;
/// Offsets per fine cell at which the per-point error is measured.
const OFFSETS: usize = 64;

/// The paper's kernel width for ε: ⌈log10(1/ε)⌉ + 1, at least 2.
pub fn paper_width(tolerance: f64) -> usize {
    // The 1e-9 margin keeps ε = 10^-k from rounding up to k + 1 digits.
    ((-tolerance.log10() - 1e-9).ceil() as usize + 1).max(2)
}

/// β for width w at σ = 2 (the paper's 2.30·w, with FINUFFT's small-w values).
pub fn beta(width: usize) -> f64 {
    let per = match width {
        2 => 2.20,
        3 => 2.26,
        4 => 2.38,
        _ => 2.30,
    };
    per * width as f64
}

/// β for width w at upsampling σ: [`beta`] at σ = 2, else FINUFFT's
/// 0.97·π(1 − 1/(2σ))·w (its `setup_spreader`; at σ = 2 that is 2.285·w,
/// near the paper's 2.30·w).
pub fn beta_at(width: usize, sigma: f64) -> f64 {
    if sigma == SIGMA {
        beta(width)
    } else {
        0.97 * PI * (1.0 - 1.0 / (2.0 * sigma)) * width as f64
    }
}

/// The fine grid size: the smallest even 2·3·5-smooth n ≥ max(σ(2K+1), 2w).
pub fn fine_size(k: u64, width: usize) -> usize {
    fine_size_at(k, width, SIGMA)
}

/// [`fine_size`] at upsampling σ.
pub fn fine_size_at(k: u64, width: usize, sigma: f64) -> usize {
    let lo = ((sigma * (2 * k + 1) as f64).ceil() as usize).max(2 * width);
    (lo..)
        .find(|&n| {
            let mut m = n;
            for p in [2, 3, 5] {
                while m % p == 0 {
                    m /= p;
                }
            }
            m == 1 && n % 2 == 0
        })
        .expect("smooth numbers are unbounded")
}

/// The 1-D kernel: width, fine size, deconvolution factors, and the piecewise
/// polynomials that evaluate it.
#[derive(Debug, Clone)]
pub(super) struct Kernel {
    pub(super) w: usize,
    pub(super) n: usize,
    /// c(ω), ω = 0..=K (N3); c(−ω) = c(ω).
    pub(super) corr: Vec<f64>,
    /// Monomial coefficients, power-major: weight t of a point at fractional
    /// offset u ∈ [0, 1) is Σ_j horner[j·w + t]·v^j, v = 2u − 1.
    pub(super) horner: Vec<f64>,
}

/// The polynomial degree of each piece is w + DEGREE_PAD.
const DEGREE_PAD: usize = 3;

impl Kernel {
    /// The kernel of width w for frequencies up to K at upsampling σ; `(z, q)`
    /// is the Gauss–Legendre rule for c(ω).
    pub(super) fn new(k: usize, w: usize, sigma: f64, (z, q): &(Vec<f64>, Vec<f64>)) -> Self {
        let n = fine_size_at(k as u64, w, sigma);
        let beta = beta_at(w, sigma);
        // c(ω) = 2/(w Σ_q q_j φ(z_j) cos(πωwz_j/n)), the cosines for all ω at
        // once from the phase recurrence of the exact kernel.
        let mut integral = vec![0.0; k + 1];
        let (mut cs, mut sn) = (vec![0.0; k + 1], vec![0.0; k + 1]);
        for (&z, &q) in z.iter().zip(q.iter()) {
            let qp = q * es(z, beta);
            phases(0.5 * w as f64 * z / n as f64, k, &mut cs, &mut sn);
            for (i, &c) in integral.iter_mut().zip(&cs) {
                *i += qp * c;
            }
        }
        let corr = integral.iter().map(|&i| 2.0 / (w as f64 * i)).collect();
        // Weight t of a point at offset u is φ(2(u + t)/w − 1), smooth in u on
        // each piece: interpolate it at degree + 1 Chebyshev points, then
        // convert to monomials for Horner's rule (FINUFFT evaluates its
        // kernel by such piecewise polynomials too).
        let degree = w + DEGREE_PAD;
        let m = degree + 1;
        // Monomial coefficients of T_0..T_degree.
        let mut tk: Vec<Vec<f64>> = vec![vec![1.0], vec![0.0, 1.0]];
        while tk.len() < m {
            let (p1, p0) = (&tk[tk.len() - 1], &tk[tk.len() - 2]);
            let mut next = vec![0.0; p1.len() + 1];
            for (j, &c) in p1.iter().enumerate() {
                next[j + 1] += 2.0 * c;
            }
            for (j, &c) in p0.iter().enumerate() {
                next[j] -= c;
            }
            tk.push(next);
        }
        let mut horner = vec![0.0; m * w];
        for t in 0..w {
            let f: Vec<f64> = (0..m)
                .map(|j| {
                    let v = (PI * (j as f64 + 0.5) / m as f64).cos();
                    let u = 0.5 * (v + 1.0);
                    es(2.0 * (u + t as f64) / w as f64 - 1.0, beta)
                })
                .collect();
            for (kk, poly) in tk.iter().take(m).enumerate() {
                let a: f64 = f
                    .iter()
                    .enumerate()
                    .map(|(j, &fj)| fj * (PI * kk as f64 * (j as f64 + 0.5) / m as f64).cos())
                    .sum::<f64>()
                    * if kk == 0 { 1.0 } else { 2.0 }
                    / m as f64;
                for (j, &c) in poly.iter().enumerate() {
                    horner[j * w + t] += a * c;
                }
            }
        }
        Kernel { w, n, corr, horner }
    }

    /// The w weights of a point at x ∈ [0, 1) into `out`, and the fine index
    /// (mod n) of the first: the same code the spreading runs.
    pub(super) fn weights(&self, x: f64, out: &mut [f64]) -> usize {
        macro_rules! go {
            ($($w:literal)*) => {
                match self.w {
                    $($w => {
                        let (v, l0) = weights_w::<$w>(self, x);
                        out[..$w].copy_from_slice(&v);
                        l0
                    })*
                    _ => unreachable!("kernel width"),
                }
            };
        }
        go!(2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
    }

    /// η, the largest error of the 1-D transform of one point (N4) over
    /// ω = 0..=K and OFFSETS offsets in one fine cell, and the largest
    /// c(ω)·Σ_t weight_t: how much a relative rounding error in the fine grid
    /// can grow per axis.
    pub(super) fn per_point_error(&self) -> (f64, f64) {
        let n = self.n;
        let table: Vec<(f64, f64)> = (0..n)
            .map(|j| {
                let (s, c) = (TAU * j as f64 / n as f64).sin_cos();
                (c, -s)
            })
            .collect();
        let (w, k) = (self.w, self.corr.len() - 1);
        let mut wts = vec![0.0; w];
        let (mut ph_re, mut ph_im) = (vec![0.0; k + 1], vec![0.0; k + 1]);
        let (mut idx, mut step) = (vec![0usize; w], vec![0usize; w]);
        let mut worst: f64 = 0.0;
        let mut mass: f64 = 0.0;
        for s in 0..OFFSETS {
            let x = s as f64 / (OFFSETS * n) as f64;
            let l0 = self.weights(x, &mut wts);
            mass = mass.max(wts.iter().map(|v| v.abs()).sum());
            // The exact e^{−2πiωx}, ω = 0..=K.
            phases(x, k, &mut ph_re, &mut ph_im);
            for t in 0..w {
                step[t] = (l0 + t) % n;
                idx[t] = 0;
            }
            for (om, &c) in self.corr.iter().enumerate() {
                // Σ_t φ_t e^{−2πiω(l0+t)/n}, the index ω(l0 + t) mod n kept
                // incrementally.
                let (mut re, mut im) = (0.0, 0.0);
                for t in 0..w {
                    let (tr, ti) = table[idx[t]];
                    re += wts[t] * tr;
                    im += wts[t] * ti;
                    idx[t] += step[t];
                    if idx[t] >= n {
                        idx[t] -= n;
                    }
                }
                let (er, ei) = (re * c - ph_re[om], im * c - ph_im[om]);
                worst = worst.max(er * er + ei * ei);
            }
        }
        let cmax = self.corr.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        (worst.sqrt(), cmax * mass)
    }
}

/// The W weights of a point at x ∈ [0, 1) and the fine index (mod n) of the
/// first, by Horner's rule on all W pieces at once.
#[inline(always)]
pub(super) fn weights_w<const W: usize>(kernel: &Kernel, x: f64) -> ([f64; W], usize) {
    let (v, l) = weights_m::<W, 1>(kernel, [x]);
    (v[0], l[0])
}

/// The stencil of a point at x ∈ [0, 1) on a fine axis of n cells: its
/// first cell ⌈n·x − w/2⌉ (mod n) and the offset v = 2(⌈f⌉ − f) − 1 at which
/// the weights are evaluated (what [`weights_m`] and the crowd count use).
#[inline(always)]
pub(super) fn stencil(n: usize, w: usize, x: f64) -> (usize, f64) {
    let f = x * n as f64 - 0.5 * w as f64;
    // ⌈f⌉ without a libm call: truncation is ⌈f⌉ for f < 0 and ⌊f⌋ for f ≥ 0.
    let tr = f as i64;
    let l = tr + i64::from(f > tr as f64);
    let v = 2.0 * (l as f64 - f) - 1.0;
    let n = n as i64;
    let l0 = if l < 0 {
        l + n
    } else if l >= n {
        l - n
    } else {
        l
    };
    (l0 as usize, v)
}

/// [`weights_w`] for M coordinates at once, interleaved so that the M Horner
/// recurrences overlap; each lane computes exactly what `weights_w` does.
#[inline(always)]
pub(super) fn weights_m<const W: usize, const M: usize>(
    kernel: &Kernel,
    xs: [f64; M],
) -> ([[f64; W]; M], [usize; M]) {
    let mut v = [0.0; M];
    let mut l0 = [0usize; M];
    for j in 0..M {
        (l0[j], v[j]) = stencil(kernel.n, W, xs[j]);
    }
    let mut chunks = kernel.horner.chunks_exact(W).rev();
    let top: &[f64; W] = chunks
        .next()
        .expect("degree ≥ 0")
        .try_into()
        .expect("W coefficients");
    let mut acc = [*top; M];
    for c in chunks {
        let c: &[f64; W] = c.try_into().expect("W coefficients");
        for j in 0..M {
            for t in 0..W {
                acc[j][t] = acc[j][t] * v[j] + c[t];
            }
        }
    }
    (acc, l0)
}

/// φ(z) = e^{β(√(1−z²) − 1)} on |z| ≤ 1 (N2).
#[inline]
fn es(z: f64, beta: f64) -> f64 {
    let r = 1.0 - z * z;
    if r >= 0.0 {
        (beta * (r.sqrt() - 1.0)).exp()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::special::quadrature::gauss_legendre;

    #[test]
    fn the_paper_width_and_fine_sizes() {
        let w: Vec<usize> = [1e-3, 1e-6, 1e-9, 1e-12]
            .iter()
            .map(|&e| paper_width(e))
            .collect();
        assert_eq!(w, [4, 7, 10, 13]);
        assert_eq!(beta(10), 23.0);
        for (k, w, n) in [
            (1u64, 5usize, 10usize),
            (32, 11, 144),
            (64, 8, 270),
            (128, 15, 540),
        ] {
            assert_eq!(fine_size(k, w), n, "K = {k}");
        }
        for k in 1..300u64 {
            let n = fine_size(k, 16);
            assert!(n as f64 >= SIGMA * (2 * k + 1) as f64 && n >= 32 && n.is_multiple_of(2));
        }
    }

    #[test]
    fn the_piecewise_polynomials_reproduce_the_kernel() {
        // Horner weights against φ itself, to far below each width's aliasing error.
        let rule = gauss_legendre(4 * MAX_WIDTH + 40);
        for w in [4usize, 8, 11, 15] {
            let kernel = Kernel::new(16, w, SIGMA, &rule);
            let mut out = vec![0.0; w];
            let mut worst: f64 = 0.0;
            for s in 0..200 {
                let x = 0.37 + s as f64 * 1e-4;
                let l0 = kernel.weights(x, &mut out) as f64;
                for (t, &v) in out.iter().enumerate() {
                    // The fine point l0 + t is at distance (l0 + t)/n − x, unwrapped.
                    let l = l0 + t as f64;
                    let z = 2.0 * (l - x * kernel.n as f64) / w as f64;
                    worst = worst.max((v - es(z, beta(w))).abs());
                }
            }
            // η(w) is about 3·10^{1−w}; the fit costs at most a tenth of it
            // (or rounding, for the widest).
            let digits = (w - 1) as i32;
            println!("w = {w}: max |Horner − φ| = {worst:.1e}");
            assert!(
                worst < (0.3 * 10f64.powi(-digits)).max(1e-14),
                "w = {w}: {worst:e}"
            );
        }
    }

    #[test]
    fn the_correction_is_converged_in_the_quadrature() {
        let (coarse, fine) = (gauss_legendre(4 * MAX_WIDTH + 40), gauss_legendre(400));
        // φ's edge term e^{−β}√(1 − z²)·β converges algebraically: 104 nodes
        // put c(ω) far below each width's aliasing error 3·10^{1−w}.
        for w in [5usize, 8, 11, 16] {
            let (a, b) = (
                Kernel::new(64, w, SIGMA, &coarse),
                Kernel::new(64, w, SIGMA, &fine),
            );
            let limit = 10f64.powi(-(w as i32) - 2).max(1e-14);
            for (x, y) in a.corr.iter().zip(&b.corr) {
                assert!((x / y - 1.0).abs() < limit, "w = {w}: {x} vs {y}");
            }
        }
    }
}
