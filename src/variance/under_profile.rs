//! Model variances of §7's profiles on the crate's integrands: the exact
//! spectrum of a [`TorusIntegrand`] or [`SphereIntegrand`] under a
//! [`SpectralProfile`] (E–10 and S–24 with the profile for ⟨P_S⟩), which
//! Figs. 4 and 5's variance bounds are made of. The profile sums themselves
//! are [`crate::theory::variance`]'s; this module joins them to integrands,
//! so that theory stays below the integrands in the layering.

use crate::domain::SphereDomain;
use crate::error::{Error, Param, Result};
use crate::integrand::TorusIntegrand;
use crate::integrand::envelope::tail_rho_min;
use crate::integrand::sphere::SphereIntegrand;
use crate::theory::profile::{Space, SpectralProfile};
use crate::theory::variance::{
    CANCELLATION, ball_sums, sphere_degrees_needed, variance_under_sphere,
};

/// [`crate::theory::variance::variance_under_torus`] with a [`TorusIntegrand`]'s exact spectrum
/// (`TorusIntegrand::power`) and energy ∫|F|² − (∫F)². When less than 1e-3
/// of the energy lies beyond the edge (d = 2), that part is summed directly
/// over e < |ω|, ‖ω‖∞ ≤ K, K doubling until the integrand's envelope bounds
/// the rest by 1e-15 of the whole sum ([`Envelope::lattice_tail`]; K ≤ 4096):
/// so a Gaussian under a step keeps its digits down to the underflow of |F̂|².
///
/// [`Envelope::lattice_tail`]: crate::integrand::Envelope::lattice_tail
pub fn variance_under(profile: &SpectralProfile, n: f64, f: &dyn TorusIntegrand) -> f64 {
    let d = f.dim();
    let energy = f.l2_norm_sq() - f.integral().powi(2);
    let power = |w: &[i64]| f.power(w);
    let e = profile.edge(n, Space::Torus { d });
    let r2max = (e * e).floor() as i64;
    let (inside, in_energy) = ball_sums(profile, n, d, &power, 0, r2max, i64::MAX);
    let mut outside = (energy - in_energy).max(0.0);
    if d == 2 && outside < CANCELLATION * energy {
        let mut k = e.ceil() as i64 + 4;
        loop {
            let r2_all = 2 * k * k;
            let (_, direct) = ball_sums(profile, n, d, &power, r2max, r2_all, k);
            let ku = k as u64;
            let rest = f.envelope(tail_rho_min(1, ku)).lattice_tail(1, ku);
            let g = profile.gamma();
            if g * rest <= 1e-15 * (inside + g * direct) || k >= 4096 {
                outside = direct;
                break;
            }
            k *= 2;
        }
    }
    (inside + profile.gamma() * outside) / n
}

/// [`variance_under_sphere`] with a [`SphereIntegrand`]'s exact spectrum,
/// to L = max(⌈edge⌉, 1), and the tail E − Σ_{l≤L}(2l+1)P_F(l) from its
/// exact energy E (0 beyond a band limit ≤ L). When that tail is under 1e-3
/// of E, where the subtraction would lose digits, the spectrum is instead
/// summed directly to L' = 2L, 4L, … (at most 4096) until the integrand's
/// tail bound beyond L' is under 1e-15 of the directly summed tail.
/// Only on S² (the profiles of Fig. 5 are sphere spectra).
pub fn variance_under_sphere_integrand(
    profile: &SpectralProfile,
    n: f64,
    f: &dyn SphereIntegrand,
) -> Result<f64> {
    if f.domain() != SphereDomain::Sphere {
        return Err(Error::param(
            Param::Integrand,
            f.spec(),
            "an integrand on S² (profile bounds are not defined on H²)",
        ));
    }
    let energy = f.spectral_energy();
    let l = sphere_degrees_needed(profile, n).max(1);
    let power = f.angular_power(l);
    if f.band_limit().is_some_and(|b| b <= l) {
        return variance_under_sphere(profile, n, &power, 0.0);
    }
    let partial: f64 = (1..=l).map(|d| (2 * d + 1) as f64 * power[d]).sum();
    let tail = (energy - partial).max(0.0);
    if tail >= CANCELLATION * energy {
        return variance_under_sphere(profile, n, &power, tail);
    }
    let mut big = 2 * l;
    loop {
        let power = f.angular_power(big);
        let direct: f64 = (l + 1..=big).map(|d| (2 * d + 1) as f64 * power[d]).sum();
        if f.tail_bound(big) <= 1e-15 * direct || big >= 4096 {
            return variance_under_sphere(profile, n, &power, 0.0);
        }
        big *= 2;
    }
}
