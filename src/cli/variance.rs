//! `mcvar variance`.

use super::Domain;
use super::output::{emit, json};
use super::own;
use clap::ValueEnum;
use mcvar::experiment::study::run_sphere_study;
use mcvar::experiment::{PredictMode, Progress, Recipe, Study, run_study};
use mcvar::spectrum::angular_mean::check_lmax;
use mcvar::variance::PredictionOptions;
use mcvar::{Error, Param, Result};
use std::fmt::Write as _;
use std::path::PathBuf;

/// A randomization applied on top of the sampler.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ScrambleArg {
    /// Nested uniform scrambling in base 2 (Owen 1995) of each trial's set.
    Owen,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Json,
    Table,
}

/// Measured variance beside the variance predicted by E-10, and the convergence slope
///
/// Measures Var(I_N) over --trials trials (default 1000) at each N, beside
/// E–10's prediction on the torus (S–24 on S², its analogue on H²), and fits
/// the slope of log variance against log N. Samplers are shifted by default
/// (§3.1); --no-shift runs them as they are, to study the non-homogeneous
/// case, where E–10 does not hold and the output says so. --predict measured
/// uses a mean periodogram of --spectrum-realizations (100) realizations up to
/// --max-freq (64) instead of the closed form. --target-fraction (1e-3) sets
/// the truncation target of the E–10 sum.
///
/// On --domain sphere|hemisphere the integrands are sh (real Y_lm, keys l, m;
/// even l on H²) and cap (key theta, the half-angle in degrees about +z; at
/// most 90 on H²); samplers are rotated unless --no-rotate; the prediction
/// uses white noise's exact spectrum or a spectrum measured from
/// --spectrum-realizations realizations (one for fixed patterns) up to --lmax
/// (default 4⌈√N⌉ + 16, for fixed patterns 8⌈√N⌉ + 16, doubled once where
/// the truncation estimate there exceeds 10% of the predicted variance).
///
/// --integrand image[:path=FILE] (torus) and envmap[:path=FILE] (sphere,
/// hemisphere) are the Rec. 709 luminance of a Radiance .hdr or OpenEXR file
/// as piecewise-constant pixels (default: the shipped
/// paper/data/venice_sunset_1k.hdr, compiled into the binary; paths cannot
/// contain commas); a missing, truncated or corrupt file, another format or a
/// zero-size image is a one-line error naming the file, exit code 2.
///
/// `rare` in the flag column marks the rows where the trials expect fewer
/// than 30 points in the smallest set holding half of ∫F² (a map's sun, the
/// disk of radius σ√(ln 2) of a narrow Gaussian, half a small disk or cap),
/// for every integrand, and a note under the table says so.
///
/// --dim D (torus only, default 2) runs on T^D, D = 1 to 4, with every
/// sampler implemented in D (white, jittered, regular, latin-hypercube) and
/// the integrands of T^d: gaussian, ball (r, the indicator of a ball;
/// an interval in d = 1) and box (side, an axis-aligned cube), each centred
/// by cx, cy, cz, cw (as many as D); disk and image are 2-D only.
///
/// --sampler file:path=P reads realizations from a point file (txt as
/// `mcvar sample` writes it, or .npy of shape (R, N, d) or (N, d), float64 or
/// float32); P runs to the end of the spec and may contain {n}, one file per
/// N. Realizations are the trials: all of them unless --trials T (the first
/// T; more than the file holds is an error); with one file of one N, --n may
/// be left out. --sampler cmd:TEMPLATE runs a generator command without a
/// shell, with {n} {seed} {realization} {realizations} {dim} {out} replaced,
/// and reads its standard output (or the file {out}); with {realization} once
/// per realization, else once per N for all of them; --cmd-timeout SECONDS
/// (default 600, or MCVAR_CMD_TIMEOUT) limits each run. The prediction of a
/// sampler from outside uses the spectrum measured from min(R,
/// --spectrum-realizations) of its realizations. Shifts (rotations) are drawn
/// as for every sampler; --no-shift (--no-rotate) studies the sets exactly as
/// given.
///
/// Table columns and flags: paper/reference.md. --format json writes one
/// Study (rustdoc of mcvar::experiment::Study; field list in
/// paper/reference.md).
///
/// Examples:
///
///     $ mcvar variance --sampler jittered --integrand disk --n 16,64,256,1024
///     # jittered:dim=2+shift on disk:r=0.25,cx=0.5,cy=0.5 (exact integral 0.19634954084936207)
///            n           mean     variance       var_se       flag    predicted    ratio      z
///           16   0.1988750000    3.8354e-3      1.73e-4               3.9931e-3    1.041   -0.9
///           64   0.1971250000    4.9526e-4      2.02e-5               5.0673e-4    1.023   -0.6
///          256   0.1958203125    6.5390e-5      2.97e-6               6.3572e-5    0.972    0.6
///         1024   0.1962548828    7.8659e-6      3.37e-7               7.9537e-6    1.011   -0.3
///     slope -1.485 (se 0.010, measurement se 0.014)
///
///     $ mcvar variance --domain hemisphere --sampler healpix-jittered --integrand cap:theta=45 --n 48,192,768
///     # healpix-jittered+rotate+fold on cap:theta=45 (exact integral 1.84030236902122)
///            n           mean     variance       var_se       flag    predicted    ratio      z
///           48   1.8391406993    4.9046e-2      2.30e-3               5.1028e-2    1.040   -0.8
///          192   1.8415623436    5.9055e-3      2.65e-4               6.3801e-3    1.080   -1.7
///          768   1.8397379291    8.2710e-4      3.96e-5               7.9473e-4    0.961    0.8
///     slope -1.472 (se 0.031, measurement se 0.024)
///
///     $ mcvar variance --integrand image --sampler jittered --n 16,256,4096
///     # jittered:dim=2+shift on image:path=builtin:venice_sunset_1k.hdr (exact integral 0.4251250931227776)
///            n           mean     variance       var_se       flag    predicted    ratio      z
///           16   0.4234730233    6.7298e-3      3.45e-4       rare    6.8018e-1  101.070 -1954.2
///          256   0.4224498435    1.7416e-2      1.69e-2       rare    4.2075e-2    2.416   -1.5
///         4096   0.4219658766    1.4787e-3      5.77e-4       rare    2.5765e-3    1.742   -1.9
///     # rare: half of ∫F² sits on a tiny part of the domain, and the trials expect only 0.03 points in it at N = 16 (under 30 at the rows marked): ...
///     slope -0.273 (se 0.356, measurement se 0.071)
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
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
    /// The dimension d of the torus T^d (1 to 4; default 2).
    #[arg(long)]
    dim: Option<usize>,
    /// The N values, comma-separated (may be left out for a file:path=P of sets of one N).
    #[arg(long)]
    n: Option<String>,
    /// Trials per N [default: 1000; for a file sampler, all its realizations].
    #[arg(long)]
    trials: Option<usize>,
    /// The seed.
    #[arg(long, default_value_t = 2015)]
    seed: u64,
    /// Do not homogenize on the torus: run the sampler without the random toroidal shift.
    #[arg(long)]
    no_shift: bool,
    /// Scramble each trial's set on the torus (owen: nested uniform scrambling in base 2), before the
    /// shift; what --predict walsh predicts. A file's R realizations are reused cyclically, each trial
    /// scrambled afresh.
    #[arg(long, value_enum)]
    scramble: Option<ScrambleArg>,
    /// Do not homogenize on the sphere or hemisphere: run the sampler without the random rotation.
    #[arg(long)]
    no_rotate: bool,
    /// Largest degree of measured angular spectra (sphere, hemisphere); default 4*ceil(sqrt(N)) + 16 (8*ceil(sqrt(N)) + 16 for fixed patterns), doubled once where the truncation estimate exceeds 10% of the variance.
    #[arg(long)]
    lmax: Option<usize>,
    /// Where the predicted variance's spectrum comes from.
    #[arg(long, value_enum, default_value = "auto")]
    predict: PredictMode,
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
                Error::param(
                    Param::N,
                    mcvar::error::excerpt(text),
                    "a comma-separated list of positive integers",
                )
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
    let walsh = s.rows.iter().any(|r| {
        r.prediction
            .as_ref()
            .is_some_and(|p| p.model.starts_with("walsh"))
    });
    if walsh {
        out.push_str("# nested uniform scrambling: predicted by the Walsh prediction (Owen 1997), the unscrambled set's gains times the integrand's Walsh components\n");
    } else if !s.homogeneous {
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
            // Rare first: with no point in the concentrated set a trial's
            // estimate can be exactly constant, a zero variance that is not
            // rounding.
            if !r.measurement_trusted() {
                "rare"
            } else if m.resolution_limited {
                "fp-limit"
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
             ratio, z and the slope are not to be trusted there; the prediction is the variance \
             (raise --trials)",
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
            own("--no-rotate/--lmax"),
            "set",
            "these are for --domain sphere|hemisphere",
        ));
    }
    if a.domain != Domain::Torus && a.dim.is_some() {
        return Err(Error::param(
            own("--dim"),
            "set",
            "--dim is for --domain torus (the sphere and hemisphere are 2-D)",
        ));
    }
    if a.domain != Domain::Torus && a.scramble.is_some() {
        return Err(Error::param(
            own("--scramble"),
            "owen",
            "--scramble is for --domain torus",
        ));
    }
    if a.domain != Domain::Torus && a.no_shift {
        return Err(Error::param(
            own("--no-shift"),
            "set",
            "--no-shift is for the torus; use --no-rotate",
        ));
    }
    if let Some(l) = a.lmax {
        check_lmax(l)?;
    }
    if !(a.target_fraction > 0.0 && a.target_fraction < 1.0) {
        return Err(Error::param(
            own("--target-fraction"),
            mcvar::params::num(a.target_fraction),
            "a fraction in (0, 1)",
        ));
    }
    let recipe = Recipe {
        seed: a.seed,
        n: match &a.n {
            Some(n) => parse_n_list(n)?,
            None => Vec::new(),
        },
        trials: a.trials.unwrap_or(1000),
        // Without --trials a file sampler runs all its realizations; with
        // it, the first T, and T > R is an error.
        held: if a.trials.is_some() {
            mcvar::experiment::HeldTrials::Exact
        } else {
            mcvar::experiment::HeldTrials::All
        },
        shift: !a.no_shift,
        dim: a.dim.unwrap_or(2),
        predict: a.predict,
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
        None if a.scramble.is_some() => {
            let f = mcvar::integrand::torus_integrand(&a.integrand, recipe.dim)?;
            let s = mcvar::sampler::Scrambled::new(mcvar::sampler::torus_sampler(
                &a.sampler, recipe.dim,
            )?);
            let s: Box<dyn mcvar::sampler::TorusSampler> = if recipe.shift {
                Box::new(mcvar::sampler::Shifted { inner: s })
            } else {
                Box::new(s)
            };
            mcvar::experiment::study::run_study_with(s.as_ref(), f.as_ref(), &recipe, &progress)?
        }
        None => run_study(&a.sampler, &a.integrand, &recipe, &progress)?,
        Some(d) => run_sphere_study(&a.sampler, &a.integrand, d, &recipe, &progress)?,
    };
    let text = match a.format {
        Format::Json => json(&study),
        Format::Table => table(&study),
    };
    emit(a.out.as_deref(), &text)
}
