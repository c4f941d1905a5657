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
    /// A bound on the deviation beyond the model's lmax L, weighted as S–24
    /// weighs it: on |Σ_{l>L} w_l (P̆_S(l) − p̄)| / Σ_{l>L} w_l, p̄ the
    /// [`plateau`](Self::plateau), for the integrand's weights w_l =
    /// (2l+1)P_F(l), given for l = 0..=L (a measured model reads them over
    /// its upper band, an exact one ignores them).
    fn bound_beyond(&self, weights: &[f64]) -> f64;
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
    fn bound_beyond(&self, _weights: &[f64]) -> f64 {
        0.0
    }
    fn max_l(&self) -> Option<usize> {
        None
    }
    fn bound_is_rigorous(&self) -> bool {
        true
    }
}

/// The blocks the upper band (L/2, L] of a measured spectrum is cut into
/// for its truncation estimate ([`MeasuredAngular`]): each L/8 wide, about
/// √N at the degree L = 8⌈√N⌉ + 16 of a deterministic pattern, so that a
/// block holds a period of the pattern's spectral structure (its peaks
/// recur at multiples of ~√N) and several of the integrand's (a cap of
/// half-angle θ0 oscillates with period 2π/θ0 in l).
pub const TAIL_BLOCKS: usize = 4;

/// A measured P̆_S(l) up to its lmax L. Beyond L the prediction *assumes*
/// the spectrum flat at its plateau p̄, the mean of the measured values over
/// the upper half (L/2, L] (1 for white-like patterns, 2 for a folded
/// antipodally symmetric pattern such as HEALPix, whose points coincide in
/// pairs). The error of that assumption is Σ_{l>L} w_l (P̆_S − p̄), w_l =
/// (2l+1)P_F(l); it is estimated by assuming that beyond L the deviation,
/// averaged with the weights w over a block of L/8 degrees
/// ([`TAIL_BLOCKS`]), is no larger than in the worst of the four blocks of
/// (L/2, L]. A single degree's |P̆_S − p̄| (the estimate before issue 17)
/// counts a one-realization pattern's peaks as if they filled the tail and
/// exceeded the error that summing to 2048 shows by 70 to 1000 times; the block
/// mean exceeded it by 3 to 40 times in every case tried (tests/it/
/// sphere_truncation.rs). Either is an assumption, and the model says so
/// (`bound_is_rigorous` false).
pub struct MeasuredAngular {
    /// The measured spectrum.
    pub spectrum: AngularSpectrum,
    plateau: f64,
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
        MeasuredAngular { spectrum, plateau }
    }

    /// The largest |P̆_S(l) − p̄| over (L/2, L]: the bound where the weights
    /// vanish on every block.
    fn worst_degree(&self) -> f64 {
        let l = self.spectrum.lmax;
        let step = if self.spectrum.hemisphere { 2 } else { 1 };
        (l / 2 + 1..=l)
            .filter(|d| d % step == 0)
            .map(|d| (self.spectrum.power[d] - self.plateau).abs())
            .fold(0.0, f64::max)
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
    fn bound_beyond(&self, weights: &[f64]) -> f64 {
        let l = self.spectrum.lmax;
        let lo = l / 2 + 1;
        let len = l + 1 - lo;
        let mut worst: Option<f64> = None;
        for b in 0..TAIL_BLOCKS {
            let (start, end) = (lo + b * len / TAIL_BLOCKS, lo + (b + 1) * len / TAIL_BLOCKS);
            let (mut w, mut dev) = (0.0, 0.0);
            let start = start.min(weights.len());
            let end = end.min(weights.len()).max(start);
            for (wd, p) in weights[start..end]
                .iter()
                .zip(&self.spectrum.power[start..end])
            {
                w += wd;
                dev += wd * (p - self.plateau);
            }
            if w > 0.0 {
                worst = Some(worst.unwrap_or(0.0).max(dev.abs() / w));
            }
        }
        worst.unwrap_or_else(|| self.worst_degree())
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A spectrum flat at 1 to L = 40 but for a spike of height h at one
    /// degree of the upper band (21..=40, 20 degrees, blocks of 5).
    fn spiked(h: f64, at: usize) -> MeasuredAngular {
        let mut power = vec![1.0; 41];
        power[0] = 100.0;
        power[at] += h;
        MeasuredAngular::new(AngularSpectrum {
            lmax: 40,
            n: 100,
            realizations: 1,
            hemisphere: false,
            power,
            each: vec![],
        })
    }

    #[test]
    fn block_mean_of_a_spike_is_three_quarters_of_it_over_its_block() {
        // By hand: p̄ = 1 + h/20; the spike's block of 5 deviates by
        // h − 5h/20 = 3h/4 in all, 3h/20 on average; the other blocks by
        // −h/20. Unit weights: the bound is 3h/20.
        let (h, at) = (10.0, 33);
        let m = spiked(h, at);
        assert!((m.plateau() - 1.5).abs() < 1e-15);
        let g = m.bound_beyond(&[1.0; 41]);
        assert!((g - 3.0 * h / 20.0).abs() < 1e-13, "{g}");
        // Weights only on the spike's block, 2 on the spike: its weighted
        // mean deviation is (2(h − h/20) − 4h/20)/6 = (2·9.5 − 2)/6.
        let mut w = vec![0.0; 41];
        for x in &mut w[31..36] {
            *x = 1.0;
        }
        w[at] = 2.0;
        let g = m.bound_beyond(&w);
        assert!((g - 17.0 / 6.0).abs() < 1e-13, "{g}");
    }

    #[test]
    fn no_weight_in_the_upper_band_falls_back_to_the_worst_degree() {
        let m = spiked(10.0, 25);
        let g = m.bound_beyond(&[0.0; 41]);
        assert!((g - 9.5).abs() < 1e-13, "{g}");
        assert_eq!(WhiteAngular.bound_beyond(&[1.0; 41]), 0.0);
    }
}
