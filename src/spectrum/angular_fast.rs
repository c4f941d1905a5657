//! The fast angular spectrum on S²: the harmonic sums S_lm = Σ_k P̄_l^m(cos θ_k) e^{−imφ_k}
//! (convention of [`legendre`](crate::special::legendre)) by a 2-D type-1 NUFFT
//! of the points on the doubled sphere, then an exact conversion from Fourier
//! to Legendre coefficients by Wigner d-matrices at π/2. Cost O(N·w² + L² log L + L³/6),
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
//! Only the edge column is carried from degree to degree. F2 needs, for
//! each m, the n ≡ l (mod 2), so the conversion runs the columns n of
//! Δ^l instead of its rows: by the symmetry Δ^l_{nm} = (−1)^{m−n} Δ^l_{mn},
//! the row step read down a column is Δ^l_{m−1,n} = −2n/√((l−m+1)(l+m)) Δ^l_{mn}
//! − √((l−m)(l+m+1)/((l−m+1)(l+m))) Δ^l_{m+1,n}, from the edge Δ^l_{ln} = Δ^l_{nl}.
//! Scaled so that a step is a multiply and a fused multiply-add, with the
//! sum's weight ε_n Δ^l_{0n} (constant down a column) in the starting value,
//! each term of F2 is then two fused multiply-adds (see [`Tables`]): four
//! operations per term, where the rows, whose weight changes along them,
//! took five. Each column is run once and consumed at once by the sums of
//! F2, 16 columns at a time in four AVX2 vectors (portable code elsewhere,
//! the same operations: `f64::mul_add`, the same bits on every CPU), and
//! the columns of up to 16 degrees of one parity run together, tile by
//! tile of m, so that they share their reads of T (see [`convert`]).
//! Δ^l_{ll} = 2^{−l} underflows past l ≈ 1020, so the edge column is
//! carried with an extended exponent (powers of 2^{−256}) and the columns
//! that start below 2^{−1000} run scaled until they grow into range. Cost
//! per degree: the (l+1)·(⌊l/2⌋+1) steps of its columns.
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
//! most 4.05, 2.03 and 1.52·λ_l·N·(l+2)·u at L = 512, 1024 and 2048, ε = 1e-12
//! (`cargo run --release --example fastsh_rounding -- L`; 4.1 with the rows
//! of the two-step recurrence that the columns replaced), so r_l has a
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
/// The extended exponent's step: values are carried as mantissa · 2^{−256k}.
const STEP: i32 = 256;
/// An edge value is rescaled when its mantissa falls below 2^{−1000}
/// (so up to l = 1000 every column runs unscaled, in the vectorized kernel).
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
/// (2n(L+1) complex), its (2L+1)² sums, the T arrays (at most 2(L+1)(L+1+2·CHUNK)
/// doubles) and a group's sums (2·GROUP·(L+1) doubles),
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
        + 16.0 * l1 * (l1 + 2.0 * CHUNK as f64)
        + 16.0 * (GROUP as f64) * l1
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
/// 0 ≤ m ≤ l ≤ L, degree by degree (even degrees first) and for each l in
/// ascending m ([`convert`]); nothing for an empty set.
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

/// T_m(n) of F2, laid out for the conversion's columns: by parity of n, then
/// chunk of [`CHUNK`] values of n of that parity, then m, then lane:
/// [n mod 2][⌊n/2⌋ / CHUNK][m][⌊n/2⌋ mod CHUNK], so that a chunk's columns
/// read one contiguous row of T per m (a tile of [`TILE`] rows is 16 kB).
struct TSums {
    lmax: usize,
    /// Chunks per parity: ⌈(⌊L/2⌋ + 1)/CHUNK⌉.
    chunks: usize,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl TSums {
    fn with_degree(lmax: usize) -> Self {
        let chunks = (lmax / 2 + 1).div_ceil(CHUNK);
        let len = 2 * chunks * (lmax + 1) * CHUNK;
        TSums {
            lmax,
            chunks,
            re: vec![0.0; len],
            im: vec![0.0; len],
        }
    }

    /// Where chunk c of parity p starts: its rows m = 0..=L follow, CHUNK apart.
    fn chunk_start(&self, parity: usize, c: usize) -> usize {
        chunk_start(self.lmax, self.chunks, parity, c)
    }

    /// T_m(n) from the NUFFT's folded sums H(n, m) = G(n, m) + (−1)^m G(−n, m)
    /// ([`Nufft::for_each_folded_sum`]): T_m(n) = H/2 for even m and
    /// i·H/2 for odd m (F2), in one pass over its output; every T_m(n) of
    /// n, m ≤ L is written (H(0, m) = 0 for odd m), the padding lanes
    /// n > L stay 0 from the allocation.
    fn fill(&mut self, nufft: &mut Nufft, torus: &PointSet) {
        debug_assert!(!torus.is_empty(), "every T is written by a nonempty set");
        let (lmax, chunks) = (self.lmax, self.chunks);
        let (re, im) = (&mut self.re, &mut self.im);
        nufft.for_each_folded_sum(torus, |n, m, hr, hi| {
            let j = n / 2;
            let i = chunk_start(lmax, chunks, n % 2, j / CHUNK) + m * CHUNK + j % CHUNK;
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

/// [`TSums::chunk_start`] for degree L with `chunks` chunks per parity.
#[inline(always)]
fn chunk_start(lmax: usize, chunks: usize, parity: usize, c: usize) -> usize {
    (parity * chunks + c) * (lmax + 1) * CHUNK
}

/// What the conversion F1–F3 needs at degree L that does not depend on the
/// points, made once per (thread, L) and kept in its [`Workspace`]: per
/// degree l the column recurrence's coefficients κ_m, the output factors
/// σ_lm λ_l s_m, and the columns' starting values (mantissa and extended
/// exponent).
///
/// **The column recurrence.** F2 sums, for each m, over the n ≡ l (mod 2)
/// of Δ^l_{mn}, so the conversion runs the columns n of Δ^l, each from its
/// edge m = l down to m = 0, [`CHUNK`] columns side by side. With the
/// symmetry Δ^l_{nm} = (−1)^{m−n} Δ^l_{mn}, F3's row step read along a
/// column is
///
///   Δ_{m−1,n} = n·a_m·Δ_{mn} − b_m·Δ_{m+1,n},  a_m = −2/√((l−m+1)(l+m)),
///   b_m = √((l−m)(l+m+1)/((l−m+1)(l+m))),
///
/// starting from Δ_{ln} = Δ^l_{nl} (the edge column; n ≡ l) and Δ_{l+1,n} = 0.
/// In y_m = v_n·Δ_{mn}/s_m, with v_n = ε_n Δ^l_{0n} the sum's weight of the
/// column (constant along it, so it rides in the starting value) and scales
/// s_l = s_{l−1} = 1 (b_l = 0 meets the zero Δ_{l+1,n}, so s_{l−1} is free),
/// s_{m−1} = b_m s_{m+1} below, it becomes
///
///   y_{m−1} = (n·κ_m)·y_m − y_{m+1},  κ_m = a_m s_m/s_{m−1},
///
/// a multiply and a fused multiply-add per step, and F2's sum is
/// S_lm = σ_lm λ_l s_m Σ_n y_m(n) T_m(n): two fused multiply-adds per term,
/// against the rows' five operations per term of two-step recurrence, weight
/// and sum. The b's pair up into a ratio of products over every m (b_m² =
/// f(m)/f(m−1) with f(m) = (l−m)(l+m+1)), so s stays within a factor l^{±1/4}
/// of 1: no range to lose. `tests` check the columns against the rows of
/// the one-step row recurrence, and the kernels against each other bit for bit.
struct Tables {
    lmax: usize,
    /// Where degree l's κ and factors start: l + 1 entries, entry m.
    start: Vec<usize>,
    /// κ_m (entry 0 unused).
    kappa: Vec<f64>,
    /// σ_lm λ_l s_m.
    factor: Vec<f64>,
    /// Where degree l's starting values start: its ⌊l/2⌋ + 1 columns
    /// n = (l mod 2) + 2j by lane j, padded with zeros to whole chunks.
    init_start: Vec<usize>,
    /// y_l(n) = v_n Δ^l_{nl} as mantissa · 2^{−256k}.
    init_mant: Vec<f64>,
    init_k: Vec<u32>,
}

/// Degree l's tables ([`Tables`]).
#[derive(Clone, Copy)]
struct Degree<'a> {
    l: usize,
    kappa: &'a [f64],
    init_mant: &'a [f64],
    init_k: &'a [u32],
}

impl Tables {
    /// The bytes of the tables at degree L (in [`workspace_bytes`]): κ and
    /// the factors, Σ_l (l + 1) doubles each, the starting values, at most
    /// Σ_l (l/2 + CHUNK) mantissas and exponents, and the starts.
    fn bytes(lmax: usize) -> f64 {
        let l1 = lmax as f64 + 1.0;
        16.0 * l1 * (l1 + 1.0) / 2.0 + 12.0 * l1 * (l1 / 4.0 + CHUNK as f64) + 16.0 * (l1 + 1.0)
    }

    fn new(lmax: usize) -> Self {
        let mut start = Vec::with_capacity(lmax + 2);
        let mut init_start = Vec::with_capacity(lmax + 2);
        start.push(0);
        init_start.push(0);
        for l in 0..=lmax {
            start.push(start[l] + l + 1);
            init_start.push(init_start[l] + (l / 2 + 1).div_ceil(CHUNK) * CHUNK);
        }
        let mut kappa = vec![0.0; start[lmax + 1]];
        let mut factor = vec![0.0; start[lmax + 1]];
        let mut init_mant = vec![0.0; init_start[lmax + 1]];
        let mut init_k = vec![0u32; init_start[lmax + 1]];
        // b_m, a_m and s_m of the degree at hand.
        let (mut a, mut b, mut s) = (
            vec![0.0; lmax + 2],
            vec![0.0; lmax + 2],
            vec![0.0; lmax + 2],
        );
        let mut edge = EdgeColumn::new(lmax);
        for l in 0..=lmax {
            if l > 0 {
                edge.advance(l);
            }
            let lf = l as f64;
            for m in 1..=l {
                let mf = m as f64;
                let d = (lf - mf + 1.0) * (lf + mf);
                a[m] = -2.0 / d.sqrt();
                b[m] = ((lf - mf) * (lf + mf + 1.0) / d).sqrt();
            }
            s[l] = 1.0;
            if l > 0 {
                s[l - 1] = 1.0;
            }
            for m in (2..=l).rev() {
                s[m - 2] = b[m - 1] * s[m];
            }
            let o = start[l];
            let lambda = ((2 * l + 1) as f64 / (4.0 * PI)).sqrt();
            for m in 0..=l {
                if m > 0 {
                    kappa[o + m] = a[m] * s[m] / s[m - 1];
                }
                factor[o + m] = sign(l, m) * lambda * s[m];
            }
            // Row 0: Δ^l_{0,n−2} = −b_{n−1} Δ^l_{0n} (b of the row step, the
            // same formula), from the edge Δ^l_{0l}; the weight v_n = ε_n Δ^l_{0n}.
            let p = l % 2;
            let mut d0 = edge.mant[0];
            let mut n = l;
            loop {
                let v = if n == 0 { d0 } else { 2.0 * d0 };
                let at = init_start[l] + (n - p) / 2;
                init_mant[at] = v * edge.mant[n];
                init_k[at] = edge.k[n];
                if n < 2 {
                    break;
                }
                d0 *= -b[n - 1];
                n -= 2;
            }
        }
        Tables {
            lmax,
            start,
            kappa,
            factor,
            init_start,
            init_mant,
            init_k,
        }
    }

    /// Degree l's tables.
    fn degree(&self, l: usize) -> Degree<'_> {
        let r = self.init_start[l]..self.init_start[l + 1];
        Degree {
            l,
            kappa: &self.kappa[self.start[l]..self.start[l + 1]],
            init_mant: &self.init_mant[r.clone()],
            init_k: &self.init_k[r],
        }
    }

    /// σ_lm λ_l s_m of degree l, m = 0..=l.
    fn factors(&self, l: usize) -> &[f64] {
        &self.factor[self.start[l]..self.start[l + 1]]
    }
}

/// Lanes (columns n of one parity) per chunk of the conversion: four AVX2
/// vectors, whose two states fill eight of its sixteen registers.
const CHUNK: usize = 16;
/// Degrees per group of [`convert`].
const GROUP: usize = 16;
/// Values of m per tile of [`convert`]: a chunk's 16 kB of T.
const TILE: usize = 64;

/// F1–F3: S_lm = σ_lm λ_l s_m Σ_n y_m(n) T_m(n) (see [`Tables`]), by parity
/// p, group of up to [`GROUP`] degrees l ≡ p, and chunk of [`CHUNK`]
/// columns n ≡ p: the group's degrees run the chunk's columns from their
/// edges down to m = 0 together, a tile of [`TILE`] values of m at a time,
/// so that each tile of T is read from memory once per group and from L1 by
/// each degree. Per m, a chunk's terms are summed in a fixed tree (lane
/// slots of four, then pairs) and added to S_lm chunk by chunk in ascending
/// n, so the result depends on the points alone. Calls `emit(l, m, Re, Im)`
/// degree by degree (even degrees first), each in ascending m.
fn convert(tab: &Tables, t: &TSums, lmax: usize, mut emit: impl FnMut(usize, usize, f64, f64)) {
    debug_assert_eq!(tab.lmax, lmax);
    debug_assert_eq!(t.lmax, lmax);
    let rows = lmax + 1;
    // The group's sums S_lm/(σ λ s), [degree][m][re, im].
    let mut acc = vec![0.0; GROUP * rows * 2];
    for parity in 0..2 {
        let mut l0 = parity;
        while l0 <= lmax {
            let group: Vec<usize> = (l0..=lmax).step_by(2).take(GROUP).collect();
            l0 += 2 * GROUP;
            acc.fill(0.0);
            let top = *group.last().expect("a nonempty group");
            for c in 0..t.chunks {
                let n0 = parity + 2 * CHUNK * c;
                if n0 > top {
                    break;
                }
                let tc = t.chunk_start(parity, c);
                let span = tc..tc + rows * CHUNK;
                let (tr, ti) = (&t.re[span.clone()], &t.im[span]);
                columns_chunk(tab, &group, n0, c, tr, ti, &mut acc);
            }
            for (d, &l) in group.iter().enumerate() {
                let f = tab.factors(l);
                let a = &acc[d * rows * 2..];
                for m in 0..=l {
                    emit(l, m, f[m] * a[2 * m], f[m] * a[2 * m + 1]);
                }
            }
        }
    }
}

/// A column chunk's state between tiles: y_m (`y1`) and y_{m+1} (`y2`) by
/// lane, and m.
#[derive(Clone, Copy)]
struct Columns {
    y1: [f64; CHUNK],
    y2: [f64; CHUNK],
    m: usize,
}

/// One chunk c (columns n0 + 2j) of the group's degrees (those with l ≥ n0),
/// their terms added to `acc` ([`convert`]). A degree whose chunk starts
/// with an extended exponent runs in [`columns_scaled`] instead, alone.
fn columns_chunk(
    tab: &Tables,
    group: &[usize],
    n0: usize,
    c: usize,
    tr: &[f64],
    ti: &[f64],
    acc: &mut [f64],
) {
    let rows = tab.lmax + 1;
    let mut nl = [0.0; CHUNK];
    for (j, x) in nl.iter_mut().enumerate() {
        *x = (n0 + 2 * j) as f64;
    }
    let zero = Columns {
        y1: [0.0; CHUNK],
        y2: [0.0; CHUNK],
        m: 0,
    };
    // A degree that does not run here (l < n0, or scaled) keeps m = 0.
    let mut state = [zero; GROUP];
    for (d, &l) in group.iter().enumerate() {
        if l < n0 {
            continue;
        }
        let deg = tab.degree(l);
        let lanes = c * CHUNK..(c + 1) * CHUNK;
        let a = &mut acc[d * rows * 2..(d + 1) * rows * 2];
        if deg.init_k[lanes.clone()].iter().any(|&k| k > 0) {
            columns_scaled(&nl, deg, c, tr, ti, a);
            continue;
        }
        let st = &mut state[d];
        st.y1.copy_from_slice(&deg.init_mant[lanes]);
        st.m = l;
        let (sr, si) = dot(&st.y1, &tr[l * CHUNK..][..CHUNK], &ti[l * CHUNK..][..CHUNK]);
        a[2 * l] += sr;
        a[2 * l + 1] += si;
    }
    let top = *group.last().expect("a nonempty group");
    let mut lo = top;
    while lo > 0 {
        lo = lo.saturating_sub(TILE);
        for (d, &l) in group.iter().enumerate() {
            if state[d].m <= lo {
                continue;
            }
            let kappa = tab.degree(l).kappa;
            let a = &mut acc[d * rows * 2..(d + 1) * rows * 2];
            let run = Run {
                nl: &nl,
                kappa,
                tr,
                ti,
            };
            columns_run(run, a, &mut state[d], lo);
        }
    }
}

/// The fixed-tree sum of a chunk's terms y(n)·T(n): lane slots j = 0..4
/// (fused multiply-adds over the four vectors in turn, the first a
/// multiply), then (s0 + s1) + (s2 + s3); the AVX2 kernel's order.
#[inline(always)]
fn dot(y: &[f64], tr: &[f64], ti: &[f64]) -> (f64, f64) {
    let (mut pr, mut pi) = ([0.0; 4], [0.0; 4]);
    for j in 0..4 {
        pr[j] = y[j] * tr[j];
        pi[j] = y[j] * ti[j];
    }
    for v in 1..CHUNK / 4 {
        for j in 0..4 {
            let q = 4 * v + j;
            pr[j] = y[q].mul_add(tr[q], pr[j]);
            pi[j] = y[q].mul_add(ti[q], pi[j]);
        }
    }
    (
        (pr[0] + pr[1]) + (pr[2] + pr[3]),
        (pi[0] + pi[1]) + (pi[2] + pi[3]),
    )
}

/// What one degree's run down a chunk's columns reads: the columns' n, the
/// degree's κ, and the chunk's rows of T.
#[derive(Clone, Copy)]
struct Run<'a> {
    nl: &'a [f64; CHUNK],
    kappa: &'a [f64],
    tr: &'a [f64],
    ti: &'a [f64],
}

/// The chunk's columns of one degree from y_{st.m} down to y_lo, each
/// consumed by its sum, on the widest kernel the CPU has. Both kernels run
/// the same operations in the same order, f64::mul_add included (fused
/// where the CPU has FMA, libm's correctly rounded fma elsewhere), so the
/// bits do not depend on the CPU.
fn columns_run(run: Run, acc: &mut [f64], st: &mut Columns, lo: usize) {
    let Run { kappa, tr, ti, .. } = run;
    // Every index the kernels touch: κ_m, rows m of T and S for lo ≤ m ≤ st.m.
    assert!(lo < st.m && st.m < kappa.len());
    assert!(tr.len() >= (st.m + 1) * CHUNK && ti.len() >= (st.m + 1) * CHUNK);
    assert!(acc.len() >= 2 * (st.m + 1));
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        if has!("avx2") && has!("fma") {
            // SAFETY: the CPU has AVX2 and FMA (checked just above), and the
            // indices are within the lengths asserted.
            return unsafe { columns_avx2(run, acc, st, lo) };
        }
    }
    columns_portable(run, acc, st, lo)
}

/// [`columns_run`] in portable code.
fn columns_portable(run: Run, acc: &mut [f64], st: &mut Columns, lo: usize) {
    let Run { nl, kappa, tr, ti } = run;
    let Columns {
        mut y1, mut y2, m, ..
    } = *st;
    for m in (lo + 1..=m).rev() {
        for q in 0..CHUNK {
            y2[q] = (nl[q] * kappa[m]).mul_add(y1[q], -y2[q]);
        }
        std::mem::swap(&mut y1, &mut y2);
        let (sr, si) = dot(
            &y1,
            &tr[(m - 1) * CHUNK..][..CHUNK],
            &ti[(m - 1) * CHUNK..][..CHUNK],
        );
        acc[2 * (m - 1)] += sr;
        acc[2 * (m - 1) + 1] += si;
    }
    *st = Columns { y1, y2, m: lo };
}

/// [`columns_run`] on AVX2 and FMA: the four vectors' states in registers,
/// two steps per pass with the roles of the states swapped in between (no
/// copies), the horizontal sum by `hadd`.
///
/// # Safety
/// The CPU has AVX2 and FMA, lo < st.m < kappa.len(), T holds rows
/// 0..=st.m and `acc` entries 0..2(st.m + 1) ([`columns_run`] asserts them).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn columns_avx2(run: Run, acc: &mut [f64], st: &mut Columns, lo: usize) {
    use std::arch::x86_64::*;
    const V: usize = CHUNK / 4;
    let Run { nl, kappa, tr, ti } = run;
    let load = |p: &[f64; CHUNK]| -> [__m256d; V] {
        // SAFETY: 4v + 4 ≤ CHUNK.
        std::array::from_fn(|v| unsafe { _mm256_loadu_pd(p.as_ptr().add(4 * v)) })
    };
    let n = load(nl);
    let (mut y1, mut y2) = (load(&st.y1), load(&st.y2));
    /// κ, T's two parts and the sums, as raw pointers.
    #[derive(Clone, Copy)]
    struct At {
        k: *const f64,
        r: *const f64,
        i: *const f64,
        s: *mut f64,
    }
    let at = At {
        k: kappa.as_ptr(),
        r: tr.as_ptr(),
        i: ti.as_ptr(),
        s: acc.as_mut_ptr(),
    };
    // y_{m−1} into `new` (which held y_{m+1}), from `cur` = y_m; its terms into S_{m−1}.
    #[inline(always)]
    unsafe fn step(new: &mut [__m256d; V], cur: &[__m256d; V], n: &[__m256d; V], at: At, m: usize) {
        // SAFETY (the caller's): κ_m, rows m − 1 of T and S are within the lengths asserted.
        unsafe {
            let a = m - 1;
            let (tr, ti, s) = (at.r.add(a * CHUNK), at.i.add(a * CHUNK), at.s.add(2 * a));
            let kb = _mm256_set1_pd(*at.k.add(m));
            for v in 0..V {
                new[v] = _mm256_fmsub_pd(_mm256_mul_pd(n[v], kb), cur[v], new[v]);
            }
            let mut pr = _mm256_mul_pd(new[0], _mm256_loadu_pd(tr));
            let mut pi = _mm256_mul_pd(new[0], _mm256_loadu_pd(ti));
            for v in 1..V {
                pr = _mm256_fmadd_pd(new[v], _mm256_loadu_pd(tr.add(4 * v)), pr);
                pi = _mm256_fmadd_pd(new[v], _mm256_loadu_pd(ti.add(4 * v)), pi);
            }
            // [pr0 + pr1, pi0 + pi1, pr2 + pr3, pi2 + pi3], then the halves' sum.
            let h = _mm256_hadd_pd(pr, pi);
            let sum = _mm_add_pd(_mm256_castpd256_pd128(h), _mm256_extractf128_pd(h, 1));
            _mm_storeu_pd(s, _mm_add_pd(_mm_loadu_pd(s), sum));
        }
    }
    let mut m = st.m;
    // SAFETY: every m below satisfies lo < m ≤ st.m, within the lengths asserted.
    unsafe {
        while m >= lo + 2 {
            step(&mut y2, &y1, &n, at, m);
            step(&mut y1, &y2, &n, at, m - 1);
            m -= 2;
        }
        if m > lo {
            step(&mut y2, &y1, &n, at, m);
            std::mem::swap(&mut y1, &mut y2);
        }
        for v in 0..V {
            _mm256_storeu_pd(st.y1.as_mut_ptr().add(4 * v), y1[v]);
            _mm256_storeu_pd(st.y2.as_mut_ptr().add(4 * v), y2[v]);
        }
    }
    st.m = lo;
}

/// One degree's chunk c with the extended exponent, lane by lane: a column
/// starting at mantissa·2^{−256k} runs on the mantissa, and each time it
/// exceeds 2^{256} the two running values are scaled down and k drops by
/// one; a term's value is mantissa·2^{−256k} (0 below 2^{−768}, far below
/// any term that counts). The steps are [`columns_portable`]'s and the sums
/// [`dot`]'s, over m = l down to 0.
fn columns_scaled(
    nl: &[f64; CHUNK],
    deg: Degree,
    c: usize,
    tr: &[f64],
    ti: &[f64],
    acc: &mut [f64],
) {
    let Degree {
        l,
        kappa,
        init_mant,
        init_k,
    } = deg;
    let big = 2f64.powi(STEP);
    let small = 2f64.powi(-STEP);
    let unscale = [1.0, small, small * small];
    let value = |x: f64, k: u32| unscale.get(k as usize).map_or(0.0, |u| x * u);
    let lanes = c * CHUNK..(c + 1) * CHUNK;
    let mut y1: [f64; CHUNK] = init_mant[lanes.clone()].try_into().expect("a chunk");
    let mut ks: [u32; CHUNK] = init_k[lanes].try_into().expect("a chunk");
    let mut y2 = [0.0; CHUNK];
    let mut terms = [0.0; CHUNK];
    for m in (0..=l).rev() {
        if m < l {
            for q in 0..CHUNK {
                let mut y0 = (nl[q] * kappa[m + 1]).mul_add(y1[q], -y2[q]);
                if ks[q] > 0 && y0.abs() > big {
                    y0 *= small;
                    y1[q] *= small;
                    ks[q] -= 1;
                }
                y2[q] = y1[q];
                y1[q] = y0;
            }
        }
        for q in 0..CHUNK {
            terms[q] = value(y1[q], ks[q]);
        }
        let (sr, si) = dot(&terms, &tr[m * CHUNK..][..CHUNK], &ti[m * CHUNK..][..CHUNK]);
        acc[2 * m] += sr;
        acc[2 * m + 1] += si;
    }
}

/// The edge column Δ^l_{ml}, m = 0..=l, as mantissa · 2^{−256·k}.
struct EdgeColumn {
    mant: Vec<f64>,
    k: Vec<u32>,
}

impl EdgeColumn {
    fn new(lmax: usize) -> Self {
        let len = lmax + 2;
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

    // The column recurrence of `Tables` against the rows of the one-step row
    // recurrence (`delta`, an independent direction through Δ^l): each
    // column's y_m(n)·s_m must be ε_n Δ^l_{0n} Δ^l_{mn}, relative to the
    // largest |ε_n Δ_{0n}|, at every m of columns that start unscaled
    // (l ≤ 1000 for every n).
    #[test]
    fn columns_equal_the_row_recurrence() {
        let lmax = 1000;
        let tab = Tables::new(lmax);
        for l in [0usize, 1, 2, 3, 4, 17, 128, 301, 1000] {
            let d = delta(l);
            let deg = tab.degree(l);
            let f = tab.factors(l);
            let lam = ((2 * l + 1) as f64 / (4.0 * PI)).sqrt();
            let scale = (0..=l).map(|n| 2.0 * d[0][n].abs()).fold(0.0, f64::max);
            for j in 0..=l / 2 {
                let n = l % 2 + 2 * j;
                assert_eq!(deg.init_k[j], 0, "l {l} n {n} starts unscaled");
                let (mut y1, mut y2) = (deg.init_mant[j], 0.0);
                for m in (0..=l).rev() {
                    if m < l {
                        let y0 = (n as f64 * deg.kappa[m + 1]).mul_add(y1, -y2);
                        y2 = y1;
                        y1 = y0;
                    }
                    let e = if n == 0 { 1.0 } else { 2.0 };
                    let want = e * d[m][n] * d[0][n];
                    let got = y1 * f[m] / (sign(l, m) * lam);
                    assert!(
                        (got - want).abs() <= 1e-12 * scale,
                        "l {l} m {m} n {n}: {got} vs {want}"
                    );
                }
            }
        }
    }

    /// T filled with a fixed pattern.
    fn patterned(lmax: usize) -> TSums {
        let mut t = TSums::with_degree(lmax);
        for (i, (r, im)) in t.re.iter_mut().zip(t.im.iter_mut()).enumerate() {
            *r = ((i as f64) * 0.618).sin();
            *im = ((i as f64) * 0.414).cos();
        }
        t
    }

    // Grouping degrees and tiling m (`convert`) change no bit: a group's
    // sums equal each degree's run alone, with group, chunk and tile
    // boundaries crossed (L = 600: chunks 0, 1 and 9 of both parities,
    // groups of up to 16 from four first degrees).
    #[test]
    fn grouped_columns_give_the_bits_of_single_columns() {
        let lmax = 600;
        let rows = lmax + 1;
        let tab = Tables::new(lmax);
        let t = patterned(lmax);
        for c in [0usize, 1, 9] {
            for parity in 0..2 {
                let n0 = parity + 2 * CHUNK * c;
                let span = t.chunk_start(parity, c)..t.chunk_start(parity, c) + rows * CHUNK;
                let (tr, ti) = (&t.re[span.clone()], &t.im[span]);
                for first in [parity, n0 + 2 * 3, 301 - parity, 571 + parity] {
                    let group: Vec<usize> = (first..=lmax).step_by(2).take(GROUP).collect();
                    let mut together = vec![0.0; GROUP * rows * 2];
                    columns_chunk(&tab, &group, n0, c, tr, ti, &mut together);
                    for (d, &l) in group.iter().enumerate() {
                        let mut alone = vec![0.0; GROUP * rows * 2];
                        columns_chunk(&tab, &[l], n0, c, tr, ti, &mut alone);
                        let (a, b) = (&together[d * rows * 2..][..rows * 2], &alone[..rows * 2]);
                        for (x, y) in a.iter().zip(b) {
                            assert_eq!(x.to_bits(), y.to_bits(), "c {c} l {l}");
                        }
                    }
                }
            }
        }
    }

    // The AVX2 kernel and the portable one give the same bits (on a CPU
    // that has AVX2 and FMA; elsewhere both calls run the portable kernel),
    // over runs of even and odd lengths.
    #[test]
    fn the_kernels_agree_bit_for_bit() {
        let lmax = 300;
        let tab = Tables::new(lmax);
        let t = patterned(lmax);
        let span = t.chunk_start(1, 2)..t.chunk_start(1, 2) + (lmax + 1) * CHUNK;
        let (tr, ti) = (&t.re[span.clone()], &t.im[span]);
        let mut nl = [0.0; CHUNK];
        for (j, x) in nl.iter_mut().enumerate() {
            *x = (65 + 2 * j) as f64;
        }
        let l = 299;
        let deg = tab.degree(l);
        let start = Columns {
            y1: deg.init_mant[2 * CHUNK..3 * CHUNK].try_into().unwrap(),
            y2: [0.0; CHUNK],
            m: l,
        };
        for lo in [0usize, 1, 150, 297, 298] {
            let (mut s1, mut s2) = (start, start);
            let (mut a1, mut a2) = (vec![0.0; 2 * (l + 1)], vec![0.0; 2 * (l + 1)]);
            let run = Run {
                nl: &nl,
                kappa: deg.kappa,
                tr,
                ti,
            };
            columns_run(run, &mut a1, &mut s1, lo);
            columns_portable(run, &mut a2, &mut s2, lo);
            assert_eq!(s1.m, s2.m);
            for (x, y) in a1.iter().zip(&a2).chain(s1.y1.iter().zip(&s2.y1)) {
                assert_eq!(x.to_bits(), y.to_bits(), "lo {lo}");
            }
            assert!(a1.iter().any(|&x| x != 0.0));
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
