//! `mcvar gains`.

use super::output::{emit, json};
use super::own;
use clap::ValueEnum;
use mcvar::experiment::gain_figure::{GainEntry, gain_figure_svg, sampler_spectrum};
use mcvar::experiment::study::build_sampler;
use mcvar::rng::stream;
use mcvar::spectrum::gains::{MAX_BASE, MAX_DIM, gains, max_depth};
use mcvar::spectrum::mean::check_grid;
use mcvar::{Error, Param, Result};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Json,
    Csv,
}

/// Gain coefficients of a point set under nested uniform scrambling
///
/// Owen (1997): a set x_1..x_N in [0,1)^d scrambled by nested uniform
/// scrambling in base b has Var(I_N) = (1/N) Σ_{u≠∅} Σ_κ Γ_{u,κ} σ²_{u,κ};
/// Γ_{u,κ}, the gain of the unscrambled set at scale κ on the coordinates u,
/// is 1 for white noise and 0 where a net's elementary intervals force it.
/// This writes Γ_{u,κ} for every non-empty u ⊆ {1..d} (d ≤ 4) and every κ
/// with each κ_j < --depth, of realization 0 of the sampler at N (the set
/// `mcvar sample --seed S` writes first; `file:` specs read a set). Each Γ is
/// an exact rational, written as numerator and denominator N (b−1)^{|u|}
/// beside its value.
///
/// csv: a header, then one row per (u, κ): u (coordinates, 1-based, e.g.
/// "1,2"), kappa (one level per coordinate of u, e.g. "3,1"), gain,
/// numerator, denominator. json: sampler, n, dim, base, depth, seed and rows,
/// a list of objects with those five keys. Rows are ordered by u (by size,
/// then lexicographically), then κ (row-major).
///
/// --image FILE.svg (d = 2) also draws them beside the sampler's mean
/// periodogram (--spectrum-realizations realizations from the same stream,
/// ‖ω‖∞ ≤ --max-freq, the exact kernel): left, the heat map
/// Γ_{{1,2},(κ1,κ2)} (κ1 right, κ2 up) with Γ_{{1},κ1} above and Γ_{{2},κ2}
/// to the right, each cell's value written in it up to depth 16; right, the
/// periodogram, DC at the centre, ω_y up. One colour scale for both: log10
/// from −2 to 2 through ColorBrewer's RdBu, dark blue ≤ 1e-2, near white 1
/// (white noise), dark red ≥ 1e2; exactly 0 black. The gains drawn are the
/// ones written (realization 0; an Owen-scrambled net's are the unscrambled
/// net's, since nested scrambling keeps every pair's shared digits)
/// (src/experiment/gain_figure.rs).
///
/// Example:
///
///     $ mcvar gains --sampler sobol:scramble=none --n 16 --dim 1 --depth 6 --format csv
///     u,kappa,gain,numerator,denominator
///     "1","0",0,0,16
///     "1","1",0,0,16
///     "1","2",0,0,16
///     "1","3",0,0,16
///     "1","4",1,16,16
///     "1","5",1,16,16
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The sampler, NAME[:key=value,...]; see `mcvar list`.
    #[arg(long)]
    sampler: String,
    /// Points of the set.
    #[arg(long)]
    n: usize,
    /// The dimension d, 1 to 4.
    #[arg(long, default_value_t = 2)]
    dim: usize,
    /// Levels per coordinate: κ_j from 0 to depth − 1 (b^depth ≤ 2^32).
    #[arg(long, default_value_t = 12)]
    depth: usize,
    /// The base b of the scrambling, 2 to 256.
    #[arg(long, default_value_t = 2)]
    base: u64,
    /// The seed; the set is realization 0 of the stream (seed, sampler, N).
    #[arg(long, default_value_t = 2015)]
    seed: u64,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    format: Format,
    /// Output file (default: stdout).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also draw the gains (d = 2) beside the mean periodogram as an SVG.
    #[arg(long, value_name = "FILE.svg")]
    image: Option<PathBuf>,
    /// The periodogram's largest frequency K in the --image: ‖ω‖∞ ≤ K.
    #[arg(long, default_value_t = 64, requires = "image")]
    max_freq: u64,
    /// Realizations of the mean periodogram in the --image (from the
    /// gains' stream: realization 0 is the set whose gains are written).
    #[arg(long, default_value_t = 16, requires = "image")]
    spectrum_realizations: usize,
}

#[derive(serde::Serialize)]
struct Row {
    u: String,
    kappa: String,
    gain: f64,
    numerator: i128,
    denominator: i128,
}

#[derive(serde::Serialize)]
struct Doc<'a> {
    sampler: &'a str,
    n: usize,
    dim: usize,
    base: u64,
    depth: usize,
    seed: u64,
    rows: Vec<Row>,
}

fn joined(v: impl Iterator<Item = usize>) -> String {
    v.map(|x| x.to_string()).collect::<Vec<_>>().join(",")
}

pub fn run(a: Args) -> Result<()> {
    // The CLI's own flags first, by their names (the library names them
    // `base` and `depth`).
    if !(2..=MAX_BASE).contains(&a.base) {
        return Err(Error::param(
            own("--base"),
            a.base,
            format!("a whole number from 2 to {MAX_BASE}"),
        ));
    }
    let cap = max_depth(a.base);
    if a.depth == 0 || a.depth > cap {
        return Err(Error::param(
            own("--depth"),
            a.depth,
            format!("from 1 to {cap} in base {} (b^depth ≤ 2^32)", a.base),
        ));
    }
    if a.dim == 0 || a.dim > MAX_DIM {
        return Err(Error::param(
            Param::Dim,
            a.dim,
            format!("from 1 to {MAX_DIM} for gain coefficients"),
        ));
    }
    if let Some(path) = &a.image
        && a.dim != 2
    {
        return Err(Error::param(
            own("--image"),
            path.display(),
            format!(
                "a picture of 2-D gains, and this set is --dim {} (use --dim 2)",
                a.dim
            ),
        ));
    }
    if a.image.is_some() {
        check_grid(2, a.max_freq)?;
        if a.spectrum_realizations == 0 {
            return Err(Error::param(
                Param::SpectrumRealizations,
                0,
                "at least 1 realization for the --image's periodogram",
            ));
        }
    }
    let sampler = build_sampler(&a.sampler, a.dim, false)?;
    sampler.check_n(a.n)?;
    mcvar::budget::check_memory(
        Param::N,
        a.n,
        8.0 * a.n as f64 * a.dim as f64,
        &format!("a realization of N points in d = {}", a.dim),
    )?;
    // The output: about 64 bytes a row, (depth+1)^d rows at most.
    let rows = ((a.depth + 1) as f64).powi(a.dim as i32);
    mcvar::budget::check_memory(
        own("--depth"),
        a.depth,
        rows * 160.0,
        &format!("the gains' {rows:.0} rows"),
    )?;
    let tag = sampler.stream_tag();
    let set = sampler.sample(a.n, &mut stream(a.seed, &tag, a.n as u64, 0))?;
    let g = gains(&set.coords, a.dim, a.base, a.depth)?;
    // The picture first: a failed write (exit 1) leaves stdout empty.
    if let Some(path) = &a.image {
        let spectrum = sampler_spectrum(
            sampler.as_ref(),
            a.n,
            a.seed,
            a.spectrum_realizations,
            a.max_freq,
        )?;
        let entry = GainEntry {
            label: sampler.spec(),
            gains: vec![g.clone()],
            spectrum: Some(spectrum),
        };
        mcvar::io::output::write_file(path, gain_figure_svg(&[entry])?)?;
    }
    let mut out = Vec::new();
    for (s, u) in g.subsets.iter().enumerate() {
        let den = g.denominator(s);
        for kappa in g.kappas(u.len()) {
            let num = g.numerator(s, &kappa);
            out.push(Row {
                u: joined(u.iter().map(|j| j + 1)),
                kappa: joined(kappa.iter().copied()),
                gain: num as f64 / den as f64,
                numerator: num,
                denominator: den,
            });
        }
    }
    let text = match a.format {
        Format::Json => json(&Doc {
            sampler: &sampler.spec(),
            n: a.n,
            dim: a.dim,
            base: a.base,
            depth: a.depth,
            seed: a.seed,
            rows: out,
        }),
        Format::Csv => {
            let mut t = String::from("u,kappa,gain,numerator,denominator\n");
            for r in &out {
                t.push_str(&format!(
                    "\"{}\",\"{}\",{},{},{}\n",
                    r.u, r.kappa, r.gain, r.numerator, r.denominator
                ));
            }
            t
        }
    };
    emit(a.out.as_deref(), &text)
}
