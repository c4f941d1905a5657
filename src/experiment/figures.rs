//! The paper's Figs. 4, 5 and 6 from mcvar's studies: per sampler, its mean
//! spectrum | its variance on the first integrand | on the second (Figs. 4
//! and 5), and every sampler on each integrand (Fig. 6), with the crossing
//! points §8 reports. Each panel row is an SVG with its CSV (see
//! [`crate::plot`]).

use super::Study;
use super::study::{Recipe, build_sampler, sphere_lmax};
use crate::error::Result;
use crate::plot::{Chart, Series, Style};
use crate::sampler::sphere::sphere_sampler;
use crate::spectrum::angular::AngularEstimator;
use crate::spectrum::angular_mean::mean_angular_spectrum;
use crate::spectrum::estimator::Estimator;
use crate::spectrum::mean::mean_periodogram_est;
use crate::spectrum::radial::radial_mean;
use crate::theory::bounds::MeasuredProfile as Measured;
use serde::Serialize;

/// A measured mean spectrum for a figure: the theory's [`Measured`] (for
/// the bounds) and how it was made.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct SpectrumPanel {
    /// The sampler's spec.
    pub sampler: String,
    /// Realizations averaged.
    pub realizations: usize,
    /// Frequencies (ρ on T², l on S²) and mean powers, DC excluded.
    pub measured: Measured,
}

impl SpectrumPanel {
    /// (frequency/√N, power): the figures' axis.
    pub fn points(&self) -> Vec<(f64, f64)> {
        let sq = self.measured.n.sqrt();
        self.measured
            .points
            .iter()
            .map(|&(f, p)| (f / sq, p))
            .collect()
    }
}

/// The N and realizations of Figs. 4 and 5's measured spectra and of
/// Fig. 4's pair correlations. The quick run's ([`FigureScale::quick`]):
/// N = 1024 on T² and 768 on S², from the realizations of the recipe's
/// predictions. The full run's ([`FigureScale::paper`]): the paper's
/// N = 16384 on T² and 4096 on S² (§6, Figs. 4 and 5), from its 1000
/// realizations, the optimizing samplers from fewer: their sets cost
/// seconds each at these N, and the paper ran 200 to 1000 for its slowest.
/// A sampler that cannot make N (HEALPix at 4096) is drawn at the largest
/// of the recipe's N below it that it makes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FigureScale {
    /// The N of the panels.
    pub n: usize,
    /// Realizations of each spectrum; None: the recipe's `spectrum_realizations`.
    pub realizations: Option<usize>,
    /// The same for the optimizing samplers; None: their schedule's.
    pub slow_realizations: Option<usize>,
    /// The most sets a pair correlation averages (its cost is N² per set at
    /// small radii); None: every realization of the spectrum.
    pub pcf_sets: Option<usize>,
    /// The torus periodograms' estimator: the exact kernel in the quick
    /// run; at the paper's N = 16384 and K = 256 the NUFFT at ε = 1e-12
    /// (|S̃ − S| ≤ 1e-12·N, [`crate::spectrum::nufft`]), 0.4 s a
    /// realization for the exact kernel against a few ms.
    #[serde(skip)]
    pub estimator: Estimator,
    /// The sphere spectra's estimator: `auto` in the quick run (exact at
    /// its N); at the paper's N = 4096, L = 272, the fast one at ε = 1e-12
    /// (0.17 s a realization for the direct sum against about 15 ms).
    #[serde(skip)]
    pub angular: AngularEstimator,
}

impl FigureScale {
    /// The quick run's scale on a domain: N, and the recipe's realizations.
    pub fn quick(n: usize) -> Self {
        FigureScale {
            n,
            realizations: None,
            slow_realizations: None,
            pcf_sets: None,
            estimator: Estimator::Exact,
            angular: AngularEstimator::Auto,
        }
    }

    /// The paper's scale on T² (N = 16384) or S² (N = 4096): 1000
    /// realizations, `slow` for the optimizing samplers, pair
    /// correlations from 32 sets (at N = 16384 that is 5·10^5 points; g's
    /// standard error is below 1% at every bin, tests/it/pcf.rs's rule).
    pub fn paper(n: usize, slow: usize) -> Self {
        FigureScale {
            n,
            realizations: Some(1000),
            slow_realizations: Some(slow),
            pcf_sets: Some(32),
            estimator: Estimator::Auto {
                tolerance: crate::spectrum::nufft::MIN_TOLERANCE,
            },
            angular: AngularEstimator::Fast {
                tolerance: crate::spectrum::angular_fast::FAST_TOLERANCE,
            },
        }
    }

    /// The recipe of a paper sampler's panels: `recipe` (already the
    /// sampler's schedule, [`Recipe::for_sampler`]) with this scale's
    /// realizations.
    pub fn recipe(&self, recipe: &Recipe, slow: bool) -> Recipe {
        let m = if slow {
            self.slow_realizations
        } else {
            self.realizations
        };
        Recipe {
            spectrum_realizations: m.unwrap_or(recipe.spectrum_realizations),
            ..recipe.clone()
        }
    }

    /// The recipe of a pair correlation panel: `recipe` with at most
    /// `pcf_sets` realizations.
    pub fn pcf_recipe(&self, recipe: &Recipe) -> Recipe {
        Recipe {
            spectrum_realizations: self.pcf_sets.map_or(recipe.spectrum_realizations, |c| {
                recipe.spectrum_realizations.min(c)
            }),
            ..recipe.clone()
        }
    }
}

/// A figure's value kept as a cell of the run's store, when it has one
/// (`reproduce` keeps one; [`super::cells`]), so that an interrupted run
/// or a merge of shards does not compute it again.
fn kept<T: Serialize + serde::de::DeserializeOwned + Clone>(
    recipe: &Recipe,
    key: String,
    make: impl FnOnce() -> Result<T>,
) -> Result<T> {
    match &recipe.cells {
        Some(store) => store.value(&key, make),
        None => make(),
    }
}

/// The key of a figure's cell: what it is, the sampler's spec and content
/// digest, N, the realizations and their seed, then what else it depends on.
fn figure_key(
    what: &str,
    (spec, digest): (String, Option<u64>),
    (n, m, seed): (usize, usize, u64),
    rest: String,
) -> String {
    format!(
        "figure {what} | {spec} | digest={digest:?} | N={n} | realizations={m} | spectrum_seed={seed} | {rest}"
    )
}

/// ` | estimator` in a key, nothing for the default one (the keys from
/// before there was a choice).
fn estimator_tag<E: std::fmt::Debug + PartialEq>(e: E, default: E) -> String {
    if e == default {
        String::new()
    } else {
        format!(" | {e:?}")
    }
}

/// The radial mean spectrum of a torus sampler at N (K = 2√N, at least
/// 16), from the realizations the recipe's predictions use (so the
/// optimizing samplers' sets come from the cache), by the exact kernel.
/// Kept as a cell.
pub fn torus_profile(name: &str, n: usize, recipe: &Recipe) -> Result<SpectrumPanel> {
    torus_profile_by(name, n, recipe, Estimator::Exact)
}

/// [`torus_profile`] by the given periodogram estimator.
pub fn torus_profile_by(
    name: &str,
    n: usize,
    recipe: &Recipe,
    estimator: Estimator,
) -> Result<SpectrumPanel> {
    let s = build_sampler(name, recipe.dim, recipe.shift)?;
    let k = (2.0 * (n as f64).sqrt()).ceil().max(16.0) as u64;
    let m = recipe.spectrum_realizations.max(1);
    let key = figure_key(
        "spectrum",
        (s.spec(), s.content_digest(n)?),
        (n, m, recipe.spectrum_seed),
        format!("K={k}{}", estimator_tag(estimator, Estimator::Exact)),
    );
    kept(recipe, key, || {
        let grid = mean_periodogram_est(s.as_ref(), n, m, recipe.spectrum_seed, k, estimator)?;
        Ok(SpectrumPanel {
            sampler: s.spec(),
            realizations: m,
            measured: Measured::from_radial(&radial_mean(&grid), n, recipe.dim),
        })
    })
}

/// The pair correlation panel of a torus sampler at N (Fig. 4's PCF
/// column, as psa and the blue-noise literature draw it beside the
/// spectrum): g(r) against r√N (distances in mean spacings, 0 to 3) from
/// the realizations of [`torus_profile`], by the Gaussian kernel of
/// bandwidth ℓ/8 (Öztireli & Gross 2012; [`crate::spatial::pcf`]), with
/// white noise's g ≡ 1 as a dashed guide. `title` names the sampler.
pub fn torus_pcf_panel(spec: &str, title: &str, n: usize, recipe: &Recipe) -> Result<Chart> {
    use crate::spatial::pcf::{PcfDomain, PcfKernel, PcfPlan, mean_spacing, pcf_of};
    use crate::spectrum::mean::TorusPoints;
    let s = build_sampler(spec, recipe.dim, recipe.shift)?;
    let m = recipe.spectrum_realizations.max(1);
    let spacing = mean_spacing(PcfDomain::Torus, n);
    let plan = PcfPlan {
        domain: PcfDomain::Torus,
        kernel: PcfKernel::Gaussian {
            bandwidth: spacing / 8.0,
        },
        rmax: 3.0 * spacing,
        bins: 120,
    };
    let key = format!(
        "figure pcf | {} | digest={:?} | N={n} | sets={m} | spectrum_seed={} | {plan:?}",
        s.spec(),
        s.content_digest(n)?,
        recipe.spectrum_seed
    );
    let points: Vec<(f64, f64)> = kept(recipe, key, || {
        let sets = TorusPoints::realizations(s.as_ref(), n, recipe.spectrum_seed, m)?;
        let pcf = pcf_of(&sets, &plan)?;
        Ok(pcf.r.iter().map(|r| r / spacing).zip(pcf.g).collect())
    })?;
    let ends = vec![(0.0, 1.0), (3.0, 1.0)];
    Ok(Chart {
        title: format!("{title}: pair correlation, N = {n}, {m} sets"),
        x_label: "r·√N (mean spacings)".into(),
        y_label: "g(r), Gaussian kernel h = 1/(8√N)".into(),
        series: vec![
            Series {
                name: s.spec(),
                points,
                style: Style::Line,
                accent: None,
            },
            Series {
                name: "white noise: g = 1".into(),
                points: ends,
                style: Style::Dashed,
                accent: None,
            },
        ],
    })
}

/// The mean angular spectrum of a sphere sampler at N, l = 1..lmax, by the
/// cheapest estimator ([`AngularEstimator::Auto`]). Kept as a cell.
pub fn sphere_profile(name: &str, n: usize, recipe: &Recipe) -> Result<SpectrumPanel> {
    sphere_profile_by(name, n, recipe, AngularEstimator::Auto)
}

/// [`sphere_profile`] by the given estimator.
pub fn sphere_profile_by(
    name: &str,
    n: usize,
    recipe: &Recipe,
    estimator: AngularEstimator,
) -> Result<SpectrumPanel> {
    let s = sphere_sampler(name, recipe.rotate, false)?;
    let lmax = sphere_lmax(recipe, n, s.deterministic_spectrum());
    let m = if s.deterministic_spectrum() {
        1
    } else {
        recipe.spectrum_realizations.max(1)
    };
    let key = figure_key(
        "angular spectrum",
        (s.spec(), s.content_digest(n)?),
        (n, m, recipe.spectrum_seed),
        format!(
            "lmax={lmax}{}",
            estimator_tag(estimator, AngularEstimator::Auto)
        ),
    );
    kept(recipe, key, || {
        let a = mean_angular_spectrum(s.as_ref(), n, m, recipe.spectrum_seed, lmax, estimator)?;
        Ok(SpectrumPanel {
            sampler: s.spec(),
            realizations: m,
            measured: Measured::from_angular(&a)?,
        })
    })
}

/// (N, variance) of a study, leaving out rows whose variance is rounding noise.
pub fn variance_points(s: &Study) -> Vec<(f64, f64)> {
    s.rows
        .iter()
        .filter(|r| !r.measured.resolution_limited)
        .map(|r| (r.measured.n as f64, r.measured.variance))
        .collect()
}

/// A panel row of Figs. 4 and 5: the spectrum, then the variance on each
/// integrand; `extra` adds series (bounds) to each chart, by index.
pub fn sampler_row(
    profile: &SpectrumPanel,
    studies: &[&Study],
    mut extra: impl FnMut(usize) -> Vec<Series>,
) -> Vec<Chart> {
    let axis = if profile.sampler.contains("rotate") {
        "l / sqrt(N)"
    } else {
        "frequency / sqrt(N)"
    };
    let mut charts = vec![Chart {
        title: format!("{} spectrum, N = {}", profile.sampler, profile.measured.n),
        x_label: axis.into(),
        y_label: "mean power".into(),
        series: {
            let mut v = vec![Series {
                name: format!("measured ({} realizations)", profile.realizations),
                points: profile.points(),
                style: Style::Line,
                accent: None,
            }];
            v.extend(extra(0));
            v
        },
    }];
    for (k, s) in studies.iter().enumerate() {
        let mut series = vec![Series {
            name: "measured variance".into(),
            points: variance_points(s),
            style: Style::LineMarkers,
            accent: None,
        }];
        series.extend(extra(k + 1));
        charts.push(Chart {
            title: format!("{} on {}", s.sampler, s.integrand),
            x_label: "N".into(),
            y_label: "variance".into(),
            series,
        });
    }
    charts
}

/// White noise, the reference the charts dash (the registered one; white
/// noise added by `--with` is drawn as the other added samplers are).
fn is_white(s: &Study) -> bool {
    use crate::sampler::{sphere, torus};
    s.added.is_none()
        && (s.sampler_name == torus::white::DESCRIPTOR.name
            || s.sampler_name == sphere::white::DESCRIPTOR.name)
}

/// A study's legend entry: its sampler's spec, or for a sampler added by
/// `reproduce --with` its label (the spec as given, shortened).
pub fn legend(s: &Study) -> String {
    s.added
        .as_ref()
        .map_or_else(|| s.sampler.clone(), |a| a.label.clone())
}

/// Fig. 6: every sampler's variance on one integrand, white noise dashed.
pub fn comparison_chart(title: &str, studies: &[&Study]) -> Chart {
    Chart {
        title: title.to_string(),
        x_label: "N".into(),
        y_label: "variance".into(),
        series: studies
            .iter()
            .map(|s| Series {
                name: legend(s),
                points: variance_points(s),
                style: if is_white(s) {
                    Style::Dashed
                } else {
                    Style::LineMarkers
                },
                accent: s.added.as_ref().map(|a| a.index),
            })
            .collect(),
    }
}

/// [`comparison_chart`] with each study's trusted predictions (truncation
/// bound at most 10% of the prediction) as a dashed line beside its
/// measured markers.
pub fn comparison_chart_with_predictions(title: &str, studies: &[&Study]) -> Chart {
    let mut chart = comparison_chart(title, studies);
    for s in studies {
        let points: Vec<(f64, f64)> = s
            .rows
            .iter()
            .filter(|r| !r.measured.resolution_limited)
            .filter_map(|r| {
                let p = r.prediction.as_ref()?;
                p.trusted().then_some((r.measured.n as f64, p.variance))
            })
            .collect();
        if !points.is_empty() {
            chart.series.push(Series {
                name: format!("{} (prediction)", legend(s)),
                points,
                style: Style::Dashed,
                accent: None,
            });
        }
    }
    chart
}

/// Where the variance of `a` falls below that of `b` for good: the N,
/// log-log interpolated between the two measured N that bracket the last
/// sign change of log(var_a/var_b), or None if `a` is never below (or always
/// below, from the first common N).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Crossing {
    /// `a` is below `b` from this N on.
    At(f64),
    /// `a` is below `b` at every common N.
    Always,
    /// `a` is not below `b` at the largest common N.
    Never,
}

/// The crossing of two studies on the same integrand (see [`Crossing`]).
pub fn crossing(a: &Study, b: &Study) -> Crossing {
    let pa = variance_points(a);
    let pb = variance_points(b);
    let common: Vec<(f64, f64)> = pa
        .iter()
        .filter_map(|&(n, va)| {
            pb.iter()
                .find(|&&(m, _)| m == n)
                .map(|&(_, vb)| (n, (va / vb).ln()))
        })
        .collect();
    match common.last() {
        None => Crossing::Never,
        Some(&(_, d)) if d >= 0.0 => Crossing::Never,
        _ => match common.iter().rposition(|&(_, d)| d >= 0.0) {
            None => Crossing::Always,
            Some(i) => {
                let ((n0, d0), (n1, d1)) = (common[i], common[i + 1]);
                let t = d0 / (d0 - d1);
                Crossing::At((n0.ln() + t * (n1.ln() - n0.ln())).exp())
            }
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::Row;
    use crate::variance::Measurement;

    fn study(name: &str, var: &[(usize, f64)]) -> Study {
        Study {
            domain: crate::domain::Domain::Torus,
            sampler_name: "test",
            integrand_name: "f",
            concentration: None,
            tabulated: false,
            sampler: name.into(),
            integrand: "f".into(),
            homogeneous: true,
            exact_integral: 0.0,
            rows: var
                .iter()
                .map(|&(n, v)| {
                    Row::new(
                        Measurement {
                            n,
                            trials: 10,
                            mean: 0.0,
                            bias: 0.0,
                            bias_se: 0.0,
                            variance: v,
                            variance_se: 0.0,
                            resolution_limited: false,
                        },
                        None,
                    )
                })
                .collect(),
            slope: None,
            predicted_slope: None,
            theory: None,
            recipe: Recipe::default(),
            added: None,
        }
    }

    #[test]
    fn crossings_interpolate_log_log() {
        // a ∝ N^-2 from 1 at N = 1; b ∝ N^-1 from 0.01: equal at N = 100.
        let a = study(
            "a",
            &[
                (16, 16f64.powi(-2)),
                (64, 64f64.powi(-2)),
                (256, 256f64.powi(-2)),
                (1024, 1024f64.powi(-2)),
            ],
        );
        let b = study(
            "b",
            &[
                (16, 0.01 / 16.0),
                (64, 0.01 / 64.0),
                (256, 0.01 / 256.0),
                (1024, 0.01 / 1024.0),
            ],
        );
        match crossing(&a, &b) {
            Crossing::At(n) => assert!((n - 100.0).abs() < 1e-9, "{n}"),
            c => panic!("{c:?}"),
        }
        assert_eq!(crossing(&b, &a), Crossing::Never);
        assert_eq!(crossing(&a, &a), Crossing::Never);
        let c = study("c", &[(16, 1e-9), (64, 1e-10)]);
        assert_eq!(crossing(&c, &b), Crossing::Always);
    }
}

/// One curve of Fig. 2: a profile's variance for a model integrand over N,
/// with its slope at the largest N beside §7's rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TheoryCurve {
    /// The profile, e.g. "ramp b=2".
    pub profile: String,
    /// "T2" or "S2".
    pub space: String,
    /// "best" or "worst".
    pub case: String,
    /// (N, variance).
    pub points: Vec<(f64, f64)>,
    /// The secant slope over the last decade of N.
    pub slope: Option<f64>,
    /// §7's asymptotic rate (None: exactly 0 beyond a finite N, or none).
    pub rate: Option<f64>,
}

/// Fig. 2: the variance the profiles of §7 give (E–25, E–27 on T²;
/// S–28, S–29 through S–24 on S²) for the best- and worst-case model
/// integrands, N = 10..10^7, by [`crate::theory::variance::model_variance`].
pub fn theory_curves() -> Vec<TheoryCurve> {
    use crate::theory::IntegrandClass;
    use crate::theory::profile::{Space, SpectralProfile};
    use crate::theory::variance::{ModelIntegrand, loglog_slope, model_variance};
    let ns: Vec<f64> = (0..=24)
        .map(|k| 10f64.powf(1.0 + k as f64 * 0.25))
        .collect();
    let profiles = [
        ("constant", SpectralProfile::constant(1.0)),
        (
            "step a=1/sqrt(pi)",
            SpectralProfile::step(1.0 / std::f64::consts::PI.sqrt(), 1.0),
        ),
        ("ramp b=1", SpectralProfile::ramp(1.0, 1.0, 1.0)),
        ("ramp b=2", SpectralProfile::ramp(1.0, 1.0, 2.0)),
        ("ramp b=4", SpectralProfile::ramp(1.0, 1.0, 4.0)),
    ];
    let mut out = Vec::new();
    for (space, sname) in [(Space::Torus { d: 2 }, "T2"), (Space::Sphere, "S2")] {
        for (pname, p) in &profiles {
            if space == Space::Sphere
                && !matches!(*pname, "constant" | "step a=1/sqrt(pi)" | "ramp b=2")
            {
                continue;
            }
            for (case, f, class) in [
                ("best", ModelIntegrand::best(), IntegrandClass::BandLimited),
                (
                    "worst",
                    ModelIntegrand::worst(space),
                    IntegrandClass::WorstCase,
                ),
            ] {
                let v = |n: f64| model_variance(p, &f, n, space);
                let points: Vec<(f64, f64)> = ns.iter().map(|&n| (n, v(n))).collect();
                let last = *ns.last().expect("N values") / 10f64.sqrt();
                let slope = (v(last * 10f64.sqrt()) > 0.0).then(|| loglog_slope(&v, last));
                // The band-limited best case decays as the smooth class does,
                // except under the step, where it vanishes beyond finite N.
                let rate = p.rate(class, space).exponent();
                out.push(TheoryCurve {
                    profile: pname.to_string(),
                    space: sname.into(),
                    case: case.into(),
                    points,
                    slope,
                    rate,
                });
            }
        }
    }
    out
}

/// Fig. 2's charts: per space, the best and the worst case.
pub fn theory_charts(curves: &[TheoryCurve]) -> Vec<Chart> {
    let mut charts = Vec::new();
    for space in ["T2", "S2"] {
        for case in ["best", "worst"] {
            charts.push(Chart {
                title: format!("{case} case on {space}"),
                x_label: "N".into(),
                y_label: "variance".into(),
                series: curves
                    .iter()
                    .filter(|c| c.space == space && c.case == case)
                    .map(|c| Series {
                        name: format!(
                            "{} (slope {}, rate {})",
                            c.profile,
                            c.slope.map_or("-".into(), |s| format!("{s:.3}")),
                            c.rate.map_or("0 or -".into(), |r| format!("{r:.3}"))
                        ),
                        points: c.points.clone(),
                        style: Style::Line,
                        accent: None,
                    })
                    .collect(),
            });
        }
    }
    charts
}
