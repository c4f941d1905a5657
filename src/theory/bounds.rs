//! Profile bounds on a measured mean spectrum (Figs. 4 and 5), and the
//! paper's bound parameters.
//!
//! # Criterion
//! A bound is a profile of a given [`Family`] lying below (lower) or above
//! (upper) the measured mean spectrum at every measured frequency ν_j (the
//! radial bins j ≥ 1 on T², the degrees 1 ≤ l ≤ L on S²). Among those, the
//! fit takes the tightest: the one with the least area between bound and
//! spectrum on the figures' linear axes, i.e. the upper bound minimizing,
//! the lower bound maximizing, Σ_j P̆(ν_j; N).
//! - α given (the paper's way: fix the family and α): γ is the extreme
//!   ratio, γ_u = max_j m_j/s(t_j), γ_l = min_j m_j/s(t_j) over s(t_j) > 0.
//! - α free, upper bound: the constraints separate. A ramp is
//!   min(κ ν^b/N^{b/d}, γ) with κ = γ/α^b, which lies above m iff both pieces
//!   do: γ_u = max m_j, κ_u = max_j m_j N^{b/d}/ν_j^b, α_u = (γ_u/κ_u)^{1/b}.
//!   This bound is below every other upper bound of the family, pointwise.
//!   A step lies above m only where m = 0 below its edge: the edge is put at
//!   the first ν_j with m_j > 0, γ_u = max m_j.
//! - α free, lower bound: no pointwise-best bound exists; the area is
//!   maximized over α, exactly for the step (the edge at a measured
//!   frequency: γ = min of m beyond it), and for a ramp by a search over
//!   edges e ∈ [ν_min, ν_max] (every e ≤ ν_min gives the same area, as does
//!   every e ≥ ν_max): 2048 log-spaced edges, then golden section on the
//!   best bracket to a relative 1e-9 in e.
//!
//! A radial bin's value is the mean over its shell j ± 1/2, so a bound on
//! the bins bounds the radial mean spectrum, not every frequency of an
//! anisotropic spectrum (as in the paper).

use super::profile::{Space, SpectralProfile};
use crate::error::{Error, Param, Result};
use crate::spectrum::angular_mean::AngularSpectrum;
use crate::spectrum::radial::RadialBin;
use serde::Serialize;

/// The family of a bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Family {
    /// Constant profiles γ.
    Constant,
    /// Steps; α fixed when given, fitted when None.
    Step {
        /// The edge α in units of N^{1/d}.
        alpha: Option<f64>,
    },
    /// Ramps of degree b; α fixed when given, fitted when None (b = 2 is the
    /// quadratic profile on S²).
    Ramp {
        /// The degree.
        b: f64,
        /// The edge α in units of N^{1/d}.
        alpha: Option<f64>,
    },
}

/// A measured mean spectrum: (frequency, power) at positive frequencies.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct MeasuredProfile {
    /// Where it was measured.
    pub space: Space,
    /// The number of points N.
    pub n: f64,
    /// (ν_j, m_j): frequency (ρ on T^d, l on S²) and mean power, ν_j > 0.
    pub points: Vec<(f64, f64)>,
}

impl MeasuredProfile {
    /// From a radial mean on T^d (empty bins are skipped). Each bin is placed
    /// at the mean |ω| of its lattice frequencies (the rule of
    /// [`radial_mean`](crate::spectrum::radial::radial_mean): j − 1/2 ≤ |ω| <
    /// j + 1/2), not at its centre j: on T² bin 1 holds (±1, 0), (0, ±1) and
    /// (±1, ±1), mean |ω| = (1 + √2)/2 ≈ 1.207, and a ρ² spectrum averages
    /// 1.5 there, which at ρ = 1 would inflate an upper ramp by 1.5. From
    /// j = 4 on the two agree to a few percent (lattice fluctuations).
    pub fn from_radial(bins: &[RadialBin], n: usize, d: usize) -> Self {
        let k = bins.len();
        let mut sum = vec![0.0; k + 1];
        let mut count = vec![0usize; k + 1];
        let side = 2 * k + 1;
        let total = side.pow(d as u32);
        let mut omega = vec![0i64; d];
        for idx in 0..total {
            let mut rest = idx;
            for w in omega.iter_mut() {
                *w = (rest % side) as i64 - k as i64;
                rest /= side;
            }
            let r2: i64 = omega.iter().map(|w| w * w).sum();
            if r2 == 0 {
                continue;
            }
            let r = (r2 as f64).sqrt();
            let j = (r + 0.5).floor() as usize;
            if j <= k {
                sum[j] += r;
                count[j] += 1;
            }
        }
        MeasuredProfile {
            space: Space::Torus { d },
            n: n as f64,
            points: bins
                .iter()
                .enumerate()
                .filter(|(_, b)| b.count > 0)
                .map(|(i, b)| {
                    let j = i + 1;
                    let nu = if count[j] > 0 {
                        sum[j] / count[j] as f64
                    } else {
                        b.frequency
                    };
                    (nu, b.power)
                })
                .collect(),
        }
    }

    /// From a mean angular spectrum on S², degrees 1..=L (DC is N).
    pub fn from_angular(s: &AngularSpectrum) -> Result<Self> {
        if s.hemisphere {
            return Err(Error::param(
                Param::Spectrum,
                "hemisphere",
                "a spectrum on S² (H² spectra vanish at odd l)",
            ));
        }
        Ok(MeasuredProfile {
            space: Space::Sphere,
            n: s.n as f64,
            points: s
                .power
                .iter()
                .enumerate()
                .skip(1)
                .map(|(l, &p)| (l as f64, p))
                .collect(),
        })
    }

    /// The frequency unit N^{1/d}.
    fn unit(&self) -> f64 {
        self.space.frequency_unit(self.n)
    }
}

/// A lower and an upper bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bounds {
    /// Below the spectrum.
    pub lower: SpectralProfile,
    /// Above the spectrum.
    pub upper: SpectralProfile,
}

/// Fits the tightest lower and upper bounds of `family` to `measured` (see
/// the module doc for the criterion).
pub fn fit_bounds(family: Family, measured: &MeasuredProfile) -> Result<Bounds> {
    let pts = &measured.points;
    if pts.is_empty() {
        return Err(Error::param(
            Param::Spectrum,
            "(empty)",
            "at least one frequency",
        ));
    }
    if let Some(&(nu, m)) = pts
        .iter()
        .find(|(nu, m)| !(nu.is_finite() && *nu > 0.0 && m.is_finite() && *m >= 0.0))
    {
        return Err(Error::param(
            Param::SpectrumPoint,
            format!("({nu}, {m})"),
            "positive finite frequency and finite power >= 0",
        ));
    }
    let unit = measured.unit();
    let max_m = pts.iter().map(|p| p.1).fold(0.0, f64::max);
    let min_m = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    match family {
        Family::Constant => Ok(Bounds {
            lower: SpectralProfile::constant(min_m),
            upper: SpectralProfile::constant(max_m),
        }),
        Family::Step { alpha: Some(alpha) }
        | Family::Ramp {
            alpha: Some(alpha), ..
        } => {
            let shape = match family {
                Family::Ramp { b, .. } => SpectralProfile::ramp(alpha, 1.0, b),
                _ => SpectralProfile::step(alpha, 1.0),
            };
            let (lo, hi) = extreme_ratios(&shape, measured);
            let Some(hi) = hi else {
                return Err(Error::param(
                    Param::BoundFamily,
                    format!("{family:?}"),
                    "a family that can lie above the spectrum (a step cannot where the spectrum is positive below its edge)",
                ));
            };
            // The lower profile reaches γ beyond α, maybe beyond the measured
            // frequencies, where the spectrum stays near its measured tail
            // (→ 1): γ may not exceed the tail's least value, or the
            // variance lower bound, which sums all frequencies, would rise
            // above the variance (BNOT's α = 3.5 fitted γ = 10 against a
            // tail of 0.4–1 measured to 2√N).
            let nu_max = pts.iter().map(|p| p.0).fold(0.0, f64::max);
            let tail = pts
                .iter()
                .filter(|p| p.0 >= 0.75 * nu_max)
                .map(|p| p.1)
                .fold(f64::INFINITY, f64::min);
            Ok(Bounds {
                lower: shape.with_gamma(lo.min(tail)),
                upper: shape.with_gamma(hi),
            })
        }
        Family::Step { alpha: None } => {
            let first_positive = pts
                .iter()
                .map(|p| p.0)
                .zip(pts.iter().map(|p| p.1))
                .filter(|(_, m)| *m > 0.0)
                .map(|(nu, _)| nu)
                .fold(f64::INFINITY, f64::min);
            let upper = if first_positive.is_finite() {
                SpectralProfile::step(first_positive / unit, max_m)
            } else {
                SpectralProfile::constant(0.0)
            };
            // Lower: the edge at a measured frequency, γ = min of m beyond.
            let mut best: Option<(f64, SpectralProfile)> = None;
            for &(e, _) in pts {
                let beyond: Vec<f64> = pts.iter().filter(|p| p.0 >= e).map(|p| p.1).collect();
                let g = beyond.iter().copied().fold(f64::INFINITY, f64::min);
                let area = g * beyond.len() as f64;
                if best.is_none_or(|(a, _)| area > a) {
                    best = Some((area, SpectralProfile::step(e / unit, g)));
                }
            }
            Ok(Bounds {
                lower: best.unwrap().1,
                upper,
            })
        }
        Family::Ramp { b, alpha: None } => {
            let kappa = pts
                .iter()
                .map(|&(nu, m)| m / (nu / unit).powf(b))
                .fold(0.0, f64::max);
            let upper = if kappa > 0.0 && max_m > 0.0 {
                SpectralProfile::ramp((max_m / kappa).powf(1.0 / b), max_m, b)
            } else {
                SpectralProfile::constant(0.0)
            };
            Ok(Bounds {
                lower: fit_ramp_lower(b, measured),
                upper,
            })
        }
    }
}

/// (min, max) of m_j/s(t_j) over the points where the unit shape s > 0; max
/// is None when some m_j > 0 has s(t_j) = 0 (no upper bound in the family).
fn extreme_ratios(shape: &SpectralProfile, m: &MeasuredProfile) -> (f64, Option<f64>) {
    let (mut lo, mut hi) = (f64::INFINITY, Some(0.0f64));
    for &(nu, p) in &m.points {
        let s = shape.eval(nu, m.n, m.space);
        if s > 0.0 {
            lo = lo.min(p / s);
            hi = hi.map(|h| h.max(p / s));
        } else if p > 0.0 {
            hi = None;
        }
    }
    (if lo.is_finite() { lo } else { 0.0 }, hi)
}

/// The lower ramp of degree b maximizing Σ_j P̆(ν_j) (module doc).
fn fit_ramp_lower(b: f64, m: &MeasuredProfile) -> SpectralProfile {
    let unit = m.unit();
    let nu_min = m.points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let nu_max = m.points.iter().map(|p| p.0).fold(0.0, f64::max);
    let candidate = |e: f64| {
        let shape = SpectralProfile::ramp(e / unit, 1.0, b);
        let (g, _) = extreme_ratios(&shape, m);
        let area: f64 = m.points.iter().map(|p| shape.eval(p.0, m.n, m.space)).sum();
        (g * area, shape.with_gamma(g))
    };
    if nu_max <= nu_min {
        return candidate(nu_min).1;
    }
    const GRID: usize = 2048;
    let (l0, l1) = (nu_min.ln(), nu_max.ln());
    let at = |i: usize| (l0 + (l1 - l0) * i as f64 / (GRID - 1) as f64).exp();
    let mut best_i = 0;
    let mut best_area = f64::NEG_INFINITY;
    for i in 0..GRID {
        let (a, _) = candidate(at(i));
        if a > best_area {
            best_area = a;
            best_i = i;
        }
    }
    // Golden section on ln e over the bracket around the best grid point.
    let (mut lo, mut hi) = (
        at(best_i.saturating_sub(1)).ln(),
        at((best_i + 1).min(GRID - 1)).ln(),
    );
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let f = |x: f64| candidate(x.exp()).0;
    let (mut x1, mut x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > 1e-9 {
        if f1 >= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - phi * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + phi * (hi - lo);
            f2 = f(x2);
        }
    }
    let (a_gs, p_gs) = candidate(((lo + hi) / 2.0).exp());
    let (a_grid, p_grid) = candidate(at(best_i));
    if a_gs >= a_grid { p_gs } else { p_grid }
}

/// The bounds the paper gives in the captions of Figs. 4 and 5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperBounds {
    /// The figure panel, e.g. "4(a)".
    pub panel: &'static str,
    /// The lower bound (γl, αl, bl).
    pub lower: SpectralProfile,
    /// The upper bound (γu, αu, bu).
    pub upper: SpectralProfile,
    /// True for Fig. 4(m): the step sampler is compared with its target
    /// profile, not bounded (lower = upper = the step).
    pub approximation: bool,
}

impl PaperBounds {
    /// The bounds of a panel (not an approximation).
    pub fn new(panel: &'static str, lower: SpectralProfile, upper: SpectralProfile) -> Self {
        PaperBounds {
            panel,
            lower,
            upper,
            approximation: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measured(space: Space, n: f64, f: impl Fn(f64) -> f64, nus: &[f64]) -> MeasuredProfile {
        MeasuredProfile {
            space,
            n,
            points: nus.iter().map(|&nu| (nu, f(nu))).collect(),
        }
    }

    fn lies(p: &SpectralProfile, m: &MeasuredProfile, below: bool) -> bool {
        m.points.iter().all(|&(nu, v)| {
            let b = p.eval(nu, m.n, m.space);
            if below {
                b <= v * (1.0 + 1e-12)
            } else {
                b >= v * (1.0 - 1e-12)
            }
        })
    }

    #[test]
    fn recovers_a_profile_sampled_exactly() {
        // Oracle: a spectrum that *is* a profile; both bounds must return it.
        let space = Space::Torus { d: 2 };
        let n = 256.0;
        let nus: Vec<f64> = (1..=48).map(f64::from).collect();
        let truth = SpectralProfile::ramp(0.7, 1.2, 2.0);
        let m = measured(space, n, |nu| truth.eval(nu, n, space), &nus);
        let fit = fit_bounds(
            Family::Ramp {
                b: 2.0,
                alpha: None,
            },
            &m,
        )
        .unwrap();
        for p in [fit.lower, fit.upper] {
            let SpectralProfile::Ramp { alpha, gamma, .. } = p else {
                panic!("{p:?}")
            };
            assert!(
                (alpha - 0.7).abs() < 1e-6 && (gamma - 1.2).abs() < 1e-9,
                "{p:?}"
            );
        }
        let fixed = fit_bounds(
            Family::Ramp {
                b: 2.0,
                alpha: Some(0.7),
            },
            &m,
        )
        .unwrap();
        assert!((fixed.lower.gamma() - 1.2).abs() < 1e-12);
        assert!((fixed.upper.gamma() - 1.2).abs() < 1e-12);
        let step = SpectralProfile::step(0.5, 0.9);
        let m = measured(space, n, |nu| step.eval(nu, n, space), &nus);
        let fit = fit_bounds(Family::Step { alpha: None }, &m).unwrap();
        assert_eq!(fit.lower, fit.upper);
        assert_eq!(fit.lower, SpectralProfile::step(0.5, 0.9));
    }

    #[test]
    fn bounds_lie_on_their_side_and_touch() {
        // A jittered-like spectrum with ripples on S²: each bound lies on its
        // side at every point and touches at one at least (else a tighter γ
        // would exist); the free-α lower bound has at least the area of the
        // fixed-α one, and the free-α upper bound lies below the fixed one.
        let n: f64 = 768.0;
        let nus: Vec<f64> = (1..=90).map(f64::from).collect();
        let f = |l: f64| {
            let x = l / n.sqrt();
            (1.0 - (-x * x).exp()) * (1.0 + 0.15 * (7.0 * x).sin())
        };
        let m = measured(Space::Sphere, n, f, &nus);
        for fam in [
            Family::Constant,
            Family::Ramp {
                b: 2.0,
                alpha: None,
            },
            Family::Ramp {
                b: 2.0,
                alpha: Some(0.6f64.sqrt()),
            },
            Family::Ramp {
                b: 4.0,
                alpha: None,
            },
            Family::Step { alpha: None },
            Family::Step { alpha: Some(0.5) },
        ] {
            let fit = match fit_bounds(fam, &m) {
                Ok(f) => f,
                Err(_) => {
                    assert!(matches!(fam, Family::Step { alpha: Some(_) }));
                    continue;
                }
            };
            assert!(lies(&fit.lower, &m, true), "{fam:?} lower {:?}", fit.lower);
            assert!(lies(&fit.upper, &m, false), "{fam:?} upper {:?}", fit.upper);
            let touches = |p: &SpectralProfile| {
                m.points
                    .iter()
                    .any(|&(nu, v)| (p.eval(nu, m.n, m.space) / v - 1.0).abs() < 1e-9)
            };
            assert!(touches(&fit.lower), "{fam:?}");
            if !matches!(fam, Family::Step { .. }) {
                assert!(touches(&fit.upper), "{fam:?}");
            }
        }
        let area = |p: &SpectralProfile| -> f64 {
            m.points.iter().map(|q| p.eval(q.0, m.n, m.space)).sum()
        };
        let free = fit_bounds(
            Family::Ramp {
                b: 2.0,
                alpha: None,
            },
            &m,
        )
        .unwrap();
        let fixed = fit_bounds(
            Family::Ramp {
                b: 2.0,
                alpha: Some(0.6f64.sqrt()),
            },
            &m,
        )
        .unwrap();
        assert!(area(&free.lower) >= area(&fixed.lower) * (1.0 - 1e-12));
        for &(nu, _) in &m.points {
            assert!(
                free.upper.eval(nu, n, Space::Sphere)
                    <= fixed.upper.eval(nu, n, Space::Sphere) * (1.0 + 1e-12)
            );
        }
    }

    #[test]
    fn free_lower_ramp_beats_a_brute_force_search() {
        // Oracle: a second algorithm, 20000 uniformly spaced edges.
        let n = 1024.0;
        let space = Space::Torus { d: 2 };
        let nus: Vec<f64> = (1..=96).map(f64::from).collect();
        let f = |nu: f64| {
            let x = nu / 32.0;
            1.0 - (1.0 + 0.3 * x.cos()) * (-1.5 * x * x).exp() / 1.3
        };
        let m = measured(space, n, f, &nus);
        let fit = fit_bounds(
            Family::Ramp {
                b: 2.0,
                alpha: None,
            },
            &m,
        )
        .unwrap();
        let area =
            |p: &SpectralProfile| -> f64 { m.points.iter().map(|q| p.eval(q.0, n, space)).sum() };
        let mut brute = 0.0f64;
        for i in 1..=20000 {
            let e = 96.0 * i as f64 / 20000.0;
            let shape = SpectralProfile::ramp(e / 32.0, 1.0, 2.0);
            let (g, _) = extreme_ratios(&shape, &m);
            brute = brute.max(area(&shape.with_gamma(g)));
        }
        assert!(
            area(&fit.lower) >= brute * (1.0 - 1e-9),
            "{} < {brute}",
            area(&fit.lower)
        );
    }

    #[test]
    fn radial_bins_sit_at_their_mean_radius() {
        // Oracle: bin 1 on T² by hand, (4·1 + 4·√2)/8; and bin counts agree
        // with radial_mean's.
        use crate::spectrum::{SpectrumGrid, radial::radial_mean};
        let mut g = SpectrumGrid::zeros(2, 6, 36);
        g.power.iter_mut().for_each(|p| *p = 1.0);
        let bins = radial_mean(&g);
        let m = MeasuredProfile::from_radial(&bins, 36, 2);
        assert!((m.points[0].0 - (1.0 + 2f64.sqrt()) / 2.0).abs() < 1e-15);
        assert_eq!(m.points.len(), 6);
        for (p, b) in m.points.iter().zip(&bins) {
            assert!((p.0 - b.frequency).abs() < 0.21, "{p:?} vs {b:?}");
        }
        for p in &m.points[3..] {
            assert!((p.0 / p.0.round() - 1.0).abs() < 0.03, "{p:?}");
        }
    }

    #[test]
    fn a_lower_ramp_with_a_large_alpha_stays_below_the_tail() {
        // A flat spectrum P = 1 measured to ν = 2√N, Fig. 4(j)'s lower family
        // (b = 4, α = 3.5): the shape (ν/(α√N))⁴ alone would allow
        // γ = 1/(2/3.5)⁴ ≈ 9.4, a profile that reaches 9.4 beyond the
        // measured ν. Capped at the measured tail's least value, γ = 1, and
        // the profile is ≤ P at every ν, measured or not (P = 1 there too).
        let n = 1024.0;
        let nus: Vec<f64> = (1..=64).map(|k| k as f64).collect();
        let m = measured(Space::Torus { d: 2 }, n, |_| 1.0, &nus);
        let b = fit_bounds(
            Family::Ramp {
                b: 4.0,
                alpha: Some(3.5),
            },
            &m,
        )
        .unwrap();
        assert!((b.lower.gamma() - 1.0).abs() < 1e-12, "{:?}", b.lower);
        for nu in [1.0, 64.0, 200.0, 1e4] {
            assert!(b.lower.eval(nu, n, m.space) <= 1.0 + 1e-12);
        }
    }
}
