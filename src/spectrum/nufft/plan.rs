//! The NUFFT plan (see [`super`]): the kernel chosen to meet the tolerance
//! (N5), the pruned FFT of the fine grid (step 2), the deconvolution (N3,
//! step 3) and the periodogram (step 4). After Barnett, Magland &
//! af Klinteberg 2019, \[Barnett2019\].

#[cfg(doc)]
use super::kernel::LOW_SIGMA;
use super::kernel::{Kernel, MAX_WIDTH, SIGMA, paper_width};
#[cfg(test)]
use super::spread::crowd;
use super::spread::{Spreader, bin_order, crowd_within, spread};
use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::special::quadrature::gauss_legendre;
use crate::spectrum::SpectrumGrid;
use crate::spectrum::grid::check_grid;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::{Arc, OnceLock};

/// The smallest tolerance accepted: near the double-precision floor of the FFT.
pub const MIN_TOLERANCE: f64 = 1e-12;
/// The largest tolerance accepted.
pub const MAX_TOLERANCE: f64 = 1e-3;
/// The largest fine grid a plan allocates: n^d ≤ 2^27 values (1 GiB of f64).
pub const MAX_FINE_GRID: usize = 1 << 27;
/// Lines per batched FFT call.
const BATCH: usize = 16;
/// Columns per batch of the folded axis-0 pass (column pairs, BATCH of
/// them), and per block of the stage it reads ([`Nufft::fft_last_axis`]).
const FOLD_COLS: usize = 2 * BATCH;

/// Where row `row`'s columns from `col0` (a multiple of `width`) start in a
/// stage laid out by blocks of `width` columns, [block][row][column], of
/// `rows` rows ([`Nufft::fft_last_axis`]; width K + 1 is the row layout).
#[inline(always)]
fn block_at(col0: usize, row: usize, rows: usize, width: usize) -> usize {
    ((col0 / width) * rows + row) * width
}
/// The share of ε the sampled aliasing error may take (N5); the rest is for
/// floating-point rounding.
const ALIASING_SHARE: f64 = 0.9;
/// Headroom for η between the sampled offsets (its x-dependence has about
/// 1.25 periods per cell, so 64 samples find its maximum to 0.2%).
const SAMPLING_MARGIN: f64 = 1.05;
/// The share of ε kept for the rounding of the FFT and the deconvolution.
/// The spreading's rounding takes what the aliasing leaves
/// (see [`Nufft::compensated`]), at least 5% of ε by N5.
const OTHER_ROUNDING_SHARE: f64 = 0.05;

/// Checks ε ∈ [1e-12, 1e-3].
pub fn check_tolerance(tolerance: f64) -> Result<()> {
    if (MIN_TOLERANCE..=MAX_TOLERANCE).contains(&tolerance) {
        Ok(())
    } else {
        Err(Error::param(
            Param::Tolerance,
            format!("{tolerance:e}"),
            "a number from 1e-12 to 1e-3",
        ))
    }
}

/// A reusable type-1 NUFFT plan for periodograms in dimension d up to K, to
/// tolerance ε (see the module doc for what ε guarantees). Cloning is cheap
/// (the kernel and FFT plan are shared) and gives an independent workspace.
#[derive(Clone)]
pub struct Nufft {
    dim: usize,
    k: usize,
    tolerance: f64,
    kernel: Arc<Kernel>,
    /// (1 + η)^d − 1: the measured per-point error (N5).
    bound: f64,
    /// (max_ω c(ω)·Σ_t φ_t)^d: the growth of a relative rounding error of the
    /// fine grid into S̃/N.
    amp: f64,
    fft: Arc<dyn Fft<f64>>,
    scratch: Vec<Complex64>,
    fine: Vec<f64>,
    stage: Vec<Complex64>,
    stage2: Vec<Complex64>,
    batch: Vec<Complex64>,
    /// Kahan compensation of `fine`, when spreading is compensated.
    comp: Vec<f64>,
    /// Per slab of axis 0 (fine index i_0, n^{d−1} cells): whether the last
    /// spreading may have written nonzeros to `fine` (`comp`) there. The
    /// last axis's FFT skips the rows of clean slabs (their transform is
    /// zero) and zeroes every row it reads, so the grids are zero again
    /// before the next spreading. On the doubled sphere
    /// ([`crate::spectrum::angular_fast`]) the points fill θ ≤ π, half the slabs.
    dirty: Vec<bool>,
    /// Whether the last spreading was compensated: the grid's values are
    /// then `fine − comp`, taken as the last axis's FFT reads them.
    with_comp: bool,
    spreader: Spreader,
}

impl Nufft {
    /// A plan for dimension `dim` ≥ 1, largest frequency `k` ≥ 1 and
    /// tolerance ε ∈ [1e-12, 1e-3], at upsampling σ = 2. Errors name
    /// `--tolerance`, `--max-freq` or `--dim`; a fine grid over
    /// [`MAX_FINE_GRID`] is a `--max-freq` error.
    pub fn new(dim: usize, k: u64, tolerance: f64) -> Result<Self> {
        Self::with_upsampling(dim, k, tolerance, SIGMA)
    }

    /// [`Nufft::new`] at upsampling σ ([`SIGMA`] or [`LOW_SIGMA`]): the
    /// kernel widens from the paper's width for ε until its measured
    /// per-point error meets ε, as at σ = 2, and a `--tolerance` error says
    /// when no width up to 16 does (at σ = 1.5, ε below about 1e-11).
    pub fn with_upsampling(dim: usize, k: u64, tolerance: f64, sigma: f64) -> Result<Self> {
        check_tolerance(tolerance)?;
        if dim == 0 {
            return Err(Error::param(Param::Dim, 0, "at least 1"));
        }
        check_grid(dim, k)?;
        let ku = k as usize;
        let mut w = paper_width(tolerance);
        // φ is smooth inside (−1, 1) with a √-type edge of size e^{−β}; 4w + 40
        // nodes resolve cos(πωwz/n) (at most w/8 periods) to rounding.
        static RULE: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
        let rule = RULE.get_or_init(|| gauss_legendre(4 * MAX_WIDTH + 40));
        let (kernel, bound, amp) = loop {
            let kernel = Kernel::new(ku, w, sigma, rule);
            let (eta, amp) = kernel.per_point_error();
            let bound = (1.0 + eta).powi(dim as i32) - 1.0;
            if bound * SAMPLING_MARGIN <= ALIASING_SHARE * tolerance {
                break (kernel, bound, amp.powi(dim as i32));
            }
            if w == MAX_WIDTH {
                return Err(Error::param(
                    Param::Tolerance,
                    tolerance,
                    format!("not reached in dimension {dim} (per-point error {bound:.1e})"),
                ));
            }
            w += 1;
        };
        let n = kernel.n;
        let cells = (n as u128).pow(dim as u32);
        if cells > MAX_FINE_GRID as u128 {
            return Err(Error::param(
                Param::MaxFreq,
                k,
                format!(
                    "the NUFFT's fine grid {n}^{dim} exceeds {MAX_FINE_GRID} values; use the exact estimator"
                ),
            ));
        }
        let fft = FftPlanner::new().plan_fft_forward(n);
        let scratch = vec![Complex64::default(); fft.get_inplace_scratch_len()];
        Ok(Nufft {
            dim,
            k: ku,
            tolerance,
            bound,
            amp,
            fft,
            scratch,
            fine: Vec::new(),
            stage: Vec::new(),
            stage2: Vec::new(),
            batch: vec![Complex64::default(); BATCH * n],
            comp: Vec::new(),
            dirty: Vec::new(),
            with_comp: false,
            spreader: Spreader::default(),
            kernel: Arc::new(kernel),
        })
    }

    /// The tolerance ε asked for.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Elementary evaluations of one transform of `points` points, for the
    /// work cap: N·w^d spreading terms and n^d·log2(n^d) for the FFTs.
    pub fn evaluations(&self, points: usize) -> f64 {
        let cells = (self.kernel.n as f64).powi(self.dim as i32);
        points as f64 * (self.kernel.w as f64).powi(self.dim as i32) + cells * cells.log2().max(1.0)
    }

    /// The bytes of this workspace once it has run on `points`-point sets
    /// (an estimate for the memory budget): the fine grid n^d and its
    /// compensation (doubles), the crowd count's two grids of (n/4)^d u32,
    /// the two FFT stages of n^{d−1}·(K+1) complex values, the FFT batch
    /// (BATCH·n complex), the spreader's per-point buffers (an index, a key
    /// and d·w weights) and the kernel's tables.
    pub fn workspace_bytes(&self, points: usize) -> f64 {
        let n = self.kernel.n as f64;
        let d = self.dim as i32;
        let cells = n.powi(d);
        let stage = n.powi(d - 1) * (self.k + 1) as f64;
        let w = self.kernel.w as f64;
        8.0 * 2.0 * cells
            + 8.0 * (n / 4.0).ceil().powi(d)
            + 16.0 * 2.0 * stage
            + 16.0 * BATCH as f64 * n
            + points as f64 * (8.0 + 8.0 * self.dim as f64 * w)
            + 8.0 * (self.kernel.corr.len() + self.kernel.horner.len()) as f64
    }

    /// The dimension d.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The largest frequency K.
    pub fn max_freq(&self) -> u64 {
        self.k as u64
    }

    /// Whether spreading in which a fine cell receives up to `n` points is
    /// Kahan-compensated: when plain summation's worst case,
    /// n·u·(max_ω c(ω)Σ_tφ_t)^d relative to N, could exceed the spreading's
    /// share of ε, what the aliasing (1.05 times the measured per-point bound
    /// of N5) and 5% of ε for the other rounding leave: at least 5% of ε,
    /// and 76% at L = 528, ε = 1e-10 on the sphere's σ = 1.5 grid, where the
    /// width that N5 needs overshoots it. A set is spread compensated when
    /// this holds for its bound on the points near any one cell (N when all
    /// coincide; far fewer for spread-out points), so `compensated(N)` is
    /// whether a set of N points may be.
    pub fn compensated(&self, n: usize) -> bool {
        n as f64 * f64::EPSILON * 0.5 * self.amp > self.spread_share() * self.tolerance
    }

    /// The spreading's share of ε: 1 − 1.05·bound/ε − 0.05, what N5's
    /// aliasing and the other rounding leave (at least 0.05 by N5).
    fn spread_share(&self) -> f64 {
        1.0 - SAMPLING_MARGIN * self.bound / self.tolerance - OTHER_ROUNDING_SHARE
    }

    /// The most points a fine cell may receive and still be spread plainly:
    /// the largest m for which [`Nufft::compensated`] is false.
    fn plain_limit(&self) -> u64 {
        let x = self.spread_share() * self.tolerance / (f64::EPSILON * 0.5 * self.amp);
        let mut m = x.floor().clamp(0.0, 1e15) as u64;
        while m > 0 && self.compensated(m as usize) {
            m -= 1;
        }
        while !self.compensated(m as usize + 1) {
            m += 1;
        }
        m
    }

    /// The kernel width w in fine grid points.
    pub fn width(&self) -> usize {
        self.kernel.w
    }

    /// The fine grid size n per axis.
    pub fn fine_size(&self) -> usize {
        self.kernel.n
    }

    /// The measured per-point error (1 + η)^d − 1 ≤ 0.9ε/1.05 (N5): the sums' error
    /// is at most this times N, plus rounding.
    pub fn per_point_bound(&self) -> f64 {
        self.bound
    }

    /// The periodogram of one point set.
    pub fn compute(&mut self, points: &PointSet) -> SpectrumGrid {
        let mut grid = SpectrumGrid::zeros(self.dim, self.k as u64, points.len());
        self.accumulate(points, &mut grid);
        grid
    }

    /// Adds the periodogram of `points` to `grid` and counts one realization.
    pub fn accumulate(&mut self, points: &PointSet, grid: &mut SpectrumGrid) {
        assert_eq!(points.dim, self.dim, "point dimension");
        assert_eq!(grid.k as usize, self.k, "grid size");
        let n = points.len();
        grid.realizations += 1;
        if n == 0 {
            return;
        }
        self.transform(points);
        let inv_n = 1.0 / n as f64;
        let total = grid.power.len();
        let dc = total / 2;
        let (side, k) = (grid.side(), self.k);
        self.for_each_sum(|idx, _, _, s| {
            let p = s.norm_sqr() * inv_n;
            if idx == dc {
                grid.power[idx] += n as f64;
            } else if idx % side == k {
                // ω_d = 0: −ω is visited too.
                grid.power[idx] += p;
            } else {
                grid.power[idx] += p;
                grid.power[total - 1 - idx] += p;
            }
        });
    }

    /// The Fourier sums S̃(ω) themselves, as (re, im), on the grid ‖ω‖∞ ≤ K in
    /// [`SpectrumGrid`] order.
    pub fn fourier_sums(&mut self, points: &PointSet) -> Vec<[f64; 2]> {
        assert_eq!(points.dim, self.dim, "point dimension");
        let side = 2 * self.k + 1;
        let total = side.pow(self.dim as u32);
        let mut out = vec![[0.0; 2]; total];
        if points.is_empty() {
            return out;
        }
        self.transform(points);
        let k = self.k;
        self.for_each_sum(|idx, _, _, s| {
            out[idx] = [s.re, s.im];
            if idx % side != k {
                out[total - 1 - idx] = [s.re, -s.im];
            }
        });
        out
    }

    /// The Fourier sums S̃(ω) with ω_d ≥ 0 only (S̃(−ω) is their conjugate):
    /// calls `f(index, re, im)` with the index in [`SpectrumGrid`] order, in a
    /// fixed order, without allocating an output grid. Nothing is called for
    /// an empty set.
    pub fn for_each_fourier_sum(&mut self, points: &PointSet, mut f: impl FnMut(usize, f64, f64)) {
        assert_eq!(points.dim, self.dim, "point dimension");
        if points.is_empty() {
            return;
        }
        self.transform(points);
        self.for_each_sum(|idx, _, _, s| f(idx, s.re, s.im));
    }

    /// The sums of a 2-D point set folded across axis 0 with a half-period
    /// shift on axis 1, H(a, b) = S(a, b) + (−1)^b S(−a, b) for 0 ≤ a, b ≤ K:
    /// the Fourier sums of the points together with their images
    /// (−x₀, x₁ + ½), which is what the doubled sphere needs
    /// ([`angular_fast`](crate::spectrum::angular_fast)). Calls `f(a, b, re, im)`
    /// in a fixed order: by blocks of 2·BATCH columns b, within a block by
    /// pairs of columns (b, b + 1) of even b, each pair by rows a (the pair's
    /// two values of a together); nothing for an empty set.
    /// |H̃ − H| ≤ 2εN (two sums of the guarantee above).
    ///
    /// The fold is taken on the fine grid after the last axis's FFT: a
    /// column b (a function of the grid index t on axis 0) folds to
    /// u(t) = B_b(t) + (−1)^b B_b(−t), even in t for even b and odd for odd b,
    /// and the transform of u is H(·, b)/c. An even and an odd column share
    /// one complex FFT: z = u_even + u_odd has Z(a) = U(a) + V(a) and
    /// Z(−a) = U(a) − V(a). So axis 0 takes (K+1)/2 FFTs of length n where
    /// [`Nufft::fourier_sums`] takes K + 1, and keeps K + 1 rows, not 2K + 1.
    pub fn for_each_folded_sum(
        &mut self,
        points: &PointSet,
        mut f: impl FnMut(usize, usize, f64, f64),
    ) {
        assert_eq!(self.dim, 2, "the fold is defined in 2-D");
        assert_eq!(points.dim, 2, "point dimension");
        if points.is_empty() {
            return;
        }
        self.spread_and_last_axis(points, true);
        self.fft_first_axis_folded(&mut f);
    }

    /// Axis 0 of [`Nufft::for_each_folded_sum`]: `self.stage` ([n] × [K+1],
    /// by blocks of FOLD_COLS columns: [`Nufft::fft_last_axis`]) to H,
    /// column pairs (b, b + 1) of even b, BATCH pairs per batched FFT, each
    /// batch's H(a, b) = c(a)c(b)·(transform) passed to `f` as it is taken
    /// from the batch (pair by pair, a by a).
    #[inline(never)]
    fn fft_first_axis_folded(&mut self, f: &mut impl FnMut(usize, usize, f64, f64)) {
        let (n, keep) = (self.kernel.n, self.k + 1);
        let zero = Complex64::default();
        // The rows of quiet pairs were not written ([`Nufft::fft_last_axis`]):
        // they read as this row of zeros, the values the stage would hold.
        let zeros = [zero; FOLD_COLS];
        let quiet: Vec<bool> = (0..n).map(|t| self.quiet_row(t)).collect();
        for b0 in (0..keep).step_by(FOLD_COLS) {
            let cols = FOLD_COLS.min(keep - b0);
            let pairs = cols.div_ceil(2);
            for t in 0..=n / 2 {
                let t2 = (n - t) % n;
                let row = |t: usize| {
                    if quiet[t] {
                        &zeros[..cols]
                    } else {
                        &self.stage[block_at(b0, t, n, FOLD_COLS)..][..cols]
                    }
                };
                let (r1, r2) = (row(t), row(t2));
                for p in 0..pairs {
                    let u = r1[2 * p] + r2[2 * p];
                    let v = if 2 * p + 1 < cols {
                        r1[2 * p + 1] - r2[2 * p + 1]
                    } else {
                        zero
                    };
                    self.batch[p * n + t] = u + v;
                    self.batch[p * n + t2] = u - v;
                }
            }
            self.fft
                .process_with_scratch(&mut self.batch[..pairs * n], &mut self.scratch);
            // Pair by pair, each read in one sweep up and one down.
            let corr = &self.kernel.corr;
            for p in 0..pairs {
                let z = &self.batch[p * n..(p + 1) * n];
                let b = b0 + 2 * p;
                let (cb, odd) = (corr[b], (2 * p + 1 < cols).then(|| corr[b + 1]));
                for (a, &c) in corr.iter().enumerate().take(keep) {
                    let (zp, zm) = (z[a], z[(n - a) % n]);
                    let s = (zp + zm) * 0.5 * (c * cb);
                    f(a, b, s.re, s.im);
                    if let Some(cb1) = odd {
                        let s = (zp - zm) * 0.5 * (c * cb1);
                        f(a, b + 1, s.re, s.im);
                    }
                }
            }
        }
    }

    /// Steps 1–2: spread, then the pruned FFT into `self.stage`, laid out as
    /// [2K+1]^{d−1} × [K+1] (ω_i + K on the first axes, ω_d on the last).
    fn transform(&mut self, points: &PointSet) {
        self.spread_and_last_axis(points, false);
        let n = self.kernel.n;
        let (d, k) = (self.dim, self.k);
        let m = 2 * k + 1;
        // Shape [n]^{a+1} × [2K+1]^{d−2−a} × [K+1] before axis a.
        for a in (0..d - 1).rev() {
            let outer = n.pow(a as u32);
            let inner = m.pow((d - 2 - a) as u32) * (k + 1);
            self.stage2.resize(outer * m * inner, Complex64::default());
            for o in 0..outer {
                for j0 in (0..inner).step_by(BATCH) {
                    let nb = BATCH.min(inner - j0);
                    for t in 0..n {
                        let src = &self.stage[(o * n + t) * inner + j0..][..nb];
                        for (b, &v) in src.iter().enumerate() {
                            self.batch[b * n + t] = v;
                        }
                    }
                    self.fft
                        .process_with_scratch(&mut self.batch[..nb * n], &mut self.scratch);
                    for wi in 0..m {
                        let t = (wi as i64 - k as i64).rem_euclid(n as i64) as usize;
                        let dst = &mut self.stage2[(o * m + wi) * inner + j0..][..nb];
                        for (b, v) in dst.iter_mut().enumerate() {
                            *v = self.batch[b * n + t];
                        }
                    }
                }
            }
            std::mem::swap(&mut self.stage, &mut self.stage2);
        }
    }

    /// Step 1, compensated where [`Nufft::spread_points`] says so, then the
    /// last axis of step 2 (`folded`: see [`Nufft::fft_last_axis`]): what
    /// every transform starts with.
    fn spread_and_last_axis(&mut self, points: &PointSet, folded: bool) {
        if self.spread_points(points) {
            self.spread::<true>(points);
        } else {
            self.spread::<false>(points);
        }
        self.fft_last_axis(folded);
    }

    /// Whether row r of `self.stage` after [`Nufft::fft_last_axis`] is zero
    /// by construction: its pair of rows lies in clean slabs (d ≥ 2; in
    /// d = 1 the one row is axis 0 itself).
    fn quiet_row(&self, r: usize) -> bool {
        let rows = self.kernel.n.pow(self.dim as u32 - 1);
        let per_slab = (rows / self.kernel.n).max(1);
        let clean = |r: usize| self.dim >= 2 && !self.dirty[r / per_slab];
        let r = r & !1;
        clean(r) && (r + 1 >= rows || clean(r + 1))
    }

    /// Sorts the points into bins for step 1 and says whether it must be
    /// compensated: whether [`Nufft::compensated`] holds for the most points
    /// any one fine cell receives, as recursive summation errs by m·u at most
    /// for m terms in a cell. The count is [`crowd`]'s bound from the bins (N
    /// when points coincide), made exact by [`crowd_within`] where it would
    /// compensate (in 2-D; refining at most N/16 boxes). For white noise on
    /// the sphere's σ = 1.5 grids at ε = 1e-10 the bound is far below the
    /// limit (32 against 365 at N = 49152, L = 904; the limit is 119 at
    /// L = 528): the refinement is for clusters and tight tolerances.
    fn spread_points(&mut self, points: &PointSet) -> bool {
        let n = self.kernel.n;
        bin_order(points, n, &mut self.spreader);
        let budget = (points.len() / 16).max(64);
        let limit = self.plain_limit();
        let m = crowd_within(points, &self.kernel, &mut self.spreader, limit, budget);
        self.compensated(m as usize)
    }

    /// Step 1: the fine grid b(l) (N2); with `COMP`, Kahan-compensated.
    /// The grids are zero here: allocated so, and zeroed row by row by the
    /// last axis's FFT of the previous transform ([`Nufft::fft_last_axis`]).
    fn spread<const COMP: bool>(&mut self, points: &PointSet) {
        let n = self.kernel.n;
        let cells = n.pow(self.dim as u32);
        if self.fine.len() != cells {
            self.fine = vec![0.0; cells];
        }
        if COMP && self.comp.len() != cells {
            self.comp = vec![0.0; cells];
        }
        let touched = touched_slabs(points, n, self.kernel.w);
        spread::<COMP>(
            &self.kernel,
            points,
            &mut self.fine,
            &mut self.comp,
            &mut self.spreader,
        );
        self.with_comp = COMP;
        self.dirty = touched;
    }

    /// Step 2 on the last axis: real rows two to a complex FFT, keeping
    /// ω_d = 0..=K, into `self.stage` ([n]^{d−1} × [K+1]). The rows of a
    /// pair in clean slabs have a zero transform, written as zeros, unless
    /// `folded`. `folded` (for [`Nufft::for_each_folded_sum`]) leaves them
    /// for the caller to read as zero ([`Nufft::quiet_row`]) and lays the
    /// stage out by blocks of [`FOLD_COLS`] columns, [block][row][column],
    /// so that the folded axis-0 pass reads each of its batches in one
    /// sweep. Every row read is zeroed after it is read (it is in cache
    /// then), which leaves `fine` and `comp` zero.
    #[inline(never)]
    fn fft_last_axis(&mut self, folded: bool) {
        let (d, n, k) = (self.dim, self.kernel.n, self.k);
        let rows = n.pow(d as u32 - 1);
        let keep = k + 1;
        // Rows whole ([`block_at`] with width K + 1), or in blocks.
        let width = if folded { FOLD_COLS } else { keep };
        self.stage
            .resize(rows * keep.div_ceil(width) * width, Complex64::default());
        // A row pair whose slabs are clean has a zero transform (written as
        // zeros, not computed).
        let pairs: Vec<usize> = (0..rows.div_ceil(2))
            .filter(|&p| {
                let r = 2 * p;
                let quiet = self.quiet_row(r);
                if quiet && !folded {
                    let end = (r + 2).min(rows);
                    self.stage[r * keep..end * keep].fill(Complex64::default());
                }
                !quiet
            })
            .collect();
        for p0 in (0..pairs.len()).step_by(BATCH) {
            let nb = BATCH.min(pairs.len() - p0);
            for b in 0..nb {
                let r = 2 * pairs[p0 + b];
                let re = &self.fine[r * n..(r + 1) * n];
                let slot = &mut self.batch[b * n..(b + 1) * n];
                // A compensated grid's value is fine − comp (comp is 0
                // outside the slabs it touched).
                if r + 1 < rows {
                    let im = &self.fine[(r + 1) * n..(r + 2) * n];
                    if self.with_comp {
                        let cr = &self.comp[r * n..(r + 1) * n];
                        let ci = &self.comp[(r + 1) * n..(r + 2) * n];
                        for (t, s) in slot.iter_mut().enumerate() {
                            *s = Complex64::new(re[t] - cr[t], im[t] - ci[t]);
                        }
                    } else {
                        for ((s, &a), &c) in slot.iter_mut().zip(re).zip(im) {
                            *s = Complex64::new(a, c);
                        }
                    }
                } else if self.with_comp {
                    let cr = &self.comp[r * n..(r + 1) * n];
                    for (t, s) in slot.iter_mut().enumerate() {
                        *s = Complex64::new(re[t] - cr[t], 0.0);
                    }
                } else {
                    for (s, &a) in slot.iter_mut().zip(re) {
                        *s = Complex64::new(a, 0.0);
                    }
                }
                // Read: zero the pair for the next spreading.
                let end = (r + 2).min(rows) * n;
                self.fine[r * n..end].fill(0.0);
                if self.with_comp {
                    self.comp[r * n..end].fill(0.0);
                }
            }
            self.fft
                .process_with_scratch(&mut self.batch[..nb * n], &mut self.scratch);
            for b in 0..nb {
                let r = 2 * pairs[p0 + b];
                let z = &self.batch[b * n..(b + 1) * n];
                for om0 in (0..keep).step_by(width) {
                    let cols = width.min(keep - om0);
                    let at = block_at(om0, r, rows, width);
                    if r + 1 < rows {
                        // Z = A + iB with A, B the transforms of the two real rows:
                        // A(ω) = (Z(ω) + conj Z(−ω))/2, B(ω) = (Z(ω) − conj Z(−ω))/(2i).
                        // Row r + 1 follows row r at `width`.
                        for o in 0..cols {
                            let om = om0 + o;
                            let zp = z[om];
                            let zm = z[(n - om) % n].conj();
                            let sum = zp + zm;
                            let diff = zp - zm;
                            self.stage[at + o] = Complex64::new(0.5 * sum.re, 0.5 * sum.im);
                            self.stage[at + width + o] =
                                Complex64::new(0.5 * diff.im, -0.5 * diff.re);
                        }
                    } else {
                        self.stage[at..at + cols].copy_from_slice(&z[om0..om0 + cols]);
                    }
                }
            }
        }
    }

    /// Step 3: calls `f(index, row, ω_d, S̃(ω))` for every ω with ω_d ≥ 0
    /// (N3), the index in [`SpectrumGrid`] order (row·(2K+1) + K + ω_d).
    fn for_each_sum(&self, mut f: impl FnMut(usize, usize, usize, Complex64)) {
        let (d, k) = (self.dim, self.k);
        let m = 2 * k + 1;
        let keep = k + 1;
        let corr = &self.kernel.corr;
        let rows = m.pow(d as u32 - 1);
        for r in 0..rows {
            let mut c = 1.0;
            let mut rest = r;
            for _ in 0..d - 1 {
                let wi = (rest % m) as i64 - k as i64;
                rest /= m;
                c *= corr[wi.unsigned_abs() as usize];
            }
            let base = r * m + k;
            let row = &self.stage[r * keep..(r + 1) * keep];
            for (om, (&b, &co)) in row.iter().zip(corr).enumerate() {
                f(base + om, r, om, b * (c * co));
            }
        }
    }
}

/// The slabs of axis 0 a stencil of width w can reach: those within w of a
/// point's fine cell ⌊x_0·n⌋ (the stencil starts at ⌈x_0·n − w/2⌉, so
/// this holds every slab it touches). In d = 1 a slab is one cell, and all
/// are marked.
fn touched_slabs(points: &PointSet, n: usize, w: usize) -> Vec<bool> {
    if points.dim == 1 || 2 * w + 1 >= n {
        return vec![true; n];
    }
    let mut hit = vec![false; n];
    for p in points.points() {
        let x = p[0] - p[0].floor();
        hit[((x * n as f64) as usize).min(n - 1)] = true;
    }
    // touched[i] = any hit in i − w ..= i + w (mod n): a running count
    // over the window as it slides once round the circle.
    let mut count = (0..=2 * w).filter(|&t| hit[(t + n - w) % n]).count();
    let mut touched = vec![false; n];
    for i in 0..n {
        touched[i] = count > 0;
        count += usize::from(hit[(i + w + 1) % n]);
        count -= usize::from(hit[(i + n - w) % n]);
    }
    touched
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::periodogram::frac_product;

    /// m coincident points put m terms in every cell of their stencil: at
    /// the plain limit they are spread plainly, one more compensated, and
    /// either way the sums meet ε·m against S(ω) = m·e^{−2πiω·x} (each
    /// phase reduced mod 1 from its exact product, `frac_product`, before
    /// the sine). The plans are those where the
    /// limit is largest against the old 5% share (σ = 1.5, L = 528,
    /// ε = 1e-10: 119, from 7) and a torus plan at the 1e-12 floor.
    #[test]
    fn coincident_points_at_the_plain_limit_stay_within_tolerance() {
        for (k, tol, sigma) in [
            (528u64, 1e-10, crate::spectrum::nufft::LOW_SIGMA),
            (64, 1e-12, SIGMA),
        ] {
            let mut plan = Nufft::with_upsampling(2, k, tol, sigma).unwrap();
            let limit = plan.plain_limit();
            // What the aliasing leaves, more than the 5% it had before.
            assert!(plan.spread_share() > 0.05, "share {}", plan.spread_share());
            let x = [0.123456789, 0.654321987];
            for (m, comp) in [(limit as usize, false), (limit as usize + 1, true)] {
                let pts = PointSet {
                    dim: 2,
                    coords: x.repeat(m),
                };
                assert_eq!(plan.spread_points(&pts), comp, "m = {m}");
                let sums = plan.fourier_sums(&pts);
                let kk = k as i64;
                let mut worst = 0.0f64;
                for (i, s) in sums.iter().enumerate() {
                    let (w0, w1) = (i as i64 / (2 * kk + 1) - kk, i as i64 % (2 * kk + 1) - kk);
                    let t = frac_product(w0 as f64, x[0]) + frac_product(w1 as f64, x[1]);
                    let (sn, cs) = (std::f64::consts::TAU * t).sin_cos();
                    let e = (s[0] - m as f64 * cs).hypot(s[1] + m as f64 * sn);
                    worst = worst.max(e);
                }
                assert!(
                    worst <= tol * m as f64,
                    "m = {m}: {worst:e} > {:e}",
                    tol * m as f64
                );
            }
        }
    }

    #[test]
    fn compensation_switches_on_where_plain_sums_could_cost_tolerance() {
        let lo = Nufft::new(2, 32, 1e-3).unwrap();
        let hi = Nufft::new(2, 32, 1e-12).unwrap();
        assert!(!lo.compensated(1 << 20));
        assert!(hi.compensated(1000));
        assert!(!hi.compensated(1));
    }

    /// A pseudo-random set in [lo, hi) × [0, 1) (a fixed LCG: no seed to track).
    fn band(n: usize, lo: f64, hi: f64, state: &mut u64) -> PointSet {
        let mut next = || {
            *state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (*state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut coords = Vec::with_capacity(2 * n);
        for _ in 0..n {
            coords.push(lo + (hi - lo) * next());
            coords.push(next());
        }
        PointSet { dim: 2, coords }
    }

    /// The slabs marked are exactly those within w of a point's cell,
    /// against a brute-force scan of every slab and point (wrap-around included).
    #[test]
    fn touched_slabs_are_those_within_the_width_of_a_point() {
        let mut state = 7;
        for (n, w, count, lo, hi) in [
            (64, 5, 3, 0.0, 1.0),
            (64, 5, 10, 0.9, 1.0),
            (90, 13, 40, 0.0, 0.5),
            (30, 16, 2, 0.2, 0.3),
        ] {
            let p = band(count, lo, hi, &mut state);
            let got = touched_slabs(&p, n, w);
            let cells: Vec<usize> = p
                .points()
                .map(|q| ((q[0] * n as f64) as usize).min(n - 1))
                .collect();
            for (i, &g) in got.iter().enumerate() {
                let near = cells.iter().any(|&c| {
                    let d = (i as i64 - c as i64).rem_euclid(n as i64) as usize;
                    d.min(n - d) <= w
                });
                assert_eq!(g, near || 2 * w + 1 >= n, "n={n} w={w} slab {i}");
            }
        }
    }

    /// The crowd bound holds every fine cell's true count of contributing
    /// points (each point's stencil from the kernel's own `weights`, brute
    /// force over the grid), is N for coincident points, and is far below N
    /// for points spread over the torus (so it can fail in either direction).
    #[test]
    fn the_crowd_bound_holds_every_cells_count() {
        let mut state = 5;
        for (k, tol, count, lo, hi) in [
            (24u64, 1e-12, 400, 0.0, 1.0),
            (24, 1e-6, 400, 0.45, 0.55),
            (40, 1e-9, 2000, 0.0, 1.0),
            (7, 1e-3, 50, 0.99, 1.0),
        ] {
            let mut plan = Nufft::new(2, k, tol).unwrap();
            let (n, w) = (plan.kernel.n, plan.kernel.w);
            for coincident in [false, true] {
                let mut p = band(count, lo, hi, &mut state);
                if coincident {
                    let first = [p.coords[0], p.coords[1]];
                    p.coords = first.repeat(count);
                }
                let mut hits = vec![0u64; n * n];
                let mut out = vec![0.0; w];
                for q in p.points() {
                    let l0 = plan.kernel.weights(q[0].rem_euclid(1.0), &mut out);
                    let l1 = plan.kernel.weights(q[1].rem_euclid(1.0), &mut out);
                    for i in 0..w {
                        for j in 0..w {
                            hits[(l0 + i) % n * n + (l1 + j) % n] += 1;
                        }
                    }
                }
                let truth = hits.into_iter().max().unwrap();
                bin_order(&p, n, &mut plan.spreader);
                let bound = crowd(&p, n, w, &mut plan.spreader);
                assert!(bound >= truth, "K={k}: bound {bound} < true {truth}");
                // The refined count decides exactly on both sides of the
                // truth, with any limit below the coarse bound (no budget).
                for limit in [truth.saturating_sub(3), truth - 1, truth, truth + 2, bound] {
                    let r = crowd_within(&p, &plan.kernel, &mut plan.spreader, limit, usize::MAX);
                    if limit >= truth {
                        assert!(
                            truth <= r && r <= limit,
                            "K={k} limit {limit}: {r}, true {truth}"
                        );
                    } else {
                        assert!(r > limit, "K={k} limit {limit}: {r}, true {truth}");
                    }
                }
                if coincident {
                    assert_eq!(bound, count as u64, "K={k}");
                } else if hi - lo == 1.0 {
                    assert!(
                        bound <= 4 * truth && bound < count as u64 / 4,
                        "K={k}: {bound} vs {truth}"
                    );
                }
            }
        }
    }

    /// A plan that spreads one set plainly and the next compensated (the
    /// crowd decides per set) gives the bits of fresh plans each time.
    #[test]
    fn plans_switching_between_plain_and_compensated_equal_fresh_plans() {
        let tol = 1e-9;
        let mut state = 3;
        let spread_out = band(3000, 0.0, 1.0, &mut state);
        let coincident = PointSet {
            dim: 2,
            coords: [0.3, 0.7].repeat(200_000),
        };
        let mut reused = Nufft::new(2, 24, tol).unwrap();
        assert!(
            !reused.spread_points(&spread_out),
            "plain for spread-out points"
        );
        assert!(
            reused.spread_points(&coincident),
            "compensated for coincident points"
        );
        for set in [&spread_out, &coincident, &spread_out, &coincident] {
            let fresh = Nufft::new(2, 24, tol).unwrap().fourier_sums(set);
            assert_eq!(reused.fourier_sums(set), fresh);
        }
    }

    /// A plan that skips clean slabs gives, call after call, the bits of a
    /// fresh plan: a set filling the torus, then one in x_0 < 0.3 (so the
    /// first set's slabs must be zeroed), then one in 0.6 ≤ x_0 < 0.8, at a
    /// compensated and a plain tolerance.
    #[test]
    fn reused_plans_with_clean_slabs_equal_fresh_plans() {
        for tol in [1e-12, 1e-3] {
            let mut state = 11;
            let sets = [
                band(500, 0.0, 1.0, &mut state),
                band(300, 0.0, 0.3, &mut state),
                band(200, 0.6, 0.8, &mut state),
            ];
            let mut reused = Nufft::new(2, 24, tol).unwrap();
            for set in &sets {
                let fresh = Nufft::new(2, 24, tol).unwrap().fourier_sums(set);
                assert_eq!(reused.fourier_sums(set), fresh, "tolerance {tol}");
            }
            // In d = 1 a slab is one cell and every one is marked.
            let mut one = Nufft::new(1, 24, tol).unwrap();
            for set in &sets {
                let line = PointSet {
                    dim: 1,
                    coords: set.coords.iter().step_by(2).copied().collect(),
                };
                let fresh = Nufft::new(1, 24, tol).unwrap().fourier_sums(&line);
                assert_eq!(one.fourier_sums(&line), fresh, "d = 1, tolerance {tol}");
            }
        }
    }
}
