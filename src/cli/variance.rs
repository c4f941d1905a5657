//! `mcvar variance`.

use super::Domain;
use super::output::{emit, json};
use clap::ValueEnum;
use mcvar::experiment::study::run_sphere_study;
use mcvar::experiment::{PredictMode, Progress, Recipe, Study, run_study};
use mcvar::spectrum::angular_mean::check_lmax;
use mcvar::variance::PredictionOptions;
use mcvar::{Error, Result};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Json,
    Table,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Predict {
    /// The closed form where there is one (torus samplers, white noise on the sphere), measured otherwise.
    Auto,
    /// The sampler's closed-form mean spectrum.
    ClosedForm,
    /// A mean periodogram measured from the sampler.
    Measured,
    /// No prediction.
    None,
}

#[derive(clap::Args)]
pub struct Args {
    /// The domain.
    #[arg(long, value_enum, default_value = "torus")]
    domain: Domain,
    /// The sampler, NAME[:key=value,...]; see `mcvar list`.
    #[arg(long)]
    sampler: String,
    /// The integrand, NAME[:key=value,...], e.g. disk:r=0.3.
    #[arg(long)]
    integrand: String,
    /// The N values, comma-separated.
    #[arg(long)]
    n: String,
    /// Trials per N.
    #[arg(long, default_value_t = 1000)]
    trials: usize,
    /// The seed.
    #[arg(long, default_value_t = 2015)]
    seed: u64,
    /// Do not homogenize on the torus: run the sampler without the random toroidal shift.
    #[arg(long)]
    no_shift: bool,
    /// Do not homogenize on the sphere or hemisphere: run the sampler without the random rotation.
    #[arg(long)]
    no_rotate: bool,
    /// Largest degree of measured angular spectra (sphere, hemisphere); default 4*ceil(sqrt(N)) + 16.
    #[arg(long)]
    lmax: Option<usize>,
    /// Where the predicted variance's spectrum comes from.
    #[arg(long, value_enum, default_value = "auto")]
    predict: Predict,
    /// Realizations of the measured spectrum (--predict measured).
    #[arg(long, default_value_t = 100)]
    spectrum_realizations: usize,
    /// Largest frequency K of the measured spectrum (--predict measured).
    #[arg(long, default_value_t = 64)]
    max_freq: u64,
    /// Truncate E-10 once its bound is below this fraction of the prediction.
    #[arg(long, default_value_t = 1e-3)]
    target_fraction: f64,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// Output file (default: stdout).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
}

/// Parses `16,64,256`.
pub fn parse_n_list(text: &str) -> Result<Vec<usize>> {
    text.split(',')
        .map(|t| {
            t.trim().parse::<usize>().map_err(|_| {
                Error::param("--n", text, "a comma-separated list of positive integers")
            })
        })
        .collect()
}

fn table(s: &Study) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# {} on {} (exact integral {})",
        s.sampler, s.integrand, s.exact_integral
    );
    if !s.homogeneous {
        out.push_str("# not homogeneous: the spectral prediction does not apply (drop --no-shift / --no-rotate)\n");
    }
    let _ = writeln!(
        out,
        "{:>8} {:>14} {:>12} {:>12} {:>10} {:>12} {:>8} {:>6}",
        "n", "mean", "variance", "var_se", "flag", "predicted", "ratio", "z"
    );
    for r in &s.rows {
        let m = &r.measured;
        let opt = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |v| format!("{v:.p$e}"));
        let _ = writeln!(
            out,
            "{:>8} {:>14.10} {:>12.4e} {:>12.2e} {:>10} {:>12} {:>8} {:>6}",
            m.n,
            m.mean,
            m.variance,
            m.variance_se,
            if m.resolution_limited {
                "fp-limit"
            } else if !r.measurement_trusted() {
                "rare"
            } else {
                ""
            },
            opt(r.predicted_variance, 4),
            r.ratio.map_or("-".into(), |x| format!("{x:.3}")),
            r.z.map_or("-".into(), |x| format!("{x:.1}")),
        );
    }
    if let Some(r) = s.rows.iter().find(|r| !r.measurement_trusted()) {
        let _ = writeln!(
            out,
            "# rare: half of ∫F² sits on a tiny part of the domain, and the trials expect only {:.2} \
             points in it at N = {} (under {} at the rows marked): their variance misses it, so \
             ratio and z are not to be trusted there; the prediction is the variance (raise --trials)",
            r.rare_hits.unwrap_or(0.0),
            r.measured.n,
            mcvar::experiment::study::RARE_HITS
        );
    }
    match s.slope {
        Some(sl) => {
            let _ = writeln!(
                out,
                "slope {:.3} (se {}, measurement se {:.3})",
                sl.value,
                sl.se.map_or("-".into(), |e| format!("{e:.3}")),
                sl.se_measurement
            );
        }
        None => out.push_str("slope: not enough rows with a resolvable variance\n"),
    }
    out
}

pub fn run(a: Args) -> Result<()> {
    if a.domain == Domain::Torus && (a.no_rotate || a.lmax.is_some()) {
        return Err(Error::param(
            "--no-rotate/--lmax",
            "set",
            "these are for --domain sphere|hemisphere",
        ));
    }
    if a.domain != Domain::Torus && a.no_shift {
        return Err(Error::param(
            "--no-shift",
            "set",
            "--no-shift is for the torus; use --no-rotate",
        ));
    }
    if let Some(l) = a.lmax {
        check_lmax(l)?;
    }
    if !(a.target_fraction > 0.0 && a.target_fraction < 1.0) {
        return Err(Error::param(
            "--target-fraction",
            a.target_fraction,
            "a fraction in (0, 1)",
        ));
    }
    let recipe = Recipe {
        seed: a.seed,
        n: parse_n_list(&a.n)?,
        trials: a.trials,
        shift: !a.no_shift,
        dim: 2,
        predict: match a.predict {
            Predict::Auto => PredictMode::Auto,
            Predict::ClosedForm => PredictMode::ClosedForm,
            Predict::Measured => PredictMode::Measured,
            Predict::None => PredictMode::None,
        },
        prediction: PredictionOptions {
            target_fraction: a.target_fraction,
            ..PredictionOptions::default()
        },
        spectrum_realizations: a.spectrum_realizations,
        spectrum_max_freq: a.max_freq,
        rotate: !a.no_rotate,
        spectrum_lmax: a.lmax,
        ..Recipe::default()
    };
    let progress = Progress::new(!a.quiet);
    let study = match a.domain.spherical() {
        None => run_study(&a.sampler, &a.integrand, &recipe, &progress)?,
        Some(d) => run_sphere_study(&a.sampler, &a.integrand, d, &recipe, &progress)?,
    };
    let text = match a.format {
        Format::Json => json(&study),
        Format::Table => table(&study),
    };
    emit(a.out.as_deref(), &text)
}
