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

/// Variance analysis for Monte Carlo integration (Pilleboue et al. 2015).
#[derive(Parser)]
#[command(name = "mcvar", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

pub use mcvar::domain::Domain;

#[derive(Subcommand)]
enum Command {
    /// List the samplers and integrands with their parameters.
    List(list::Args),
    /// Generate point sets.
    Sample(sample::Args),
    /// Mean periodogram and radial mean spectrum of a sampler or of point sets in a file.
    Spectrum(spectrum::Args),
    /// Measured variance beside the variance predicted by E-10, and the convergence slope.
    Variance(variance::Args),
    /// Run the convergence study of every sampler on every integrand.
    Reproduce(reproduce::Args),
    /// Render a scene (the Cornell box of §8) with a sphere sampler, as a PNG, with its MSE.
    Render(render::Args),
    /// Charts: speed-accuracy (estimators and samplers, time against error).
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
    let result = match cli.command {
        Command::List(a) => list::run(a),
        Command::Sample(a) => sample::run(a),
        Command::Spectrum(a) => spectrum::run(a),
        Command::Variance(a) => variance::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Chart(a) => chart::run(a),
        Command::Render(a) => render::run(a),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("mcvar: error: {e}");
            e.exit_code()
        }
    }
}
