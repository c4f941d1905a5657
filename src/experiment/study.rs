//! A convergence study: one sampler on one integrand over a range of N,
//! measured variance beside predicted variance (E–10), and the fitted slope.

use super::Progress;
use crate::error::{Error, Result};
use crate::integrand::{TorusIntegrand, torus_integrand};
use crate::sampler::{Shifted, TorusSampler, torus_sampler};
use crate::spectrum::{MeasuredSpectrum, mean_periodogram};
use crate::theory::{Rate, variance_rate};
use crate::variance::{
    Measurement, Prediction, PredictionOptions, Slope, fit_slope, measure, predict,
};
use serde::Serialize;

/// Where the predicted variance's spectrum comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PredictMode {
    /// No prediction.
    None,
    /// The sampler's closed-form mean spectrum.
    ClosedForm,
    /// A mean periodogram measured from the sampler.
    Measured,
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
        }
    }
}

/// One N of a study.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
    /// (measured − predicted)/variance_se: the measurement's deviation from the
    /// prediction in standard errors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
    /// The prediction's details.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prediction: Option<Prediction>,
}

/// A convergence study's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Study {
    /// The sampler's canonical spec (`+shift` when homogenized).
    pub sampler: String,
    /// The integrand's canonical spec.
    pub integrand: String,
    /// Whether the sampler as run is homogeneous; E–10 holds only when it is.
    pub homogeneous: bool,
    /// ∫F.
    pub exact_integral: f64,
    /// One row per N.
    pub rows: Vec<Row>,
    /// The slope over the rows that are not resolution-limited.
    pub slope: Option<Slope>,
    /// The theory's rate (§7) for this sampler's profile and integrand class.
    pub theory: Option<Rate>,
    /// The recipe.
    pub recipe: Recipe,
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
    let f = torus_integrand(integrand_spec)?;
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
    if recipe.n.is_empty() {
        return Err(Error::param(
            "--n",
            "(empty)",
            "a list of N values such as 16,64,256",
        ));
    }
    for &n in &recipe.n {
        sampler.check_n(n)?;
    }
    let mut rows = Vec::new();
    for &n in &recipe.n {
        progress.note(&format!(
            "{} on {}: N = {n}, {} trials",
            sampler.spec(),
            f.spec(),
            recipe.trials
        ));
        let measured = measure(sampler, f, n, recipe.trials, recipe.seed)?;
        let prediction = match recipe.predict {
            PredictMode::None => None,
            PredictMode::ClosedForm => match sampler.spectrum_model(n) {
                Some(model) => Some(predict(model.as_ref(), f, n, recipe.prediction)?),
                None => {
                    return Err(Error::param(
                        "--predict",
                        "closed-form",
                        format!(
                            "{} has no closed-form spectrum; use --predict measured",
                            sampler.spec()
                        ),
                    ));
                }
            },
            PredictMode::Measured => {
                let grid = mean_periodogram(
                    sampler,
                    n,
                    recipe.spectrum_realizations,
                    recipe.spectrum_seed,
                    recipe.spectrum_max_freq,
                )?;
                Some(predict(
                    &MeasuredSpectrum::new(grid),
                    f,
                    n,
                    recipe.prediction,
                )?)
            }
        };
        let predicted_variance = prediction.as_ref().map(|p| p.variance);
        let ratio = predicted_variance.map(|p| p / measured.variance);
        let z = predicted_variance.map(|p| (measured.variance - p) / measured.variance_se);
        rows.push(Row {
            measured,
            predicted_variance,
            ratio,
            z,
            prediction,
        });
    }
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
    let theory = sampler
        .profile()
        .map(|p| variance_rate(p, f.class(), sampler.dim()));
    Ok(Study {
        sampler: sampler.spec(),
        integrand: f.spec(),
        homogeneous: sampler.homogeneous(),
        exact_integral: f.integral(),
        rows,
        slope,
        theory,
        recipe: recipe.clone(),
    })
}
