//! The fast angular spectrum on S²: the harmonic sums S_lm = Σ_k P̄_l^m(cos θ_k) e^{−imφ_k}
//! (convention of [`legendre`](crate::special::legendre)) by a 2-D type-1 NUFFT
//! of the points on the doubled sphere, then an exact conversion from Fourier
//! to Legendre coefficients by Wigner d-matrices at π/2. Cost O(N·w² + L² log L + L³/3),
//! against O(N·L²/2) for the direct sum.
//!
//! ## Method
//!
//! (F1) **P̄_l^m as a trigonometric polynomial in θ.** With the Wigner
//! d-matrix at π/2, Δ^l = d^l(π/2), the d-functions have the Fourier series
//! d^l_{m0}(θ) = i^m Σ_{n=−l}^{l} Δ^l_{nm} Δ^l_{n0} e^{inθ} (Risbo 1996, J. Geodesy 70:383;
//! McEwen & Wiaux 2011, IEEE TSP 59:5876, eq. 8), and P̄_l^m(cos θ) =
//! ±√((2l+1)/(4π)) d^l_{m0}(θ). Folding n and −n with the symmetries of Δ
//! (Δ^l_{n0} = 0 for l − n odd, Δ^l_{−n,m} = (−1)^{l+m} Δ^l_{nm}) gives
//!
//!   P̄_l^m(cos θ) = σ_lm λ_l Σ_{n ≡ l (2), 0 ≤ n ≤ l} ε_n Δ^l_{mn} Δ^l_{0n} · t_m(nθ),
//!
//! with λ_l = √((2l+1)/(4π)), ε_0 = 1, ε_n = 2 for n > 0, t_m = cos for even m
//! and sin for odd m, and a sign σ_lm = ±1 that `tests/it/angular_fast.rs` pins
//! against the direct recurrence of P̄_l^m at random θ (see [`sign`]).
//!
//! (F2) **Fourier sums.** Then S_lm = σ_lm λ_l Σ_n ε_n Δ^l_{mn} Δ^l_{0n} T_m(n)
//! with T_m(n) = Σ_k t_m(nθ_k) e^{−imφ_k}, which are half-sums of
//! G(a, b) = Σ_k e^{−i(aθ_k + bφ_k)}: T_m(n) = (G(n, m) + G(−n, m))/2 for
//! even m, (G(−n, m) − G(n, m))/(2i) for odd m. G on |a|, |b| ≤ L is the type-1
//! NUFFT of the 2-D points (θ_k/2π, φ_k/2π) on the torus: the doubled sphere,
//! θ ∈ [0, 2π), of which the points fill the half θ ≤ π. Only the folded sums
//! H(n, m) = G(n, m) + (−1)^m G(−n, m) = 2T_m(n) (even m), −2i·T_m(n) (odd m), n ≥ 0,
//! are needed, the sums of the points with their images (2π − θ, φ + π) on
//! the doubled sphere; [`Nufft::for_each_folded_sum`] takes them from the
//! fine grid with half the θ-axis FFTs and output of the full G.
//!
//! (F3) **Δ^l by the recurrences of Trapani & Navaza** (Acta Cryst. A62:262, 2006,
//! eqs. 9–11), degree by degree, 0 ≤ m, n ≤ l: the edge column
//! Δ^l_{0l} = −√((2l−1)/(2l)) Δ^{l−1}_{0,l−1},
//! Δ^l_{ml} = √(l(2l−1)/(2(l+m)(l+m−1))) Δ^{l−1}_{m−1,l−1}, then each row down
//! in n: Δ^l_{m,n−1} = 2m/√((l−n+1)(l+n)) Δ^l_{mn} − √((l−n)(l+n+1)/((l−n+1)(l+n))) Δ^l_{m,n+1}.
//! Only the edge column is carried from degree to degree; each row is run
//! once and consumed at once by the sum of F2, 32 rows (orders m) at a
//! time so that the compiler vectorizes it, with fused multiply-adds
//! (`f64::mul_add`: the same bits on every CPU). Δ^l_{ll} = 2^{−l} underflows past
//! l ≈ 1020, so the edge column is carried with an extended exponent
//! (powers of 2^{−256}) and the rows that start below 2^{−1000} run scaled until
//! they grow into range. The rows run scaled so that a step is one multiply
//! and one fused multiply-subtract (see [`Tables`]). Cost per degree: the
//! (l+1)² steps of the rows.
//!
//! The plan is σ = 2's, or where ε allows one (ε above about 1e-11: not the
//! default 1e-12) a plan at σ = 1.5 with a wider kernel, on (1.5/2)² of the
//! cells, whichever a cost model (spreading N·w² against the FFT passes'
//! n²·log2 n², weighed as measured) says is cheaper for the N at hand: at
//! ε = 1e-10, 17–25% less time at N = 4096 to 49152 (benches/README.md).
//! Both meet the same guarantee, so the bound below holds for either.
//!
//! ## Error bound
//!
//! The NUFFT guarantees |G̃(a, b) − G(a, b)| ≤ ε·N for every (a, b) (see
//! [`nufft`](super::nufft)), so |T̃_m(n) − T_m(n)| ≤ ε·N. The rows of Δ^l are
//! orthonormal (Σ_{n=−l}^{l} (Δ^l_{mn})² = 1) and |Δ^l_{m,−n}| = |Δ^l_{mn}|,
//! so by Cauchy–Schwarz Σ_{n≥0} ε_n |Δ^l_{mn} Δ^l_{0n}| = Σ_{n=−l}^{l} |Δ^l_{mn} Δ^l_{0n}| ≤ 1 and
//!
//!   (F4) |S̃_lm − S_lm| ≤ e_l := λ_l · N · (ε + r_l),
//!
//! r_l = 16(l + 2)·u (u = 2^−53) allowing for the rounding of the recurrences
//! and of the sum: the whole error |S̃_lm − S_lm|, NUFFT included, measured at
//! most 4.1·λ_l·N·(l+2)·u over L = 512, 1024, 2048 at ε = 1e-12
//! (`cargo run --release --example fastsh_rounding -- L`), so r_l has a
//! margin of 4. (A model bound, not a proof: the recurrences' rounding is
//! measured, the NUFFT's is guaranteed.)
//! For P_S(l) = (4π/(N(2l+1))) Σ_{m=−l}^{l} |S_lm|², from ||S̃|² − |S|²| ≤ e(2|S̃| + e),
//!
//!   (F5) |P̃_S(l) − P_S(l)| ≤ (4π/(N(2l+1))) · e_l · Σ_{m=−l}^{l} (2|S̃_lm| + e_l),
//!
//! computed from the result itself and returned beside it ([`FastSpectrum::bound`]).
//! These are worst cases (N coincident points make the NUFFT's errors add
//! coherently); for spread-out points the errors are about √N smaller.
//!
//! ## Determinism
//!
//! The NUFFT plan runs on one thread in a fixed order, and the conversion is a
//! fixed sequence of operations: the result depends on the points alone.
//! A mean over realizations runs them in parallel ([`angular_mean`](super::angular_mean)).
//!
//! After the "general" spherical harmonic transforms of ducc0 (Reinecke,
//! Belkner & Carron, A&A 678, A165, 2023), which also go through a NUFFT on the
//! doubled sphere; the conversion here is the Wigner-d route of Risbo and of
//! McEwen & Wiaux rather than ducc0's.

// The kernels loop over lanes by index, the form LLVM vectorizes.
#![allow(clippy::needless_range_loop)]

use super::nufft::{LOW_SIGMA, Nufft, SIGMA, check_tolerance, fine_size, paper_width};
use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::special::legendre::column_offset;
use std::cell::RefCell;
use std::f64::consts::{PI, TAU};

/// The default tolerance of the fast estimator: the NUFFT's finest.
pub const FAST_TOLERANCE: f64 = 1e-12;
/// Rows of Δ^l (orders m) per block of the T layout and of the kernel: 32,
/// four AVX-512 vectors, so that four independent recurrences hide each
/// other's latency (AVX2 runs a block as two halves of [`HALF`]).
const LANES: usize = 32;
/// Rows per run of the AVX2 and portable kernels: four 4-lane vectors.
const HALF: usize = LANES / 2;
/// The extended exponent's step: values are carried as mantissa · 2^{−256k}.
const STEP: i32 = 256;
/// An edge value is rescaled when its mantissa falls below 2^{−1000}
/// (so up to l = 1000 every row runs unscaled, in the vectorized kernel).
const RESCALE_BELOW: f64 = f64::from_bits((1023 - 1000) << 52);

/// The rounding allowance r_l of F4 per unit of (l + 2).
const ROUNDING_PER_DEGREE: f64 = 16.0 * f64::EPSILON / 2.0;

/// The fast estimator's result: P̃_S(l) and the bound F5 on |P̃_S(l) − P_S(l)|.
#[derive(Debug, Clone, PartialEq)]
pub struct FastSpectrum {
    /// P̃_S(l), l = 0..=L.
    pub power: Vec<f64>,
    /// The worst-case bound F5 on |P̃_S(l) − P_S(l)|.
    pub bound: Vec<f64>,
}

/// The harmonic sums S̃_lm (m ≥ 0), packed by column m as in
/// [`column_offset`], with the bound F4 per degree.
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicSums {
    /// The largest degree L.
    pub lmax: usize,
    /// Re S̃_lm.
    pub re: Vec<f64>,
    /// Im S̃_lm.
    pub im: Vec<f64>,
    /// e_l of F4: |S̃_lm − S_lm| ≤ e_l for every m.
    pub bound: Vec<f64>,
}

/// σ_lm of F1, the sign that makes the folded Wigner series equal P̄_l^m:
/// with the Trapani–Navaza Δ above and mcvar's Condon–Shortley P̄ it is
/// (−1)^{⌊m/2⌋} at every l (the i^m of F1 folded with the sine's 1/i; found
/// by comparing with P̄ and pinned by `sign_makes_the_series_equal_pbar`).
pub fn sign(_l: usize, m: usize) -> f64 {
    if (m / 2).is_multiple_of(2) { 1.0 } else { -1.0 }
}

/// The fine size the NUFFT of the fast estimator uses at (L, ε) (for the
/// budget, before a plan is made): the paper's width + 2 bounds the plan's.
fn fine_estimate(lmax: usize, tolerance: f64) -> f64 {
    let w = paper_width(tolerance) + 2;
    fine_size(lmax as u64, w).max((SIGMA * (2 * lmax + 1) as f64) as usize) as f64
}

/// Checks ε and that the NUFFT grid of degree L fits (`--tolerance`, `--lmax` errors).
pub fn check_fast(lmax: usize, tolerance: f64) -> Result<()> {
    check_tolerance(tolerance)?;
    let n = fine_estimate(lmax, tolerance);
    if n * n > super::nufft::MAX_FINE_GRID as f64 {
        return Err(Error::param(
            Param::Lmax,
            lmax,
            "a degree whose NUFFT grid fits; use --estimator direct",
        ));
    }
    Ok(())
}

/// The peak bytes of one fast spectrum of N points to degree L: the NUFFT's
/// fine grid and its compensation (2n² doubles, and (1.5/2)² of that again
/// for the σ = 1.5 plan a thread may keep beside it) and the crowd count's
/// (n²/2 bytes), its two FFT stages
/// (2n(L+1) complex), its (2L+1)² sums, the T arrays (2(L+1)(L+9) doubles),
/// the 2-D points and the spreader's buffers (per point 16 + 8 + 16w bytes),
/// and the conversion's tables ([`Tables::bytes`]).
pub fn workspace_bytes(n: usize, lmax: usize, tolerance: f64) -> f64 {
    let fine = fine_estimate(lmax, tolerance);
    let l1 = lmax as f64 + 1.0;
    let w = (paper_width(tolerance) + 2) as f64;
    // A thread may hold the σ = 1.5 plan's grids beside σ = 2's.
    let low = (LOW_SIGMA / SIGMA).powi(2);
    16.0 * fine * fine * (1.0 + low)
        + 0.5 * fine * fine * (1.0 + low)
        + 32.0 * fine * l1
        + 16.0 * (2.0 * l1 - 1.0).powi(2)
        + 16.0 * l1 * (l1 + LANES as f64)
        + n as f64 * (24.0 + 16.0 * w)
        + 64.0 * l1
        + Tables::bytes(lmax)
}

/// Elementary evaluations of one fast spectrum (for the work cap): N·w²
/// spreading terms, n²·log2(n²) for the FFTs and the (L+1)³/3 steps of the
/// conversion.
pub fn evaluations(n: usize, lmax: usize, tolerance: f64) -> f64 {
    let fine = fine_estimate(lmax, tolerance);
    let w = (paper_width(tolerance) + 2) as f64;
    let l1 = lmax as f64 + 1.0;
    n as f64 * w * w + fine * fine * (fine * fine).log2() + l1 * l1 * l1 / 3.0
}

/// A thread's workspace: the last plan made on this thread, reused while
/// (L, ε) repeat, and the T sums' buffers. The plan's result depends on the
/// points alone (its buffers are overwritten each time), so reuse changes
/// no bit; it saves the plan and the page faults of fresh buffers. The
/// buffers stay allocated on each thread that ran a fast spectrum (their
/// size is in [`workspace_bytes`]).
struct Workspace {
    key: (usize, u64),
    /// The σ = 2 plan, and the σ = 1.5 plan where its kernel reaches ε
    /// (None where it does not: at ε = 1e-12, the default, it never does,
    /// so the default's results are σ = 2's). Buffers are allocated on a
    /// plan's first transform.
    nufft: Nufft,
    low: Option<Nufft>,
    t: TSums,
    tables: Tables,
}

/// The model's weight of one cell·log2(cells) of the fine grid's FFT passes
/// (with their transposes and zeroing) against one spreading term: 0.25 ns
/// against 2.7 ns in a profile at N = 49152, L = 904, ε = 1e-10 (perf, one
/// thread, σ = 2).
const FFT_PER_CELL: f64 = 0.1;

/// The model cost of spreading `points` points and transforming with `plan`.
fn plan_cost(plan: &Nufft, points: usize) -> f64 {
    let (w, n) = (plan.width() as f64, plan.fine_size() as f64);
    let cells = n * n;
    points as f64 * w * w + FFT_PER_CELL * cells * cells.log2()
}

/// The cheaper of a workspace's plans for `points` points ([`plan_cost`]).
fn plan_for<'a>(nufft: &'a mut Nufft, low: &'a mut Option<Nufft>, points: usize) -> &'a mut Nufft {
    match low {
        Some(low) if plan_cost(low, points) < plan_cost(nufft, points) => low,
        _ => nufft,
    }
}

thread_local! {
    static WORKSPACE: RefCell<Option<Workspace>> = const { RefCell::new(None) };
}

/// P̃_S(l), l = 0..=L, with its bound F5 (see the module doc). The sums are
/// consumed as they come ([`for_each_sum`]), not stored: for each l they
/// come in ascending m, the order of the sums below.
pub fn fast(points: &PointSet, lmax: usize, tolerance: f64) -> Result<FastSpectrum> {
    let n = points.len();
    let (mut sq, mut abs) = (vec![0.0; lmax + 1], vec![0.0; lmax + 1]);
    for_each_sum(points, lmax, tolerance, |l, m, re, im| {
        let w = if m == 0 { 1.0 } else { 2.0 };
        let a2 = re * re + im * im;
        sq[l] += w * a2;
        abs[l] += w * a2.sqrt();
    })?;
    let mut power = vec![0.0; lmax + 1];
    let mut bound = vec![0.0; lmax + 1];
    if n == 0 {
        return Ok(FastSpectrum { power, bound });
    }
    let e = sums_bound(n, lmax, tolerance);
    for l in 0..=lmax {
        let f = 4.0 * PI / (n as f64 * (2 * l + 1) as f64);
        power[l] = f * sq[l];
        bound[l] = f * e[l] * (2.0 * abs[l] + (2 * l + 1) as f64 * e[l]);
    }
    Ok(FastSpectrum { power, bound })
}

/// The harmonic sums S̃_lm, 0 ≤ m ≤ l ≤ L, with the bound F4.
pub fn harmonic_sums(points: &PointSet, lmax: usize, tolerance: f64) -> Result<HarmonicSums> {
    let size = (lmax + 1) * (lmax + 2) / 2;
    let (mut re, mut im) = (vec![0.0; size], vec![0.0; size]);
    for_each_sum(points, lmax, tolerance, |l, m, r, i| {
        let at = column_offset(lmax, m) + l - m;
        re[at] = r;
        im[at] = i;
    })?;
    Ok(HarmonicSums {
        lmax,
        re,
        im,
        bound: sums_bound(points.len(), lmax, tolerance),
    })
}

/// e_l of F4 for N points, l = 0..=L.
fn sums_bound(n: usize, lmax: usize, tolerance: f64) -> Vec<f64> {
    (0..=lmax)
        .map(|l| {
            let lambda = ((2 * l + 1) as f64 / (4.0 * PI)).sqrt();
            lambda * n as f64 * (tolerance + ROUNDING_PER_DEGREE * (l + 2) as f64)
        })
        .collect()
}

/// F1–F3 on the points: calls `emit(l, m, Re S̃_lm, Im S̃_lm)` for every
/// 0 ≤ m ≤ l ≤ L, block of orders by block, the block's degrees in turn
/// ([`convert`]), so for each l in ascending m; nothing for an empty set.
/// Checks (L, ε) first.
fn for_each_sum(
    points: &PointSet,
    lmax: usize,
    tolerance: f64,
    emit: impl FnMut(usize, usize, f64, f64),
) -> Result<()> {
    assert_eq!(points.dim, 3, "unit vectors");
    check_fast(lmax, tolerance)?;
    let n = points.len();
    if n == 0 {
        return Ok(());
    }
    // The points on the doubled sphere's torus: (θ/2π, φ/2π).
    let mut flat = Vec::with_capacity(2 * n);
    for p in points.points() {
        let s = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let theta = s.atan2(p[2]);
        let phi = if s == 0.0 { 0.0 } else { p[1].atan2(p[0]) };
        flat.push(theta / TAU);
        flat.push(phi / TAU);
    }
    let torus = PointSet {
        dim: 2,
        coords: flat,
    };
    let key = (lmax, tolerance.to_bits());
    WORKSPACE.with(|cell| -> Result<()> {
        let mut slot = cell.borrow_mut();
        if slot.as_ref().is_none_or(|w| w.key != key) {
            *slot = None;
            *slot = Some(Workspace {
                key,
                nufft: Nufft::new(2, lmax as u64, tolerance)?,
                low: Nufft::with_upsampling(2, lmax as u64, tolerance, LOW_SIGMA).ok(),
                t: TSums::with_degree(lmax),
                tables: Tables::new(lmax),
            });
        }
        let ws = slot.as_mut().expect("just set");
        ws.t.fill(plan_for(&mut ws.nufft, &mut ws.low, n), &torus);
        convert(&ws.tables, &ws.t, lmax, emit);
        Ok(())
    })
}

/// T_m(n) of F2, laid out by lane block of orders: [m / LANES][n][m % LANES],
/// so that a block's rows of Δ read their T in one contiguous sweep (a
/// [n][m] layout strides by a whole row per step and is memory-bound).
struct TSums {
    /// (L + 1)·LANES: the length of one block.
    stride: usize,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl TSums {
    fn with_degree(lmax: usize) -> Self {
        let blocks = (lmax + 1).div_ceil(LANES);
        let stride = (lmax + 1) * LANES;
        TSums {
            stride,
            re: vec![0.0; blocks * stride],
            im: vec![0.0; blocks * stride],
        }
    }

    /// T_m(n) from the NUFFT's folded sums H(n, m) = G(n, m) + (−1)^m G(−n, m)
    /// ([`Nufft::for_each_folded_sum`]): T_m(n) = H/2 for even m and
    /// i·H/2 for odd m (F2), in one pass over its output; every T_m(n) of
    /// m ≤ L is written (H(0, m) = 0 for odd m), the padding lanes m > L
    /// stay 0 from the allocation.
    fn fill(&mut self, nufft: &mut Nufft, torus: &PointSet) {
        debug_assert!(!torus.is_empty(), "every T is written by a nonempty set");
        let stride = self.stride;
        let (re, im) = (&mut self.re, &mut self.im);
        nufft.for_each_folded_sum(torus, |n, m, hr, hi| {
            let i = (m / LANES) * stride + n * LANES + m % LANES;
            if m.is_multiple_of(2) {
                re[i] = 0.5 * hr;
                im[i] = 0.5 * hi;
            } else {
                re[i] = -0.5 * hi;
                im[i] = 0.5 * hr;
            }
        });
    }
}

/// What the conversion F1–F3 needs at degree L that does not depend on the
/// points, made once per (thread, L) and kept in its [`Workspace`]: per
/// degree l the scaled recurrence's coefficients c_n and weights v_n s_n
/// (below) and λ_l; per block of orders and degree the edge column
/// Δ^l_{ml} (mantissa and extended exponent).
///
/// **The scaled recurrence.** F3's row step is
/// Δ_{m,n−1} = 2m·a_n·Δ_{mn} − b_n·Δ_{m,n+1} with a_n = 1/√((l−n+1)(l+n)) and
/// b_n = √((l−n)(l+n+1)/((l−n+1)(l+n))). In y_n = Δ_{mn}/s_n with s_l = s_{l−1} = 1
/// and s_{n−1} = b_n s_{n+1} (n < l; b_l = 0 and Δ_{m,l+1} = 0 make the first step
/// y_{l−1} = m·2a_l·y_l) it becomes
///
///   y_{n−1} = m·c_n·y_n − y_{n+1},  c_n = 2a_n s_n / s_{n−1},
///
/// one multiply and one fused multiply-subtract per step (the unscaled form
/// takes a third operation, b_n·Δ_{m,n+1}), and F2's sum takes the weights
/// v_n s_n with v_n = ε_n Δ^l_{0n} (n ≡ l mod 2, 0 otherwise). The scales are
/// products of b's over every other n, within l^{±1/2} of 1 (no range to lose).
struct Tables {
    lmax: usize,
    /// c and v·s of degree l at [offset(l)..offset(l) + l + 2].
    c: Vec<f64>,
    v: Vec<f64>,
    lambda: Vec<f64>,
    /// Edge mantissas and exponents of block k at degree l at
    /// [(k·(L + 1) + l)·LANES..][..LANES].
    edge_mant: Vec<f64>,
    edge_k: Vec<u32>,
}

/// Degree l's coefficients c and v·s (see [`Tables`]).
#[derive(Clone, Copy)]
struct Degree<'a> {
    l: usize,
    c: &'a [f64],
    v: &'a [f64],
}

/// Where degree l's coefficients start: degrees 0..l take l + 2 slots each.
fn offset(l: usize) -> usize {
    l * (l + 3) / 2
}

impl Tables {
    /// The bytes of the tables at degree L (in [`workspace_bytes`]).
    fn bytes(lmax: usize) -> f64 {
        let l1 = lmax as f64 + 1.0;
        let blocks = (lmax + 1).div_ceil(LANES) as f64;
        2.0 * 8.0 * (offset(lmax + 1) as f64) + 32.0 * l1 + 12.0 * blocks * l1 * LANES as f64
    }

    fn new(lmax: usize) -> Self {
        let blocks = (lmax + 1).div_ceil(LANES);
        let len = offset(lmax + 1);
        let (mut c, mut v) = (vec![0.0; len], vec![0.0; len]);
        // a_n, b_n and s_n of the degree at hand.
        let (mut a, mut b, mut sc) = (
            vec![0.0; lmax + 2],
            vec![0.0; lmax + 2],
            vec![0.0; lmax + 2],
        );
        let mut lambda = vec![0.0; lmax + 1];
        let mut edge_mant = vec![0.0; blocks * (lmax + 1) * LANES];
        let mut edge_k = vec![0u32; blocks * (lmax + 1) * LANES];
        let mut edge = EdgeColumn::new(lmax);
        for l in 0..=lmax {
            if l > 0 {
                edge.advance(l);
            }
            let o = offset(l);
            let lf = l as f64;
            for nn in 1..=l {
                let nf = nn as f64;
                let d = (lf - nf + 1.0) * (lf + nf);
                a[nn] = 1.0 / d.sqrt();
                b[nn] = ((lf - nf) * (lf + nf + 1.0) / d).sqrt();
            }
            // The scales: s_l = s_{l−1} = 1, s_{n−1} = b_n s_{n+1}; then c_n.
            sc[l] = 1.0;
            if l >= 1 {
                sc[l - 1] = 1.0;
            }
            for nn in (1..l).rev() {
                sc[nn - 1] = b[nn] * sc[nn + 1];
            }
            for nn in 1..=l {
                c[o + nn] = 2.0 * a[nn] * sc[nn] / sc[nn - 1];
            }
            // Row 0: Δ^l_{0,n−2} = −b_{n−1} Δ^l_{0,n}; v_n = ε_n Δ^l_{0n} for n ≡ l (2).
            let mut d0 = edge.mant[0];
            let mut nn = l;
            loop {
                v[o + nn] = if nn == 0 { d0 } else { 2.0 * d0 } * sc[nn];
                if nn < 2 {
                    break;
                }
                d0 *= -b[nn - 1];
                nn -= 2;
            }
            lambda[l] = ((2 * l + 1) as f64 / (4.0 * PI)).sqrt();
            for k in 0..blocks {
                let m0 = k * LANES;
                if m0 > l {
                    break;
                }
                let at = (k * (lmax + 1) + l) * LANES;
                edge_mant[at..at + LANES].copy_from_slice(&edge.mant[m0..m0 + LANES]);
                edge_k[at..at + LANES].copy_from_slice(&edge.k[m0..m0 + LANES]);
            }
        }
        Tables {
            lmax,
            c,
            v,
            lambda,
            edge_mant,
            edge_k,
        }
    }

    /// a, b and v of degree l.
    fn degree(&self, l: usize) -> Degree<'_> {
        let r = offset(l)..offset(l) + l + 2;
        Degree {
            l,
            c: &self.c[r.clone()],
            v: &self.v[r],
        }
    }

    /// The edge column of block k at degree l.
    fn edge(&self, k: usize, l: usize) -> (&[f64], &[u32]) {
        let at = (k * (self.lmax + 1) + l) * LANES;
        (
            &self.edge_mant[at..at + LANES],
            &self.edge_k[at..at + LANES],
        )
    }
}

/// F1–F3: S_lm = σ_lm λ_l Σ_{n ≡ l (2)} ε_n Δ^l_{mn} Δ^l_{0n} T_m(n), block
/// of orders by block, each block's degrees l ≥ m0 in turn: the block's T
/// sums (2·32·(L + 1) doubles, 0.46 MB at L = 904) stay in cache while every
/// degree reads them (degree by degree, all of T, 13 MB there, streamed
/// from memory at each l: half of the time went to waiting for it).
fn convert(tab: &Tables, t: &TSums, lmax: usize, mut emit: impl FnMut(usize, usize, f64, f64)) {
    debug_assert_eq!(tab.lmax, lmax);
    for k in 0..(lmax + 1).div_ceil(LANES) {
        let m0 = k * LANES;
        for l in m0..=lmax {
            let deg = tab.degree(l);
            let (mant, ks) = tab.edge(k, l);
            let rows = LANES.min(l + 1 - m0);
            let (ar, ai) = if ks[..rows].iter().any(|&e| e > 0) {
                rows_scaled(mant, ks, m0, deg, t)
            } else {
                rows_block(mant, m0, deg, t)
            };
            for j in 0..rows {
                let m = m0 + j;
                let f = sign(l, m) * tab.lambda[l];
                emit(l, m, f * ar[j], f * ai[j]);
            }
        }
    }
}

/// The edge column Δ^l_{ml}, m = 0..=l, as mantissa · 2^{−256·k}.
struct EdgeColumn {
    mant: Vec<f64>,
    k: Vec<u32>,
}

impl EdgeColumn {
    fn new(lmax: usize) -> Self {
        // Padded to whole lane blocks; lanes past l hold 0.
        let len = (lmax + 1).div_ceil(LANES) * LANES + LANES;
        let mut mant = vec![0.0; len];
        mant[0] = 1.0;
        EdgeColumn {
            mant,
            k: vec![0; len],
        }
    }

    /// Degree l − 1 to l (T&N eqs. 9–10).
    fn advance(&mut self, l: usize) {
        let lf = l as f64;
        for m in (1..=l).rev() {
            let mf = m as f64;
            let f = (lf * (2.0 * lf - 1.0) / (2.0 * (lf + mf) * (lf + mf - 1.0))).sqrt();
            let (mut x, mut k) = (f * self.mant[m - 1], self.k[m - 1]);
            if x.abs() < RESCALE_BELOW && x != 0.0 {
                x *= 2f64.powi(STEP);
                k += 1;
            }
            self.mant[m] = x;
            self.k[m] = k;
        }
        self.mant[0] *= -((2.0 * lf - 1.0) / (2.0 * lf)).sqrt();
    }
}

/// LANES rows m0.. of Δ^l, unscaled, each consumed by its sum of F2, on
/// the widest vector unit the CPU has: AVX-512 runs the block at once (four
/// 8-lane vectors), AVX2 as two halves of 16 (four 4-lane vectors each),
/// others as halves in portable code. Every row runs the same operations
/// in the same order, f64::mul_add included (fused where the CPU has FMA,
/// libm's correctly rounded fma elsewhere, only slower), so the bits do not
/// depend on the CPU or on the block's width.
fn rows_block(start: &[f64], m0: usize, deg: Degree, t: &TSums) -> ([f64; LANES], [f64; LANES]) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        if has!("avx512f") && has!("fma") {
            // SAFETY: the CPU has AVX-512F and FMA (checked just above),
            // the only requirements of `rows_block_avx512`.
            return unsafe { rows_block_avx512(start, m0, deg, t) };
        }
        if has!("avx2") && has!("fma") {
            // SAFETY: as above, for AVX2 and FMA.
            return unsafe { rows_block_avx2(start, m0, deg, t) };
        }
    }
    rows_halves(start, m0, deg, t)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
unsafe fn rows_block_avx512(
    start: &[f64],
    m0: usize,
    deg: Degree,
    t: &TSums,
) -> ([f64; LANES], [f64; LANES]) {
    rows_run::<LANES>(start, m0, 0, deg, t)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn rows_block_avx2(
    start: &[f64],
    m0: usize,
    deg: Degree,
    t: &TSums,
) -> ([f64; LANES], [f64; LANES]) {
    rows_halves(start, m0, deg, t)
}

/// The block as two runs of HALF rows.
#[inline(always)]
fn rows_halves(start: &[f64], m0: usize, deg: Degree, t: &TSums) -> ([f64; LANES], [f64; LANES]) {
    let (mut ar, mut ai) = ([0.0; LANES], [0.0; LANES]);
    for h in [0, HALF] {
        let (r, i) = rows_run::<HALF>(&start[h..h + HALF], m0, h, deg, t);
        ar[h..h + HALF].copy_from_slice(&r);
        ai[h..h + HALF].copy_from_slice(&i);
    }
    (ar, ai)
}

/// B rows m0 + lane0.. of Δ^l, unscaled, each consumed by its sum of F2:
/// the scaled y_{n−1} = m·c_n·y_n − y_{n+1} of [`Tables`] as fma(m·c_n, y_n, −y_{n+1}),
/// and the sum's terms as fma(y_n·v_n s_n, T, acc) ([`rows_scaled`] runs the same).
#[inline(always)]
fn rows_run<const B: usize>(
    start: &[f64],
    m0: usize,
    lane0: usize,
    deg: Degree,
    t: &TSums,
) -> ([f64; B], [f64; B]) {
    let Degree { l, c, v } = deg;
    let mut x1 = [0.0; B];
    x1.copy_from_slice(&start[..B]);
    let mut x2 = [0.0; B];
    let mut tw = [0.0; B];
    for j in 0..B {
        tw[j] = (m0 + lane0 + j) as f64;
    }
    let (mut ar, mut ai) = ([0.0; B], [0.0; B]);
    let blk = (m0 / LANES) * t.stride + lane0;
    {
        let (tr, ti) = (&t.re[blk + l * LANES..][..B], &t.im[blk + l * LANES..][..B]);
        for j in 0..B {
            let p = x1[j] * v[l];
            ar[j] = p.mul_add(tr[j], ar[j]);
            ai[j] = p.mul_add(ti[j], ai[j]);
        }
    }
    // Two steps per pass with the roles of x1 and x2 swapped in between, so
    // that no value is copied (the copies spill to the stack and stall).
    let mut nn = l;
    while nn >= 2 {
        let c1 = c[nn];
        for j in 0..B {
            // y_{nn−1} into x2 (x2 held y_{nn+1}).
            x2[j] = (tw[j] * c1).mul_add(x1[j], -x2[j]);
        }
        let (c2, vv) = (c[nn - 1], v[nn - 2]);
        let base = blk + (nn - 2) * LANES;
        let (tr, ti) = (&t.re[base..base + B], &t.im[base..base + B]);
        for j in 0..B {
            // y_{nn−2} into x1 (x1 held y_{nn}).
            x1[j] = (tw[j] * c2).mul_add(x2[j], -x1[j]);
            let p = x1[j] * vv;
            ar[j] = p.mul_add(tr[j], ar[j]);
            ai[j] = p.mul_add(ti[j], ai[j]);
        }
        nn -= 2;
    }
    (ar, ai)
}

/// The rows m0..m0+LANES of Δ^l one at a time with the extended exponent: a row
/// starting at mantissa·2^{−256k} runs on the mantissa, and each time it
/// exceeds 2^{256} the two running values are scaled down and k drops by one;
/// a value is mantissa·2^{−256k} (0 below 2^{−768}, far below any term that counts).
fn rows_scaled(
    mant: &[f64],
    ks: &[u32],
    m0: usize,
    deg: Degree,
    t: &TSums,
) -> ([f64; LANES], [f64; LANES]) {
    let Degree { l, c, v } = deg;
    let big = 2f64.powi(STEP);
    let small = 2f64.powi(-STEP);
    let unscale = [1.0, small, small * small, 0.0];
    let (mut ar, mut ai) = ([0.0; LANES], [0.0; LANES]);
    let stride = t.stride;
    for j in 0..LANES.min(l + 1 - m0) {
        let m = m0 + j;
        let tw = m as f64;
        let mut x1 = mant[j];
        let mut k = ks[j] as usize;
        let mut x2 = 0.0;
        let value = |x: f64, k: usize| {
            if k < unscale.len() {
                x * unscale[k]
            } else {
                0.0
            }
        };
        let mut add = |nn: usize, d: f64| {
            let p = d * v[nn];
            let i = (m / LANES) * stride + nn * LANES + m % LANES;
            ar[j] = p.mul_add(t.re[i], ar[j]);
            ai[j] = p.mul_add(t.im[i], ai[j]);
        };
        add(l, value(x1, k));
        for nn in (1..=l).rev() {
            // The operations of `rows_run`, so that an unscaled row gives its bits.
            let mut x0 = (tw * c[nn]).mul_add(x1, -x2);
            if k > 0 && x0.abs() > big {
                x0 *= small;
                x1 *= small;
                k -= 1;
            }
            x2 = x1;
            x1 = x0;
            if (l - (nn - 1)).is_multiple_of(2) {
                add(nn - 1, value(x0, k));
            }
        }
    }
    (ar, ai)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plan the model picks, and its cost against σ = 2's.
    fn picked(points: usize, lmax: usize, tol: f64) -> (bool, f64) {
        let mut two = Nufft::new(2, lmax as u64, tol).unwrap();
        let mut low = Nufft::with_upsampling(2, lmax as u64, tol, LOW_SIGMA).ok();
        let base = plan_cost(&two, points);
        let p = plan_for(&mut two, &mut low, points);
        let is_low = p.fine_size() < fine_size(lmax as u64, 2);
        (is_low, plan_cost(p, points) / base)
    }

    #[test]
    fn the_smaller_grid_is_taken_where_the_fft_dominates() {
        // The cases tests/it/angular_fast.rs runs at σ = 1.5, and the peers'
        // (model cost 0.98, 0.70, 0.87 and 0.72 of σ = 2's).
        for (n, l, tol) in [
            (4096, 128, 1e-10),
            (4096, 272, 1e-10),
            (4096, 128, 1e-6),
            (49152, 904, 1e-10),
        ] {
            let (low, ratio) = picked(n, l, tol);
            assert!(low && ratio < 1.0, "N = {n}, L = {l}, ε = {tol:e}: {ratio}");
        }
        // Many points on a small grid: spreading dominates, σ = 2 stays.
        assert!(!picked(1 << 20, 32, 1e-10).0);
        // ε = 1e-12 has no σ = 1.5 plan.
        assert!(!picked(49152, 904, 1e-12).0);
    }

    /// Δ^l by the same recurrences, stored whole (for the tests below).
    fn delta(l: usize) -> Vec<Vec<f64>> {
        let mut edge = EdgeColumn::new(l);
        for d in 1..=l {
            edge.advance(d);
        }
        let lf = l as f64;
        let mut out = vec![vec![0.0; l + 2]; l + 1];
        for m in 0..=l {
            let mut x1 = (0..edge.k[m]).fold(edge.mant[m], |x, _| x * 2f64.powi(-STEP));
            let mut x2 = 0.0;
            out[m][l] = x1;
            for n in (1..=l).rev() {
                let nf = n as f64;
                let d = (lf - nf + 1.0) * (lf + nf);
                let x0 =
                    2.0 * m as f64 / d.sqrt() * x1 - ((lf - nf) * (lf + nf + 1.0) / d).sqrt() * x2;
                x2 = x1;
                x1 = x0;
                out[m][n - 1] = x0;
            }
        }
        out
    }

    // Δ^1 = d^1(π/2) in closed form (Varshalovich et al., Quantum Theory of
    // Angular Momentum, Table 4.3, d^1 at β = π/2, up to the convention's
    // sign of β): |Δ_00| = 0, |Δ_01| = |Δ_10| = 1/√2, |Δ_11| = 1/2.
    #[test]
    fn degree_one_matches_the_closed_form() {
        let d = delta(1);
        assert!(d[0][0].abs() < 1e-16);
        assert!((d[0][1].abs() - 0.5f64.sqrt()).abs() < 1e-15);
        assert!((d[1][0].abs() - 0.5f64.sqrt()).abs() < 1e-15);
        assert!((d[1][1] - 0.5).abs() < 1e-15);
    }

    // Rows of a rotation matrix are orthonormal: Δ_m0² + 2Σ_{n>0} Δ_mn² = 1.
    #[test]
    fn rows_are_unit_vectors() {
        for l in [2usize, 17, 300, 1000] {
            let d = delta(l);
            for m in [0, 1, l / 3, l / 2 + 1, l] {
                let s: f64 = (0..=l)
                    .map(|n| if n == 0 { 1.0 } else { 2.0 } * d[m][n] * d[m][n])
                    .sum();
                assert!((s - 1.0).abs() < 1e-12, "l {l} m {m}: {s}");
            }
        }
    }

    // F1 with σ_lm = sign(l, m) against the direct column recurrence of P̄_l^m
    // (special::legendre::pbar, an independent algorithm) at θ spread over
    // (0, π), poles included; relative to the largest |P̄_l^m| ≤ λ_l.
    #[test]
    fn sign_makes_the_series_equal_pbar() {
        use crate::special::legendre::pbar;
        let thetas = [0.0, 1e-12, 0.1, 0.7, 1.3, 1.57, 2.2, 3.0, PI - 1e-9, PI];
        for l in [0usize, 1, 2, 3, 4, 5, 6, 7, 12, 33, 128, 501] {
            let d = delta(l);
            let lam = ((2 * l + 1) as f64 / (4.0 * PI)).sqrt();
            let ms: Vec<usize> = if l <= 12 {
                (0..=l).collect()
            } else {
                vec![0, 1, 2, 3, l / 2, l / 2 + 1, l - 1, l]
            };
            for m in ms {
                for &th in &thetas {
                    let mut s = 0.0;
                    for n in (0..=l).filter(|n| (l - n) % 2 == 0) {
                        let e = if n == 0 { 1.0 } else { 2.0 };
                        let nt = n as f64 * th;
                        let tr = if m % 2 == 0 { nt.cos() } else { nt.sin() };
                        s += e * d[m][n] * d[0][n] * tr;
                    }
                    let series = sign(l, m) * lam * s;
                    let p = pbar(l, m, th.cos(), th.sin());
                    assert!(
                        (series - p).abs() <= 1e-12 * lam,
                        "l {l} m {m} θ {th}: {series} vs {p}"
                    );
                }
            }
        }
    }
}
