//! Predicted variance on S², S–24, and its analogue on H² (paper/hemisphere.md):
//!
//! S²: Var(I_N) = (4π/N) Σ_{l≥1} (2l+1) P̆_S(l) P_F(l);
//! H²: Var(I_N) = (π/N) Σ_{l≥2 even} (2l+1) P̆_S^H(l) P_{F_e}(l),
//! with P̆_S^H the spectrum of the symmetrized set, normalized so that white
//! noise on H² is 1, and F_e the even extension of F.
//!
//! Both are summed as (c/N)[E − Σ_{l=1}^{L}(2l+1) G(l) P_F(l)], G = 1 − P̆_S and
//! E = Σ_{l≥1}(2l+1)P_F(l) exact ([`SphereIntegrand::spectral_energy`]), to L
//! = the model's lmax (or, for white noise, nothing at all: G = 0). Beyond L
//! a measured P̆_S is taken flat at its plateau (see
//! [`MeasuredAngular`](crate::spectrum::angular_model::MeasuredAngular)),
//! and the truncation bound is (c/N)·g·tail_F(L), g the model's bound on the
//! weighted mean deviation from the plateau beyond L
//! ([`AngularModel::bound_beyond`]) and tail_F(L) = Σ_{l>L}(2l+1)P_F(l).

use super::{Moments, Prediction};
use crate::domain::SphereDomain;
use crate::error::{Error, Param, Result};
use crate::integrand::sphere::SphereIntegrand;
use crate::spectrum::angular_model::AngularModel;
use std::f64::consts::PI;

/// The sum's factor c: 4π on S², π on H².
pub fn factor(domain: SphereDomain) -> f64 {
    match domain {
        SphereDomain::Sphere => 4.0 * PI,
        SphereDomain::Hemisphere => PI,
    }
}

/// Predicts Var(I_N) from a mean angular spectrum, summed to the model's
/// lmax, or to `lmax` for models known at every degree.
pub fn predict_sphere(
    model: &dyn AngularModel,
    f: &dyn SphereIntegrand,
    n: usize,
    lmax: usize,
) -> Result<Prediction> {
    if n == 0 {
        return Err(Error::param(Param::N, 0, "N must be at least 1"));
    }
    let l = model.max_l().unwrap_or(lmax);
    let pf = f.angular_power(l);
    let mut correction = 0.0;
    for (d, p) in pf.iter().enumerate().skip(1) {
        if *p != 0.0 {
            correction += (2 * d + 1) as f64 * model.one_minus(d) * p;
        }
    }
    let c = factor(f.domain()) / n as f64;
    let energy = f.spectral_energy();
    // Beyond L, P̆_S is taken at its plateau p̄: the rest of the correction is
    // (1 − p̄)·Σ_{l>L}(2l+1)P_F(l) = (1 − p̄)(E − Σ_{l≤L}(2l+1)P_F(l)).
    // w_l = (2l+1)P_F(l), the weights S–24 gives the spectrum.
    let weights: Vec<f64> = pf
        .iter()
        .enumerate()
        .map(|(d, p)| (2 * d + 1) as f64 * p)
        .collect();
    let partial: f64 = weights.iter().skip(1).sum();
    let rest = (energy - partial).max(0.0);
    let beyond = (1.0 - model.plateau()) * rest;
    let correction = correction + beyond;
    let variance = c * (energy - correction);
    // S–24 is linear in P̆_S: the mean of per-realization predictions, whose
    // spread gives the standard error of a measured-spectrum prediction.
    let each = model.realizations();
    let variance_se = (each.len() >= 2).then(|| {
        let mut m = Moments::default();
        for spec in each {
            let corr: f64 = pf
                .iter()
                .enumerate()
                .skip(1)
                .filter(|(_, p)| **p != 0.0)
                .map(|(d, p)| (2 * d + 1) as f64 * (1.0 - spec[d]) * p)
                .sum();
            m.push(c * (energy - corr - beyond));
        }
        m.mean_se()
    });
    let g = model.bound_beyond(&weights);
    // The tail Σ_{l>L}(2l+1)P_F(l): exactly E − partial (E is exact), up to
    // its rounding, or the integrand's own bound where that is smaller.
    let tail = f.tail_bound(l).min(rest + 1e-12 * energy.abs());
    let bound = if g == 0.0 { 0.0 } else { c * g * tail };
    Ok(Prediction {
        variance,
        max_freq: l as u64,
        truncation_bound: bound,
        bound_rigorous: model.bound_is_rigorous(),
        target_met: bound <= 1e-3 * variance.abs(),
        model: model.describe(),
        variance_se,
    })
}
