//! `mcvar sample`.

use super::Domain;
use super::output::{emit, json};
use super::pointio::write_txt;
use clap::ValueEnum;
use mcvar::domain::PointSet;
use mcvar::experiment::study::build_sampler;
use mcvar::rng::{Stream, stream};
use mcvar::sampler::TorusSampler;
use mcvar::sampler::sphere::{SphereDomain, SphereSampler, sphere_sampler};
use mcvar::{Error, Result};
use serde_json::json;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Txt,
    Json,
}

#[derive(clap::Args)]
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
            "--rotate",
            "set",
            "--rotate is for --domain sphere|hemisphere; use --shift on the torus",
        ));
    }
    if a.domain != Domain::Torus && a.shift {
        return Err(Error::param(
            "--shift",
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
            "--realizations",
            a.realizations,
            format!("from 1 to {} / N in all", mcvar::sampler::MAX_N),
        ));
    }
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
