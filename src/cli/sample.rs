//! `mcvar sample`.

use super::Domain;
use super::own;
use super::pointio::write_txt_set;
use clap::ValueEnum;
use mcvar::domain::PointSet;
use mcvar::experiment::study::build_sampler;
use mcvar::io::npy::NpyOut;
use mcvar::io::output::{OutputFile, output_error, sweep_beside};
use mcvar::rng::{Stream, stream};
use mcvar::sampler::TorusSampler;
use mcvar::sampler::sphere::{SphereDomain, SphereSampler, sphere_sampler};
use mcvar::{Error, Param, Result};
use std::cell::RefCell;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Txt,
    Json,
    Npy,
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
/// seed, and realizations, a list of point lists. npy: one float64 array of
/// shape (R, N, d) (d = 3 on the sphere), NumPy's format 1.0, C order
/// (`numpy.load`; `mcvar variance --sampler file:path=…` reads it back).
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
    let draw = |r: usize| sampler.sample(a.n, &mut stream(a.seed, &tag, a.n as u64, r as u64));
    // The first realization before the output is opened: a sampler that
    // fails at this N fails before any file is made.
    let first = draw(0)?;
    let doc = Points {
        first: RefCell::new(Some(first)),
        m: a.realizations,
        draw: &draw,
        failed: RefCell::new(None),
    };
    let domain = format!("{:?}", a.domain).to_lowercase();
    let spec = sampler.spec();
    // Each realization is written as it is drawn: the output is never held
    // in memory whole (issue 13).
    let write = |out: &mut dyn Write| -> std::io::Result<()> {
        match a.format {
            Format::Txt => doc.write_txt(out),
            Format::Npy => {
                let dim = doc.first.borrow().as_ref().map_or(0, |s| s.dim);
                doc.write_npy(out, [a.realizations, a.n, dim].map(|x| x as u64))
            }
            Format::Json => {
                // The same bytes as serde_json::to_string_pretty of the
                // json! object this replaced: its keys sorted, so declared
                // here in that order.
                #[derive(serde::Serialize)]
                struct Doc<'a, 'b> {
                    dim: usize,
                    domain: &'a str,
                    n: usize,
                    realizations: &'a Points<'b>,
                    sampler: &'a str,
                    seed: u64,
                }
                let dim = doc.first.borrow().as_ref().map_or(0, |s| s.dim);
                let json = Doc {
                    dim,
                    domain: &domain,
                    n: a.n,
                    realizations: &doc,
                    sampler: &spec,
                    seed: a.seed,
                };
                serde_json::to_writer_pretty(&mut *out, &json)?;
                out.write_all(b"\n")
            }
        }
    };
    let result = match a.out.as_deref() {
        Some(path) => {
            sweep_beside(path);
            let mut file = OutputFile::create(path)?;
            match write(&mut file) {
                Ok(()) => file.commit(),
                Err(e) => Err(file.error(e)),
            }
        }
        None => {
            let mut stdout = std::io::BufWriter::new(std::io::stdout().lock());
            write(&mut stdout)
                .and_then(|_| stdout.flush())
                .map_err(|e| output_error(Path::new("stdout"), e))
        }
    };
    // A sampler's failure mid-way is reported as itself, not as the write
    // it interrupted (the unfinished file has been removed).
    match doc.failed.into_inner() {
        Some(e) => Err(e),
        None => result,
    }
}

/// The realizations of a `sample` run, drawn one at a time as they are
/// written (txt, or as the JSON array `realizations`).
struct Points<'a> {
    /// Realization 0, drawn before the output was opened.
    first: RefCell<Option<PointSet>>,
    m: usize,
    draw: &'a dyn Fn(usize) -> Result<PointSet>,
    /// The sampler's error, when one stopped the writing.
    failed: RefCell<Option<Error>>,
}

impl Points<'_> {
    /// Realization `r`; a failure is kept in `failed` and becomes an I/O error.
    fn get(&self, r: usize) -> std::io::Result<PointSet> {
        let set = match self.first.borrow_mut().take() {
            Some(set) if r == 0 => Ok(set),
            _ => (self.draw)(r),
        };
        set.map_err(|e| {
            let message = e.to_string();
            *self.failed.borrow_mut() = Some(e);
            std::io::Error::other(message)
        })
    }

    /// The txt format (see `pointio`), one realization at a time.
    fn write_txt(&self, out: &mut dyn Write) -> std::io::Result<()> {
        for r in 0..self.m {
            write_txt_set(out, &self.get(r)?, r == 0)?;
        }
        Ok(())
    }
}

impl Points<'_> {
    /// The npy format: one (R, N, d) array, one realization at a time.
    fn write_npy(&self, out: &mut dyn Write, shape: [u64; 3]) -> std::io::Result<()> {
        let mut npy = NpyOut::begin(out, &shape)?;
        for r in 0..self.m {
            npy.extend(&self.get(r)?.coords)?;
        }
        npy.finish()
    }
}

impl serde::Serialize for Points<'_> {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::{Error as _, SerializeSeq};
        let mut seq = serializer.serialize_seq(Some(self.m))?;
        for r in 0..self.m {
            let set = self.get(r).map_err(S::Error::custom)?;
            let points: Vec<&[f64]> = set.points().collect();
            seq.serialize_element(&points)?;
        }
        seq.end()
    }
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
