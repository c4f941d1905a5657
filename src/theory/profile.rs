//! Spectral profiles of §7 with their parameters: P̆_S(ρ; N) on T^d and
//! P̆_S(l; N) on S².
//!
//! Every profile is γ·s(t), t = ρ/(α N^{1/d}) the frequency in units of the
//! edge α N^{1/d} (on S²: t = l/(α√N), i.e. d = 2):
//! - constant, E–30: s(t) = 1;
//! - step, E–31: s(t) = 0 for t < 1, 1 otherwise;
//! - polynomial ramp, E–33: s(t) = t^b for t < 1, 1 otherwise. On S² the
//!   paper studies only b = 2, the quadratic profile of S–37/S–39
//!   ([`SpectralProfile::sphere_quadratic`]).
//!
//! Frequencies are in the crate's units: ρ = |ω| for ω ∈ Z^d (the periodogram
//! P_S(ω) = |Σ_k e^{−2πiω·s_k}|²/N, white noise 1), l the SH degree (white
//! noise 1 at every l ≥ 1). These are the paper's units: its Fig. 4 puts
//! jittered sampling's upper bound at γ = 1, α = √3/π, which is E–40's
//! 1 − Π sinc²(πω_i/√N) ≈ π²ρ²/(3N) = (ρ/(α√N))² near DC exactly when
//! ρ counts integer frequencies.

use super::rates::{IntegrandClass, ProfileClass, Rate, variance_rate};
use serde::Serialize;

/// Where a profile (or an integrand) lives: the torus T^d or the sphere S².
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Space {
    /// T^d; frequencies ρ = |ω|, ω ∈ Z^d; the edge is α N^{1/d}.
    Torus {
        /// The dimension d ≥ 1.
        d: usize,
    },
    /// S²; frequencies are degrees l; the edge is α√N (d = 2).
    Sphere,
}

impl Space {
    /// The exponent d of the edge α N^{1/d}: the dimension, 2 on S².
    pub fn dim(self) -> usize {
        match self {
            Space::Torus { d } => d,
            Space::Sphere => 2,
        }
    }

    /// N^{1/d}: the unit of frequency in which α is measured.
    pub fn frequency_unit(self, n: f64) -> f64 {
        match self.dim() {
            1 => n,
            2 => n.sqrt(),
            d => n.powf(1.0 / d as f64),
        }
    }
}

/// A spectral profile of §7 with its parameters: γ > 0, α > 0, b > 0 (its
/// shape alone is a [`ProfileClass`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SpectralProfile {
    /// P̆(ρ; N) = γ (E–30).
    Constant {
        /// The level γ.
        gamma: f64,
    },
    /// P̆(ρ; N) = 0 for ρ < α N^{1/d}, γ otherwise (E–31; on S² S–36).
    Step {
        /// The edge α, in units of N^{1/d}.
        alpha: f64,
        /// The level γ above the edge.
        gamma: f64,
    },
    /// P̆(ρ; N) = γ (ρ/(α N^{1/d}))^b below the edge α N^{1/d}, γ above (E–33;
    /// on S² with b = 2, S–37).
    Ramp {
        /// The edge α, in units of N^{1/d}.
        alpha: f64,
        /// The level γ at and above the edge.
        gamma: f64,
        /// The degree b of the ramp.
        b: f64,
    },
}

impl SpectralProfile {
    /// The constant profile γ (E–30). Panics unless γ ≥ 0 is finite.
    pub fn constant(gamma: f64) -> Self {
        check_level(gamma);
        SpectralProfile::Constant { gamma }
    }

    /// The step profile (E–31). Panics unless α > 0 and γ ≥ 0 are finite.
    pub fn step(alpha: f64, gamma: f64) -> Self {
        check_level(gamma);
        check_positive("alpha", alpha);
        SpectralProfile::Step { alpha, gamma }
    }

    /// The polynomial ramp of degree b (E–33). Panics unless α, b > 0 and
    /// γ ≥ 0 are finite.
    pub fn ramp(alpha: f64, gamma: f64, b: f64) -> Self {
        check_level(gamma);
        check_positive("alpha", alpha);
        check_positive("b", b);
        SpectralProfile::Ramp { alpha, gamma, b }
    }

    /// The quadratic profile on S² (S–37): γ(l/(α√N))² for l < α√N, γ above;
    /// the ramp with b = 2, evaluated by [`sphere`](Self::sphere).
    pub fn sphere_quadratic(alpha: f64, gamma: f64) -> Self {
        Self::ramp(alpha, gamma, 2.0)
    }

    /// The level γ.
    pub fn gamma(&self) -> f64 {
        match *self {
            SpectralProfile::Constant { gamma }
            | SpectralProfile::Step { gamma, .. }
            | SpectralProfile::Ramp { gamma, .. } => gamma,
        }
    }

    /// The edge α (None for the constant profile).
    pub fn alpha(&self) -> Option<f64> {
        match *self {
            SpectralProfile::Constant { .. } => None,
            SpectralProfile::Step { alpha, .. } | SpectralProfile::Ramp { alpha, .. } => {
                Some(alpha)
            }
        }
    }

    /// The same shape at level γ.
    pub fn with_gamma(&self, gamma: f64) -> Self {
        match *self {
            SpectralProfile::Constant { .. } => Self::constant(gamma),
            SpectralProfile::Step { alpha, .. } => Self::step(alpha, gamma),
            SpectralProfile::Ramp { alpha, b, .. } => Self::ramp(alpha, gamma, b),
        }
    }

    /// The shape class used by [`variance_rate`].
    pub fn class(&self) -> ProfileClass {
        match *self {
            SpectralProfile::Constant { .. } => ProfileClass::Constant,
            SpectralProfile::Step { alpha, .. } => ProfileClass::Step { alpha },
            SpectralProfile::Ramp { b, .. } => ProfileClass::Polynomial { b },
        }
    }

    /// The asymptotic rate §7 gives for this profile (see [`variance_rate`]).
    pub fn rate(&self, class: IntegrandClass, space: Space) -> Rate {
        variance_rate(self.class(), class, space.dim())
    }

    /// The unit shape s(t), t = frequency / edge: P̆ = γ·s(t).
    pub fn unit(&self, t: f64) -> f64 {
        match *self {
            SpectralProfile::Constant { .. } => 1.0,
            SpectralProfile::Step { .. } => {
                if t < 1.0 {
                    0.0
                } else {
                    1.0
                }
            }
            SpectralProfile::Ramp { b, .. } => {
                if t < 1.0 {
                    t.powf(b)
                } else {
                    1.0
                }
            }
        }
    }

    /// The edge α N^{1/d} in absolute frequency (ρ on T^d, l on S²); 0 for
    /// the constant profile. Below it the profile differs from γ; at and
    /// above it the profile is γ.
    pub fn edge(&self, n: f64, space: Space) -> f64 {
        match self.alpha() {
            None => 0.0,
            Some(alpha) => alpha * space.frequency_unit(n),
        }
    }

    /// P̆(ν; N) at absolute frequency ν ≥ 0 (ρ on T^d, l on S²).
    pub fn eval(&self, nu: f64, n: f64, space: Space) -> f64 {
        match self.alpha() {
            None => self.gamma(),
            Some(_) => self.gamma() * self.unit(nu / self.edge(n, space)),
        }
    }

    /// P̆(ρ; N) on T^d (E–30, E–31, E–33).
    pub fn torus(&self, rho: f64, n: f64, d: usize) -> f64 {
        self.eval(rho, n, Space::Torus { d })
    }

    /// P̆(l; N) on S² (§7.2; the edge at α√N).
    pub fn sphere(&self, l: f64, n: f64) -> f64 {
        self.eval(l, n, Space::Sphere)
    }
}

fn check_level(gamma: f64) {
    assert!(
        gamma.is_finite() && gamma >= 0.0,
        "profile level gamma = {gamma}: must be finite and >= 0"
    );
}

fn check_positive(name: &str, v: f64) {
    assert!(
        v.is_finite() && v > 0.0,
        "profile parameter {name} = {v}: must be finite and > 0"
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::JitteredSpectrum;
    use std::f64::consts::PI;

    #[test]
    fn shapes_at_their_defining_points() {
        // Oracle: the definitions E–30, E–31, E–33 evaluated by hand.
        let n = 100.0;
        let c = SpectralProfile::constant(0.3);
        assert_eq!(c.torus(0.0, n, 2), 0.3);
        assert_eq!(c.torus(1e6, n, 3), 0.3);
        let s = SpectralProfile::step(0.5, 2.0);
        // Edge 0.5·√100 = 5 on T², 0.5·100^{1/3} on T³.
        assert_eq!(s.torus(4.999, n, 2), 0.0);
        assert_eq!(s.torus(5.0, n, 2), 2.0);
        assert_eq!(s.edge(n, Space::Torus { d: 1 }), 50.0);
        assert!((s.edge(n, Space::Torus { d: 3 }) - 0.5 * 100f64.cbrt()).abs() < 1e-14);
        let r = SpectralProfile::ramp(0.5, 2.0, 3.0);
        assert!((r.torus(2.5, n, 2) - 2.0 * 0.125).abs() < 1e-15);
        assert_eq!(r.torus(7.0, n, 2), 2.0);
        let q = SpectralProfile::sphere_quadratic(0.2, 1.0);
        // Edge 0.2·√400 = 4: l = 2 gives (2/4)² = 1/4.
        assert!((q.sphere(2.0, 400.0) - 0.25).abs() < 1e-15);
        assert_eq!(q.sphere(4.0, 400.0), 1.0);
        assert_eq!(q.class(), ProfileClass::Polynomial { b: 2.0 });
        assert_eq!(
            q.rate(IntegrandClass::WorstCase, Space::Sphere),
            Rate::Power(-1.5)
        );
    }

    #[test]
    fn ramp_tends_to_constant_and_step() {
        // §7.1: b = 0 is the constant profile, b → ∞ the step.
        let n = 64.0;
        for rho in [0.5, 3.0, 7.9, 8.0, 20.0] {
            let small = SpectralProfile::ramp(1.0, 1.5, 1e-12).torus(rho, n, 2);
            assert!((small - 1.5).abs() < 1e-10, "b → 0 at ρ = {rho}");
            let big = SpectralProfile::ramp(1.0, 1.5, 1e4).torus(rho, n, 2);
            let step = SpectralProfile::step(1.0, 1.5).torus(rho, n, 2);
            assert!((big - step).abs() < 1e-12, "b → ∞ at ρ = {rho}");
        }
    }

    #[test]
    fn jittered_is_bounded_above_by_the_papers_ramp() {
        // Fig. 4(a): γu = 1, αu = √3/π, bu = 2 bounds E–40 (an independent
        // closed form, spectrum::jittered) from above at every integer ω, and
        // matches it to second order at DC.
        let k = 16u64;
        let n = (k * k) as f64;
        let j = JitteredSpectrum { dim: 2, k };
        let up = SpectralProfile::ramp(3f64.sqrt() / PI, 1.0, 2.0);
        for x in -40i64..=40 {
            for y in -40i64..=40 {
                let rho = ((x * x + y * y) as f64).sqrt();
                let p = j.at(&[x as f64, y as f64]);
                assert!(p <= up.torus(rho, n, 2) + 1e-15, "ω = ({x}, {y})");
            }
        }
        let p = j.at(&[0.01, 0.0]);
        assert!((p / up.torus(0.01, n, 2) - 1.0).abs() < 1e-5);
    }

    #[test]
    #[should_panic(expected = "alpha")]
    fn rejects_a_zero_edge() {
        let _ = SpectralProfile::step(0.0, 1.0);
    }
}
