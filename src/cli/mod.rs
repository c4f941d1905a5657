//! Argument parsing (clap) and dispatch, one file per subcommand.

mod chart;
mod list;
mod output;
mod pointio;
mod render;
mod reproduce;
mod sample;
mod spectrum;
mod variance;

use clap::{Parser, Subcommand};
use mcvar::{Error, Param};

/// Variance analysis for Monte Carlo integration (Pilleboue et al. 2015)
///
/// Samplers and integrands are named NAME[:key=value,...], e.g. --integrand
/// disk:r=0.3; `mcvar list` shows every name, its keys and the N it accepts.
/// Bad input gets one line on stderr naming the parameter and what is allowed,
/// and exit code 2; a failure to write results exits with 1.
///
/// Every number depends only on the seed, the sampler, N and the realization:
/// it is bitwise the same for any RAYON_NUM_THREADS. The optimizing samplers'
/// point sets are cached in $MCVAR_CACHE_DIR (default $XDG_CACHE_HOME/mcvar or
/// ~/.cache/mcvar; MCVAR_CACHE_DIR=off turns the disk cache off); the cache
/// changes times only and is safe to delete. `mcvar <command> --help`
/// documents each command; paper/reference.md its outputs.
///
/// A run whose estimated memory exceeds the budget is refused up front (exit 2),
/// naming the parameter and the estimate: by default half the physical memory,
/// set by --max-memory SIZE or MCVAR_MAX_MEMORY (bytes or K/M/G/T, powers of
/// 1024, e.g. 512M, 1.5G). Work beyond 1e16 evaluations is refused likewise.
#[derive(Parser)]
#[command(name = "mcvar", version, about, verbatim_doc_comment)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// The memory budget, e.g. 512M or 1.5G [default: MCVAR_MAX_MEMORY, else half the physical memory].
    #[arg(long, global = true, value_name = "SIZE", allow_hyphen_values = true)]
    max_memory: Option<String>,
}

pub use mcvar::domain::Domain;

/// The subcommands; each one's help is the doc comment of its `Args`.
#[derive(Subcommand)]
enum Command {
    List(list::Args),
    Sample(sample::Args),
    Spectrum(spectrum::Args),
    Variance(variance::Args),
    Reproduce(reproduce::Args),
    Render(render::Args),
    Chart(chart::Args),
}

/// Parses the command line, runs it, and returns the exit code.
pub fn run() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap prints usage errors to stderr and exits 2, help and version to stdout with 0.
            let _ = e.print();
            return e.exit_code();
        }
    };
    let result = install_budget(cli.max_memory.as_deref()).and_then(|()| match cli.command {
        Command::List(a) => list::run(a),
        Command::Sample(a) => sample::run(a),
        Command::Spectrum(a) => spectrum::run(a),
        Command::Variance(a) => variance::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Chart(a) => chart::run(a),
        Command::Render(a) => render::run(a),
    });
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("mcvar: error: {}", message(&e));
            e.exit_code()
        }
    }
}

/// Installs the memory budget: --max-memory, else MCVAR_MAX_MEMORY, else
/// half the physical memory (see `mcvar::budget`).
fn install_budget(flag: Option<&str>) -> Result<(), Error> {
    use mcvar::budget::{self, Budget, Source};
    let b = match flag {
        Some(t) => Budget {
            bytes: budget::parse_size(t).map_err(|allowed| {
                Error::param(own("--max-memory"), budget::excerpt(t), allowed)
            })?,
            source: Source::Flag,
        },
        None => budget::from_env()?.unwrap_or_else(budget::machine_default),
    };
    budget::set(b);
    Ok(())
}

/// A flag of the CLI's own, one the library has no [`Param`] for, as the
/// parameter of an error.
fn own(flag: &str) -> Param {
    Param::Other(flag.to_string())
}

/// The flag that sets `param`, or `None` for a parameter the user does not
/// set by a flag of its own (a spec and its keys, a value read from a file):
/// those print as the library names them.
fn flag(param: &Param) -> Option<&'static str> {
    Some(match param {
        Param::N => "--n",
        Param::Dim => "--dim",
        Param::Trials => "--trials",
        Param::Realizations => "--realizations",
        Param::SpectrumRealizations => "--spectrum-realizations",
        Param::MaxFreq => "--max-freq",
        Param::Tolerance => "--tolerance",
        Param::Lmax => "--lmax",
        Param::Input => "--input",
        Param::Width => "--width",
        Param::Height => "--height",
        Param::Pool => "--pool",
        Param::Radius => "--radius",
        Param::ReferenceRays => "--reference-rays",
        Param::Predict => "--predict",
        Param::Domain => "--domain",
        Param::Sampler
        | Param::Integrand
        | Param::SamplerKey { .. }
        | Param::IntegrandKey { .. }
        | Param::SamplerName(_)
        | Param::ImageSize
        | Param::PixelValue
        | Param::AngularPower
        | Param::Spectrum
        | Param::SpectrumPoint
        | Param::BoundFamily
        | Param::Other(_) => return None,
    })
}

/// The one-line message for `e`: the library's, with each parameter named by
/// the flag that sets it.
fn message(e: &Error) -> String {
    match e {
        Error::InvalidParameter {
            param,
            value,
            allowed,
        } => match flag(param) {
            Some(f) => format!("invalid {f} = {value}: {allowed}"),
            None => e.to_string(),
        },
        Error::NoClosedForm { sampler } => format!(
            "invalid --predict = closed-form: {sampler} has no closed-form spectrum; use --predict measured or auto"
        ),
        Error::Input { .. } | Error::Output { .. } => e.to_string(),
    }
}
