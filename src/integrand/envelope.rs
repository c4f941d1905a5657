//! Radial envelopes of |F̂|² and the lattice-tail bounds built on them.
//!
//! For a truncated E–10 sum we need T(s, K) ≥ Σ |F̂(ω)|² over ω ∈ sZ^d with
//! ‖ω‖∞ > K. With a decreasing radial envelope f ≥ |F̂|², write ω = s·m:
//! ‖m‖∞ > K/s =: R implies |m| > R. Every lattice point m owns the unit cube
//! m + [−½, ½]^d, on which |x| ≤ |m| + h, h = √d/2 (the half-diagonal); so
//! f(s|m|) ≤ f(s(|x| − h)) on the cube (f decreases), and those cubes, which
//! do not overlap, lie in |x| ≥ |m| − h > R − h. Hence, with S_{d−1} the area
//! of the unit sphere of R^d (2, 2π, 4π, 2π² for d = 1…4),
//!
//!   Σ_{|m| > R} f(s|m|) ≤ ∫_{|x| > R − h} f(s(|x| − h)) dx
//!                      = S_{d−1} ∫_{t0}^∞ (t + h)^{d−1} f(s t) dt,   t0 = R − 2h > 0,
//!
//! (polar coordinates, r = t + h), which is closed-form for a power law
//! a·ρ^{−p} with p > d: expanding (t + h)^{d−1} binomially,
//! a s^{−p} S_{d−1} Σ_{j<d} C(d−1, j) h^{d−1−j} t0^{j+1−p}/(p − j − 1). In
//! d = 2 this is 2π a s^{−p}(t0^{2−p}/(p−2) + h t0^{1−p}/(p−1)). Since ‖m‖∞
//! is an integer, R can be raised to M = ⌊K/s⌋ + 1. The envelope must hold
//! for |ω| ≥ s·t0, which callers ensure through `rho_min`
//! ([`tail_rho_min_in`]). A Gaussian envelope and the sinc² products are
//! separable, and their lattice tails are summed exactly (Gaussian) or
//! bounded per axis instead: Σ_{‖m‖∞ ≥ M} Π_i u(m_i) = U^d − U_in^d with U
//! the sum over all of Z and U_in over |m| < M.

use std::f64::consts::{PI, SQRT_2};

/// A decreasing radial bound f(ρ) ≥ |F̂(ω)|² at ρ = |ω|.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Envelope {
    /// f(ρ) = a·ρ^{−p}, p > 2.
    PowerLaw {
        /// The constant a.
        a: f64,
        /// The exponent p.
        p: f64,
    },
    /// f(ρ) = a·exp(−bρ²).
    Gaussian {
        /// The constant a.
        a: f64,
        /// The rate b.
        b: f64,
    },
    /// A separable bound a·Π_i u_w(ω_i) over the d axes, u_w(t) = min(1,
    /// (w/πt)²): an axis-aligned box of side L has |F̂|² = Π sin²(πω_iL)/(πω_i)²
    /// ≤ L^{2d} Π u_{1/L}(ω_i). Not radial: with max_i |ω_i| ≥ ρ/√d and every
    /// factor ≤ 1, [`Envelope::at`] gives a·u_w(ρ/√d), its largest value on
    /// the sphere |ω| = ρ.
    SincProduct {
        /// The constant a.
        a: f64,
        /// The scale w of every axis.
        w: f64,
        /// The dimension d.
        dim: usize,
    },
    /// A separable bound a·u_w(ω_x)·u_h(ω_y), u_w(t) = min(1, (w/πt)²): a
    /// pixel grid's |F̂|² (see [`crate::integrand::torus::Pixels`]). Not
    /// radial; [`Envelope::at`] gives its largest value on the circle |ω| = ρ.
    Separable {
        /// The constant a.
        a: f64,
        /// The grid's width W.
        w: f64,
        /// The grid's height H.
        h: f64,
    },
}

/// u_w(t) = min(1, (w/(πt))²), the bound on sinc²(πt/w).
fn sinc2_bound(w: f64, t: f64) -> f64 {
    let x = PI * t.abs() / w;
    if x <= 1.0 { 1.0 } else { 1.0 / (x * x) }
}

/// Upper bounds on (Σ_{m∈Z} u(s·m), Σ_{|s·m| ≤ k} u(s·m)): the first with
/// Σ_{m > M} 1/m² < 1/M past the summed terms, the second exact.
fn sinc2_sums(w: f64, s: f64, k: u64) -> (f64, f64) {
    let inner_m = (k as f64 / s).floor() as i64;
    let inner: f64 = (-inner_m..=inner_m)
        .map(|m| sinc2_bound(w, s * m as f64))
        .sum();
    // Beyond M ≥ inner_m, u(sm) = (w/(π s m))² once π s m ≥ w.
    let big_m = inner_m.max((w / (PI * s)).ceil() as i64);
    let mid: f64 = (inner_m + 1..=big_m)
        .map(|m| 2.0 * sinc2_bound(w, s * m as f64))
        .sum();
    let c = (w / (PI * s)).powi(2);
    let tail = 2.0 * c / big_m.max(1) as f64;
    (inner + mid + tail, inner)
}

/// (Σ_{|s·m| ≤ k} u(s·m), an upper bound on Σ_{|s·m| > k} u(s·m)), u = u_w:
/// the same sums as [`sinc2_sums`], the rest kept apart so that a tail is
/// not the difference of two nearly equal numbers.
fn sinc2_inner_and_rest(w: f64, s: f64, k: u64) -> (f64, f64) {
    let inner_m = (k as f64 / s).floor() as i64;
    let inner: f64 = (-inner_m..=inner_m)
        .map(|m| sinc2_bound(w, s * m as f64))
        .sum();
    let big_m = inner_m.max((w / (PI * s)).ceil() as i64);
    let mid: f64 = (inner_m + 1..=big_m)
        .map(|m| 2.0 * sinc2_bound(w, s * m as f64))
        .sum();
    let c = (w / (PI * s)).powi(2);
    (inner, mid + 2.0 * c / big_m.max(1) as f64)
}

/// x^d − y^d = (x − y)·Σ_{i<d} x^i y^{d−1−i} for x ≥ y ≥ 0, given x − y:
/// no cancellation.
fn power_difference(x: f64, y: f64, x_minus_y: f64, d: usize) -> f64 {
    let sum: f64 = (0..d)
        .map(|i| x.powi(i as i32) * y.powi((d - 1 - i) as i32))
        .sum();
    x_minus_y * sum
}

/// The half-diagonal √d/2 of a unit cube in d dimensions.
fn half_diagonal(dim: usize) -> f64 {
    if dim == 2 {
        H
    } else {
        0.5 * (dim as f64).sqrt()
    }
}

/// S_{d−1} = 2π^{d/2}/Γ(d/2), the area of the unit sphere in R^d.
pub fn sphere_area(dim: usize) -> f64 {
    // Γ(d/2) by Γ(1/2) = √π, Γ(1) = 1 and Γ(x + 1) = xΓ(x).
    let mut gamma = if dim.is_multiple_of(2) {
        1.0
    } else {
        PI.sqrt()
    };
    let mut x = if dim.is_multiple_of(2) { 1.0 } else { 0.5 };
    while x + 0.5 < 0.5 * dim as f64 {
        gamma *= x;
        x += 1.0;
    }
    2.0 * PI.powf(0.5 * dim as f64) / gamma
}

/// h = √2/2: the half-diagonal of a unit square in 2-D.
const H: f64 = SQRT_2 / 2.0;

/// The smallest |ω| at which [`Envelope::lattice_tail`] evaluates the envelope (d = 2).
pub fn tail_rho_min(spacing: u64, k: u64) -> f64 {
    tail_rho_min_in(2, spacing, k)
}

/// The smallest |ω| at which [`Envelope::lattice_tail_in`] evaluates the
/// envelope in dimension `dim`: s·(M − 2h), h = √d/2.
pub fn tail_rho_min_in(dim: usize, spacing: u64, k: u64) -> f64 {
    spacing as f64 * ((k / spacing + 1) as f64 - 2.0 * half_diagonal(dim))
}

impl Envelope {
    /// f(ρ).
    pub fn at(&self, rho: f64) -> f64 {
        match *self {
            Envelope::PowerLaw { a, p } => a * rho.powf(-p),
            Envelope::Gaussian { a, b } => a * (-b * rho * rho).exp(),
            Envelope::SincProduct { a, w, dim } => {
                a * sinc2_bound(w, rho / (dim.max(1) as f64).sqrt())
            }
            // On |ω| = ρ the product is largest on an axis.
            Envelope::Separable { a, w, h } => a * sinc2_bound(w.max(h), rho),
        }
    }

    /// An upper bound on Σ f(|ω|) over ω ∈ sZ² with ‖ω‖∞ > k (2-D), or +∞ when
    /// the bound does not apply (M = ⌊k/s⌋ + 1 ≤ √2).
    ///
    /// The lattice points are ω = s·m with ‖m‖∞ ≥ M. For the Gaussian the
    /// sum is separable and is computed exactly: with A = 2Σ_{m≥M} e^{−c m²}
    /// and θ = Σ_m e^{−c m²}, c = b s², it is a·A(2θ − A). For the power law
    /// the integral bound of the module doc is used with t0 = M − 2h.
    pub fn lattice_tail(&self, spacing: u64, k: u64) -> f64 {
        self.lattice_tail_in(2, spacing, k)
    }

    /// An upper bound on Σ f(ω) over ω ∈ sZ^d with ‖ω‖∞ > k in dimension
    /// `dim` ≥ 1, or +∞ when the bound does not apply (t0 = M − √d ≤ 0, or a
    /// power law with p ≤ d, whose sum diverges). Power law: the integral
    /// bound of the module doc. Gaussian: exact, a(θ^d − (θ − A)^d) with
    /// θ = Σ_m e^{−c m²}, A = 2Σ_{m≥M} e^{−c m²}, c = b s²; in d = 2,
    /// a·A(2θ − A). Sinc products: a·(U^d − U_in^d) per axis sums. The
    /// pixel grid's [`Envelope::Separable`] is 2-D only (+∞ elsewhere).
    pub fn lattice_tail_in(&self, dim: usize, spacing: u64, k: u64) -> f64 {
        if dim == 0 {
            return f64::INFINITY;
        }
        let s = spacing as f64;
        let m = (k / spacing + 1) as f64;
        let h = half_diagonal(dim);
        match *self {
            Envelope::PowerLaw { a, p } if dim == 2 => {
                let t0 = m - 2.0 * H;
                if t0 <= 0.0 {
                    return f64::INFINITY;
                }
                // 2π a s^{−p} ∫_{t0}^∞ (t + h) t^{−p} dt
                2.0 * PI
                    * a
                    * s.powf(-p)
                    * (t0.powf(2.0 - p) / (p - 2.0) + H * t0.powf(1.0 - p) / (p - 1.0))
            }
            Envelope::PowerLaw { a, p } => {
                let t0 = m - 2.0 * h;
                if t0 <= 0.0 || p <= dim as f64 {
                    return f64::INFINITY;
                }
                // S_{d−1} a s^{−p} Σ_j C(d−1, j) h^{d−1−j} ∫_{t0}^∞ t^{j−p} dt
                let mut binom = 1.0;
                let mut sum = 0.0;
                for j in 0..dim {
                    let jf = j as f64;
                    sum += binom * h.powi((dim - 1 - j) as i32) * t0.powf(jf + 1.0 - p)
                        / (p - jf - 1.0);
                    binom = binom * (dim - 1 - j) as f64 / (jf + 1.0);
                }
                sphere_area(dim) * a * s.powf(-p) * sum * (1.0 + 1e-12)
            }
            Envelope::Gaussian { a, b } => {
                let c = b * s * s;
                let tail_1d = |from: f64| {
                    // Σ_{j ≥ from} e^{−c j²}, until the terms fall below 1e-20 of the first.
                    let first = (-c * from * from).exp();
                    let mut sum = 0.0;
                    let mut j = from;
                    loop {
                        let t = (-c * j * j).exp();
                        sum += t;
                        if t <= 1e-20 * first || t == 0.0 {
                            break sum;
                        }
                        j += 1.0;
                    }
                };
                let big_a = 2.0 * tail_1d(m);
                let theta = 1.0 + 2.0 * tail_1d(1.0);
                // Rounded up by 1e-12 so that it stays an upper bound.
                if dim == 2 {
                    a * big_a * (2.0 * theta - big_a) * (1.0 + 1e-12)
                } else {
                    a * power_difference(theta, theta - big_a, big_a, dim) * (1.0 + 1e-12)
                }
            }
            Envelope::SincProduct { a, w, .. } => {
                let (inner, rest) = sinc2_inner_and_rest(w, s, k);
                a * power_difference(inner + rest, inner, rest, dim) * (1.0 + 1e-12)
            }
            Envelope::Separable { .. } if dim != 2 => f64::INFINITY,
            Envelope::Separable { a, w, h } => {
                // Σ_{‖ω‖∞ > k} = Σ_all − Σ_{‖ω‖∞ ≤ k}, separable in x and y.
                let (ux, ux_in) = sinc2_sums(w, s, k);
                let (uy, uy_in) = sinc2_sums(h, s, k);
                a * (ux * uy - ux_in * uy_in).max(0.0) * (1.0 + 1e-12)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force lattice sums over a large box, for comparison.
    fn brute(f: &Envelope, s: u64, k: u64, box_m: i64) -> f64 {
        let mut sum = 0.0;
        for mx in -box_m..=box_m {
            for my in -box_m..=box_m {
                let (wx, wy) = (mx * s as i64, my * s as i64);
                if wx.abs().max(wy.abs()) as u64 > k {
                    sum += f.at(((wx * wx + wy * wy) as f64).sqrt());
                }
            }
        }
        sum
    }

    #[test]
    fn tail_bounds_hold_and_are_not_loose() {
        let g = Envelope::Gaussian {
            a: 1.0,
            b: 4.0 * PI * PI * 0.01,
        };
        for (s, k) in [(1u64, 5u64), (1, 20), (3, 12)] {
            let b = g.lattice_tail(s, k);
            let t = brute(&g, s, k, 200);
            assert!(
                b >= t && b < 50.0 * t,
                "gaussian s={s} k={k}: bound {b} vs {t}"
            );
        }
        let p = Envelope::PowerLaw { a: 1.0, p: 3.0 };
        for (s, k) in [(1u64, 10u64), (1, 40), (4, 40)] {
            // The brute sum misses ‖m‖∞ > 1000, under 1% of these tails.
            let t = brute(&p, s, k, 1000);
            let b = p.lattice_tail(s, k);
            assert!(b >= t && b < 3.0 * t, "power s={s} k={k}: bound {b} vs {t}");
        }
    }

    /// Σ g(m) over m ∈ Z^d with ‖m‖∞ ≤ `box_m` and ‖s·m‖∞ > k: a lower
    /// bound on the full tail (g ≥ 0), by brute force.
    fn brute_d(d: usize, s: u64, k: u64, box_m: i64, g: &dyn Fn(&[f64]) -> f64) -> f64 {
        let side = (2 * box_m + 1) as usize;
        let mut m = vec![0i64; d];
        let mut w = vec![0f64; d];
        let mut sum = 0.0;
        for idx in 0..side.pow(d as u32) {
            let mut r = idx;
            for i in 0..d {
                m[i] = (r % side) as i64 - box_m;
                r /= side;
                w[i] = (m[i] * s as i64) as f64;
            }
            if m.iter().map(|x| x.unsigned_abs() * s).max().unwrap() > k {
                sum += g(&w);
            }
        }
        sum
    }

    #[test]
    fn tail_bounds_hold_in_d_dimensions() {
        // Brute sums to ‖m‖∞ ≤ box: exact for the Gaussian (the rest is
        // below e^{−c·box²}), a lower bound for the slow power law and sinc
        // products, whose rest beyond the box is under 1/3 of the tail here
        // (∝ box^{d−p} against M^{d−p}), so "not loose" allows a factor 5.
        let radial =
            |e: Envelope| move |w: &[f64]| e.at(w.iter().map(|x| x * x).sum::<f64>().sqrt());
        for (d, box_m) in [(1usize, 20000i64), (3, 90), (4, 28)] {
            let g = Envelope::Gaussian {
                a: 1.0,
                b: 4.0 * PI * PI * 0.01,
            };
            for (s, k) in [(1u64, 5u64), (1, 12), (3, 12)] {
                let b = g.lattice_tail_in(d, s, k);
                let t = brute_d(d, s, k, box_m.min(40), &radial(g));
                assert!(
                    b >= t && b < 50.0 * t,
                    "gaussian d={d} s={s} k={k}: {b} vs {t}"
                );
            }
            let p = Envelope::PowerLaw {
                a: 1.0,
                p: d as f64 + 1.0,
            };
            for (s, k) in [(1u64, 6u64), (1, 10), (2, 8)] {
                let b = p.lattice_tail_in(d, s, k);
                let t = brute_d(d, s, k, box_m, &radial(p));
                assert!(b >= t && b < 5.0 * t, "power d={d} s={s} k={k}: {b} vs {t}");
            }
            // The box's own product (not the envelope's radial `at`).
            let w = 4.0;
            let e = Envelope::SincProduct { a: 1.0, w, dim: d };
            let prod = |x: &[f64]| x.iter().map(|&t| sinc2_bound(w, t)).product::<f64>();
            for (s, k) in [(1u64, 6u64), (1, 10), (2, 8)] {
                let b = e.lattice_tail_in(d, s, k);
                let t = brute_d(d, s, k, box_m, &prod);
                assert!(b >= t && b < 5.0 * t, "sinc d={d} s={s} k={k}: {b} vs {t}");
            }
            // `at` bounds the product on every sphere |ω| = ρ.
            for x in [
                [0.3, 7.0, 2.0, 1.0],
                [5.0, 5.0, 5.0, 5.0],
                [9.0, 0.0, 0.0, 0.0],
            ] {
                let rho = x[..d].iter().map(|t| t * t).sum::<f64>().sqrt();
                assert!(prod(&x[..d]) <= e.at(rho), "d={d} {x:?}");
            }
        }
        // The area of the unit sphere: 2, 2π, 4π, 2π².
        for (d, a) in [(1, 2.0), (2, 2.0 * PI), (3, 4.0 * PI), (4, 2.0 * PI * PI)] {
            assert!((sphere_area(d) - a).abs() < 1e-14, "d = {d}");
        }
        // d = 2 through the general entry point is the 2-D bound, bit for bit.
        let p = Envelope::PowerLaw { a: 0.3, p: 3.0 };
        assert_eq!(
            p.lattice_tail_in(2, 1, 17).to_bits(),
            p.lattice_tail(1, 17).to_bits()
        );
    }
}
