//! `mcvar sample`.

use super::Domain;
use super::output::{emit, json};
use super::pointio::write_txt;
use clap::ValueEnum;
use mcvar::experiment::study::build_sampler;
use mcvar::rng::stream;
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
    /// Homogenize: shift each realization by a uniform random vector (§3.1).
    #[arg(long)]
    shift: bool,
    /// Output format.
    #[arg(long, value_enum, default_value = "txt")]
    format: Format,
    /// Output file (default: stdout).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let Domain::Torus = a.domain;
    let sampler = build_sampler(&a.sampler, a.dim, a.shift)?;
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
            "domain": "torus",
            "sampler": sampler.spec(),
            "n": a.n,
            "dim": a.dim,
            "seed": a.seed,
            "realizations": sets.iter().map(|s| s.points().map(|p| p.to_vec()).collect::<Vec<_>>()).collect::<Vec<_>>(),
        })),
    };
    emit(a.out.as_deref(), &text)
}
