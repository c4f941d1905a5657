//! Mean angular spectra used by the S–24 prediction: white noise (exact) and measured.

use super::angular_mean::AngularSpectrum;

/// A mean angular spectrum P̆_S(l), written as G(l) = 1 − P̆_S(l) (the
/// [`Form::OneMinus`](super::Form::OneMinus) of the torus): S–24 is then
/// (µ/N)[Σ_{l≥1}(2l+1)P_F(l) − Σ_l (2l+1)G(l)P_F(l)], whose first sum is exact.
pub trait AngularModel: Send + Sync {
    /// What it is.
    fn describe(&self) -> String;
    /// G(l) = 1 − P̆_S(l), l ≥ 1.
    fn one_minus(&self, l: usize) -> f64;
    /// A bound on |G(l)| for l > lmax.
    fn bound_beyond(&self, lmax: usize) -> f64;
    /// The largest l at which G is known; None: all.
    fn max_l(&self) -> Option<usize>;
    /// False when the bound is an assumption (measured spectra).
    fn bound_is_rigorous(&self) -> bool;
    /// The per-realization spectra a measured model averages, if any.
    fn realizations(&self) -> &[Vec<f64>] {
        &[]
    }
    /// The value assumed for P̆_S(l) beyond max_l: 1 for white noise.
    fn plateau(&self) -> f64 {
        1.0
    }
}

/// White noise: P̆_S(l) = 1 for l ≥ 1 (on H²: at even l).
pub struct WhiteAngular;

impl AngularModel for WhiteAngular {
    fn describe(&self) -> String {
        "white noise, P_S(l) = 1".into()
    }
    fn one_minus(&self, _l: usize) -> f64 {
        0.0
    }
    fn bound_beyond(&self, _lmax: usize) -> f64 {
        0.0
    }
    fn max_l(&self) -> Option<usize> {
        None
    }
    fn bound_is_rigorous(&self) -> bool {
        true
    }
}

/// A measured P̆_S(l) up to its lmax L. Beyond L the prediction *assumes*
/// the spectrum flat at its plateau p̄, the mean of the measured values over
/// the upper half (L/2, L] (1 for white-like patterns, 2 for a folded
/// antipodally symmetric pattern such as HEALPix, whose points coincide in
/// pairs), and bounds the error by max |P̆_S − p̄| over that half; it says so
/// (`bound_is_rigorous` false).
pub struct MeasuredAngular {
    /// The measured spectrum.
    pub spectrum: AngularSpectrum,
    plateau: f64,
    tail: f64,
}

impl MeasuredAngular {
    /// Wraps a measured spectrum.
    pub fn new(spectrum: AngularSpectrum) -> Self {
        let l = spectrum.lmax;
        let step = if spectrum.hemisphere { 2 } else { 1 };
        let upper: Vec<f64> = (l / 2 + 1..=l)
            .filter(|d| d % step == 0)
            .map(|d| spectrum.power[d])
            .collect();
        let plateau = if upper.is_empty() {
            1.0
        } else {
            upper.iter().sum::<f64>() / upper.len() as f64
        };
        let tail = upper
            .iter()
            .map(|p| (p - plateau).abs())
            .fold(0.0, f64::max);
        MeasuredAngular {
            spectrum,
            plateau,
            tail,
        }
    }
}

impl AngularModel for MeasuredAngular {
    fn describe(&self) -> String {
        format!(
            "measured angular spectrum, {} realizations, lmax = {}",
            self.spectrum.realizations, self.spectrum.lmax
        )
    }
    fn one_minus(&self, l: usize) -> f64 {
        self.spectrum.power.get(l).map_or(0.0, |p| 1.0 - p)
    }
    fn bound_beyond(&self, _lmax: usize) -> f64 {
        self.tail
    }
    fn max_l(&self) -> Option<usize> {
        Some(self.spectrum.lmax)
    }
    fn bound_is_rigorous(&self) -> bool {
        false
    }
    fn realizations(&self) -> &[Vec<f64>] {
        &self.spectrum.each
    }
    fn plateau(&self) -> f64 {
        self.plateau
    }
}
