//! A convergence study: one sampler on one integrand over a range of N,
//! measured variance beside predicted variance (E–10), and the fitted slope.

use super::Progress;
use crate::domain::Domain;
use crate::error::{Error, Param, Result};
use crate::integrand::sphere::{SphereIntegrand, sphere_integrand};
use crate::integrand::walsh::WalshComponents;
use crate::integrand::{TorusIntegrand, torus_integrand};
use crate::sampler::sphere::{SphereDomain, SphereSampler, sphere_sampler};
use crate::sampler::{NestedScramble, Shifted, TorusSampler, torus_sampler};
use crate::spectrum::angular::AngularEstimator;
use crate::spectrum::angular_fast::{FAST_TOLERANCE, check_fast};
use crate::spectrum::angular_mean::{MAX_LMAX, check_angular_budget, mean_angular_spectrum};
use crate::spectrum::angular_model::{MeasuredAngular, WhiteAngular};
use crate::spectrum::mean::{check_grid, check_mean_budget, mean_periodogram_with};
use crate::spectrum::{MeasuredSpectrum, SpectrumGrid};
use crate::theory::{Rate, variance_rate};
use crate::variance::estimate::{check_held, check_trial_memory, check_trials};
use crate::variance::walsh::{GainMemo, SetGains};
use crate::variance::{
    Measurement, Moments, Prediction, PredictionOptions, Slope, fit_slope, measure, measure_sphere,
    predict, predict_sphere,
};
use serde::Serialize;

/// Where the predicted variance's spectrum comes from. Serialized (and given
/// on the command line, `--predict`) as `auto`, `closed-form`, `measured`,
/// `none`; the doc comments are the CLI's help.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum PredictMode {
    /// The closed form where there is one (torus samplers, white noise on the sphere), measured otherwise; walsh for a nested-uniform-scrambled set without a shift.
    Auto,
    /// The sampler's closed-form mean spectrum.
    ClosedForm,
    /// A mean periodogram measured from the sampler.
    Measured,
    /// Owen's scrambled-net variance: the unscrambled set's gains times the integrand's Walsh components (nested uniform scrambling, no shift).
    Walsh,
    /// No prediction.
    None,
}

/// Everything a study's numbers depend on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recipe {
    /// The master seed.
    pub seed: u64,
    /// The N values.
    pub n: Vec<usize>,
    /// Trials per N.
    pub trials: usize,
    /// Homogenize by a random toroidal shift per trial (§3.1).
    pub shift: bool,
    /// The dimension of the samplers.
    pub dim: usize,
    /// Where predictions come from.
    pub predict: PredictMode,
    /// Truncation of E–10.
    pub prediction: PredictionOptions,
    /// Realizations of the measured mean periodogram (PredictMode::Measured).
    pub spectrum_realizations: usize,
    /// Its largest frequency K.
    pub spectrum_max_freq: u64,
    /// The seed of those realizations: independent of the trials' streams.
    pub spectrum_seed: u64,
    /// On S² and H²: homogenize by a random rotation per trial.
    pub rotate: bool,
    /// On S² and H²: the largest degree of measured spectra; None: 4⌈√N⌉ + 16.
    pub spectrum_lmax: Option<usize>,
    /// A budget of points per N: at N the trials are
    /// [`Recipe::trials_at`], at most `trials` and at least
    /// [`MIN_CAPPED_TRIALS`]; None: `trials` at every N. It is what lets the
    /// full recipe reach N = 65536 (T²) and 49152 (S²) with the samplers
    /// whose sets are dear (Poisson disk's exact RSA, the optimizing
    /// samplers), as the paper's own 200 to 1000 trials did; every row
    /// carries its trials and standard error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_points: Option<usize>,
    /// The schedule of the optimizing samplers ([`crate::sampler::descriptor::Cost::Optimizing`]),
    /// in place of `n`, `trials`, `max_points` and `spectrum_realizations`; None: the same as the others.
    pub slow: Option<Schedule>,
    /// Where finished cells are kept, so that an interrupted run resumes
    /// (see [`super::cells`]); None: nowhere.
    #[serde(skip)]
    pub cells: Option<super::cells::CellStore>,
    /// How `trials` meets a sampler that holds R realizations (a file).
    #[serde(skip)]
    pub held: HeldTrials,
}

/// How a recipe's trials meet a sampler from outside that holds R
/// realizations at N ([`TorusSampler::realizations`]); generators make as
/// many as asked and run `trials` in every case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HeldTrials {
    /// `trials` exactly: more than R is an error naming R.
    #[default]
    Exact,
    /// All R realizations (`variance` without `--trials`).
    All,
    /// min(trials, R) (the recipes, whose trials are a default).
    AtMost,
}

impl HeldTrials {
    /// The trials of a study asking `trials` of a sampler holding `held`.
    pub fn trials(self, trials: usize, held: Option<usize>) -> usize {
        match (self, held) {
            (_, None) | (HeldTrials::Exact, _) => trials,
            (HeldTrials::All, Some(r)) => r,
            (HeldTrials::AtMost, Some(r)) => trials.min(r),
        }
    }
}

/// The recipe of one study of a sampler: N filled in from a sampler of one
/// N (a file of sets of one size) when the recipe names none, or checked
/// against it; trials resolved against the realizations the sampler holds
/// when that is one number for every N.
fn recipe_for(
    recipe: &Recipe,
    fixed_n: Option<usize>,
    held: impl Fn(usize) -> Option<usize>,
) -> Result<Recipe> {
    let mut r = recipe.clone();
    match fixed_n {
        Some(only) if r.n.is_empty() => r.n = vec![only],
        Some(only) => {
            if let Some(&n) = r.n.iter().find(|&&n| n != only) {
                return Err(Error::param(
                    Param::N,
                    n,
                    format!("the sampler's file holds sets of N = {only} only"),
                ));
            }
        }
        None if r.n.is_empty() => {
            return Err(Error::param(
                Param::N,
                "none",
                "a list of N (only a file of sets of one N may leave it out)",
            ));
        }
        None => {}
    }
    let counts: Vec<Option<usize>> = r.n.iter().map(|&n| held(n)).collect();
    if let Some(Some(first)) = counts.first()
        && counts.iter().all(|c| *c == Some(*first))
    {
        r.trials = r.held.trials(r.trials, Some(*first));
        r.held = HeldTrials::Exact;
    }
    Ok(r)
}

/// The realizations of a measured spectrum of a sampler holding `held`:
/// min(`asked`, R); fewer than 2 is an error (the prediction's standard
/// error needs 2).
fn spectrum_count(asked: usize, held: Option<usize>, source: Option<String>) -> Result<usize> {
    match held {
        Some(r) if r.min(asked) < 2 => Err(Error::param(
            Param::SpectrumRealizations,
            r.min(asked),
            format!(
                "{} holds {r} realizations; a measured spectrum needs at least 2",
                source.unwrap_or_else(|| "the sampler".into())
            ),
        )),
        Some(r) => Ok(r.min(asked)),
        None => Ok(asked),
    }
}

/// N values, trials and spectrum realizations for the optimizing samplers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Schedule {
    /// The N values.
    pub n: Vec<usize>,
    /// Trials per N.
    pub trials: usize,
    /// Its budget of points per N ([`Recipe::max_points`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_points: Option<usize>,
    /// Realizations of measured mean spectra.
    pub spectrum_realizations: usize,
}

/// The fewest trials a point budget leaves at any N ([`Recipe::trials_at`]):
/// enough for a standard error of the variance within about 14% (√(2/T)
/// for Gaussian estimates).
pub const MIN_CAPPED_TRIALS: usize = 100;

impl Recipe {
    /// The trials at N: `trials`, or under a point budget P
    /// min(trials, max(P / N, [`MIN_CAPPED_TRIALS`])).
    pub fn trials_at(&self, n: usize) -> usize {
        match self.max_points {
            Some(p) => self.trials.min((p / n.max(1)).max(MIN_CAPPED_TRIALS)),
            None => self.trials,
        }
    }

    /// The key of one (sampler on integrand, N) cell of a study under this
    /// recipe: every parameter its row depends on (see [`super::cells`]).
    pub fn cell_key(&self, label: &str, n: usize) -> String {
        format!(
            "{label} | N={n} | seed={} trials={} dim={} \
             predict={:?} prediction={:?} spectrum_realizations={} spectrum_max_freq={} \
             spectrum_seed={} spectrum_lmax={:?}",
            self.seed,
            self.trials_at(n),
            self.dim,
            self.predict,
            self.prediction,
            self.spectrum_realizations,
            self.spectrum_max_freq,
            self.spectrum_seed,
            self.spectrum_lmax,
        )
    }

    /// The recipe for a sampler: this one, or for a slow sampler the slow schedule.
    pub fn for_sampler(&self, slow: bool) -> Recipe {
        match (&self.slow, slow) {
            (Some(s), true) => Recipe {
                n: s.n.clone(),
                trials: s.trials,
                max_points: s.max_points,
                spectrum_realizations: s.spectrum_realizations,
                slow: None,
                ..self.clone()
            },
            _ => self.clone(),
        }
    }
}

impl Default for Recipe {
    fn default() -> Self {
        Recipe {
            seed: 2015,
            n: vec![16, 64, 256, 1024],
            trials: 1000,
            shift: true,
            dim: 2,
            predict: PredictMode::ClosedForm,
            prediction: PredictionOptions::default(),
            spectrum_realizations: 100,
            spectrum_max_freq: 64,
            spectrum_seed: 2016,
            rotate: true,
            slow: None,
            spectrum_lmax: None,
            max_points: None,
            cells: None,
            held: HeldTrials::Exact,
        }
    }
}

/// One N of a study.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Row {
    /// The measured statistics, N among them.
    #[serde(flatten)]
    pub measured: Measurement,
    /// The predicted variance, when predicted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_variance: Option<f64>,
    /// predicted / measured variance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio: Option<f64>,
    /// (measured − predicted)/se, se combining the measurement's variance_se
    /// and the prediction's own (measured spectra): the deviation in standard errors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
    /// The prediction's details.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prediction: Option<Prediction>,
    /// How many of the trials' N·trials points are expected in the smallest
    /// set that holds half of ∫F² ([`crate::integrand::Concentration`]: the
    /// map's sun, the disk of radius σ√(ln 2) of a Gaussian, half a disk or
    /// cap); absent only when ∫F² = 0. Below [`RARE_HITS`] the measured
    /// variance (and so `ratio` and `z`) is not to be trusted: most trials
    /// never sample that set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rare_hits: Option<f64>,
}

/// The fewest expected hits of an integrand's concentrated set for which a
/// measured variance is trusted (see [`Row::rare_hits`]).
pub const RARE_HITS: f64 = 30.0;

impl Row {
    /// False when the trials expect fewer than [`RARE_HITS`] points in the
    /// integrand's concentrated set.
    pub fn measurement_trusted(&self) -> bool {
        self.rare_hits.is_none_or(|h| h >= RARE_HITS)
    }
}

impl Row {
    /// A row; z combines the measurement's standard error with the
    /// prediction's, when the prediction has one.
    pub fn new(measured: Measurement, prediction: Option<Prediction>) -> Self {
        let predicted_variance = prediction.as_ref().map(|p| p.variance);
        let ratio = predicted_variance.map(|p| p / measured.variance);
        let z = prediction.as_ref().map(|p| {
            let se2 = measured.variance_se.powi(2) + p.variance_se.unwrap_or(0.0).powi(2);
            (measured.variance - p.variance) / se2.sqrt()
        });
        Row {
            measured,
            predicted_variance,
            ratio,
            z,
            prediction,
            rare_hits: None,
        }
    }
}

/// A convergence study's results: what `mcvar variance --format json` writes,
/// and each entry of `studies` in `mcvar reproduce`'s summary.json and
/// studies.jsonl. Fields that are None are written as null, except the
/// optional fields of a [`Row`] and its [`Prediction`], which are left out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Study {
    /// Where it ran: `torus`, `sphere` or `hemisphere`.
    pub domain: Domain,
    /// The sampler's descriptor name ([`TorusSampler::name`]): the typed
    /// handle figures and the report find a study by.
    #[serde(skip)]
    pub sampler_name: &'static str,
    /// The integrand's descriptor name ([`TorusIntegrand::name`]).
    #[serde(skip)]
    pub integrand_name: &'static str,
    /// Where the integrand's energy concentrates
    /// ([`crate::integrand::Concentration`]).
    #[serde(skip)]
    pub concentration: Option<crate::integrand::Concentration>,
    /// Whether the integrand is tabulated (pixels of a file,
    /// [`TorusIntegrand::tabulated`]).
    #[serde(skip)]
    pub tabulated: bool,
    /// The sampler's canonical spec with its wrappers: `+shift` when
    /// homogenized on the torus, `+rotate` on S² and H², `+fold` on H².
    pub sampler: String,
    /// The integrand's canonical spec, with every parameter.
    pub integrand: String,
    /// Whether the sampler as run is homogeneous; E–10 holds only when it is.
    pub homogeneous: bool,
    /// ∫F.
    pub exact_integral: f64,
    /// One row per N.
    pub rows: Vec<Row>,
    /// The slope over the rows that are not resolution-limited.
    pub slope: Option<Slope>,
    /// The slope of the predicted variance, over the N whose prediction is
    /// trusted (all but at most one, and at least three); None otherwise.
    pub predicted_slope: Option<Slope>,
    /// The theory's rate (§7) for this sampler's profile and integrand class.
    pub theory: Option<Rate>,
    /// The recipe.
    pub recipe: Recipe,
    /// Set when the sampler was added to a `reproduce` run by `--with`
    /// rather than drawn from the registry ([`super::with`]); the figures
    /// find the paper's samplers among the studies where this is None.
    #[serde(skip)]
    pub added: Option<super::with::Added>,
}

impl Study {
    /// True when every row's measurement is trusted ([`Row::measurement_trusted`]).
    pub fn measurement_trusted(&self) -> bool {
        self.rows.iter().all(Row::measurement_trusted)
    }

    /// True when the integrand is tabulated (an image or environment map):
    /// the report's section on real integrands shows these.
    pub fn tabulated(&self) -> bool {
        self.tabulated
    }

    /// The study as `mcvar variance --format json` writes it: pretty JSON
    /// with a trailing newline ([`crate::io::json::pretty`]).
    pub fn to_json(&self) -> String {
        crate::io::json::pretty(self)
    }
}

/// Builds the sampler of a study: homogenized when `shift`.
pub fn build_sampler(spec: &str, dim: usize, shift: bool) -> Result<Box<dyn TorusSampler>> {
    let s = torus_sampler(spec, dim)?;
    Ok(if shift {
        Box::new(Shifted { inner: s })
    } else {
        s
    })
}

/// Runs one study.
pub fn run_study(
    sampler_spec: &str,
    integrand_spec: &str,
    recipe: &Recipe,
    progress: &Progress,
) -> Result<Study> {
    let f = torus_integrand(integrand_spec, recipe.dim)?;
    let sampler = build_sampler(sampler_spec, recipe.dim, recipe.shift)?;
    run_study_with(sampler.as_ref(), f.as_ref(), recipe, progress)
}

/// Runs one study with built sampler and integrand.
pub fn run_study_with(
    sampler: &dyn TorusSampler,
    f: &dyn TorusIntegrand,
    recipe: &Recipe,
    progress: &Progress,
) -> Result<Study> {
    let label = format!("{} on {}", sampler.spec(), f.spec());
    let recipe = &recipe_for(recipe, sampler.fixed_n(), |n| sampler.realizations(n))?;
    let trials = |n| {
        recipe
            .held
            .trials(recipe.trials_at(n), sampler.realizations(n))
    };
    let scramble = walsh_scramble(sampler, f, recipe.predict)?;
    let mut walsh: Option<(WalshComponents, usize)> = None;
    let rows = rows_over(
        recipe,
        &label,
        progress,
        |n| sampler.content_digest(n),
        |n| {
            sampler.check_n(n)?;
            // The budget, up front for every N: the trials, and a measured
            // spectrum's realizations and grid where one will be measured.
            check_trials(n, trials(n))?;
            check_held(sampler.realizations(n), sampler.external(), trials(n))?;
            check_trial_memory(n, sampler.dim())?;
            let measured = match recipe.predict {
                PredictMode::Measured => true,
                PredictMode::Auto => scramble.is_none() && sampler.spectrum_model(n).is_none(),
                PredictMode::ClosedForm | PredictMode::Walsh | PredictMode::None => false,
            };
            if measured {
                check_grid(sampler.dim(), recipe.spectrum_max_freq)?;
                check_mean_budget(
                    None,
                    sampler.dim(),
                    n,
                    recipe.spectrum_realizations,
                    recipe.spectrum_max_freq,
                    Param::SpectrumRealizations,
                )?;
            }
            Ok(())
        },
        |n| {
            let unit = sampler.name();
            let measured = progress.timed(unit, "trials", || {
                measure(sampler, f, n, trials(n), recipe.seed)
            })?;
            let prediction = progress.timed(unit, "prediction", || -> Result<_> {
                if let Some(nested) = &scramble {
                    if walsh.is_none() {
                        walsh = Some(crate::variance::walsh::components_for(f, nested.base)?);
                    }
                    let (comps, gain_depth) = walsh.as_ref().expect("computed above");
                    let p = predict_scrambled(
                        nested,
                        comps,
                        *gain_depth,
                        n,
                        trials(n),
                        recipe,
                        &GainMemo::default(),
                    )?;
                    return Ok(Some(p));
                }
                let closed = match recipe.predict {
                    PredictMode::ClosedForm | PredictMode::Auto => sampler.spectrum_model(n),
                    PredictMode::Measured | PredictMode::Walsh | PredictMode::None => None,
                };
                Ok(match (recipe.predict, closed) {
                    (PredictMode::None, _) => None,
                    (_, Some(model)) => Some(predict(model.as_ref(), f, n, recipe.prediction)?),
                    (PredictMode::ClosedForm, None) => {
                        return Err(no_closed_form(&sampler.spec()));
                    }
                    (_, None) => Some(predict_measured(sampler, f, n, recipe)?),
                })
            })?;
            Ok(Row::new(measured, prediction))
        },
    )?;
    let concentration = f.concentration();
    let rows = with_rare_hits(rows, concentration);
    let theory = sampler
        .profile()
        .map(|p| variance_rate(p, f.class(), sampler.dim()));
    Ok(Study {
        concentration,
        tabulated: f.tabulated(),
        ..finish_study(
            Domain::Torus,
            (sampler.name(), sampler.spec()),
            (f.name(), f.spec()),
            sampler.homogeneous(),
            f.integral(),
            rows,
            theory,
            recipe,
        )
    })
}

/// The measured-spectrum degree for N points: the recipe's, or c⌈√N⌉ + 16
/// with c = 4 (several times the ~√N degree where sampling spectra reach
/// their plateau), or c = 8 for patterns whose spectrum one realization
/// gives exactly, for which a higher degree costs little.
pub fn sphere_lmax(recipe: &Recipe, n: usize, deterministic: bool) -> usize {
    let c = if deterministic { 8 } else { 4 };
    recipe
        .spectrum_lmax
        .unwrap_or(c * (n as f64).sqrt().ceil() as usize + 16)
        .min(MAX_LMAX)
}

/// The degree a measured S–24 prediction is made again at when its
/// truncation estimate at `lmax` is not trusted (above 10% of the
/// variance, [`Prediction::trusted`]): 2·lmax, once, where the recipe leaves
/// the degree to the study ([`sphere_lmax`]), the doubled degree is one the
/// fast estimator's grid holds (so its cost stays that of a few spectra at
/// lmax) and the m spectra to it fit the memory budget; None otherwise.
/// One realization of a fixed pattern, or a spectrum still short of its
/// plateau at lmax, is where this helps (CCVT's at N = 3072 on the
/// environment map: 14% at L = 240, 0.7% at 480).
pub fn raised_lmax(
    recipe: &Recipe,
    n: usize,
    m: usize,
    lmax: usize,
    p: &Prediction,
) -> Option<usize> {
    if recipe.spectrum_lmax.is_some() || p.trusted() {
        return None;
    }
    let raised = (2 * lmax).min(MAX_LMAX);
    let fits = check_fast(raised, FAST_TOLERANCE).is_ok()
        && check_angular_budget(
            n,
            m,
            raised,
            AngularEstimator::Auto,
            true,
            Param::SpectrumRealizations,
        )
        .is_ok();
    (raised > lmax && fits).then_some(raised)
}

/// [`mean_angular_spectrum`], memoized in the process by (the sampler's
/// stream tag and spec, N, realizations, seed, lmax): the studies of one
/// sampler on several integrands (the cap, the environment map) need the
/// same spectrum, whose cost grows as N² (N points × lmax² with lmax ∝ √N).
/// The value is a deterministic function of that key, so the memo changes
/// times only.
fn memo_angular_spectrum(
    sampler: &dyn SphereSampler,
    n: usize,
    m: usize,
    seed: u64,
    lmax: usize,
) -> Result<crate::spectrum::angular_mean::AngularSpectrum> {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    type Memo = Mutex<HashMap<String, crate::spectrum::angular_mean::AngularSpectrum>>;
    static MEMO: OnceLock<Memo> = OnceLock::new();
    let key = format!(
        "{} | {} | {n} | {m} | {seed} | {lmax}",
        sampler.stream_tag(),
        sampler.spec()
    );
    let memo = MEMO.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(s) = memo.lock().expect("memo lock").get(&key) {
        return Ok(s.clone());
    }
    let s = mean_angular_spectrum(sampler, n, m, seed, lmax, AngularEstimator::Auto)?;
    let mut map = memo.lock().expect("memo lock");
    // A few spectra of ≤ 4097 values each per run; bounded all the same.
    if map.len() >= 256 {
        map.clear();
    }
    map.insert(key, s.clone());
    Ok(s)
}

/// Runs one study on S² or H².
pub fn run_sphere_study(
    sampler_spec: &str,
    integrand_spec: &str,
    domain: SphereDomain,
    recipe: &Recipe,
    progress: &Progress,
) -> Result<Study> {
    let f = sphere_integrand(integrand_spec, domain)?;
    let sampler = sphere_sampler(
        sampler_spec,
        recipe.rotate,
        domain == SphereDomain::Hemisphere,
    )?;
    run_sphere_study_with(sampler.as_ref(), f.as_ref(), recipe, progress)
}

/// Runs one study on S² or H² with built sampler and integrand.
pub fn run_sphere_study_with(
    sampler: &dyn SphereSampler,
    f: &dyn SphereIntegrand,
    recipe: &Recipe,
    progress: &Progress,
) -> Result<Study> {
    let label = format!("{} on {}", sampler.spec(), f.spec());
    let recipe = &recipe_for(recipe, sampler.fixed_n(), |n| sampler.realizations(n))?;
    let trials = |n| {
        recipe
            .held
            .trials(recipe.trials_at(n), sampler.realizations(n))
    };
    let rows = rows_over(
        recipe,
        &label,
        progress,
        |n| sampler.content_digest(n),
        |n| {
            sampler.check_n(n)?;
            // The budget, up front for every N: the trials, and a measured
            // angular spectrum's realizations and degree where one will be.
            check_trials(n, trials(n))?;
            check_held(sampler.realizations(n), sampler.external(), trials(n))?;
            check_trial_memory(n, 3)?;
            let white = matches!(recipe.predict, PredictMode::ClosedForm | PredictMode::Auto)
                && sampler.is_white();
            if !white && matches!(recipe.predict, PredictMode::Measured | PredictMode::Auto) {
                let det = sampler.deterministic_spectrum();
                let lmax = f
                    .band_limit()
                    .map_or(sphere_lmax(recipe, n, det), |b| b.max(1));
                let m = if det { 1 } else { recipe.spectrum_realizations };
                check_angular_budget(
                    n,
                    m,
                    lmax,
                    AngularEstimator::Auto,
                    true,
                    Param::SpectrumRealizations,
                )?;
            }
            Ok(())
        },
        |n| {
            let unit = sampler.name();
            let measured = progress.timed(unit, "trials", || {
                measure_sphere(sampler, f, n, trials(n), recipe.seed)
            })?;
            // A band-limited integrand needs the spectrum up to its band limit only.
            let lmax = f.band_limit().map_or(
                sphere_lmax(recipe, n, sampler.deterministic_spectrum()),
                |b| b.max(1),
            );
            let prediction = progress.timed(unit, "prediction", || -> Result<_> {
                Ok(match recipe.predict {
                    PredictMode::None => None,
                    PredictMode::ClosedForm | PredictMode::Auto if sampler.is_white() => {
                        Some(predict_sphere(&WhiteAngular, f, n, lmax)?)
                    }
                    PredictMode::ClosedForm => return Err(no_closed_form(&sampler.spec())),
                    _ => {
                        let m = if sampler.deterministic_spectrum() {
                            1
                        } else {
                            spectrum_count(
                                recipe.spectrum_realizations,
                                sampler.realizations(n),
                                sampler.external(),
                            )?
                        };
                        let at = |l| -> Result<_> {
                            let spectrum =
                                memo_angular_spectrum(sampler, n, m, recipe.spectrum_seed, l)?;
                            predict_sphere(&MeasuredAngular::new(spectrum), f, n, l)
                        };
                        let p = at(lmax)?;
                        Some(match raised_lmax(recipe, n, m, lmax, &p) {
                            Some(l) => {
                                progress.note(&format!(
                                    "{label}: N = {n}, truncation estimate {:.0}% of the \
                                     variance at L = {lmax}: measuring to L = {l}",
                                    100.0 * p.truncation_bound / p.variance.abs()
                                ));
                                at(l)?
                            }
                            None => p,
                        })
                    }
                })
            })?;
            Ok(Row::new(measured, prediction))
        },
    )?;
    let concentration = f.concentration();
    let rows = with_rare_hits(rows, concentration);
    Ok(Study {
        concentration,
        tabulated: f.tabulated(),
        ..finish_study(
            f.domain().into(),
            (sampler.name(), sampler.spec()),
            (f.name(), f.spec()),
            sampler.homogeneous(),
            f.integral(),
            rows,
            sampler.profile().map(|p| variance_rate(p, f.class(), 2)),
            recipe,
        )
    })
}

/// Sets each row's expected hits of the integrand's concentrated set.
fn with_rare_hits(mut rows: Vec<Row>, c: Option<crate::integrand::Concentration>) -> Vec<Row> {
    if let Some(c) = c {
        for r in &mut rows {
            let trials = r.measured.trials;
            r.rare_hits = Some(c.measure * r.measured.n as f64 * trials as f64);
        }
    }
    rows
}

#[allow(clippy::too_many_arguments)]
fn finish_study(
    domain: Domain,
    (sampler_name, sampler): (&'static str, String),
    (integrand_name, integrand): (&'static str, String),
    homogeneous: bool,
    exact_integral: f64,
    rows: Vec<Row>,
    theory: Option<Rate>,
    recipe: &Recipe,
) -> Study {
    let usable: Vec<&Row> = rows
        .iter()
        .filter(|r| !r.measured.resolution_limited)
        .collect();
    let slope = fit_slope(
        &usable
            .iter()
            .map(|r| r.measured.n as f64)
            .collect::<Vec<_>>(),
        &usable
            .iter()
            .map(|r| r.measured.variance)
            .collect::<Vec<_>>(),
        &usable
            .iter()
            .map(|r| r.measured.variance_se)
            .collect::<Vec<_>>(),
    );
    // The slope of the E–10 / S–24 prediction, over the N whose prediction
    // is trusted (truncation bound at most 10% of it): where one rare
    // feature holds most of ∫F² (the sun of an HDR map), trials seldom
    // sample it and the measured slope is noise; the predicted one is not.
    let trusted: Vec<(f64, f64)> = usable
        .iter()
        .filter_map(|r| {
            r.prediction.as_ref().and_then(|p| {
                (p.variance > 0.0 && p.trusted()).then_some((r.measured.n as f64, p.variance))
            })
        })
        .collect();
    let predicted_slope = if trusted.len() + 1 >= usable.len() && trusted.len() >= 3 {
        let (n, v): (Vec<f64>, Vec<f64>) = trusted.into_iter().unzip();
        fit_slope(&n, &v, &vec![0.0; n.len()])
    } else {
        None
    };
    Study {
        domain,
        concentration: None,
        tabulated: false,
        sampler_name,
        integrand_name,
        sampler,
        integrand,
        homogeneous,
        exact_integral,
        rows,
        slope,
        predicted_slope,
        theory,
        recipe: recipe.clone(),
        added: None,
    }
}

/// The error for `--predict closed-form` on a sampler without a closed-form spectrum.
/// The nested scramble a study predicts with the Walsh prediction: under
/// `walsh`, the sampler's (an error saying why it has none); under `auto`,
/// that of an unshifted nested-uniform-scrambled sampler on an integrand
/// with box integrals; None otherwise.
fn walsh_scramble(
    sampler: &dyn TorusSampler,
    f: &dyn TorusIntegrand,
    mode: PredictMode,
) -> Result<Option<NestedScramble>> {
    match mode {
        PredictMode::Walsh => sampler
            .nested_scramble()
            .map(Some)
            .map_err(|why| Error::param(Param::Predict, "walsh", why)),
        PredictMode::Auto => {
            let d = f.dim();
            Ok(sampler
                .nested_scramble()
                .ok()
                .filter(|_| f.box_integral(&vec![0.0; d], &vec![1.0; d]).is_some()))
        }
        _ => Ok(None),
    }
}

/// The Walsh prediction at N ([`crate::variance::walsh`]) from the
/// unscrambled sets of the trials: realization 0 when the unscrambled
/// pattern is fixed, else realizations 0..M with M the fewest of the
/// spectrum realizations, the trials and the realizations it holds.
#[allow(clippy::too_many_arguments)]
fn predict_scrambled(
    nested: &NestedScramble,
    comps: &WalshComponents,
    gain_depth: usize,
    n: usize,
    trials: usize,
    recipe: &Recipe,
    memo: &GainMemo,
) -> Result<Prediction> {
    use crate::spectrum::mean::TorusPoints;
    let plain = nested.unscrambled.as_ref();
    let count = if plain.deterministic() {
        1
    } else {
        let held = plain.realizations(n).unwrap_or(usize::MAX);
        recipe.spectrum_realizations.min(trials).min(held).max(1)
    };
    plain.prepare(n, recipe.seed, count)?;
    let digest = plain.content_digest(n)?;
    let sets = (0..count as u64)
        .map(|r| {
            let key = format!(
                "{}|{digest:?}|{n}|{}|{r}|{}|{gain_depth}",
                plain.spec(),
                recipe.seed,
                comps.base
            );
            memo.get(key, || {
                let set = plain.realization(n, recipe.seed, r)?;
                SetGains::of(&set.coords, set.dim, comps.base, gain_depth)
            })
        })
        .collect::<Result<Vec<_>>>()?;
    crate::variance::walsh::predict_walsh_from(
        &sets.iter().map(|s| s.as_ref()).collect::<Vec<_>>(),
        comps,
        recipe.prediction.target_fraction,
    )
}

fn no_closed_form(sampler: &str) -> Error {
    Error::NoClosedForm {
        sampler: sampler.to_string(),
    }
}

/// The rows of a study: checks every N first (so a bad N fails before any
/// work), then measures and predicts N by N with a progress line each.
/// A cell's key is [`Recipe::cell_key`], with the sampler's
/// [`TorusSampler::content_digest`] at N appended when it has one (points
/// read from a file: a changed file is recomputed; every other key is as it was).
fn rows_over(
    recipe: &Recipe,
    label: &str,
    progress: &Progress,
    digest: impl Fn(usize) -> Result<Option<u64>>,
    check_n: impl Fn(usize) -> Result<()>,
    mut row: impl FnMut(usize) -> Result<Row>,
) -> Result<Vec<Row>> {
    if recipe.n.is_empty() {
        return Err(Error::param(
            Param::N,
            "(empty)",
            "a list of N values such as 16,64,256",
        ));
    }
    for &n in &recipe.n {
        check_n(n)?;
    }
    recipe
        .n
        .iter()
        .map(|&n| match &recipe.cells {
            Some(store) => store.value(&digest_key(recipe.cell_key(label, n), digest(n)?), || {
                progress.note(&format!("{label}: N = {n}, {} trials", recipe.trials_at(n)));
                row(n)
            }),
            None => {
                progress.note(&format!("{label}: N = {n}, {} trials", recipe.trials_at(n)));
                row(n)
            }
        })
        .collect()
}

/// A cell key with a content digest appended, when there is one.
fn digest_key(key: String, digest: Option<u64>) -> String {
    match digest {
        Some(d) => format!("{key} | content={d:016x}"),
        None => key,
    }
}

/// E–10 from a measured mean periodogram, with the prediction's standard
/// error: the prediction is linear in the spectrum, so the spread over
/// realizations of Σ_ω P_r(ω)|F̂(ω)|² (over the measured grid, DC excluded)
/// gives it, divided by N√M.
fn predict_measured(
    sampler: &dyn TorusSampler,
    f: &dyn TorusIntegrand,
    n: usize,
    recipe: &Recipe,
) -> Result<Prediction> {
    let k = recipe.spectrum_max_freq;
    check_grid(sampler.dim(), k)?;
    if sampler.dim() != f.dim() {
        return Err(Error::param(
            Param::Dim,
            sampler.dim(),
            format!("the integrand {} lives in d = {}", f.spec(), f.dim()),
        ));
    }
    let probe = SpectrumGrid::zeros(sampler.dim(), k, n);
    let mut omega = vec![0i64; probe.dim];
    let weights: Vec<f64> = (0..probe.power.len())
        .map(|i| {
            probe.omega(i, &mut omega);
            if omega.iter().all(|&w| w == 0) {
                0.0
            } else {
                f.power(&omega)
            }
        })
        .collect();
    // The per-realization predictions stream into their moments (in order).
    let mut m = Moments::default();
    // A fixed set's realizations all have one periodogram: one is measured,
    // exactly (no sampling error, variance_se stays None).
    let fixed = sampler.deterministic_spectrum();
    let count = if fixed {
        1
    } else {
        spectrum_count(
            recipe.spectrum_realizations,
            sampler.realizations(n),
            sampler.external(),
        )?
    };
    let grid = mean_periodogram_with(
        sampler,
        n,
        count,
        recipe.spectrum_seed,
        k,
        |g| g.power.iter().zip(&weights).map(|(p, w)| p * w).sum(),
        |v| m.push(v / n as f64),
    )?;
    let model = if fixed {
        MeasuredSpectrum::of_fixed_set(grid)
    } else {
        MeasuredSpectrum::new(grid)
    };
    let mut p = predict(&model, f, n, recipe.prediction)?;
    if m.count >= 2 {
        p.variance_se = Some(m.mean_se());
    }
    Ok(p)
}

/// The Walsh prediction ([`crate::variance::walsh`]) of `sampler` as it is
/// run, without a shift, on `f` at each N of `recipe`: what
/// `--predict walsh` puts beside a measurement, for a study that has
/// measured already (the QMC study's unshifted sets). Err when the sampler
/// is not randomized by nested uniform scrambling or `f` has no box
/// integrals. The sets' gains are kept in `memo`, for the next integrand.
pub fn walsh_predictions(
    sampler: &dyn TorusSampler,
    f: &dyn TorusIntegrand,
    recipe: &Recipe,
    memo: &GainMemo,
) -> Result<Vec<Prediction>> {
    let nested = walsh_scramble(sampler, f, PredictMode::Walsh)?.expect("walsh mode");
    let (comps, gain_depth) = crate::variance::walsh::components_for(f, nested.base)?;
    recipe
        .n
        .iter()
        .map(|&n| {
            let trials = recipe
                .held
                .trials(recipe.trials_at(n), sampler.realizations(n));
            predict_scrambled(&nested, &comps, gain_depth, n, trials, recipe, memo)
        })
        .collect()
}
