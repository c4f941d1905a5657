//! `mcvar list`.

use super::output::{emit, json};
use clap::ValueEnum;
use mcvar::Result;
use mcvar::integrand::TORUS_INTEGRANDS;
use mcvar::integrand::sphere::SPHERE_INTEGRANDS;
use mcvar::sampler::descriptor::Descriptor;
use mcvar::sampler::sphere::REGISTRY as SPHERE_SAMPLERS;
use mcvar::sampler::torus::REGISTRY as TORUS_SAMPLERS;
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
                "samplers": TORUS_SAMPLERS.iter().map(sampler_json).collect::<Vec<_>>(),
                "integrands": TORUS_INTEGRANDS.iter().map(|f| json!({"name": f.name, "summary": f.summary, "keys": f.keys_text()})).collect::<Vec<_>>(),
            },
            "sphere": {
                "samplers": SPHERE_SAMPLERS.iter().map(sampler_json).collect::<Vec<_>>(),
                "integrands": SPHERE_INTEGRANDS.iter().map(|f| json!({"name": f.name, "summary": f.summary, "keys": f.keys_text()})).collect::<Vec<_>>(),
                "hemisphere": "the same samplers, folded onto z >= 0, and integrands (cap theta <= 90, sh with even l)",
            }
        })),
        Format::Txt => {
            let mut out = String::from("torus samplers (--sampler NAME, --dim D):\n");
            for s in TORUS_SAMPLERS {
                sampler_line(&mut out, s);
            }
            out.push_str(
                "torus integrands on T^2, and on T^d with --dim D where they say d = 1..4 (--integrand NAME:key=value,...):\n",
            );
            for f in TORUS_INTEGRANDS {
                let _ = writeln!(
                    out,
                    "  {:<16} {}\n  {:<16} keys: {}",
                    f.name,
                    f.summary,
                    "",
                    f.keys_text()
                );
            }
            out.push_str("sphere and hemisphere samplers (--domain sphere|hemisphere; the hemisphere folds them onto z >= 0):\n");
            for s in SPHERE_SAMPLERS {
                sampler_line(&mut out, s);
            }
            out.push_str("sphere and hemisphere integrands:\n");
            for f in SPHERE_INTEGRANDS {
                let _ = writeln!(
                    out,
                    "  {:<16} {}\n  {:<16} keys: {}",
                    f.name,
                    f.summary,
                    "",
                    f.keys_text()
                );
            }
            out
        }
    };
    emit(None, &text)
}

/// A sampler in `list --format json`: name, summary, valid N, its keys.
fn sampler_json<B>(s: &Descriptor<B>) -> serde_json::Value {
    json!({
        "name": s.name, "summary": s.summary, "valid_n": s.valid_n,
        "keys": s.keys.iter().map(|k| json!({"name": k.name, "default": k.default, "allowed": k.allowed})).collect::<Vec<_>>(),
    })
}

/// A sampler in `list`: its line, and a line of keys where it has any.
fn sampler_line<B>(out: &mut String, s: &Descriptor<B>) {
    let _ = writeln!(out, "  {:<16} {} [{}]", s.name, s.summary, s.valid_n);
    if let Some(keys) = s.keys_text() {
        let _ = writeln!(out, "  {:<16} keys: {keys}", "");
    }
}
