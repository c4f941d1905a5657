//! `mcvar spectrum`.

use super::Domain;
use super::output::{emit_bytes, json_compact};
use super::own;
use clap::ValueEnum;
use mcvar::experiment::Progress;
use mcvar::experiment::study::build_sampler;
use mcvar::io::points::{check_unit_vectors, read_txt};
use mcvar::sampler::sphere::{SphereDomain, sphere_sampler};
use mcvar::scene::png::encode_gray8;
use mcvar::spatial::anisotropy::anisotropy;
use mcvar::spatial::nyquist::nyquist_summary;
use mcvar::spectrum::SpectrumGrid;
use mcvar::spectrum::angular::AngularEstimator;
use mcvar::spectrum::angular_fast::FAST_TOLERANCE;
use mcvar::spectrum::angular_mean::{
    check_angular_budget, check_lmax, mean_angular_power, mean_angular_power_bounded,
    mean_angular_spectrum_of_est,
};
use mcvar::spectrum::estimator::{DEFAULT_TOLERANCE, Estimator, choose};
use mcvar::spectrum::image::{image_side, periodogram_image};
use mcvar::spectrum::mean::{
    check_grid, check_mean_budget, mean_periodogram_est, mean_periodogram_of_est,
};
use mcvar::spectrum::model::tabulate;
use mcvar::spectrum::nufft::check_tolerance;
use mcvar::spectrum::radial::radial_mean;
use mcvar::{Error, Param, Result};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Json,
    Csv,
    Npy,
}

/// Mean periodogram and radial mean spectrum of a sampler or of point sets in a file
///
/// Torus: the mean periodogram P_S(ω) = |Σ_k e^{−2πiω·s_k}|²/N on the integer
/// grid ‖ω‖∞ ≤ K (--max-freq), averaged over realizations, and its radial
/// mean. --input reads the txt format of `mcvar sample` (coordinates are
/// taken modulo 1; all realizations must have the same N). --closed-form
/// tabulates the sampler's exact mean spectrum instead (white: 1; jittered:
/// E–40; the grid: N on kZ^d; Latin hypercube: see
/// src/spectrum/latin_hypercube.rs), with realizations 0.
///
/// --estimator exact is the direct sum; nufft the type-1 non-uniform FFT of
/// Barnett, Magland & af Klinteberg (2019), exponential-of-semicircle kernel,
/// written on rustfft (src/spectrum/nufft.rs). Its tolerance EPS is a
/// worst-case bound on the Fourier sums, max_ω |S̃(ω) − S(ω)| ≤ EPS·N, so
/// |P̃ − P| ≤ EPS(2√(N·P) + EPS·N); the plan widens its kernel until its own
/// measured per-point error meets EPS, and switches to compensated sums where
/// rounding would not. auto (the default, EPS 1e-9) picks by a cost model
/// fitted on this machine (src/spectrum/estimator.rs). Measured errors and
/// times: benches/README.md.
///
/// Sphere and hemisphere: --lmax L instead of --max-freq, and the mean angular
/// spectrum P̆_S(l) = (4π/(N(2l+1))) Σ_m |Σ_k Y_l^m(s_k)|², l = 0..L
/// (P̆_S(0) = N, white noise 1). --estimator direct is the SH sum, addition
/// the addition theorem (both exact to rounding), auto (the default) the
/// cheaper of these two; fast a type-1 NUFFT of the points on the doubled
/// sphere and a Wigner-d conversion (src/spectrum/angular_fast.rs), whose
/// Fourier sums are within EPS·N (--tolerance, default 1e-12), and whose
/// output adds the worst-case bound on |P̃ − P| per l (json `bound`, csv
/// column `bound`). On H² it is the spectrum of the symmetrized set
/// {±s_k}, halved so that white noise is again 1: even l only.
///
/// csv output: the radial mean, `frequency,power,count`; on the sphere
/// `l,power`. json output (one line), torus:
///   domain, source (the sampler's spec or the input file), seed (null for
///   files), n, dim, realizations, max_freq (K), dc (P_S(0) = N);
///   power: the mean periodogram as nested arrays of depth d, each of length
///   2K+1, indexed [ω_1+K][ω_2+K]…; in 2-D a (2K+1)×(2K+1) array
///   [ωx+K][ωy+K]. The DC entry holds N;
///   radial: a list of {frequency, power, count}: bin j = round(|ω|) holds
///   j − ½ ≤ |ω| < j + ½, for j = 1..K (shells beyond K leave the grid); DC is
///   excluded; power is the mean over the bin's count frequencies;
///   anisotropy: per bin of radial, {frequency, ratio, db, count}: Lagae &
///   Dutré (2008)'s variance of the power over the annulus / its squared
///   mean, and 10·log10 of it (white noise: ≈ 0 dB for one realization,
///   ≈ −10·log10 R dB for R; src/spatial/anisotropy.rs);
///   effective_nyquist (ν_eff·2/√N, psa's unit: a √N×√N grid's Nyquist is 1),
///   effective_nyquist_frequency (ν_eff, cycles per unit), oscillation (Ω)
///   and oscillation_ring ([ν_osc, ν_end]): Heck, Schlömer & Deussen
///   (2013)'s measures as psa computes them, from radial
///   (src/spatial/nyquist.rs); null where the grid's K is too small.
/// Sphere and hemisphere: domain, source, seed, n, realizations, lmax, and
/// angular: the list of P̆_S(l) for l = 0..L, normalized so that white noise
/// gives 1 (P̆_S(0) = N). numpy.asarray(json.load(f)["power"]) is the grid.
///
/// --image FILE.png (torus, d = 2) also writes the grid as an 8-bit gray
/// PNG, beside the output above: DC at the centre, ω_x to the right, ω_y up;
/// gray 255·(log10 P + 2)/4, rounded and clamped: P ≤ 1e-2 black, P ≥ 1e2 white, white
/// noise (P = 1) the middle gray 128; DC (= N) white. Each frequency is a
/// square of s×s pixels, s the least integer with s(2K+1) ≥ 512, so the
/// picture is s(2K+1) pixels wide (527 at K = 8, 2K+1 from K = 256)
/// (src/spectrum/image.rs).
///
/// npy output: the grid alone as a float64 array of shape (2K+1,)*d in C
/// order, indexed like json's power (DC at [K, K, …]); on the sphere the
/// angular spectrum, shape (L+1,). NumPy's format 1.0 (`numpy.load`).
///
/// Examples:
///
///     $ mcvar spectrum --sampler jittered --n 64 --realizations 100 --max-freq 8 --format csv
///     frequency,power,count
///     1,7.139897997154852e-2,8
///     2,2.0011991430546186e-1,12
///     3,3.898465067926896e-1,16
///     4,5.883054417663991e-1,32
///     5,7.940035986024283e-1,28
///     6,8.997851387377885e-1,40
///     7,9.758925733067059e-1,40
///     8,1.0060712169957944e0,48
///
///     $ mcvar spectrum --domain sphere --sampler healpix-jittered --n 192 --realizations 100 --lmax 8 --format csv
///     l,power
///     0,1.9200000000000003e2
///     1,9.78013469089696e-3
///     2,3.489053690393846e-2
///     3,7.230170112980158e-2
///     4,1.076812980900802e-1
///     5,1.4958948482464476e-1
///     6,2.1027095260802203e-1
///     7,2.885021006508179e-1
///     8,3.4398207903062283e-1
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The domain.
    #[arg(long, value_enum, default_value = "torus")]
    domain: Domain,
    #[command(flatten)]
    source: super::source::SamplerSource,
    /// The dimension d (with --sampler).
    #[arg(long, default_value_t = 2, conflicts_with = "input")]
    dim: usize,
    /// Tabulate the sampler's closed-form mean spectrum ⟨P_S⟩ (white, E-40 for
    /// jittered, the grid, Latin hypercube) instead of measuring periodograms.
    #[arg(long, requires = "sampler", conflicts_with = "input")]
    closed_form: bool,
    /// Read point sets in the txt format instead (one point per line, `#`
    /// between realizations; `-` reads standard input). The file sets N, d and
    /// the realizations, so --sampler, --n, --dim, --realizations and --seed
    /// are errors beside it. Lines are capped at 64 KiB and the points at 2^26
    /// (src/io/points.rs).
    #[arg(long)]
    input: Option<PathBuf>,
    /// The largest frequency K on the torus: the grid is ‖ω‖∞ ≤ K.
    #[arg(long)]
    max_freq: Option<u64>,
    /// The periodogram estimator on the torus: exact (the direct sum, exact to
    /// rounding), nufft (a type-1 non-uniform FFT to --tolerance), or auto
    /// (whichever a measured cost model predicts faster) [default: auto].
    /// On the sphere and hemisphere: direct, addition, fast (NUFFT on the
    /// doubled sphere, to --tolerance) or auto (the cheaper exact one; fast
    /// at 1e-12 where the exact sums would cost over 1e7 terms and over
    /// half its own count, from N = 3072 at L = 4⌈√N⌉ + 16).
    #[arg(long, value_name = "exact|nufft|auto")]
    estimator: Option<String>,
    /// The NUFFT's tolerance EPS from 1e-12 to 1e-3: its Fourier sums are
    /// within EPS·N of the exact ones [default: 1e-9 on the torus, 1e-12
    /// for the sphere's fast estimator].
    #[arg(long, value_name = "EPS", allow_hyphen_values = true)]
    tolerance: Option<String>,
    /// The largest degree L on the sphere or hemisphere.
    #[arg(long)]
    lmax: Option<usize>,
    /// json: the grid and the radial mean; csv: the radial mean; npy: the grid (the angular spectrum on the sphere).
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    /// Output file (default: stdout).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write the 2-D grid as a log-scaled gray PNG (torus, d = 2): DC at
    /// the centre, ω_y up, P from 1e-2 (black) to 1e2 (white), P = 1 gray 128.
    #[arg(long, value_name = "FILE.png")]
    image: Option<PathBuf>,
    /// With --image: two strips under the picture, as psa draws them: the
    /// radial mean (log10 P from -2 to 2, guide at P = 1) and the anisotropy
    /// in dB (-30 to 30; guides at 0 dB, one realization's white-noise value,
    /// and at -10 log10 R, the mean of R realizations').
    #[arg(long, requires = "image")]
    profiles: bool,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
}

/// The grid as nested arrays, depth d, indexed [ω_1 + K][ω_2 + K]…
fn nested(grid: &SpectrumGrid, level: usize, offset: usize) -> Value {
    let side = grid.side();
    if level + 1 == grid.dim {
        return Value::from(grid.power[offset..offset + side].to_vec());
    }
    let stride = side.pow((grid.dim - level - 1) as u32);
    Value::Array(
        (0..side)
            .map(|i| nested(grid, level + 1, offset + i * stride))
            .collect(),
    )
}

/// `values` as NPY bytes of `shape`.
fn npy(shape: &[u64], values: &[f64]) -> Result<Vec<u8>> {
    mcvar::io::npy::to_bytes(shape, values).map_err(|e| {
        Error::param(
            own("--format"),
            "npy",
            format!("an array npyz can write ({e})"),
        )
    })
}

/// --estimator and --tolerance as an [`Estimator`], checked.
fn estimator(a: &Args) -> Result<Estimator> {
    let tolerance = match &a.tolerance {
        None => DEFAULT_TOLERANCE,
        Some(t) => t
            .trim()
            .parse::<f64>()
            .map_err(|_| Error::param(Param::Tolerance, t, "a number from 1e-12 to 1e-3"))?,
    };
    let est = match a.estimator.as_deref().map(str::trim) {
        None | Some("auto") => Estimator::Auto { tolerance },
        Some("nufft") => Estimator::Nufft { tolerance },
        Some("exact") => Estimator::Exact,
        Some(other) => {
            return Err(Error::param(
                own("--estimator"),
                other,
                "exact, nufft or auto",
            ));
        }
    };
    // A tolerance is checked even beside --estimator exact: a bad value is a typo.
    Estimator::Auto { tolerance }.check().map_err(|_| {
        let given = a.tolerance.as_deref().unwrap_or_default();
        Error::param(Param::Tolerance, given, "a number from 1e-12 to 1e-3")
    })?;
    Ok(est)
}

pub fn run(a: Args) -> Result<()> {
    if let Some(domain) = a.domain.spherical() {
        return run_spherical(a, domain);
    }
    let estimator = estimator(&a)?;
    if a.lmax.is_some() {
        return Err(Error::param(
            Param::Lmax,
            "set",
            "--lmax is for --domain sphere|hemisphere; use --max-freq on the torus",
        ));
    }
    let max_freq = a
        .max_freq
        .ok_or_else(|| Error::param(Param::MaxFreq, "(missing)", "the torus needs --max-freq K"))?;
    let (source, grid) = match (&a.source.sampler, &a.input) {
        (Some(spec), _) => {
            let sampler = build_sampler(spec, a.dim, false)?;
            let n = a
                .source
                .n
                .ok_or_else(|| Error::param(Param::N, "(missing)", "--sampler needs --n"))?;
            if a.closed_form {
                if a.estimator.is_some() || a.tolerance.is_some() {
                    return Err(Error::param(
                        own("--estimator"),
                        "set",
                        "--estimator and --tolerance are for measured periodograms; drop --closed-form",
                    ));
                }
                check_grid(a.dim, max_freq)?;
                check_output(a.dim, max_freq, a.format)?;
                check_image(a.image.as_deref(), a.dim, max_freq)?;
                sampler.check_n(n)?;
                let model = sampler.spectrum_model(n).ok_or_else(|| {
                    Error::param(
                        own("--closed-form"),
                        sampler.spec(),
                        "a sampler with a closed-form spectrum",
                    )
                })?;
                (
                    format!("{} (closed form: {})", sampler.spec(), model.describe()),
                    tabulate(model.as_ref(), n, max_freq),
                )
            } else {
                sampler.check_n(n)?;
                check_grid(a.dim, max_freq)?;
                check_output(a.dim, max_freq, a.format)?;
                check_image(a.image.as_deref(), a.dim, max_freq)?;
                let est = resolve(estimator, a.dim, n, max_freq)?;
                // Refused before the progress line says it starts.
                check_mean_budget(
                    None,
                    a.dim,
                    n,
                    a.source.realizations,
                    max_freq,
                    Param::Realizations,
                )?;
                let progress = Progress::new(!a.quiet);
                progress.note(&format!(
                    "{}: mean periodogram of {} realizations, N = {n}, K = {}, {}",
                    sampler.spec(),
                    a.source.realizations,
                    max_freq,
                    describe(est)
                ));
                let grid = mean_periodogram_est(
                    sampler.as_ref(),
                    n,
                    a.source.realizations,
                    a.source.seed,
                    max_freq,
                    est,
                )?;
                progress.note("done");
                (sampler.spec(), grid)
            }
        }
        (None, Some(path)) => {
            let sets = read_txt(path, true)?;
            let (dim, n) = sets.first().map_or((a.dim, 0), |s| (s.dim, s.len()));
            check_grid(dim, max_freq)?;
            check_output(dim, max_freq, a.format)?;
            check_image(a.image.as_deref(), dim, max_freq)?;
            let est = resolve(estimator, dim, n, max_freq)?;
            (
                path.display().to_string(),
                mean_periodogram_of_est(&sets, max_freq, est)?,
            )
        }
        (None, None) => {
            return Err(Error::param(
                own("--sampler"),
                "(missing)",
                "give --sampler NAME --n N or --input FILE",
            ));
        }
    };
    let radial = radial_mean(&grid);
    // The anisotropy, for the JSON and the picture's profiles.
    let aniso = (matches!(a.format, Format::Json) || a.profiles).then(|| anisotropy(&grid));
    let text: Vec<u8> = match a.format {
        Format::Json => {
            let summary = nyquist_summary(&radial, grid.n);
            json_compact(&json!({
            "domain": "torus",
            "source": source,
            "seed": a.source.sampler.as_ref().map(|_| a.source.seed),
            "n": grid.n,
            "dim": grid.dim,
            "realizations": grid.realizations,
            "max_freq": grid.k,
            "dc": grid.n,
            "power": nested(&grid, 0, 0),
            "radial": radial,
            "anisotropy": aniso,
            "effective_nyquist": summary.effective_nyquist,
            "effective_nyquist_frequency": summary.effective_nyquist_frequency,
            "oscillation": summary.oscillation,
            "oscillation_ring": summary.oscillation_ring,
            }))
            .into()
        }
        Format::Csv => {
            let mut out = String::from("frequency,power,count\n");
            for b in &radial {
                let _ = writeln!(out, "{},{:e},{}", b.frequency, b.power, b.count);
            }
            out.into()
        }
        Format::Npy => npy(&vec![grid.side() as u64; grid.dim], &grid.power)?,
    };
    // The picture first: a failed write (exit 1) leaves stdout empty.
    if let Some(path) = &a.image {
        let mut img = periodogram_image(&grid).ok_or_else(|| image_dim_error(path, grid.dim))?;
        if a.profiles {
            let r: Vec<(f64, f64)> = radial.iter().map(|b| (b.frequency, b.power)).collect();
            let db: Vec<(f64, f64)> = aniso
                .iter()
                .flatten()
                .filter_map(|b| b.db.map(|d| (b.frequency, d)))
                .collect();
            let fmax = r.iter().map(|p| p.0).fold(1.0, f64::max);
            let white_db = -10.0 * (grid.realizations.max(1) as f64).log10();
            img = mcvar::spectrum::image::with_profiles(img, &r, &db, fmax, white_db);
        }
        let png = encode_gray8(&img.pixels, img.width, img.height)?;
        mcvar::io::output::write_file(path, png)?;
    }
    emit_bytes(a.out.as_deref(), &text)
}

fn image_dim_error(path: &std::path::Path, dim: usize) -> Error {
    Error::param(
        own("--image"),
        path.display(),
        format!(
            "a picture of a 2-D spectrum, and this one is d = {dim} (use --dim 2 or an --input of 2-D points)"
        ),
    )
}

/// Refuses --image outside d = 2, and a picture over the memory budget
/// (its s(2K+1) squared bytes, and as much again for the PNG encoder's
/// buffers), before anything is computed.
fn check_image(image: Option<&std::path::Path>, dim: usize, k: u64) -> Result<()> {
    let Some(path) = image else {
        return Ok(());
    };
    if dim != 2 {
        return Err(image_dim_error(path, dim));
    }
    let side = image_side(k);
    mcvar::budget::check_memory(
        Param::MaxFreq,
        k,
        2.0 * side * side,
        &format!("the {side:.0}x{side:.0} --image"),
    )
}

/// Refuses an output over the memory budget, before anything is computed.
/// Beside the grid ((2K+1)^d doubles), json builds a tree of one
/// serde_json Value per frequency (32 bytes, plus 24 per row's Vec) and its
/// text (at most 25 bytes a number: 17 digits, a sign, an exponent and a
/// comma); the radial mean is K + 1 bins either way.
fn check_output(dim: usize, k: u64, format: Format) -> Result<()> {
    let cells = (2.0 * k as f64 + 1.0).powi(dim as i32);
    let per = match format {
        Format::Json => 8.0 + 32.0 + 24.0 / (2.0 * k as f64 + 1.0) + 25.0,
        Format::Csv => 8.0,
        Format::Npy => 16.0,
    };
    mcvar::budget::check_memory(
        Param::MaxFreq,
        k,
        cells * per + 128.0 * (k as f64 + 1.0),
        &format!(
            "the {:?} output of the (2K+1)^{dim} = {cells:.0} grid",
            format
        )
        .to_lowercase(),
    )
}

/// Auto resolved for (d, N, K), so that the progress line can name it.
fn resolve(est: Estimator, dim: usize, n: usize, k: u64) -> Result<Estimator> {
    match est {
        Estimator::Auto { tolerance } => choose(dim, n, k, tolerance),
        other => Ok(other),
    }
}

fn describe(est: Estimator) -> String {
    match est {
        Estimator::Nufft { tolerance } => format!("NUFFT to tolerance {tolerance:e}"),
        _ => "exact kernel".to_string(),
    }
}

/// --estimator and --tolerance on the sphere, checked: --tolerance only beside fast.
fn angular_estimator(a: &Args) -> Result<AngularEstimator> {
    let est = match a.estimator.as_deref().map(str::trim) {
        None | Some("auto") => AngularEstimator::Auto,
        Some("direct") => AngularEstimator::Direct,
        Some("addition") => AngularEstimator::Addition,
        Some("fast") => {
            let tolerance = match &a.tolerance {
                None => FAST_TOLERANCE,
                Some(t) => t.trim().parse::<f64>().map_err(|_| {
                    Error::param(Param::Tolerance, t, "a number from 1e-12 to 1e-3")
                })?,
            };
            check_tolerance(tolerance)?;
            return Ok(AngularEstimator::Fast { tolerance });
        }
        Some(other) => {
            return Err(Error::param(
                own("--estimator"),
                other,
                "direct, addition, fast or auto on the sphere",
            ));
        }
    };
    if let Some(t) = &a.tolerance {
        return Err(Error::param(
            Param::Tolerance,
            t,
            "a tolerance beside --estimator fast (the other sphere estimators are exact)",
        ));
    }
    Ok(est)
}

/// `spectrum` on S² or H²: the mean angular spectrum.
fn run_spherical(a: Args, domain: SphereDomain) -> Result<()> {
    let est = angular_estimator(&a)?;
    let fast = matches!(est, AngularEstimator::Fast { .. });
    if a.max_freq.is_some() {
        return Err(Error::param(
            Param::MaxFreq,
            "set",
            "--max-freq is for the torus; use --lmax L on the sphere",
        ));
    }
    if a.closed_form {
        return Err(Error::param(
            own("--closed-form"),
            "set",
            "closed-form spectra are tabulated on the torus only",
        ));
    }
    if a.image.is_some() {
        return Err(Error::param(
            own("--image"),
            "set",
            "the picture is of the torus's 2-D grid; the sphere's spectrum is a list over l",
        ));
    }
    let lmax = a
        .lmax
        .ok_or_else(|| Error::param(Param::Lmax, "(missing)", "the sphere needs --lmax L"))?;
    check_lmax(lmax)?;
    let hemi = domain == SphereDomain::Hemisphere;
    let (source, (spectrum, bound)) = match (&a.source.sampler, &a.input) {
        (Some(spec), _) => {
            let sampler = sphere_sampler(spec, false, hemi)?;
            let n = a
                .source
                .n
                .ok_or_else(|| Error::param(Param::N, "(missing)", "--sampler needs --n"))?;
            sampler.check_n(n)?;
            // Refused before the progress line says it starts.
            check_angular_budget(
                n,
                a.source.realizations,
                lmax,
                est,
                false,
                Param::Realizations,
            )?;
            let progress = Progress::new(!a.quiet);
            let how = match est {
                AngularEstimator::Fast { tolerance } => {
                    format!(", fast (NUFFT to tolerance {tolerance:e})")
                }
                AngularEstimator::Direct => ", direct".to_string(),
                AngularEstimator::Addition => ", addition".to_string(),
                AngularEstimator::Auto => String::new(),
            };
            progress.note(&format!(
                "{}: angular spectrum of {} realizations, N = {n}, L = {lmax}{how}",
                sampler.spec(),
                a.source.realizations
            ));
            let s = if fast {
                mean_angular_power_bounded(
                    sampler.as_ref(),
                    n,
                    a.source.realizations,
                    a.source.seed,
                    lmax,
                    est,
                )?
            } else {
                let s = mean_angular_power(
                    sampler.as_ref(),
                    n,
                    a.source.realizations,
                    a.source.seed,
                    lmax,
                    est,
                )?;
                (s, vec![])
            };
            progress.note("done");
            (sampler.spec(), s)
        }
        (None, Some(path)) => {
            let sets = read_txt(path, false)?;
            check_unit_vectors(&sets, &path.display().to_string(), hemi)?;
            (
                path.display().to_string(),
                mean_angular_spectrum_of_est(&sets, lmax, hemi, est)?,
            )
        }
        (None, None) => {
            return Err(Error::param(
                own("--sampler"),
                "(missing)",
                "give --sampler NAME --n N or --input FILE",
            ));
        }
    };
    let text: Vec<u8> = match a.format {
        Format::Json => {
            let mut v = json!({
                "domain": if hemi { "hemisphere" } else { "sphere" },
                "source": source,
                "seed": a.source.sampler.as_ref().map(|_| a.source.seed),
                "n": spectrum.n,
                "realizations": spectrum.realizations,
                "lmax": spectrum.lmax,
                "angular": spectrum.power,
            });
            // Only the fast estimator adds keys: every other output is as it was.
            if let AngularEstimator::Fast { tolerance } = est {
                v["estimator"] = json!("fast");
                v["tolerance"] = json!(tolerance);
                v["bound"] = json!(bound);
            }
            json_compact(&v).into()
        }
        Format::Csv => {
            let mut out = String::from(if fast { "l,power,bound\n" } else { "l,power\n" });
            for (l, p) in spectrum.power.iter().enumerate() {
                if fast {
                    let _ = writeln!(out, "{l},{p:e},{:e}", bound[l]);
                } else {
                    let _ = writeln!(out, "{l},{p:e}");
                }
            }
            out.into()
        }
        Format::Npy => npy(&[spectrum.power.len() as u64], &spectrum.power)?,
    };
    emit_bytes(a.out.as_deref(), &text)
}
