//! E_g, the smoothed-RDF mismatch of step noise (see [`super`], "Energy"):
//! its discretization on histogram nodes, the smoothed target ḡ = E\[ĝ\], the
//! cut-off at a zero of J0, and the exact gradient through ∂E_g/∂h_m.

use super::pairs::Pairs;
use super::{Tuning, target_rdf};
use crate::special::bessel::j0_zero;
use crate::special::quadrature::gauss_legendre;
use std::f64::consts::PI;

/// The smoothed-RDF mismatch E_g at one N, discretized.
pub(super) struct Rdf {
    pub(super) n: usize,
    /// Histogram node spacing Δ; nodes t_m = mΔ, m = 0..=nodes.
    pub(super) delta: f64,
    pub(super) nodes: usize,
    /// Evaluation points r_k = (k + 1/2)Δ, k < evals.
    pub(super) evals: usize,
    /// K((j + 1/2)Δ) at index j + half_width + 1.
    pub(super) kernel: Vec<f64>,
    pub(super) half_width: isize,
    /// The equally smoothed target at r_k.
    pub(super) target: Vec<f64>,
    /// Pairs closer than this enter the histogram.
    pub(super) pair_cutoff: f64,
    /// Δ in mean spacings: the quadrature weight of E_g.
    pub(super) weight: f64,
}

impl Rdf {
    pub(super) fn new(alpha: f64, n: usize, tu: &Tuning) -> Self {
        let s = 1.0 / (n as f64).sqrt();
        let sigma = tu.sigma * s;
        let delta = sigma / tu.nodes_per_sigma as f64;
        let half_width = (tu.kernel_sigmas * tu.nodes_per_sigma as f64).ceil() as isize;
        let reach = (half_width + 1) as f64 * delta;
        let r = cutoff(alpha, n, tu.min_cutoff * s, 0.49 - reach);
        let evals = ((r / delta).round() as usize).max(1);
        let nodes = evals + half_width as usize + 2;
        let norm = 1.0 / (sigma * (2.0 * PI).sqrt());
        let kernel = (-half_width - 1..=half_width)
            .map(|j| {
                let x = (j as f64 + 0.5) * delta;
                if x.abs() <= tu.kernel_sigmas * sigma {
                    norm * (-0.5 * (x / sigma).powi(2)).exp()
                } else {
                    0.0
                }
            })
            .collect();
        let mut rdf = Rdf {
            n,
            delta,
            nodes,
            evals,
            kernel,
            half_width,
            target: Vec::new(),
            pair_cutoff: nodes as f64 * delta,
            weight: delta / s,
        };
        // E[h_m] = πN(N − 1) T_m with T_m = ∫ Λ_m(t) t g0(t) dt, Λ_m the hat
        // function of node m: the target is the estimator's expectation.
        let (gx, gw) = gauss_legendre(8);
        let tm: Vec<f64> = (0..=nodes)
            .map(|m| {
                let c = m as f64 * delta;
                let mut acc = 0.0;
                for (a, b) in [(c - delta, c), (c, c + delta)] {
                    if b <= 0.0 {
                        continue;
                    }
                    let a = a.max(0.0);
                    let (mid, half) = ((a + b) / 2.0, (b - a) / 2.0);
                    for (x, w) in gx.iter().zip(&gw) {
                        let t = mid + half * x;
                        let hat = 1.0 - (t - c).abs() / delta;
                        acc += w * half * hat * t * target_rdf(alpha, n, t);
                    }
                }
                acc
            })
            .collect();
        rdf.target = rdf.smooth(&tm, 1.0);
        rdf
    }

    pub(super) fn cutoff_spacings(&self) -> f64 {
        self.evals as f64 * self.delta * (self.n as f64).sqrt()
    }

    #[inline]
    pub(super) fn kern(&self, j: isize) -> f64 {
        let idx = j + self.half_width + 1;
        if idx < 0 {
            0.0
        } else {
            self.kernel.get(idx as usize).copied().unwrap_or(0.0)
        }
    }

    /// (1/(c r_k)) Σ_m h_m K(r_k − t_m) for every k.
    pub(super) fn smooth(&self, h: &[f64], c: f64) -> Vec<f64> {
        let hw = self.half_width;
        (0..self.evals)
            .map(|k| {
                let r = (k as f64 + 0.5) * self.delta;
                let lo = (k as isize - hw).max(0) as usize;
                let hi = ((k as isize + hw + 1) as usize).min(self.nodes);
                let mut acc = 0.0;
                for (m, hm) in h.iter().enumerate().take(hi + 1).skip(lo) {
                    acc += hm * self.kern(k as isize - m as isize);
                }
                acc / (c * r)
            })
            .collect()
    }

    pub(super) fn pair_norm(&self) -> f64 {
        PI * self.n as f64 * (self.n as f64 - 1.0)
    }

    /// The smoothed RDF estimate ĝ(r_k) of `pairs` and E_g.
    pub(super) fn evaluate(&self, pairs: &Pairs) -> (Vec<f64>, f64) {
        let mut h = vec![0.0; self.nodes + 1];
        for p in &pairs.list {
            h[p.m as usize] += 1.0 - p.frac;
            h[p.m as usize + 1] += p.frac;
        }
        let g = self.smooth(&h, self.pair_norm());
        let e = g
            .iter()
            .zip(&self.target)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            * self.weight;
        (g, e)
    }

    /// Adds ∂E_g/∂x_i to `grad`.
    pub(super) fn gradient(&self, pairs: &Pairs, g: &[f64], grad: &mut [[f64; 2]]) {
        let c = self.pair_norm();
        let w: Vec<f64> = (0..self.evals)
            .map(|k| {
                let r = (k as f64 + 0.5) * self.delta;
                2.0 * self.weight * (g[k] - self.target[k]) / (c * r)
            })
            .collect();
        // φ_m = ∂E_g/∂h_m; a pair in [t_m, t_{m+1}) has ∂E_g/∂d = (φ_{m+1} − φ_m)/Δ.
        let hw = self.half_width;
        let phi: Vec<f64> = (0..=self.nodes)
            .map(|m| {
                let lo = (m as isize - hw - 1).max(0) as usize;
                let hi = ((m as isize + hw) as usize).min(self.evals - 1);
                let mut acc = 0.0;
                for (k, wk) in w.iter().enumerate().take(hi + 1).skip(lo) {
                    acc += wk * self.kern(k as isize - m as isize);
                }
                acc
            })
            .collect();
        let inv = 1.0 / self.delta;
        for i in 0..grad.len() {
            let (mut gx, mut gy) = (0.0, 0.0);
            for p in &pairs.list[pairs.start[i]..pairs.start[i + 1]] {
                let dd = (phi[p.m as usize + 1] - phi[p.m as usize]) * inv;
                let (fx, fy) = (dd * p.ux, dd * p.uy);
                gx += fx;
                gy += fy;
                grad[p.j as usize][0] -= fx;
                grad[p.j as usize][1] -= fy;
            }
            grad[i][0] += gx;
            grad[i][1] += gy;
        }
    }
}

/// The cut-off R: the first zero j_{0,i}/k0 of J0(k0 r), k0 = 2πα√N, with
/// i ≥ MIN_ZERO and R ≥ `least`; or the last zero below `cap` if that one is
/// beyond `cap` (or `cap` itself if no zero is below it).
pub(super) fn cutoff(alpha: f64, n: usize, least: f64, cap: f64) -> f64 {
    let k0 = 2.0 * PI * alpha * (n as f64).sqrt();
    let mut best = None;
    for i in 1.. {
        let r = j0_zero(i) / k0;
        if r > cap {
            break;
        }
        best = Some(r);
        if r >= least && i >= MIN_ZERO {
            break;
        }
    }
    best.unwrap_or(cap)
}

/// The cut-off is at least the MIN_ZERO-th zero of J0(k0 r).
pub(super) const MIN_ZERO: usize = 6;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::torus::step::DEFAULT_ALPHA;
    use crate::sampler::torus::step::TUNING;
    use crate::special::bessel::j0;

    #[test]
    fn cut_off_sits_on_a_zero_of_j0() {
        for (alpha, n) in [
            (DEFAULT_ALPHA, 1024usize),
            (DEFAULT_ALPHA, 4096),
            (0.3, 1024),
        ] {
            let rdf = Rdf::new(alpha, n, &TUNING);
            let r = rdf.evals as f64 * rdf.delta;
            let k0 = 2.0 * PI * alpha * (n as f64).sqrt();
            // Within half a node of the zero.
            assert!(j0(k0 * r).abs() < k0 * rdf.delta, "α = {alpha}, N = {n}");
            assert!(rdf.cutoff_spacings() >= 5.0 - 1e-2);
            assert!(k0 * r >= j0_zero(MIN_ZERO) - k0 * rdf.delta);
        }
        // Default α: the 6th zero, 5.10 spacings.
        let rdf = Rdf::new(DEFAULT_ALPHA, 1024, &TUNING);
        assert!((rdf.cutoff_spacings() - j0_zero(6) / (2.0 * PI.sqrt())).abs() < 1e-2);
    }

    #[test]
    fn smoothed_target_tends_to_the_target_away_from_zero() {
        // ḡ(r) = (1/r)∫K(r − t) t g(t) dt = g(r) + σ²(g'' + 2g'/r)/2 + …, σ = s/16: at
        // most about 0.01 where g rises steeply (r ≈ 0.6 s, g'' ≈ 5/s²).
        let n = 1024;
        let rdf = Rdf::new(DEFAULT_ALPHA, n, &TUNING);
        let s = 1.0 / (n as f64).sqrt();
        for k in (0..rdf.evals).step_by(37) {
            let r = (k as f64 + 0.5) * rdf.delta;
            if r < 0.5 * s {
                continue;
            }
            let g = target_rdf(DEFAULT_ALPHA, n, r);
            assert!(
                (rdf.target[k] - g).abs() < 2e-2,
                "r = {r}: {} vs {g}",
                rdf.target[k]
            );
        }
    }
}
