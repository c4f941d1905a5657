//! Variance under a spectral profile, computed numerically:
//! - for the best- and worst-case integrands of §6 ([`ModelIntegrand`]): the
//!   integral E–13 on T^d (which is E–25 and E–27 with equality) by
//!   quadrature ([`model_variance`]), and the sum S–24 on S² (S–28, S–29);
//! - for an integrand's actual spectrum: the lattice sum E–10 on T^d
//!   ([`variance_under_torus`]) and S–24 on S² ([`variance_under_sphere`]).
//!
//! Normalization, both domains: Var = (µ/N)·Σ P̆_S·(energy of F at that
//! frequency), µ(T^d) = 1, µ(S²) = 4π, white noise P̆_S = 1 (so a constant
//! profile γ gives γ times the white-noise variance).
//!
//! # The model integrands, and the constants chosen
//! The paper leaves c_F, c'_F, ρ0 (and a_F, a'_F, l0) free. Shared
//! structure: on T^d the shell energy µ(S^{d−1})ρ^{d−1}P̆_F(ρ) of the worst
//! case decays as ρ^{−2} (E–26), on S² the degree energy E_F(l) = (2l+1)P_F(l)
//! = Σ_m |S_F(l, m)|² decays as l^{−2} (S–29: |S_F(l,0)|² = O(l^{−2})).
//! - best case (E–25, S–28): P̆_F(ρ) = c for ρ < ρ0, 0 beyond; on S²
//!   E_F(l) = a for 1 ≤ l ≤ l0, 0 beyond. S–28 sums P̆_S(l) with a constant
//!   weight, i.e. the constant is the degree energy (2l+1)P_F(l), not P_F(l).
//! - worst case (E–26/E–27, S–29): the same below the cut-off, and
//!   c'ρ^{−d−1} for ρ ≥ ρ0 (on S²: a'/l² for l > l0).
//! - defaults ([`ModelIntegrand::best`], [`ModelIntegrand::worst`]):
//!   c = a = 1, cut-off ρ0 = 4 (integer frequencies) on T^d and l0 = 4 on S²
//!   (the band limit of Y_4^0, the paper's band-limited test integrand on S²),
//!   and a tail continuous at the cut-off, c' = c ρ0^{d+1}, a' = a l0². The
//!   rates do not depend on these; the N from which they hold does, as
//!   (ρ0/α)^d.
//!
//! # Where this departs from the paper's formulas
//! - S–28 and S–29 carry µ(S²)²/N; S–24, from which they follow, has µ(S²)/N
//!   (the µ² of S–23 belongs to the unnormalized ⟨P_S⟩). S–24's factor is
//!   used. S–29's sum of P̆_S(l)/l² starts at l = 0; it starts at l = 1.
//! - E–25/E–27 are "≤" for integrands whose spectra are at most the model's;
//!   for the model integrands themselves they are equalities, computed here.
//! - E–34 omits the 1/(d+b) of ∫_0^{ρ0} ρ^{d−1+b} dρ and holds only once
//!   α N^{1/d} ≥ ρ0; from there the best-case variance is *exactly*
//!   ∝ N^{−1−b/d} (and the step's best case exactly 0, its worst case
//!   exactly ∝ N^{−1−1/d}). Before that the slope is shallower.
//! - Worst case, ramp: from E–35 the slope error decays as N^{−|b−1|/d}
//!   (b ≠ 1), and as 1/(d·ln N) at b = 1, where the variance is
//!   O(N^{−1−1/d} ln N) (Fig. 2 covers only b < 1 and b > 1). On S² (step
//!   and quadratic, worst case) the error decays as N^{−1/2}, the step's
//!   with oscillations from ⌈α√N⌉.

use super::profile::{Space, SpectralProfile};
use crate::error::{Error, Param, Result};
use crate::special::quadrature::gauss_legendre;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// The default cut-off ρ0 on T^d (integer frequencies) and l0 on S².
pub const DEFAULT_CUTOFF: f64 = 4.0;

/// µ(S^{d−1}) = 2π^{d/2}/Γ(d/2), the area of the unit sphere in R^d, by the
/// recurrence µ(S^{d−1}) = 2π/(d−2)·µ(S^{d−3}) from µ(S⁰) = 2, µ(S¹) = 2π.
pub fn unit_sphere_area(d: usize) -> f64 {
    assert!(d >= 1, "dimension d = {d}: must be >= 1");
    let mut a = if d % 2 == 1 { 2.0 } else { 2.0 * PI };
    let mut k = if d % 2 == 1 { 1 } else { 2 };
    while k < d {
        k += 2;
        a *= 2.0 * PI / (k - 2) as f64;
    }
    a
}

/// The best- and worst-case integrands of §6, defined by their spectra.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ModelIntegrand {
    /// Band-limited (E–25, S–28): on T^d P̆_F(ρ) = c for ρ < cutoff, 0 beyond;
    /// on S² E_F(l) = c for 1 ≤ l ≤ cutoff, 0 beyond.
    Best {
        /// c_F (a_F on S²).
        c: f64,
        /// ρ0 (l0 on S²).
        cutoff: f64,
    },
    /// The worst case of the class (E–26, S–29): as the best case below the
    /// cut-off; on T^d c_tail·ρ^{−d−1} for ρ ≥ cutoff, on S² E_F(l) =
    /// c_tail/l² for l > cutoff.
    Worst {
        /// c_F (a_F on S²).
        c: f64,
        /// c'_F (a'_F on S²).
        c_tail: f64,
        /// ρ0 (l0 on S²).
        cutoff: f64,
    },
}

impl ModelIntegrand {
    /// The default best case: c = 1, cut-off 4 (module doc).
    pub fn best() -> Self {
        ModelIntegrand::Best {
            c: 1.0,
            cutoff: DEFAULT_CUTOFF,
        }
    }

    /// The default worst case in `space`: c = 1, cut-off 4, the tail
    /// continuous at the cut-off (c' = 4^{d+1} on T^d, a' = 16 on S²).
    pub fn worst(space: Space) -> Self {
        let r0 = DEFAULT_CUTOFF;
        let c_tail = match space {
            Space::Torus { d } => r0.powi(d as i32 + 1),
            Space::Sphere => r0 * r0,
        };
        ModelIntegrand::Worst {
            c: 1.0,
            c_tail,
            cutoff: r0,
        }
    }

    /// The cut-off ρ0 (l0).
    pub fn cutoff(&self) -> f64 {
        match *self {
            ModelIntegrand::Best { cutoff, .. } | ModelIntegrand::Worst { cutoff, .. } => cutoff,
        }
    }

    /// P̆_F(ρ) on T^d (E–26's right-hand side for the worst case).
    pub fn radial(&self, rho: f64, d: usize) -> f64 {
        match *self {
            ModelIntegrand::Best { c, cutoff } => {
                if rho < cutoff {
                    c
                } else {
                    0.0
                }
            }
            ModelIntegrand::Worst { c, c_tail, cutoff } => {
                if rho < cutoff {
                    c
                } else {
                    c_tail * rho.powi(-(d as i32) - 1)
                }
            }
        }
    }

    /// The degree energy E_F(l) = (2l+1)P_F(l) on S², l ≥ 1.
    pub fn degree_energy(&self, l: usize) -> f64 {
        let lf = l as f64;
        match *self {
            ModelIntegrand::Best { c, cutoff } => {
                if l >= 1 && lf <= cutoff {
                    c
                } else {
                    0.0
                }
            }
            ModelIntegrand::Worst { c, c_tail, cutoff } => {
                if l == 0 {
                    0.0
                } else if lf <= cutoff {
                    c
                } else {
                    c_tail / (lf * lf)
                }
            }
        }
    }
}

/// Var(I_N) of a model integrand under `profile` at N (real, > 0):
/// - T^d: (µ(S^{d−1})/N)∫_0^∞ ρ^{d−1} P̆_S(ρ; N) P̆_F(ρ) dρ (E–13; E–25 and
///   E–27 with equality), by Gauss–Legendre on panels split at the cut-off
///   and the edge ([`integrate`]);
/// - S²: (4π/N) Σ_{l≥1} P̆_S(l; N) E_F(l) (S–24; S–28 and S–29, see the
///   module doc on their constants), summed exactly to max(l0, edge) and
///   beyond by Euler–Maclaurin for Σ 1/l².
pub fn model_variance(profile: &SpectralProfile, f: &ModelIntegrand, n: f64, space: Space) -> f64 {
    assert!(n > 0.0, "N = {n}: must be > 0");
    assert!(
        f.cutoff() > 0.0,
        "model cut-off {}: must be > 0",
        f.cutoff()
    );
    match space {
        Space::Torus { d } => {
            let mut cuts = vec![0.0, f.cutoff(), profile.edge(n, space)];
            cuts.sort_by(f64::total_cmp);
            cuts.dedup();
            let g = |rho: f64| rho.powi(d as i32 - 1) * profile.torus(rho, n, d) * f.radial(rho, d);
            let mut total = 0.0;
            for w in cuts.windows(2) {
                total += integrate(&g, w[0], w[1]);
            }
            if matches!(f, ModelIntegrand::Worst { .. }) {
                total += integrate(&g, *cuts.last().unwrap(), f64::INFINITY);
            }
            unit_sphere_area(d) * total / n
        }
        Space::Sphere => {
            // Beyond l_max both P̆_S = γ and E_F = a'/l² (or 0).
            let l_max = f.cutoff().max(profile.edge(n, space)).ceil() as usize + 1;
            let mut total = 0.0;
            for l in 1..=l_max {
                total += profile.sphere(l as f64, n) * f.degree_energy(l);
            }
            if let ModelIntegrand::Worst { c_tail, .. } = *f {
                total += profile.gamma() * c_tail * inverse_square_tail(l_max);
            }
            4.0 * PI * total / n
        }
    }
}

/// Σ_{l>m} 1/l²: direct to l = max(m, 64), then Euler–Maclaurin from M + 1:
/// Σ_{l≥M+1} l^{−2} = 1/M − 1/(2M²) + 1/(6M³) − 1/(30M⁵) + 1/(42M⁷) − …,
/// with M ≥ 64 the omitted terms are below 1e-19 relative.
pub fn inverse_square_tail(m: usize) -> f64 {
    let big = m.max(64);
    let direct: f64 = (m + 1..=big).map(|l| 1.0 / (l as f64 * l as f64)).sum();
    let x = big as f64;
    let em = 1.0 / x - 1.0 / (2.0 * x * x) + 1.0 / (6.0 * x.powi(3)) - 1.0 / (30.0 * x.powi(5))
        + 1.0 / (42.0 * x.powi(7));
    direct + em
}

const GL_POINTS: usize = 16;

fn gl16() -> &'static (Vec<f64>, Vec<f64>) {
    static RULE: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    RULE.get_or_init(|| gauss_legendre(GL_POINTS))
}

fn gl_panel(g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (x, w) = gl16();
    let (m, h) = ((a + b) / 2.0, (b - a) / 2.0);
    x.iter().zip(w).map(|(x, w)| w * g(m + h * x)).sum::<f64>() * h
}

/// ∫_a^b g, 0 ≤ a < b ≤ ∞, for g smooth on (a, b) with its only
/// singularities at 0 (powers of ρ): 16-point Gauss–Legendre on geometric
/// panels of ratio ≤ 2, which keep every panel's Bernstein ellipse clear of
/// 0 (error ~ 3.7^{−32} per panel for a power of ρ). From a = 0 the panels
/// are [b/2^{k+1}, b/2^k], k < 80; an infinite range is mapped by ρ = a/t,
/// t ∈ (0, 1], then integrated on geometric panels of t.
pub fn integrate(g: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    assert!(0.0 <= a && a < b, "integration range [{a}, {b}]");
    if b.is_infinite() {
        assert!(a > 0.0, "an infinite range needs a > 0");
        let h = |t: f64| g(a / t) * a / (t * t);
        return integrate(&h, 0.0, 1.0);
    }
    let mut total = 0.0;
    if a == 0.0 {
        let mut hi = b;
        for _ in 0..80 {
            let lo = hi / 2.0;
            total += gl_panel(g, lo, hi);
            hi = lo;
        }
    } else {
        let mut lo = a;
        while lo < b {
            let hi = (2.0 * lo).min(b);
            total += gl_panel(g, lo, hi);
            lo = hi;
        }
    }
    total
}

/// The sums over the ball 0 < |ω|² ≤ r2max: (Σ P̆ P_F, Σ P_F). Rows run in
/// parallel and are added in order (deterministic).
pub(crate) fn ball_sums(
    profile: &SpectralProfile,
    n: f64,
    d: usize,
    power: &(dyn Fn(&[i64]) -> f64 + Sync),
    r2min: i64,
    r2max: i64,
    kmax: i64,
) -> (f64, f64) {
    let m = ((r2max as f64).sqrt().floor() as i64).min(kmax);
    let rows: Vec<(f64, f64)> = (-m..=m)
        .into_par_iter()
        .map(|x| {
            let mut omega = vec![0i64; d];
            omega[0] = x;
            let (mut weighted, mut plain) = (0.0, 0.0);
            ball_visit(&mut omega, 1, x * x, r2max, kmax, &mut |w, r2| {
                if r2 > r2min {
                    let p = power(w);
                    if p != 0.0 {
                        weighted += profile.torus((r2 as f64).sqrt(), n, d) * p;
                        plain += p;
                    }
                }
            });
            (weighted, plain)
        })
        .collect();
    rows.iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y))
}

/// Visits every ω with |ω|² ≤ r2max and ‖ω‖∞ ≤ kmax whose first `i`
/// coordinates are fixed.
fn ball_visit(
    omega: &mut [i64],
    i: usize,
    r2: i64,
    r2max: i64,
    kmax: i64,
    visit: &mut dyn FnMut(&[i64], i64),
) {
    if i == omega.len() {
        visit(omega, r2);
        return;
    }
    let m = (((r2max - r2) as f64).sqrt().floor() as i64).min(kmax);
    for v in -m..=m {
        if r2 + v * v <= r2max {
            omega[i] = v;
            ball_visit(omega, i + 1, r2 + v * v, r2max, kmax, visit);
        }
    }
    omega[i] = 0;
}

/// Var(I_N) = (1/N) Σ_{ω ∈ Z^d∖0} P̆(|ω|; N) P_F(ω) (E–10 with the profile
/// for ⟨P_S⟩), for any spectrum P_F = `power` whose total Σ_{ω≠0} P_F(ω) =
/// `energy` (= ∫|F|² − (∫F)²) is known. The profile is γ at and above its
/// edge e, so the sum is (1/N)[Σ_{0<|ω|≤e} P̆ P_F + γ·(energy − Σ_{0<|ω|≤e} P_F)]:
/// a finite sum over the ball, exact up to rounding, but the subtraction
/// loses digits when almost all of F's energy lies inside the ball (a smooth
/// F at large N): [`crate::variance::variance_under`] then sums outside the ball directly.
pub fn variance_under_torus(
    profile: &SpectralProfile,
    n: f64,
    d: usize,
    power: &(dyn Fn(&[i64]) -> f64 + Sync),
    energy: f64,
) -> f64 {
    assert!(n > 0.0 && d >= 1, "N = {n}, d = {d}");
    let e = profile.edge(n, Space::Torus { d });
    let r2max = (e * e).floor() as i64;
    let (inside, in_energy) = ball_sums(profile, n, d, power, 0, r2max, i64::MAX);
    (inside + profile.gamma() * (energy - in_energy).max(0.0)) / n
}

/// The energy fraction below which the subtraction energy − Σ_ball P_F is
/// replaced by a direct sum (it would keep fewer than ~13 of 16 digits).
pub(crate) const CANCELLATION: f64 = 1e-3;

/// Var(I_N) = (4π/N) Σ_{l≥1} (2l+1) P̆(l; N) P_F(l) (S–24 with the profile
/// for P̆_S), from an angular spectrum `power` = P_F(l), l = 0..=L, with L at
/// or above the edge, and `tail` = Σ_{l>L} (2l+1)P_F(l), the energy beyond
/// it (0 for a band-limited F with L ≥ its band limit): the profile is γ
/// there, so Var = (4π/N)[Σ_{l=1}^{L} (2l+1)P̆(l)P_F(l) + γ·tail], a sum
/// of non-negative terms.
pub fn variance_under_sphere(
    profile: &SpectralProfile,
    n: f64,
    power: &[f64],
    tail: f64,
) -> Result<f64> {
    let need = sphere_degrees_needed(profile, n);
    if power.len() <= need {
        return Err(Error::param(
            Param::AngularPower,
            power.len(),
            format!("P_F(l) up to l = {need} (the edge of the profile at N = {n})"),
        ));
    }
    let head: f64 = (1..power.len())
        .map(|l| (2 * l + 1) as f64 * profile.sphere(l as f64, n) * power[l])
        .sum();
    Ok(4.0 * PI * (head + profile.gamma() * tail) / n)
}

/// The largest degree at which a profile can differ from γ: ⌈edge⌉ (0 for
/// the constant profile).
pub fn sphere_degrees_needed(profile: &SpectralProfile, n: f64) -> usize {
    profile.edge(n, Space::Sphere).ceil() as usize
}

/// The log-log slope of `v` at N: the secant over the decade centred at N,
/// (log v(N√10) − log v(N/√10)) / log 10. A secant rather than a derivative
/// because the sphere's sums are step functions of N (they jump when the
/// edge α√N crosses an integer).
pub fn loglog_slope(v: &dyn Fn(f64) -> f64, n: f64) -> f64 {
    let q = 10f64.sqrt();
    (v(n * q).ln() - v(n / q).ln()) / 10f64.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_sphere_area_matches_the_gamma_function() {
        // Oracle: 2π^{d/2}/Γ(d/2) with libm's Γ.
        for d in 1..=12 {
            let g = 2.0 * PI.powf(d as f64 / 2.0) / libm::tgamma(d as f64 / 2.0);
            assert!((unit_sphere_area(d) / g - 1.0).abs() < 1e-13, "d = {d}");
        }
        assert_eq!(unit_sphere_area(2), 2.0 * PI);
    }

    #[test]
    fn quadrature_integrates_powers() {
        // Oracle: ∫ρ^s = closed form, including half-integer s and ρ^{-2} to ∞.
        for s in [0.0, 0.5, 1.0, 2.5, 5.0] {
            let g = |r: f64| r.powf(s);
            let q = integrate(&g, 0.0, 3.0);
            let exact = 3f64.powf(s + 1.0) / (s + 1.0);
            assert!((q / exact - 1.0).abs() < 1e-13, "s = {s}: {q} vs {exact}");
            let q = integrate(&g, 0.7, 900.0);
            let exact = (900f64.powf(s + 1.0) - 0.7f64.powf(s + 1.0)) / (s + 1.0);
            assert!((q / exact - 1.0).abs() < 1e-13, "s = {s}");
        }
        let q = integrate(&|r: f64| r.powf(-1.5), 2.0, 5000.0);
        let exact = 2.0 * (2f64.powf(-0.5) - 5000f64.powf(-0.5));
        assert!((q / exact - 1.0).abs() < 1e-13);
        let q = integrate(&|r: f64| r.powi(-2), 4.0, f64::INFINITY);
        assert!((q - 0.25).abs() < 1e-15);
    }

    #[test]
    fn inverse_square_tail_matches_zeta_2() {
        // Oracle: π²/6 − Σ_{l≤m} 1/l² (a different algorithm; its
        // cancellation costs ~m ε relative, hence the tolerance).
        for m in [0usize, 1, 5, 63, 64, 65, 500, 3000] {
            let head: f64 = (1..=m).map(|l| 1.0 / (l as f64 * l as f64)).sum();
            let oracle = PI * PI / 6.0 - head;
            let t = inverse_square_tail(m);
            assert!(
                (t / oracle - 1.0).abs() < 1e-15 * (m as f64 + 10.0) * 10.0,
                "m = {m}: {t} vs {oracle}"
            );
        }
    }

    #[test]
    fn model_spectra_are_continuous_where_chosen_so() {
        let w = ModelIntegrand::worst(Space::Torus { d: 2 });
        assert!((w.radial(4.0, 2) - 1.0).abs() < 1e-15);
        assert_eq!(w.radial(3.999, 2), 1.0);
        assert!((w.radial(8.0, 2) - 1.0 / 8.0).abs() < 1e-15);
        let s = ModelIntegrand::worst(Space::Sphere);
        assert_eq!(s.degree_energy(4), 1.0);
        assert!((s.degree_energy(8) - 0.25).abs() < 1e-15);
        let b = ModelIntegrand::best();
        assert_eq!(b.degree_energy(0), 0.0);
        assert_eq!(b.degree_energy(4), 1.0);
        assert_eq!(b.degree_energy(5), 0.0);
        assert_eq!(b.radial(4.0, 3), 0.0);
    }
}
