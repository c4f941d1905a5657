//! `mcvar list`.

use super::output::{emit, json};
use clap::ValueEnum;
use mcvar::Result;
use mcvar::integrand::TORUS_INTEGRANDS;
use mcvar::integrand::sphere::SPHERE_INTEGRANDS;
use mcvar::sampler::TORUS_SAMPLERS;
use mcvar::sampler::sphere::SPHERE_SAMPLERS;
use serde_json::json;
use std::fmt::Write as _;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Txt,
    Json,
}

/// List the samplers and integrands with their parameters
///
/// Prints, per domain, every sampler with a one-line summary, its keys and
/// their defaults, and which N it accepts, and every integrand with its keys.
/// Use a name as --sampler NAME or --integrand NAME:key=value,... in the other
/// commands. --format json gives the same as {torus, sphere} objects with
/// samplers {name, summary, valid_n} and integrands {name, summary, keys}.
///
/// Example:
///
///     $ mcvar list | head -3
///     torus samplers (--sampler NAME, --dim D):
///       white            white noise: N independent uniform points [any N >= 1]
///       regular          regular grid of cell centres (i + 1/2)/k [N = k^d]
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// Output format.
    #[arg(long, value_enum, default_value = "txt")]
    format: Format,
}

pub fn run(args: Args) -> Result<()> {
    let text = match args.format {
        Format::Json => json(&json!({
            "torus": {
                "samplers": TORUS_SAMPLERS.iter().map(|s| json!({"name": s.name, "summary": s.summary, "valid_n": s.valid_n})).collect::<Vec<_>>(),
                "integrands": TORUS_INTEGRANDS.iter().map(|f| json!({"name": f.name, "summary": f.summary, "keys": f.keys})).collect::<Vec<_>>(),
            },
            "sphere": {
                "samplers": SPHERE_SAMPLERS.iter().map(|s| json!({"name": s.name, "summary": s.summary, "valid_n": s.valid_n})).collect::<Vec<_>>(),
                "integrands": SPHERE_INTEGRANDS.iter().map(|f| json!({"name": f.name, "summary": f.summary, "keys": f.keys})).collect::<Vec<_>>(),
                "hemisphere": "the same samplers, folded onto z >= 0, and integrands (cap theta <= 90, sh with even l)",
            }
        })),
        Format::Txt => {
            let mut out = String::from("torus samplers (--sampler NAME, --dim D):\n");
            for s in TORUS_SAMPLERS {
                let _ = writeln!(out, "  {:<16} {} [{}]", s.name, s.summary, s.valid_n);
            }
            out.push_str("torus integrands on T^2 (--integrand NAME:key=value,...):\n");
            for f in TORUS_INTEGRANDS {
                let _ = writeln!(
                    out,
                    "  {:<16} {}\n  {:<16} keys: {}",
                    f.name, f.summary, "", f.keys
                );
            }
            out.push_str("sphere and hemisphere samplers (--domain sphere|hemisphere; the hemisphere folds them onto z >= 0):\n");
            for s in SPHERE_SAMPLERS {
                let _ = writeln!(out, "  {:<16} {} [{}]", s.name, s.summary, s.valid_n);
            }
            out.push_str("sphere and hemisphere integrands:\n");
            for f in SPHERE_INTEGRANDS {
                let _ = writeln!(
                    out,
                    "  {:<16} {}\n  {:<16} keys: {}",
                    f.name, f.summary, "", f.keys
                );
            }
            out
        }
    };
    emit(None, &text)
}
