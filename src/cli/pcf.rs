//! `mcvar pcf`.

use super::Domain;
use super::output::{emit, json};
use super::own;
use clap::ValueEnum;
use mcvar::experiment::study::build_sampler;
use mcvar::io::points::{check_unit_vectors, read_txt};
use mcvar::sampler::sphere::sphere_sampler;
use mcvar::spatial::pcf::{
    CUTOFF, PcfDomain, PcfKernel, PcfPlan, check_pcf_work, mean_spacing, pcf_of,
};
use mcvar::spectrum::angular_mean::SpherePoints;
use mcvar::spectrum::mean::TorusPoints;
use mcvar::{Error, Param, Result};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Json,
    Csv,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum KernelArg {
    Gaussian,
    Box,
}

/// The pair correlation function g(r) of a sampler or of point sets in a file
///
/// g(r) on the torus T² (minimum-image distances) or the sphere S²
/// (geodesic distances, radians), averaged over realizations, at B bin
/// centres r_b = (b + ½)·r_max/B:
///
///   ĝ(r) = Σ_{i<j} w(r, ρ_ij) / (N(N−1)/2 · ∫ w(r, ρ) f(ρ) dρ),
///
/// f the distance density of two independent uniform points (2πρ on T² for
/// ρ ≤ ½; sin(ρ)/2 on S²), so that white noise gives E ĝ ≡ 1 exactly, at
/// every r. --kernel gaussian (Öztireli & Gross 2012): w = exp(−(r−ρ)²/2h²),
/// truncated at 4h, h = --bandwidth; --kernel box (psa's RDF): w = 1 when ρ
/// is in r's bin (--bandwidth is then not used). The definitions and their
/// derivation: src/spatial/pcf.rs.
///
/// Defaults, with ℓ the mean spacing (1/√N on T², √(4π/N) on S²): h = ℓ/8,
/// B = 100, r_max = 5ℓ, on T² at most ½ − 4h (gaussian) or ½ (box), on S²
/// at most π. On T², r_max + 4h ≤ ½ (gaussian) and r_max ≤ ½ (box).
/// --input reads the txt format of `mcvar sample` (T²: 2-D, coordinates
/// modulo 1; S²: unit vectors); all sets must have the same N.
///
/// csv: `r,g`. json: domain, kernel, bandwidth (gaussian), rmax, bins,
/// source, seed (null for files), n, realizations, r, g.
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The domain: torus (T², 2-D) or sphere (S²).
    #[arg(long, value_enum, default_value = "torus")]
    domain: Domain,
    #[command(flatten)]
    source: super::source::SamplerSource,
    /// Read point sets in the txt format instead (`#` between realizations;
    /// `-` reads standard input).
    #[arg(long)]
    input: Option<PathBuf>,
    /// The kernel.
    #[arg(long, value_enum, default_value = "gaussian")]
    kernel: KernelArg,
    /// The Gaussian kernel's standard deviation h [default: ℓ/8].
    #[arg(long, allow_hyphen_values = true)]
    bandwidth: Option<f64>,
    /// The largest distance r_max [default: 5ℓ, within the domain's limit].
    #[arg(long, allow_hyphen_values = true)]
    rmax: Option<f64>,
    /// The number of bins B.
    #[arg(long, default_value_t = 100)]
    bins: usize,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    format: Format,
    /// Output file (default: stdout).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(serde::Serialize)]
struct Doc<'a> {
    #[serde(flatten)]
    pcf: &'a mcvar::spatial::pcf::Pcf,
    source: &'a str,
    seed: Option<u64>,
}

/// The plan from the flags, N known.
fn plan(a: &Args, domain: PcfDomain, n: usize) -> Result<PcfPlan> {
    let ell = mean_spacing(domain, n.max(1));
    let kernel = match a.kernel {
        KernelArg::Box => {
            if let Some(h) = a.bandwidth {
                return Err(Error::param(
                    own("--bandwidth"),
                    h,
                    "a bandwidth for --kernel gaussian; the box kernel's width is --rmax/--bins",
                ));
            }
            PcfKernel::Box
        }
        KernelArg::Gaussian => PcfKernel::Gaussian {
            bandwidth: a.bandwidth.unwrap_or(ell / 8.0),
        },
    };
    let reach = match kernel {
        PcfKernel::Gaussian { bandwidth } if domain == PcfDomain::Torus => CUTOFF * bandwidth,
        _ => 0.0,
    };
    let rmax = a
        .rmax
        .unwrap_or_else(|| (5.0 * ell).min(domain.max_distance() - reach));
    let p = PcfPlan {
        domain,
        kernel,
        rmax,
        bins: a.bins,
    };
    p.check().map_err(flagged)?;
    Ok(p)
}

/// The library's names of the plan's parameters as this command's flags.
fn flagged(e: Error) -> Error {
    match e {
        Error::InvalidParameter {
            param: Param::Other(name),
            value,
            allowed,
        } if matches!(name.as_str(), "rmax" | "bins" | "bandwidth") => Error::InvalidParameter {
            param: own(&format!("--{name}")),
            value,
            allowed,
        },
        e => e,
    }
}

pub fn run(a: Args) -> Result<()> {
    let domain = match a.domain {
        Domain::Torus => PcfDomain::Torus,
        Domain::Sphere => PcfDomain::Sphere,
        Domain::Hemisphere => {
            return Err(Error::param(
                Param::Domain,
                "hemisphere",
                "torus or sphere for the pair correlation function",
            ));
        }
    };
    let (source, sets) = match (&a.source.sampler, &a.input) {
        (Some(spec), _) => {
            let n = a
                .source
                .n
                .ok_or_else(|| Error::param(Param::N, "(missing)", "--sampler needs --n"))?;
            if a.source.realizations == 0 {
                return Err(Error::param(
                    Param::Realizations,
                    0,
                    "at least 1 realization",
                ));
            }
            if n < 2 {
                return Err(Error::param(Param::N, n, "at least 2 points for pairs"));
            }
            let p = plan(&a, domain, n)?;
            check_pcf_work(n, a.source.realizations, Param::Realizations)?;
            check_memory(n, a.source.realizations, &p)?;
            let (seed, m) = (a.source.seed, a.source.realizations);
            match domain {
                PcfDomain::Torus => {
                    let s = build_sampler(spec, 2, false)?;
                    s.check_n(n)?;
                    (s.spec(), TorusPoints::realizations(s.as_ref(), n, seed, m)?)
                }
                PcfDomain::Sphere => {
                    let s = sphere_sampler(spec, false, false)?;
                    SpherePoints::check_points(s.as_ref(), n)?;
                    (
                        s.spec(),
                        SpherePoints::realizations(s.as_ref(), n, seed, m)?,
                    )
                }
            }
        }
        (None, Some(path)) => {
            let torus = domain == PcfDomain::Torus;
            let sets = read_txt(path, torus)?;
            let name = path.display().to_string();
            if !torus {
                check_unit_vectors(&sets, &name, false)?;
            }
            (name, sets)
        }
        (None, None) => {
            return Err(Error::param(
                own("--sampler"),
                "(missing)",
                "give --sampler NAME --n N or --input FILE",
            ));
        }
    };
    let n = sets.first().map_or(0, |s| s.len());
    let p = plan(&a, domain, n)?;
    check_memory(n, sets.len(), &p)?;
    let pcf = pcf_of(&sets, &p).map_err(|e| match (&a.input, e) {
        (Some(path), Error::InvalidParameter { allowed, .. }) => Error::Input {
            path: path.display().to_string(),
            message: allowed,
        },
        (_, e) => e,
    })?;
    let text = match a.format {
        Format::Json => json(&Doc {
            pcf: &pcf,
            source: &source,
            seed: a.source.sampler.as_ref().map(|_| a.source.seed),
        }),
        Format::Csv => {
            let mut t = String::from("r,g\n");
            for (r, g) in pcf.r.iter().zip(&pcf.g) {
                let _ = writeln!(t, "{r:e},{g:e}");
            }
            t
        }
    };
    emit(a.out.as_deref(), &text)
}

/// The pair loop's histograms (one of B doubles per block of 32 rows, all
/// alive at once) and the output, against the memory budget.
fn check_memory(n: usize, sets: usize, p: &PcfPlan) -> Result<()> {
    let blocks = (n as f64 / 32.0).ceil() + 1.0;
    mcvar::budget::check_memory(
        own("--bins"),
        p.bins,
        8.0 * p.bins as f64 * (blocks + 8.0) + 8.0 * n as f64 * 4.0 * sets as f64,
        &format!("the pair correlation's {} bins over N = {n}", p.bins),
    )
}
