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
//! they grow into range. The rows step two values of n at a time, over the
//! n ≡ l (mod 2) that F2 sums, by a two-step form of the recurrence scaled
//! so that a step is two fused multiply-adds (see [`Tables`]), and the rows
//! of up to 16 degrees of one parity run together, tile by tile of n, so
//! that they share their reads of T (see [`convert`]). Cost per degree: the
//! (l+1)·l/2 two-steps of the rows.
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
/// other's latency (AVX2 runs a block as four runs of [`HALF`]).
const LANES: usize = 32;
/// Rows per run of the AVX2 and portable kernels: two 4-lane vectors (with
/// their states and sums they fill AVX2's 16 registers; four spilled).
const HALF: usize = LANES / 4;
/// The pitch of T's rows (n) in a block: LANES plus a cache line, so that
/// rows two apart do not fall in the same few sets of L1.
const PITCH: usize = LANES + 8;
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
/// (2n(L+1) complex), its (2L+1)² sums, the T arrays (2(L+1)(L+33)·PITCH/LANES doubles),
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
        + 16.0 * l1 * (l1 + LANES as f64) * (PITCH as f64 / LANES as f64)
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

/// T_m(n) of F2, laid out by lane block of orders: [m / LANES][n][m % LANES]
/// with rows n [`PITCH`] apart, so that a block's rows of Δ read their T in
/// one sweep (a [n][m] layout strides by a whole row per step and is
/// memory-bound).
struct TSums {
    /// (L + 1)·PITCH: the length of one block.
    stride: usize,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl TSums {
    fn with_degree(lmax: usize) -> Self {
        let blocks = (lmax + 1).div_ceil(LANES);
        let stride = (lmax + 1) * PITCH;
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
            let i = (m / LANES) * stride + n * PITCH + m % LANES;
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
/// degree l the two-step recurrence's coefficients α_n, β_n and weights
/// v_n t_n (below) and λ_l; per block of orders and degree the edge column
/// Δ^l_{ml} (mantissa and extended exponent).
///
/// **The two-step recurrence.** F3's row step (row m of Δ^l) is
/// Δ_{n−1} = m·A_n·Δ_n − b_n·Δ_{n+1} with A_n = 2/√((l−n+1)(l+n)) and
/// b_n = √((l−n)(l+n+1)/((l−n+1)(l+n))), b_l = 0. F2's sum needs only the
/// n ≡ l (mod 2). Two steps, with m·Δ_{n+1} = (Δ_n + b_{n+1}Δ_{n+2})/A_{n+1}
/// (the step at n + 1 solved for its middle term, at every m, 0 included), give
///
///   Δ_{n−2} = (m²·P_n − Q_n)·Δ_n − R_n·Δ_{n+2},
///   P_n = A_{n−1}A_n,  Q_n = b_{n−1} + A_{n−1}b_n/A_{n+1},  R_n = A_{n−1}b_n b_{n+1}/A_{n+1},
///
/// for 2 ≤ n ≤ l − 2, and at n = l, where b_l = 0 and Δ_{l+1} = 0,
/// Q_l = b_{l−1} and R_l = 0. In w_n = Δ_n/t_n with t_l = t_{l−2} = 1 and
/// t_{n−2} = R_n·t_{n+2} it becomes
///
///   w_{n−2} = (m²·α_n − β_n)·w_n − w_{n+2},  α_n = P_n t_n/t_{n−2},  β_n = Q_n t_n/t_{n−2}:
///
/// two fused multiply-adds per two degrees of n, where the one-step form
/// took two multiplies and two fused multiply-subtracts, and F2's sum takes
/// the weights v_n t_n with v_n = ε_n Δ^l_{0n}. The t_n telescope (the b's
/// pair up into products over every n, the A's into a ratio), so they stay
/// within a factor l^{±1} of 1: no range to lose. `tests` check the rows
/// against the one-step recurrence and against orthonormality.
struct Tables {
    lmax: usize,
    /// Where degree l's entries start in `alpha`, `beta` and `weight`:
    /// l/2 + 1 entries, entry j for n = l − 2j.
    start: Vec<usize>,
    /// α_n, β_n of the step from n = l − 2j to n − 2 (entry j < l/2).
    alpha: Vec<f64>,
    beta: Vec<f64>,
    /// v_n t_n at n = l − 2j.
    weight: Vec<f64>,
    lambda: Vec<f64>,
    /// Edge mantissas and exponents of block k at degree l at
    /// [(k·(L + 1) + l)·LANES..][..LANES].
    edge_mant: Vec<f64>,
    edge_k: Vec<u32>,
}

/// Degree l's coefficients α, β and weights v·t by entry j, n = l − 2j (see [`Tables`]).
#[derive(Clone, Copy)]
struct Degree<'a> {
    l: usize,
    alpha: &'a [f64],
    beta: &'a [f64],
    weight: &'a [f64],
}

impl Tables {
    /// The bytes of the tables at degree L (in [`workspace_bytes`]): three
    /// arrays of Σ_l (l/2 + 1) ≤ (L + 1)(L + 4)/4 doubles, the starts and λ, and the edges.
    fn bytes(lmax: usize) -> f64 {
        let l1 = lmax as f64 + 1.0;
        let blocks = (lmax + 1).div_ceil(LANES) as f64;
        3.0 * 8.0 * l1 * (l1 + 3.0) / 4.0 + 16.0 * (l1 + 1.0) + 12.0 * blocks * l1 * LANES as f64
    }

    fn new(lmax: usize) -> Self {
        let blocks = (lmax + 1).div_ceil(LANES);
        let mut start = Vec::with_capacity(lmax + 2);
        start.push(0);
        for l in 0..=lmax {
            start.push(start[l] + l / 2 + 1);
        }
        let len = start[lmax + 1];
        let (mut alpha, mut beta, mut weight) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        // A_n, b_n and t_n of the degree at hand.
        let (mut a, mut b, mut t) = (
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
            let o = start[l];
            let lf = l as f64;
            for nn in 1..=l {
                let nf = nn as f64;
                let d = (lf - nf + 1.0) * (lf + nf);
                a[nn] = 2.0 / d.sqrt();
                b[nn] = ((lf - nf) * (lf + nf + 1.0) / d).sqrt();
            }
            // The scales t_l = t_{l−2} = 1, t_{n−2} = R_n t_{n+2}, and the steps' α, β.
            t[l] = 1.0;
            let mut nn = l;
            let mut j = 0;
            while nn >= 2 {
                let (p, q) = if nn == l {
                    t[l - 2] = 1.0;
                    (a[l - 1] * a[l], b[l - 1])
                } else {
                    t[nn - 2] = a[nn - 1] * b[nn] * b[nn + 1] / a[nn + 1] * t[nn + 2];
                    (a[nn - 1] * a[nn], b[nn - 1] + a[nn - 1] * b[nn] / a[nn + 1])
                };
                let ratio = t[nn] / t[nn - 2];
                alpha[o + j] = p * ratio;
                beta[o + j] = q * ratio;
                nn -= 2;
                j += 1;
            }
            // Row 0: Δ^l_{0,n−2} = −b_{n−1} Δ^l_{0,n}; the weight ε_n Δ^l_{0n} t_n.
            let mut d0 = edge.mant[0];
            let mut nn = l;
            let mut j = 0;
            loop {
                weight[o + j] = if nn == 0 { d0 } else { 2.0 * d0 } * t[nn];
                if nn < 2 {
                    break;
                }
                d0 *= -b[nn - 1];
                nn -= 2;
                j += 1;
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
            start,
            alpha,
            beta,
            weight,
            lambda,
            edge_mant,
            edge_k,
        }
    }

    /// α, β and v·t of degree l.
    fn degree(&self, l: usize) -> Degree<'_> {
        let r = self.start[l]..self.start[l + 1];
        Degree {
            l,
            alpha: &self.alpha[r.clone()],
            beta: &self.beta[r.clone()],
            weight: &self.weight[r],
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
/// of orders by block, and in each block its degrees l ≥ m0 in groups of
/// up to [`GROUP`] of one parity, which read the same rows of T: the group's
/// rows run over n together, a tile of [`TILE`] values of n at a time, so
/// that each tile of T (a few kB) is read from memory once per group and
/// from L1 by each of its rows (degree by degree, each degree read half of
/// the block's T, 0.46 MB at L = 904, from L2: 45% of the conversion's time
/// went to waiting for it). Each row runs its own operations in its own
/// order, so the grouping changes no bit.
fn convert(tab: &Tables, t: &TSums, lmax: usize, mut emit: impl FnMut(usize, usize, f64, f64)) {
    debug_assert_eq!(tab.lmax, lmax);
    let mut out = GroupSums::default();
    let mut group = [0usize; GROUP];
    for k in 0..(lmax + 1).div_ceil(LANES) {
        let m0 = k * LANES;
        for parity in 0..2 {
            let mut l = m0 + (m0 + parity) % 2;
            while l <= lmax {
                // The group: the next same-parity degrees whose rows run
                // unscaled; a row with an extended exponent runs alone.
                let mut g = 0;
                while g < GROUP && l <= lmax {
                    let (mant, ks) = tab.edge(k, l);
                    let rows = LANES.min(l + 1 - m0);
                    if ks[..rows].iter().any(|&e| e > 0) {
                        let (ar, ai) = rows_scaled(mant, ks, m0, tab.degree(l), t);
                        emit_block(tab, l, m0, &ar, &ai, &mut emit);
                    } else {
                        group[g] = l;
                        g += 1;
                    }
                    l += 2;
                }
                if g > 0 {
                    rows_block(tab, k, &group[..g], t, &mut out);
                    for (d, &l) in group[..g].iter().enumerate() {
                        emit_block(tab, l, m0, &out.re[d], &out.im[d], &mut emit);
                    }
                }
            }
        }
    }
}

/// Emits the block's rows m0.. of degree l (those with m ≤ l), signed and scaled by σ_lm λ_l.
fn emit_block(
    tab: &Tables,
    l: usize,
    m0: usize,
    ar: &[f64; LANES],
    ai: &[f64; LANES],
    emit: &mut impl FnMut(usize, usize, f64, f64),
) {
    for j in 0..LANES.min(l + 1 - m0) {
        let m = m0 + j;
        let f = sign(l, m) * tab.lambda[l];
        emit(l, m, f * ar[j], f * ai[j]);
    }
}

/// Degrees per group of [`convert`].
const GROUP: usize = 16;
/// Values of n per tile of [`convert`]: TILE/2 rows of T of one parity,
/// 8 kB of T per 8 lanes, 32 kB per block.
const TILE: usize = 128;

/// The sums of a group's rows, by degree of the group and lane.
struct GroupSums {
    re: [[f64; LANES]; GROUP],
    im: [[f64; LANES]; GROUP],
}

impl Default for GroupSums {
    fn default() -> Self {
        GroupSums {
            re: [[0.0; LANES]; GROUP],
            im: [[0.0; LANES]; GROUP],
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

/// The block k's rows of the group's degrees (ascending, one parity, every
/// row unscaled), each consumed by its sum of F2, on the widest vector unit
/// the CPU has: AVX-512 runs the block's 32 rows at once (four 8-lane
/// vectors), AVX2 as four runs of [`HALF`] (two 4-lane vectors each, which
/// with their states and sums fill its 16 registers), others as those runs
/// in portable code. Every row runs the same operations in the same order,
/// f64::mul_add included (fused where the CPU has FMA, libm's correctly
/// rounded fma elsewhere, only slower), so the bits do not depend on the CPU
/// or on the run's width.
fn rows_block(tab: &Tables, k: usize, group: &[usize], t: &TSums, out: &mut GroupSums) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        if has!("avx512f") && has!("fma") {
            // SAFETY: the CPU has AVX-512F and FMA (checked just above),
            // the only requirements of `rows_block_avx512`.
            return unsafe { rows_block_avx512(tab, k, group, t, out) };
        }
        if has!("avx2") && has!("fma") {
            // SAFETY: as above, for AVX2 and FMA.
            return unsafe { rows_block_avx2(tab, k, group, t, out) };
        }
    }
    rows_halves(tab, k, group, t, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
unsafe fn rows_block_avx512(
    tab: &Tables,
    k: usize,
    group: &[usize],
    t: &TSums,
    out: &mut GroupSums,
) {
    rows_run::<LANES>(tab, k, 0, group, t, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn rows_block_avx2(tab: &Tables, k: usize, group: &[usize], t: &TSums, out: &mut GroupSums) {
    rows_halves(tab, k, group, t, out)
}

/// The block as runs of HALF rows.
#[inline(always)]
fn rows_halves(tab: &Tables, k: usize, group: &[usize], t: &TSums, out: &mut GroupSums) {
    for h in (0..LANES).step_by(HALF) {
        rows_run::<HALF>(tab, k, h, group, t, out);
    }
}

/// The state of one row of [`rows_run`] between tiles: the last two values
/// w (x1 the latest), the sums, and the next step.
#[derive(Clone, Copy)]
struct Row<const B: usize> {
    x1: [f64; B],
    x2: [f64; B],
    ar: [f64; B],
    ai: [f64; B],
    next: usize,
}

/// B rows m0 + lane0.. (m0 = k·LANES) of Δ^l for each degree l of the
/// group, each consumed by its sum of F2, written to `out` at lanes
/// lane0..: the two-step w_{n−2} = (m²α_n − β_n)·w_n − w_{n+2} of
/// [`Tables`] as fma(fma(m², α, −β), w_n, −w_{n+2}), and the sum's terms as
/// fma(w_n·v_n t_n, T, acc) ([`rows_scaled`] runs the same). The rows run
/// tile by tile of n (see [`convert`]), each row's state kept in a [`Row`]
/// between tiles.
#[inline(always)]
fn rows_run<const B: usize>(
    tab: &Tables,
    k: usize,
    lane0: usize,
    group: &[usize],
    t: &TSums,
    out: &mut GroupSums,
) {
    let m0 = k * LANES;
    let mut m2 = [0.0; B];
    for j in 0..B {
        let m = (m0 + lane0 + j) as f64;
        m2[j] = m * m;
    }
    let blk = k * t.stride + lane0;
    let zero = Row {
        x1: [0.0; B],
        x2: [0.0; B],
        ar: [0.0; B],
        ai: [0.0; B],
        next: 0,
    };
    let mut rows = [zero; GROUP];
    for (row, &l) in rows.iter_mut().zip(group) {
        row.x1.copy_from_slice(&tab.edge(k, l).0[lane0..lane0 + B]);
        let at = blk + l * PITCH;
        let w = tab.degree(l).weight[0];
        let (tr, ti) = (&t.re[at..at + B], &t.im[at..at + B]);
        let (tr, ti) = (tr.try_into().expect("B"), ti.try_into().expect("B"));
        accumulate(&row.x1, w, tr, ti, &mut row.ar, &mut row.ai);
    }
    let top = *group.last().expect("a nonempty group");
    let mut lo = top;
    while lo > 0 {
        lo = lo.saturating_sub(TILE);
        for (row, &l) in rows.iter_mut().zip(group) {
            let Degree {
                l,
                alpha,
                beta,
                weight,
            } = tab.degree(l);
            // Steps j produce n = l − 2(j + 1); this tile's are those with n ≥ lo.
            let stop = (l.saturating_sub(lo) / 2).min(l / 2);
            let Row {
                mut x1,
                mut x2,
                mut ar,
                mut ai,
                next: mut j,
            } = *row;
            if j < stop {
                // Every T row this tile reads, n = l − 2(j + 1) down to l − 2·stop ≥ 0,
                // lies within blk + l·LANES + B.
                assert!(blk + l * PITCH + B <= t.re.len().min(t.im.len()));
                let (re, im) = (t.re.as_ptr(), t.im.as_ptr());
                let mut i = blk + (l - 2 * (j + 1)) * PITCH;
                // SAFETY (every `row_at` below): i indexes a row n ≥ 0 above,
                // so i + B ≤ the length asserted.
                let row_at = |p: *const f64, i: usize| unsafe { &*(p.add(i) as *const [f64; B]) };
                let (al, be, we) = (&alpha[j..stop], &beta[j..stop], &weight[j + 1..=stop]);
                // Two steps per pass with the roles of x1 and x2 swapped in
                // between, so that no value is copied (the copies spill to the
                // stack and stall).
                let (a2, b2, w2) = (al.chunks_exact(2), be.chunks_exact(2), we.chunks_exact(2));
                for ((a, b), w) in a2.zip(b2).zip(w2) {
                    // w_{n−2} into x2 (x2 held w_{n+2}), then w_{n−4} into x1 (x1 held w_n).
                    step(&mut x2, &x1, &m2, a[0], b[0]);
                    accumulate(&x2, w[0], row_at(re, i), row_at(im, i), &mut ar, &mut ai);
                    step(&mut x1, &x2, &m2, a[1], b[1]);
                    let i2 = i - 2 * PITCH;
                    accumulate(&x1, w[1], row_at(re, i2), row_at(im, i2), &mut ar, &mut ai);
                    i = i2.saturating_sub(2 * PITCH);
                }
                if al.len() % 2 == 1 {
                    let q = al.len() - 1;
                    step(&mut x2, &x1, &m2, al[q], be[q]);
                    accumulate(&x2, we[q], row_at(re, i), row_at(im, i), &mut ar, &mut ai);
                    std::mem::swap(&mut x1, &mut x2);
                }
                j = stop;
            }
            *row = Row {
                x1,
                x2,
                ar,
                ai,
                next: j,
            };
        }
    }
    for (d, row) in rows.iter().take(group.len()).enumerate() {
        out.re[d][lane0..lane0 + B].copy_from_slice(&row.ar);
        out.im[d][lane0..lane0 + B].copy_from_slice(&row.ai);
    }
}

/// One step of [`rows_run`]: prev ← (m²α − β)·cur − prev, lane by lane.
#[inline(always)]
fn step<const B: usize>(prev: &mut [f64; B], cur: &[f64; B], m2: &[f64; B], a: f64, b: f64) {
    for q in 0..B {
        prev[q] = m2[q].mul_add(a, -b).mul_add(cur[q], -prev[q]);
    }
}

/// One term of F2's sums in [`rows_run`]: acc += (x·wv)·T, lane by lane.
#[inline(always)]
fn accumulate<const B: usize>(
    x: &[f64; B],
    wv: f64,
    tr: &[f64; B],
    ti: &[f64; B],
    ar: &mut [f64; B],
    ai: &mut [f64; B],
) {
    for q in 0..B {
        let p = x[q] * wv;
        ar[q] = p.mul_add(tr[q], ar[q]);
        ai[q] = p.mul_add(ti[q], ai[q]);
    }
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
    let Degree {
        l,
        alpha,
        beta,
        weight,
    } = deg;
    let big = 2f64.powi(STEP);
    let small = 2f64.powi(-STEP);
    let unscale = [1.0, small, small * small, 0.0];
    let (mut ar, mut ai) = ([0.0; LANES], [0.0; LANES]);
    let stride = t.stride;
    for q in 0..LANES.min(l + 1 - m0) {
        let m = m0 + q;
        let m2 = (m * m) as f64;
        let mut x1 = mant[q];
        let mut k = ks[q] as usize;
        let mut x2 = 0.0;
        let value = |x: f64, k: usize| {
            if k < unscale.len() {
                x * unscale[k]
            } else {
                0.0
            }
        };
        let mut add = |j: usize, d: f64| {
            let p = d * weight[j];
            let i = (m / LANES) * stride + (l - 2 * j) * PITCH + m % LANES;
            ar[q] = p.mul_add(t.re[i], ar[q]);
            ai[q] = p.mul_add(t.im[i], ai[q]);
        };
        add(0, value(x1, k));
        for j in 0..l / 2 {
            // The operations of `rows_run`, so that an unscaled row gives its bits.
            let mut x0 = m2.mul_add(alpha[j], -beta[j]).mul_add(x1, -x2);
            if k > 0 && x0.abs() > big {
                x0 *= small;
                x1 *= small;
                k -= 1;
            }
            x2 = x1;
            x1 = x0;
            add(j + 1, value(x0, k));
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

    // The two-step recurrence of `Tables` against the one-step recurrence
    // (`delta`, unscaled, every n): each term's coefficient w_n·(v_n t_n)
    // must be ε_n Δ^l_{mn} Δ^l_{0n}, relative to the largest |ε_n Δ_{0n}|,
    // over every n ≡ l of rows that start unscaled (l ≤ 1000 for every m).
    #[test]
    fn two_step_rows_equal_the_one_step_recurrence() {
        let lmax = 1000;
        let tab = Tables::new(lmax);
        for l in [2usize, 3, 4, 17, 128, 301, 1000] {
            let d = delta(l);
            let Degree {
                alpha,
                beta,
                weight,
                ..
            } = tab.degree(l);
            let scale = (0..=l).map(|n| 2.0 * d[0][n].abs()).fold(0.0, f64::max);
            for m in [0, 1, 2, l / 3, l / 2 + 1, l - 1, l] {
                let (mant, ks) = tab.edge(m / LANES, l);
                assert_eq!(ks[m % LANES], 0, "l {l} m {m} starts unscaled");
                let m2 = (m * m) as f64;
                let (mut x1, mut x2) = (mant[m % LANES], 0.0);
                for j in 0..=l / 2 {
                    if j > 0 {
                        let x0 = m2.mul_add(alpha[j - 1], -beta[j - 1]).mul_add(x1, -x2);
                        x2 = x1;
                        x1 = x0;
                    }
                    let n = l - 2 * j;
                    let e = if n == 0 { 1.0 } else { 2.0 };
                    let want = e * d[m][n] * d[0][n];
                    let got = x1 * weight[j];
                    assert!(
                        (got - want).abs() <= 1e-12 * scale,
                        "l {l} m {m} n {n}: {got} vs {want}"
                    );
                }
            }
        }
    }

    // Grouping degrees and tiling n (`convert`) change no bit: a group's
    // sums equal each degree's run alone, with group and tile boundaries
    // crossed (L = 600, blocks 0 and 2, groups of up to 16 over 250 values of n).
    #[test]
    fn grouped_rows_give_the_bits_of_single_rows() {
        let lmax = 600;
        let tab = Tables::new(lmax);
        let mut t = TSums::with_degree(lmax);
        for (i, (r, im)) in t.re.iter_mut().zip(t.im.iter_mut()).enumerate() {
            *r = ((i as f64) * 0.618).sin();
            *im = ((i as f64) * 0.414).cos();
        }
        for k in [0usize, 2] {
            let m0 = k * LANES;
            for first in [m0, m0 + 1, 300, 581] {
                let group: Vec<usize> = (first..=lmax).step_by(2).take(GROUP).collect();
                let mut together = GroupSums::default();
                rows_block(&tab, k, &group, &t, &mut together);
                for (d, &l) in group.iter().enumerate() {
                    let mut alone = GroupSums::default();
                    rows_block(&tab, k, &[l], &t, &mut alone);
                    for j in 0..LANES.min(l + 1 - m0) {
                        assert_eq!(together.re[d][j].to_bits(), alone.re[0][j].to_bits());
                        assert_eq!(together.im[d][j].to_bits(), alone.im[0][j].to_bits());
                    }
                }
            }
        }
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
