//! The angular power spectrum of a point set on S²:
//! P_S(l) = (4π/(N(2l+1))) Σ_m |Σ_k Y_l^m(s_k)|² = (1/N) Σ_{j,k} P_l(s_j·s_k),
//! normalized so that white noise has mean 1 at every l ≥ 1 (P_S(0) = N).
//!
//! Two independent estimators:
//! - [`direct`]: the SH sum, O(N·L²/2): for each order m the column
//!   recurrence of P̄_l^m (see [`legendre`](crate::special::legendre)) runs
//!   over a block of points at once, eight lanes wide, so the compiler
//!   vectorizes it; e^{imφ} comes from a recurrence re-anchored every 32 orders.
//!   Since the points are real, |S_l,−m| = |S_lm| and only m ≥ 0 is summed.
//!   Fixed groups of 1024 points run in parallel (rayon) and their sums are
//!   added in group order: the result is the same for any thread count.
//! - [`addition`]: the addition theorem, O(N²·L/2): Bonnet's recurrence for
//!   P_l(s_j·s_k) over all pairs j < k.
//!
//! - [`fast`](super::angular_fast): a NUFFT on the doubled sphere and a
//!   Wigner-d conversion, O(N·w² + L³/3), to a stated worst-case bound
//!   ([`angular_fast`](super::angular_fast)) ([`AngularEstimator::Fast`]).
//!
//! [`angular_spectrum`] with [`AngularEstimator::Auto`] picks the cheaper of
//! the two exact ones, or the fast one where the exact sum would cost more
//! than [`FAST_ABOVE`] terms and [`FAST_GAIN`] times the fast one's count
//! ([`choose`]): from N = 768 with L = 8⌈√N⌉ + 16 and from
//! N = 3072 with the studies' L = 4⌈√N⌉ + 16. On H² the spectrum is that of the
//! symmetrized set {±s_k}, halved so that white noise on H² is again 1: it
//! equals P_S(l) of the folded points at even l and vanishes at odd l
//! (paper/hemisphere.md).

// The kernels loop over structure-of-arrays lanes by index: clearer than zips
// of six arrays, and the form LLVM vectorizes.
#![allow(clippy::needless_range_loop)]

use crate::domain::PointSet;
use crate::special::legendre::{INV_SCALE, LegendreTable, SCALE, column_offset};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Points per block of the direct kernel (a multiple of the 8 lanes).
const BLOCK: usize = 64;
const LANES: usize = 8;
/// Points per parallel group of the direct kernel (16 blocks).
const GROUP: usize = 16 * BLOCK;

/// Which estimator to use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AngularEstimator {
    /// The direct SH sum.
    Direct,
    /// The addition theorem.
    Addition,
    /// The NUFFT on the doubled sphere ([`super::angular_fast`]), its
    /// Fourier sums within tolerance·N.
    Fast {
        /// ε ∈ [1e-12, 1e-3].
        tolerance: f64,
    },
    /// The cheapest for (N, L) ([`choose`]).
    Auto,
}

/// The exact estimators' operation count above which [`choose`] may take the
/// fast one: about 20 ms of the direct sum (1.6–2.9 ns per (point, l, m)
/// term on one core, measured below). Below it the exact sum is cheap and
/// kept, exact to rounding: the studies' spectra at N ≤ 768 with
/// L = 4⌈√N⌉ + 16 and at N ≤ 192 with L = 8⌈√N⌉ + 16.
pub const FAST_ABOVE: f64 = 1e7;

/// How much smaller than the fast estimator's count
/// ([`super::angular_fast::evaluations`]) the exact one must be to be kept
/// above [`FAST_ABOVE`]: one-half, since a unit of the fast count costs a
/// fifth to a seventh of a direct term and a third of an addition-theorem
/// term. Measured on one core (`RAYON_NUM_THREADS=1 mcvar spectrum --domain
/// sphere --sampler white --realizations 40 --estimator direct|addition|fast`,
/// user seconds over 40): N = 3072, L = 240: direct 145 ms, addition 1.0 s,
/// fast 7.7 ms (0.32 ns per unit of its 2.4·10^7); N = 768, L = 128: direct
/// 19 ms, addition 34 ms, fast 1.3 ms. The rule it replaced (4× the other
/// way, above 2·10^8 terms) kept the direct sum where the fast one was
/// 20 times faster, which was most of the quick recipe's time on S².
pub const FAST_GAIN: f64 = 0.5;

/// Operation counts: N·(L+1)(L+2)/2 (point, l, m) terms against N(N−1)/2·L
/// (pair, l) terms, the cheaper exact one; and the fast estimator at its
/// default ε = 1e-12 ([`super::angular_fast::FAST_TOLERANCE`]) when the exact
/// count exceeds [`FAST_ABOVE`] and [`FAST_GAIN`] times the fast one's
/// (and its NUFFT grid fits). Its result then differs from the exact
/// one by at most its bound F5, of order 10^-12 relative for spread-out
/// points, far below any statistical error it enters.
pub fn choose(n: usize, lmax: usize) -> AngularEstimator {
    let direct = n as f64 * ((lmax + 1) * (lmax + 2)) as f64 / 2.0;
    let addition = (n as f64) * (n as f64 - 1.0) / 2.0 * lmax as f64;
    let exact = direct.min(addition);
    let tolerance = super::angular_fast::FAST_TOLERANCE;
    if exact > FAST_ABOVE
        && super::angular_fast::check_fast(lmax, tolerance).is_ok()
        && FAST_GAIN * super::angular_fast::evaluations(n, lmax, tolerance) < exact
    {
        AngularEstimator::Fast { tolerance }
    } else if addition < direct {
        AngularEstimator::Addition
    } else {
        AngularEstimator::Direct
    }
}

/// P_S(l), l = 0..=lmax, by the chosen estimator.
pub fn angular_spectrum(points: &PointSet, lmax: usize, estimator: AngularEstimator) -> Vec<f64> {
    match estimator {
        AngularEstimator::Direct => direct(points, lmax),
        AngularEstimator::Addition => addition(points, lmax),
        AngularEstimator::Fast { tolerance } => angular_spectrum_bounded(points, lmax, tolerance).0,
        AngularEstimator::Auto => angular_spectrum(points, lmax, choose(points.len(), lmax)),
    }
}

/// The fast estimator's P̃_S(l) and its bound F5. (L, ε) are checked by the
/// callers' budget checks ([`super::angular_fast::check_fast`]); should they
/// not hold, the direct sum is returned with a zero bound.
pub fn angular_spectrum_bounded(
    points: &PointSet,
    lmax: usize,
    tolerance: f64,
) -> (Vec<f64>, Vec<f64>) {
    match super::angular_fast::fast(points, lmax, tolerance) {
        Ok(f) => (f.power, f.bound),
        Err(_) => (direct(points, lmax), vec![0.0; lmax + 1]),
    }
}

/// Zeroes the odd degrees: the hemisphere spectrum of folded points (see the module doc).
pub fn hemisphere_from_folded(mut p: Vec<f64>) -> Vec<f64> {
    for (l, v) in p.iter_mut().enumerate() {
        if l % 2 == 1 {
            *v = 0.0;
        }
    }
    p
}

/// The peak bytes of one angular spectrum of N points to degree L by
/// `estimator` (an estimate for the memory budget). Direct: the Legendre
/// table (two triangles of (L+1)(L+2)/2 doubles) and, per thread, a group's
/// two sums of that size; addition: the N point references and the
/// recurrence's coefficients. Both: the result.
pub fn workspace_bytes(n: usize, lmax: usize, estimator: AngularEstimator, threads: usize) -> f64 {
    let size = (lmax as f64 + 1.0) * (lmax as f64 + 2.0) / 2.0;
    let out = 8.0 * (lmax as f64 + 1.0);
    match estimator {
        AngularEstimator::Direct => 16.0 * size + threads.max(1) as f64 * 16.0 * size + out,
        AngularEstimator::Addition => 16.0 * n as f64 + 24.0 * lmax as f64 + out,
        AngularEstimator::Fast { tolerance } => {
            super::angular_fast::workspace_bytes(n, lmax, tolerance) + 2.0 * out
        }
        AngularEstimator::Auto => workspace_bytes(n, lmax, choose(n, lmax), threads),
    }
}

/// The elementary evaluations of one angular spectrum (for the work cap):
/// the operation counts [`choose`] compares, the smaller one for Auto.
pub fn evaluations(n: usize, lmax: usize, estimator: AngularEstimator) -> f64 {
    let direct = n as f64 * (lmax as f64 + 1.0) * (lmax as f64 + 2.0) / 2.0;
    let addition = n as f64 * (n as f64 - 1.0) / 2.0 * lmax as f64;
    match estimator {
        AngularEstimator::Direct => direct,
        AngularEstimator::Addition => addition,
        AngularEstimator::Fast { tolerance } => {
            super::angular_fast::evaluations(n, lmax, tolerance)
        }
        AngularEstimator::Auto => evaluations(n, lmax, choose(n, lmax)),
    }
}

/// The direct SH estimator.
pub fn direct(points: &PointSet, lmax: usize) -> Vec<f64> {
    let n = points.len();
    let table = LegendreTable::new(lmax);
    let size = (lmax + 1) * (lmax + 2) / 2;
    // Fixed groups of GROUP points run in parallel, each into its own sums;
    // the groups' sums are added in group order, so the result does not
    // depend on the thread count.
    let partial = |group: &[f64]| {
        let (mut re, mut im) = (vec![0.0; size], vec![0.0; size]);
        let mut block = Block::new();
        for chunk in group.chunks(3 * BLOCK) {
            block.load(chunk);
            block.accumulate(&table, &mut re, &mut im);
        }
        (re, im)
    };
    // A wave of groups (one per thread) at a time, so that at most that
    // many groups' sums are held: the first group's sums, then each later
    // one's added in group order, whatever the wave (the thread count
    // changes the memory, never the order of the additions).
    let groups: Vec<&[f64]> = points.coords.chunks(3 * GROUP).collect();
    let wave = rayon::current_num_threads().max(1);
    let mut sums: Option<(Vec<f64>, Vec<f64>)> = None;
    for w in (0..groups.len()).step_by(wave) {
        let parts: Vec<(Vec<f64>, Vec<f64>)> = groups[w..(w + wave).min(groups.len())]
            .par_iter()
            .map(|g| partial(g))
            .collect();
        for (re, im) in parts {
            match &mut sums {
                None => sums = Some((re, im)),
                Some((s_re, s_im)) => {
                    s_re.iter_mut().zip(&re).for_each(|(a, b)| *a += b);
                    s_im.iter_mut().zip(&im).for_each(|(a, b)| *a += b);
                }
            }
        }
    }
    let (s_re, s_im) = sums.unwrap_or_else(|| (vec![0.0; size], vec![0.0; size]));
    let mut out = vec![0.0; lmax + 1];
    for (l, o) in out.iter_mut().enumerate() {
        let mut sum = 0.0;
        for m in 0..=l {
            let i = column_offset(lmax, m) + l - m;
            let w = if m == 0 { 1.0 } else { 2.0 };
            sum += w * (s_re[i] * s_re[i] + s_im[i] * s_im[i]);
        }
        *o = 4.0 * PI * sum / (n as f64 * (2 * l + 1) as f64);
    }
    out
}

/// A block of up to BLOCK points in structure-of-arrays form; padding lanes
/// carry weight 0.
struct Block {
    x: [f64; BLOCK],
    u: [f64; BLOCK],
    sg: [f64; BLOCK],
    s: [f64; BLOCK],
    c1: [f64; BLOCK],
    s1: [f64; BLOCK],
    phi: [f64; BLOCK],
    live: [f64; BLOCK],
}

impl Block {
    fn new() -> Self {
        Block {
            x: [1.0; BLOCK],
            u: [0.0; BLOCK],
            sg: [1.0; BLOCK],
            s: [0.0; BLOCK],
            c1: [1.0; BLOCK],
            s1: [0.0; BLOCK],
            phi: [0.0; BLOCK],
            live: [0.0; BLOCK],
        }
    }

    fn load(&mut self, chunk: &[f64]) {
        *self = Block::new();
        for (i, p) in chunk.chunks_exact(3).enumerate() {
            let s = (p[0] * p[0] + p[1] * p[1]).sqrt();
            self.x[i] = p[2];
            self.s[i] = s;
            self.u[i] = s * s / (1.0 + p[2].abs());
            self.sg[i] = if p[2] < 0.0 { -1.0 } else { 1.0 };
            if s > 0.0 {
                self.c1[i] = p[0] / s;
                self.s1[i] = p[1] / s;
                self.phi[i] = p[1].atan2(p[0]);
            }
            self.live[i] = 1.0;
        }
    }

    /// Adds Σ_k P̄_l^m(x_k) e^{−imφ_k} to (s_re, s_im) for all 0 ≤ m ≤ l ≤ L.
    fn accumulate(&self, t: &LegendreTable, s_re: &mut [f64], s_im: &mut [f64]) {
        let lmax = t.lmax;
        let mut pmm = [SCALE / (4.0 * PI).sqrt(); BLOCK];
        let (mut cm, mut sm) = ([1.0; BLOCK], [0.0; BLOCK]);
        let (mut wr, mut wi) = ([0.0; BLOCK], [0.0; BLOCK]);
        let (mut p1, mut p2) = ([0.0; BLOCK], [0.0; BLOCK]);
        for m in 0..=lmax {
            if m > 0 {
                let f = t.sectoral[m];
                for i in 0..BLOCK {
                    let v = pmm[i] * f * self.s[i];
                    pmm[i] = if v.abs() < f64::MIN_POSITIVE { 0.0 } else { v };
                }
                if m % 32 == 0 {
                    for i in 0..BLOCK {
                        let (sn, cs) = (m as f64 * self.phi[i]).sin_cos();
                        cm[i] = cs;
                        sm[i] = sn;
                    }
                } else {
                    for i in 0..BLOCK {
                        let c = cm[i] * self.c1[i] - sm[i] * self.s1[i];
                        sm[i] = sm[i] * self.c1[i] + cm[i] * self.s1[i];
                        cm[i] = c;
                    }
                }
            }
            for i in 0..BLOCK {
                wr[i] = self.live[i] * cm[i] * INV_SCALE;
                wi[i] = -self.live[i] * sm[i] * INV_SCALE;
            }
            let off = column_offset(lmax, m);
            let (r, im) = dot2(&pmm, &wr, &wi);
            s_re[off] += r;
            s_im[off] += im;
            if m == lmax {
                break;
            }
            let a1 = t.a[off + 1];
            for i in 0..BLOCK {
                p2[i] = pmm[i];
                p1[i] = a1 * self.x[i] * pmm[i];
            }
            let (r, im) = dot2(&p1, &wr, &wi);
            s_re[off + 1] += r;
            s_im[off + 1] += im;
            for l in m + 2..=lmax {
                let idx = off + l - m;
                let (a, b) = (t.a[idx], t.b[idx]);
                let (mut ar, mut ai) = ([0.0; LANES], [0.0; LANES]);
                for c in 0..BLOCK / LANES {
                    for j in 0..LANES {
                        let i = c * LANES + j;
                        let xp = self.sg[i] * (p1[i] - self.u[i] * p1[i]);
                        let p = a * (xp - b * p2[i]);
                        p2[i] = p1[i];
                        p1[i] = p;
                        ar[j] += p * wr[i];
                        ai[j] += p * wi[i];
                    }
                }
                s_re[idx] += lane_sum(&ar);
                s_im[idx] += lane_sum(&ai);
            }
        }
    }
}

/// (Σ p·wr, Σ p·wi) in lanes, summed in a fixed order.
#[inline]
fn dot2(p: &[f64; BLOCK], wr: &[f64; BLOCK], wi: &[f64; BLOCK]) -> (f64, f64) {
    let (mut ar, mut ai) = ([0.0; LANES], [0.0; LANES]);
    for c in 0..BLOCK / LANES {
        for j in 0..LANES {
            let i = c * LANES + j;
            ar[j] += p[i] * wr[i];
            ai[j] += p[i] * wi[i];
        }
    }
    (lane_sum(&ar), lane_sum(&ai))
}

#[inline]
fn lane_sum(a: &[f64; LANES]) -> f64 {
    ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))
}

/// The addition-theorem estimator: 1 + (2/N) Σ_{j<k} P_l(s_j·s_k).
pub fn addition(points: &PointSet, lmax: usize) -> Vec<f64> {
    let n = points.len();
    let pts: Vec<&[f64]> = points.points().collect();
    // Bonnet: P_{l+1} = c1_l·t·P_l − c2_l·P_{l−1}.
    let c1: Vec<f64> = (0..lmax)
        .map(|l| (2 * l + 1) as f64 / (l + 1) as f64)
        .collect();
    let c2: Vec<f64> = (0..lmax).map(|l| l as f64 / (l + 1) as f64).collect();
    let mut acc = vec![0.0; lmax + 1];
    for j in 0..n {
        let a = pts[j];
        for start in (j + 1..n).step_by(BLOCK) {
            let end = (start + BLOCK).min(n);
            let mut t = [0.0; BLOCK];
            let mut live = [0.0; BLOCK];
            for (i, k) in (start..end).enumerate() {
                let b = pts[k];
                t[i] = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).clamp(-1.0, 1.0);
                live[i] = 1.0;
            }
            let mut p0 = live;
            let mut p1 = [0.0; BLOCK];
            for i in 0..BLOCK {
                p1[i] = live[i] * t[i];
            }
            acc[0] += lane_sum_block(&p0);
            if lmax >= 1 {
                acc[1] += lane_sum_block(&p1);
            }
            for l in 1..lmax {
                let (k1, k2) = (c1[l], c2[l]);
                let mut s = [0.0; LANES];
                for c in 0..BLOCK / LANES {
                    for jj in 0..LANES {
                        let i = c * LANES + jj;
                        let p = k1 * t[i] * p1[i] - k2 * p0[i];
                        p0[i] = p1[i];
                        p1[i] = p;
                        s[jj] += p;
                    }
                }
                acc[l + 1] += lane_sum(&s);
            }
        }
    }
    acc.iter().map(|a| 1.0 + 2.0 * a / n as f64).collect()
}

#[inline]
fn lane_sum_block(p: &[f64; BLOCK]) -> f64 {
    let mut s = [0.0; LANES];
    for c in 0..BLOCK / LANES {
        for j in 0..LANES {
            s[j] += p[c * LANES + j];
        }
    }
    lane_sum(&s)
}
