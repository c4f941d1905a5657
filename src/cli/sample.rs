//! `mcvar sample`.

use super::Domain;
use super::output::{emit, json};
use super::own;
use super::pointio::write_txt;
use clap::ValueEnum;
use mcvar::domain::PointSet;
use mcvar::experiment::study::build_sampler;
use mcvar::rng::{Stream, stream};
use mcvar::sampler::TorusSampler;
use mcvar::sampler::sphere::{SphereDomain, SphereSampler, sphere_sampler};
use mcvar::{Error, Param, Result};
use serde_json::json;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Txt,
    Json,
}

/// Generate point sets
///
/// Writes M realizations of N points of a sampler (names and keys: `mcvar
/// list`). Realization r is drawn from the stream (seed, sampler, N, r), the
/// same one `mcvar variance` uses for trial r, so any realization can be
/// regenerated alone. On the torus, --shift homogenizes each realization by a
/// uniform random toroidal shift (§3.1).
///
/// On --domain sphere|hemisphere the points are unit vectors `x y z`; the
/// samplers are white, healpix-regular, healpix-jittered (N = 12·4^depth, or
/// key depth), fibonacci, poisson-disk and ccvt. --rotate applies a uniform
/// random rotation (Haar measure) to each realization; the hemisphere folds
/// each point onto z ≥ 0 by the antipodal map.
///
/// txt output: one point per line, coordinates separated by spaces, a line
/// `#` between realizations, as utk and psa write it (`mcvar spectrum
/// --input` reads it). json: domain, sampler (its canonical spec), n, dim,
/// seed, and realizations, a list of point lists.
///
/// Examples:
///
///     $ mcvar sample --sampler jittered --n 4 --realizations 2 --seed 1
///     0.4593119081861255 0.1337422474200886
///     0.0165570054887082 0.8316842397882327
///     0.5762345874202119 0.2111961225454675
///     0.6623842364991128 0.7406349115217569
///     #
///     0.4008018266860936 0.13544531686075356
///     0.2827575915077378 0.8621735803756785
///     0.9609500803432157 0.1842556015548773
///     0.9436002226277374 0.786296594393302
///
///     $ mcvar sample --domain sphere --sampler healpix-jittered --n 12 --rotate | head -3
///     0.3924865301407481 -0.48222343722287153 0.7832080695773218
///     0.3966794912831991 -0.7214126356638038 -0.5676347331690569
///     0.6615892316429031 0.288399417681625 -0.6921888936230144
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The domain.
    #[arg(long, value_enum, default_value = "torus")]
    domain: Domain,
    /// The sampler, NAME[:key=value,...]; see `mcvar list`.
    #[arg(long)]
    sampler: String,
    /// Points per realization.
    #[arg(long)]
    n: usize,
    /// How many realizations.
    #[arg(long, default_value_t = 1)]
    realizations: usize,
    /// The seed; realization r is drawn from the stream (seed, sampler, N, r).
    #[arg(long, default_value_t = 2015)]
    seed: u64,
    /// The dimension d.
    #[arg(long, default_value_t = 2)]
    dim: usize,
    /// Homogenize on the torus: shift each realization by a uniform random vector (§3.1).
    #[arg(long)]
    shift: bool,
    /// Homogenize on the sphere or hemisphere: rotate each realization uniformly at random.
    #[arg(long)]
    rotate: bool,
    /// Output format.
    #[arg(long, value_enum, default_value = "txt")]
    format: Format,
    /// Output file (default: stdout).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    if a.domain == Domain::Torus && a.rotate {
        return Err(Error::param(
            own("--rotate"),
            "set",
            "--rotate is for --domain sphere|hemisphere; use --shift on the torus",
        ));
    }
    if a.domain != Domain::Torus && a.shift {
        return Err(Error::param(
            own("--shift"),
            "set",
            "--shift is for --domain torus; use --rotate on the sphere",
        ));
    }
    let sampler: Box<dyn SampleSource> = match a.domain.spherical() {
        None => Box::new(build_sampler(&a.sampler, a.dim, a.shift)?),
        Some(d) => Box::new(sphere_sampler(
            &a.sampler,
            a.rotate,
            d == SphereDomain::Hemisphere,
        )?),
    };
    sampler.check_n(a.n)?;
    if a.realizations == 0 || a.realizations.saturating_mul(a.n) > mcvar::sampler::MAX_N {
        return Err(Error::param(
            Param::Realizations,
            a.realizations,
            format!("from 1 to {} / N in all", mcvar::sampler::MAX_N),
        ));
    }
    // One realization at a time (its text is written as it is made): the
    // sampler's N·d doubles, and a wrapper's copy when one transforms it
    // (shift, rotation, fold). A sampler's own working memory it checks itself.
    let dim = if a.domain == Domain::Torus { a.dim } else { 3 };
    let coords = a.n as f64 * dim as f64;
    let copies = if a.shift || a.rotate || a.domain != Domain::Torus {
        2.0
    } else {
        1.0
    };
    mcvar::budget::check_memory(
        Param::N,
        a.n,
        copies * 8.0 * coords,
        &format!("a realization of N points in d = {dim}"),
    )?;
    mcvar::budget::check_work(
        Param::Realizations,
        a.realizations,
        a.realizations as f64 * coords,
        "the realizations' coordinates",
    )?;
    let tag = sampler.stream_tag();
    let sets = (0..a.realizations)
        .map(|r| sampler.sample(a.n, &mut stream(a.seed, &tag, a.n as u64, r as u64)))
        .collect::<Result<Vec<_>>>()?;
    let text = match a.format {
        Format::Txt => write_txt(&sets),
        Format::Json => json(&json!({
            "domain": format!("{:?}", a.domain).to_lowercase(),
            "sampler": sampler.spec(),
            "n": a.n,
            "dim": sets[0].dim,
            "seed": a.seed,
            "realizations": sets.iter().map(|s| s.points().map(|p| p.to_vec()).collect::<Vec<_>>()).collect::<Vec<_>>(),
        })),
    };
    emit(a.out.as_deref(), &text)
}

/// What `sample` needs of a sampler, on any domain.
trait SampleSource {
    fn spec(&self) -> String;
    fn check_n(&self, n: usize) -> Result<()>;
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet>;
    fn stream_tag(&self) -> String;
}

impl SampleSource for Box<dyn TorusSampler> {
    fn spec(&self) -> String {
        TorusSampler::spec(self)
    }
    fn check_n(&self, n: usize) -> Result<()> {
        TorusSampler::check_n(self, n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        TorusSampler::sample(self, n, rng)
    }
    fn stream_tag(&self) -> String {
        TorusSampler::stream_tag(self)
    }
}

impl SampleSource for Box<dyn SphereSampler> {
    fn spec(&self) -> String {
        SphereSampler::spec(self)
    }
    fn check_n(&self, n: usize) -> Result<()> {
        SphereSampler::check_n(self, n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        SphereSampler::sample(self, n, rng)
    }
    fn stream_tag(&self) -> String {
        SphereSampler::stream_tag(self)
    }
}
