//! The periodogram by a type-1 non-uniform FFT, to a tolerance the caller sets.
//!
//! Method: Barnett, Magland & af Klinteberg, "A parallel non-uniform fast
//! Fourier transform library based on an 'exponential of semicircle' kernel",
//! SIAM J. Sci. Comput. 41(5), 2019 (FINUFFT) \[Barnett2019\], for the unit
//! strengths of a point set. The Fourier sums
//!
//! (N1) S(ω) = Σ_j e^{−2πiω·x_j},  ‖ω‖∞ ≤ K,  P(ω) = |S(ω)|²/N,
//!
//! are computed in four steps, each separable over the d axes:
//!
//! 1. **Spread** every point onto the periodic fine grid {l/n}^d with the
//!    "exponential of semicircle" (ES) kernel of width w grid points,
//!
//!    (N2) φ(z) = e^{β(√(1−z²) − 1)} for |z| ≤ 1, 0 otherwise,
//!    b(l) = Σ_j Π_i φ(2(l_i − n x_{j,i})/w),
//!
//!    with β = 2.30·w for the upsampling factor σ = 2 (the paper's choice;
//!    FINUFFT's tweaks β/w = 2.20, 2.26, 2.38 for w = 2, 3, 4) and w from the
//!    paper's ⌈log10(1/ε)⌉ + 1 upward (see below). Per point and axis the w
//!    weights are evaluated once, as w polynomials of degree w + 3 in the
//!    point's offset within its fine cell, fitted to φ at Chebyshev points
//!    at plan time (as FINUFFT's piecewise-polynomial kernel evaluation
//!    does): no exp or sqrt per weight. The d-dimensional stencil is the
//!    tensor product of the axes' weights. Points are visited in the order of
//!    their fine-grid bin (a stable counting sort), for cache locality, and
//!    the adds run four wide where the CPU has AVX (the same operations, so
//!    the same bits).
//! 2. **FFT** the n^d grid (n the smallest even 2·3·5-smooth size ≥ σ(2K+1)
//!    and ≥ 2w): B(ω) = Σ_l b(l) e^{−2πiω·l/n}. The grid is real, so the last
//!    axis transforms two rows per complex FFT and keeps ω_d = 0..K only
//!    (S(−ω) is the conjugate of S(ω)); each later axis transforms only the
//!    lines that survive and keeps ω_i = −K..K. One `rustfft` plan of length n,
//!    made with the plan, serves every axis and call.
//! 3. **Deconvolve**: by Poisson summation, a point at x gives
//!    B(ω) = Σ_m n ψ̂(ω + mn) e^{−2πi(ω+mn)x} per axis, where ψ(u) = φ(2nu/w)
//!    and ψ̂ is its Fourier transform; the m = 0 term is the wanted one, so
//!
//!    (N3) S̃(ω) = B(ω) Π_i c(ω_i),  c(ω) = 1/(n ψ̂(ω)) = 2/(w ∫_{−1}^{1} φ(z) cos(πωwz/n) dz),
//!
//!    the integral by Gauss–Legendre quadrature as the paper proposes (φ̂ has
//!    no closed form).
//! 4. **Square**: P̃(ω) = |S̃(ω)|²/N, mirrored to ω_d < 0. The DC entry is set
//!    to its exact value P(0) = N.
//!
//! ## Tolerance: what is guaranteed
//!
//! For every set of N points, **max_ω |S̃(ω) − S(ω)| ≤ ε·N**: the error of the
//! Fourier sums relative to their largest possible value N = S(0) = ‖c‖₁
//! (FINUFFT's normalization by ‖c‖₁, made a worst case). It follows from a
//! per-point bound. The error of one point is the aliased sum
//! (N4) e(x, ω) = Σ_{m≠0} ψ̂(ω + mn)/ψ̂(ω) e^{−2πi(ω+mn)x} per axis
//! (plus the polynomial fit and the quadrature), and |e| is 1/n-periodic in
//! x. At plan time, η = max |e(x, ω)| over ω = 0..K and 64 offsets x per cell
//! is measured by running steps 1–3 on one point with the plan's own kernel
//! code; w starts at the paper's value and grows until the d-dimensional
//! per-point error satisfies
//!
//! (N5) 1.05·((1 + η)^d − 1) ≤ 0.9·ε,
//!
//! the factor 1.05 covering η between the sampled offsets (its x-dependence
//! has about 1.25 periods per cell) and at least 0.1·ε left for rounding:
//! 0.05·ε for the FFT and the deconvolution, the rest for the spreading,
//! which also takes what the integer width leaves unused of N5's 0.9·ε
//! (from 0.05·ε when N5 is met with no room, to 0.76·ε at L = 528, ε = 1e-10
//! on the sphere's σ = 1.5 grid). The rounding of summing m stencil values
//! into one fine cell grows like m·u (u = 2^-53), and m reaches N when
//! points coincide: when m·u times the deconvolution's gain
//! (max_ω c(ω)Σ_t φ_t)^d could exceed the spreading's share, the spreading
//! switches to Kahan-compensated sums. m is bounded per set by a
//! count of the points on blocks of 4×4 fine cells (the most points in any
//! box of blocks that holds a cell's possible contributors): N for
//! coincident points, 20–30 for white noise at the densities of the
//! sphere's fast estimator. For m = N (the worst case) the switch comes, at
//! K = 128 in 2-D, from N ≈ 210 at ε = 1e-12, 6·10^4 at 1e-9, 2·10^8 at 1e-6. The paper's width gives η of about
//! 3·ε, so the plan's w is the paper's plus 1 or 2 (w = 5, 8, 11, 15 for
//! ε = 1e-3, 1e-6, 1e-9, 1e-12 in 2-D). N coincident points realize the
//! worst case (their errors add coherently); tests/it/nufft.rs checks it.
//!
//! What this implies for P = |S|²/N:
//! - |√P̃(ω) − √P(ω)| ≤ ε√N (from ||S̃| − |S|| ≤ |S̃ − S|);
//! - |P̃(ω) − P(ω)| ≤ ε(2√(N·P(ω)) + εN). For P ≈ 1 (white noise) at N = 16384
//!   and ε = 1e-9 that is ≤ 2.6e-7 absolute.
//!
//! These are worst cases: for spread-out points the per-point errors add with
//! varying phases, and the measured errors are about √N times smaller than
//! ε·N (tests/it/nufft.rs prints them).
//!
//! Cost: N·(w^d + d·w(w+3)) for spreading, about
//! n^{d−1}/2 + (K+1)n^{d−2} + … FFTs of length n, and O((2K+1)^d) for the rest; see
//! [`estimator`](super::estimator) for the measured constants (at N = 16384,
//! K = 128, d = 2 on one core: 3.9, 5.0, 5.5 and 10.1 ms for ε = 1e-3, 1e-6,
//! 1e-9, 1e-12, against 360 ms for the exact kernel). A plan uses no threads:
//! the spreading runs in a fixed point order and the FFT is deterministic,
//! so the result depends on the points alone.
//!
//! ## Parts
//!
//! `kernel` (φ, w, β, n, c(ω) and η: N2–N4), `spread` (step 1) and `plan`
//! ([`Nufft`]: the choice of w by N5, steps 2–4).
//!
//! \[Barnett2019\] A. H. Barnett, J. Magland, L. af Klinteberg, SIAM J. Sci.
//! Comput. 41(5), C479–C504 (2019), arXiv:1808.06736.

mod kernel;
mod plan;
mod spread;

pub use kernel::{LOW_SIGMA, SIGMA, beta, beta_at, fine_size, fine_size_at, paper_width};
pub use plan::{MAX_FINE_GRID, MAX_TOLERANCE, MIN_TOLERANCE, Nufft, check_tolerance};
