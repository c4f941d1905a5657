//! `mcvar reproduce`: the convergence study of every sampler on every integrand.

use super::figures::FigureScale;
use super::study::run_sphere_study;
use super::{PredictMode, Progress, Recipe, Schedule, Study, run_study};
use crate::error::Result;
use crate::integrand::PAPER_TORUS_INTEGRANDS;
use crate::integrand::sphere::SPHERE_INTEGRANDS;
use crate::sampler::sphere::{REGISTRY as SPHERE_SAMPLERS, SphereDomain};
use crate::sampler::torus::REGISTRY as TORUS_SAMPLERS;
use crate::theory::Rate;
use std::fmt::Write as _;

/// The quick recipe: N = 16..4096 in powers of 4, 1000 trials, seed 2015;
/// closed-form spectra where there are, measured ones (100 realizations, K = 64) otherwise.
/// The optimizing samplers: N = 16..1024, 64 trials, spectra from 24 realizations
/// (the test suite's time budget; their sets are cached on disk).
/// The golden snapshot (tests/it/golden.rs) pins its results.
pub fn quick_recipe() -> Recipe {
    Recipe {
        n: vec![16, 64, 256, 1024, 4096],
        trials: 1000,
        predict: PredictMode::Auto,
        slow: Some(Schedule {
            n: vec![16, 64, 256, 1024],
            trials: 64,
            max_points: None,
            spectrum_realizations: 24,
        }),
        ..Recipe::default()
    }
}

/// The full recipe, at the paper's scale: N = 16..65536 in powers of 4,
/// 1000 trials under a budget of 2^24 points per N (so 256 at N = 65536);
/// the optimizing samplers N = 16..4096, 1000 trials under 2^17 points
/// (1000 to N = 64, then 512, 128 and 100), spectra from 50 realizations.
/// [`Recipe::max_points`] says why; every row carries its trials.
pub fn full_recipe() -> Recipe {
    Recipe {
        n: vec![16, 64, 256, 1024, 4096, 16384, 65536],
        trials: 1000,
        max_points: Some(FULL_MAX_POINTS),
        predict: PredictMode::Auto,
        slow: Some(Schedule {
            n: vec![16, 64, 256, 1024, 4096],
            trials: 1000,
            max_points: Some(FULL_SLOW_MAX_POINTS),
            spectrum_realizations: FULL_SLOW_SPECTRUM_REALIZATIONS,
        }),
        ..Recipe::default()
    }
}

/// The full recipes' budget of points per N ([`Recipe::max_points`]):
/// 1000 trials to N = 16384, 341 at 49152 (S²) and 256 at 65536 (T²).
/// Poisson disk's exact RSA costs 0.3–0.7 s a set there.
pub const FULL_MAX_POINTS: usize = 1 << 24;

/// The optimizing samplers' budget in the full recipes: FPO and step cost
/// 1.7–2.8 s a set at N = 4096 on one core, CCVT 0.36 s at 3072. Under
/// 2^17 (from 2^18 at 94e7543) their rows have 1000 trials to N = 64, then
/// 512, 128 and 100 on T² (682, 170 and 100 on S²), each row with its
/// standard error, as the issue that set the 30-minute goal allows: the
/// paper itself ran 200 to 1000 trials for its slowest samplers.
pub const FULL_SLOW_MAX_POINTS: usize = 1 << 17;

/// The optimizing samplers' spectrum realizations in the full recipes
/// (the others have 100; from 100 at 94e7543): their E–10 / S–24
/// predictions carry the standard error of the per-realization predictions
/// in every row.
pub const FULL_SLOW_SPECTRUM_REALIZATIONS: usize = 50;

/// The figures' scale of the quick run: Figs. 4 and 5 at N = 1024 (T²)
/// and 768 (S²) from the recipes' spectrum realizations.
pub fn quick_figures() -> [FigureScale; 2] {
    [FigureScale::quick(1024), FigureScale::quick(768)]
}

/// The figures' scale of the full run, the paper's: Figs. 4 and 5 at
/// N = 16384 (T²) and 4096 (S²) from 1000 realizations; the optimizing
/// samplers from 16 on T² (FPO, step and BNOT sets cost 4–11 s each at
/// N = 16384 on one core) and 100 on S² (CCVT, 0.6 s at 4096).
pub fn full_figures() -> [FigureScale; 2] {
    [FigureScale::paper(16384, 16), FigureScale::paper(4096, 100)]
}

/// The quick recipe on S² and H²: N = 12·4^d for d = 0..4, 1000 trials,
/// measured spectra from 50 realizations where there is no closed form.
pub fn quick_sphere_recipe() -> Recipe {
    Recipe {
        n: vec![12, 48, 192, 768, 3072],
        trials: 1000,
        predict: PredictMode::Auto,
        spectrum_realizations: 50,
        slow: Some(Schedule {
            n: vec![12, 48, 192, 768],
            trials: 64,
            max_points: None,
            spectrum_realizations: 24,
        }),
        ..Recipe::default()
    }
}

/// The full recipe on S² and H²: N = 12·4^d up to 49152, 1000 trials
/// under [`FULL_MAX_POINTS`] (341 at 49152); the optimizing samplers to
/// 3072 under [`FULL_SLOW_MAX_POINTS`]. The measured angular spectra at
/// 49152 (lmax = 904) come from the fast estimator
/// ([`crate::spectrum::angular`]'s `auto`).
pub fn full_sphere_recipe() -> Recipe {
    Recipe {
        n: vec![12, 48, 192, 768, 3072, 12288, 49152],
        trials: 1000,
        max_points: Some(FULL_MAX_POINTS),
        predict: PredictMode::Auto,
        spectrum_realizations: 100,
        slow: Some(Schedule {
            n: vec![12, 48, 192, 768, 3072],
            trials: 1000,
            max_points: Some(FULL_SLOW_MAX_POINTS),
            spectrum_realizations: FULL_SLOW_SPECTRUM_REALIZATIONS,
        }),
        ..Recipe::default()
    }
}

/// Runs every sphere sampler on every sphere integrand (default parameters),
/// on S² and then on H².
pub fn run_all_spherical(
    recipe: &Recipe,
    progress: &Progress,
    each: impl FnMut(&Study) -> Result<()>,
) -> Result<Vec<Study>> {
    run_spherical_of(&|_| true, recipe, progress, each)
}

/// [`run_all_spherical`] for the samplers whose names `keep` accepts.
pub fn run_spherical_of(
    keep: &dyn Fn(&str) -> bool,
    recipe: &Recipe,
    progress: &Progress,
    mut each: impl FnMut(&Study) -> Result<()>,
) -> Result<Vec<Study>> {
    let mut studies = Vec::new();
    for domain in [SphereDomain::Sphere, SphereDomain::Hemisphere] {
        for s in SPHERE_SAMPLERS
            .iter()
            .filter(|s| s.in_paper() && keep(s.name))
        {
            for f in SPHERE_INTEGRANDS {
                let study = run_sphere_study(
                    s.name,
                    f.name,
                    domain,
                    &recipe.for_sampler(s.slow()),
                    progress,
                )?;
                each(&study)?;
                studies.push(study);
            }
        }
    }
    Ok(studies)
}

/// Runs every torus sampler on every torus integrand (default parameters).
/// `each` is called with every finished study, so callers can save it at once.
pub fn run_all(
    recipe: &Recipe,
    progress: &Progress,
    each: impl FnMut(&Study) -> Result<()>,
) -> Result<Vec<Study>> {
    run_torus_of(&|_| true, recipe, progress, each)
}

/// [`run_all`] for the samplers whose names `keep` accepts.
pub fn run_torus_of(
    keep: &dyn Fn(&str) -> bool,
    recipe: &Recipe,
    progress: &Progress,
    mut each: impl FnMut(&Study) -> Result<()>,
) -> Result<Vec<Study>> {
    let mut studies = Vec::new();
    for s in TORUS_SAMPLERS
        .iter()
        .filter(|s| s.in_paper() && keep(s.name))
    {
        for f in PAPER_TORUS_INTEGRANDS {
            let study = run_study(s.name, f.name, &recipe.for_sampler(s.slow()), progress)?;
            each(&study)?;
            studies.push(study);
        }
    }
    Ok(studies)
}

fn rate_text(rate: Option<Rate>) -> String {
    match rate {
        Some(Rate::Power(e)) => format!("{e:.2}"),
        Some(Rate::FasterThanAnyPower) => "< any".to_string(),
        Some(Rate::ZeroBeyondFiniteN) => "0 (N>N0)".to_string(),
        None => "-".to_string(),
    }
}

/// The table `reproduce` prints: per study the slope, its error, the theory's
/// slope, and predicted/measured at the largest N.
pub fn table(studies: &[Study]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<10} {:<40} {:<34} {:>8} {:>7} {:>8} {:>10} {:>6}",
        "domain", "sampler", "integrand", "slope", "se", "theory", "pred/meas", "z"
    );
    for s in studies {
        let last = s.rows.last();
        let (slope, se) = match s.slope {
            Some(sl) => (
                format!("{:.3}", sl.value),
                sl.se.map_or("-".into(), |e| format!("{e:.3}")),
            ),
            None => ("-".into(), "-".into()),
        };
        let limited = last.is_some_and(|r| r.measured.resolution_limited);
        // `*`: the truncation bound of the prediction exceeds 10% of it.
        let truncated = last
            .and_then(|r| r.prediction.as_ref())
            .is_some_and(|p| !p.trusted());
        // `!`: the trials expect too few points where half of ∫F² sits
        // (Row::rare_hits): the measured variance is not to be trusted.
        let rare = last.is_some_and(|r| !r.measurement_trusted());
        let ratio = match (last.and_then(|r| r.ratio), limited) {
            (_, true) => "fp-limit".to_string(),
            (Some(r), _) => format!(
                "{r:.3}{}{}",
                if truncated { "*" } else { "" },
                if rare { "!" } else { "" }
            ),
            (None, _) => "-".to_string(),
        };
        let z = match (last.and_then(|r| r.z), limited) {
            (Some(z), false) => format!("{z:.1}"),
            _ => "-".to_string(),
        };
        let _ = writeln!(
            out,
            "{:<10} {:<40} {:<34} {:>8} {:>7} {:>8} {:>10} {:>6}",
            s.domain,
            s.sampler,
            s.integrand,
            slope,
            se,
            rate_text(s.theory),
            ratio,
            z
        );
    }
    out
}

/// The golden summary: the recipe, then per study the slope and every row's
/// predicted/measured ratio, rounded to 3 decimals so that last-bit
/// differences between platforms do not show.
pub fn golden_summary(recipe: &Recipe, studies: &[Study]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "recipe: seed={} n={:?} trials={} shift={} rotate={} dim={} predict={:?} target_fraction={} \
         spectrum_realizations={} spectrum_seed={}",
        recipe.seed,
        recipe.n,
        recipe.trials,
        recipe.shift,
        recipe.rotate,
        recipe.dim,
        recipe.predict,
        recipe.prediction.target_fraction,
        recipe.spectrum_realizations,
        recipe.spectrum_seed
    );
    if let Some(slow) = &recipe.slow {
        let _ = writeln!(
            out,
            "optimizing samplers: n={:?} trials={} spectrum_realizations={}",
            slow.n, slow.trials, slow.spectrum_realizations
        );
    }
    for s in studies {
        let slope = s
            .slope
            .map_or("-".to_string(), |sl| format!("{:.3}", sl.value));
        let ratios: Vec<String> = s
            .rows
            .iter()
            .map(|r| {
                if r.measured.resolution_limited {
                    "fp-limit".to_string()
                } else {
                    let rare = if r.measurement_trusted() { "" } else { "!" };
                    r.ratio.map_or("-".to_string(), |x| format!("{x:.3}{rare}"))
                }
            })
            .collect();
        let _ = writeln!(
            out,
            "{} | {} | {} | slope {} | pred/meas {} | predicted slope {}",
            s.domain,
            s.sampler,
            s.integrand,
            slope,
            ratios.join(" "),
            s.predicted_slope
                .map_or("-".to_string(), |sl| format!("{:.3}", sl.value))
        );
    }
    out
}

/// The header of results.csv.
const CSV_HEADER: &str = "domain,sampler,integrand,n,trials,mean,bias,bias_se,variance,variance_se,resolution_limited,predicted_variance,truncation_bound,ratio,z\n";

/// results.csv: the header, then every row of every study, in order
/// (paper/reference.md documents the columns). Written whole at the end of
/// a run, never appended, so that no run (interrupted or concurrent) can
/// leave a row twice.
pub fn results_csv(studies: &[Study]) -> String {
    let mut text = String::from(CSV_HEADER);
    for study in studies {
        for r in &study.rows {
            let m = &r.measured;
            let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
            let _ = writeln!(
                text,
                "{},{},{},{},{},{:e},{:e},{:e},{:e},{:e},{},{},{},{},{}",
                study.domain,
                study.sampler,
                study.integrand.replace(',', ";"),
                m.n,
                m.trials,
                m.mean,
                m.bias,
                m.bias_se,
                m.variance,
                m.variance_se,
                m.resolution_limited,
                opt(r.predicted_variance),
                opt(r.prediction.as_ref().map(|p| p.truncation_bound)),
                opt(r.ratio),
                opt(r.z)
            );
        }
    }
    text
}

/// studies.jsonl: one study per line, as JSON, in order.
pub fn studies_jsonl(studies: &[Study]) -> String {
    let mut text = String::new();
    for s in studies {
        text.push_str(&serde_json::to_string(s).expect("studies serialize"));
        text.push('\n');
    }
    text
}
