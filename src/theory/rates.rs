//! Asymptotic variance rates of §7.1 (summarized in the paper's Fig. 2).
//!
//! A sampler's mean radial spectrum is classified by its low-frequency shape
//! ([`ProfileClass`]), an integrand by its spectral decay ([`IntegrandClass`]); the
//! variance then decays as N^rate.

use serde::Serialize;

/// The low-frequency shape class of a mean sampling spectrum, §7.1: what a
/// sampler knows of its spectrum near DC (jittered: a ramp of degree 2),
/// and all the rates need. A concrete profile with its level γ and edge α,
/// fitted to a measured spectrum or taken from the paper's captions, is a
/// [`super::SpectralProfile`], whose [`class`](super::SpectralProfile::class)
/// is one of these.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ProfileClass {
    /// P̆_S(ρ) = γ (E–30).
    Constant,
    /// A ramp γ(ρ/(α N^{1/d}))^b below α N^{1/d}, then γ (E–33).
    Polynomial {
        /// The degree b of the ramp.
        b: f64,
    },
    /// Zero below α N^{1/d}, then γ (E–31).
    Step {
        /// The width α of the energy-free band, in units of N^{1/d}.
        alpha: f64,
    },
}

/// The class of an integrand, by the decay of its radial mean power spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegrandClass {
    /// The worst case of §6 (E–26): P̆_F(ρ) ~ ρ^{−d−1}, e.g. the indicator of a
    /// smooth domain such as the disk.
    WorstCase,
    /// Decays faster than any power of ρ but is not band-limited, e.g. the
    /// Gaussian. Its rates are the best case's (E–25, E–34) except for the step,
    /// whose variance then decays faster than any power instead of vanishing.
    Smooth,
    /// P̆_F(ρ) = 0 beyond some ρ0: the best case of E–25.
    BandLimited,
}

/// An asymptotic variance rate. In JSON: `{"kind": "power", "exponent": e}`,
/// `{"kind": "faster_than_any_power"}` or `{"kind": "zero_beyond_finite_n"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", content = "exponent", rename_all = "snake_case")]
pub enum Rate {
    /// Var(I_N) = O(N^exponent).
    Power(f64),
    /// Var(I_N) decays faster than any power of N.
    FasterThanAnyPower,
    /// Var(I_N) = 0 for N beyond a finite value.
    ZeroBeyondFiniteN,
}

impl Rate {
    /// The exponent, for a power law.
    pub fn exponent(&self) -> Option<f64> {
        match self {
            Rate::Power(e) => Some(*e),
            _ => None,
        }
    }
}

/// The rate §7.1 derives for `profile` and `class` in dimension `d`:
/// - constant: −1 (E–30);
/// - polynomial of degree b: best case −1 − b/d (E–34); worst case
///   −1 − b/d for b < 1 and −1 − 1/d for b ≥ 1 (E–35; at b = 1 up to a log factor);
/// - step: worst case −1 − 1/d (E–32); band-limited: zero beyond a finite N.
pub fn variance_rate(profile: ProfileClass, class: IntegrandClass, d: usize) -> Rate {
    let d = d as f64;
    match (profile, class) {
        (ProfileClass::Constant, _) => Rate::Power(-1.0),
        (ProfileClass::Polynomial { b }, IntegrandClass::WorstCase) => {
            Rate::Power(-1.0 - b.min(1.0) / d)
        }
        (ProfileClass::Polynomial { b }, _) => Rate::Power(-1.0 - b / d),
        (ProfileClass::Step { .. }, IntegrandClass::WorstCase) => Rate::Power(-1.0 - 1.0 / d),
        (ProfileClass::Step { .. }, IntegrandClass::Smooth) => Rate::FasterThanAnyPower,
        (ProfileClass::Step { .. }, IntegrandClass::BandLimited) => Rate::ZeroBeyondFiniteN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_of_figure_2() {
        // §7.1 and §7.3 in d = 2: white −1; jittered (b = 2) −1.5 worst, −2 best.
        let w = IntegrandClass::WorstCase;
        let s = IntegrandClass::Smooth;
        assert_eq!(
            variance_rate(ProfileClass::Constant, w, 2),
            Rate::Power(-1.0)
        );
        assert_eq!(
            variance_rate(ProfileClass::Polynomial { b: 2.0 }, w, 2),
            Rate::Power(-1.5)
        );
        assert_eq!(
            variance_rate(ProfileClass::Polynomial { b: 2.0 }, s, 2),
            Rate::Power(-2.0)
        );
        assert_eq!(
            variance_rate(ProfileClass::Polynomial { b: 0.5 }, w, 2),
            Rate::Power(-1.25)
        );
        assert_eq!(
            variance_rate(ProfileClass::Step { alpha: 1.0 }, w, 2),
            Rate::Power(-1.5)
        );
        assert_eq!(
            variance_rate(ProfileClass::Step { alpha: 1.0 }, s, 2),
            Rate::FasterThanAnyPower
        );
    }

    #[test]
    fn rates_in_d_dimensions() {
        // §7.1 with d = 1, 3, 4: jittered (b = 2) falls as N^−(1+1/d) on the
        // worst case and N^−(1+2/d) on a smooth integrand; white as N^−1.
        let (w, s) = (IntegrandClass::WorstCase, IntegrandClass::Smooth);
        let jit = ProfileClass::Polynomial { b: 2.0 };
        for (d, worst, smooth) in [
            (1, -2.0, -3.0),
            (3, -4.0 / 3.0, -5.0 / 3.0),
            (4, -1.25, -1.5),
        ] {
            assert_eq!(variance_rate(jit, w, d), Rate::Power(worst), "d = {d}");
            let e = variance_rate(jit, s, d).exponent().unwrap();
            assert!((e - smooth).abs() < 1e-15, "d = {d}: {e}");
            assert_eq!(
                variance_rate(ProfileClass::Constant, s, d),
                Rate::Power(-1.0)
            );
        }
    }
}
