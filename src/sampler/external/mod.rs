//! Point sets from outside mcvar as samplers (issue 14): a file of
//! realizations ([`file`]) or a generator command ([`command`]), on the torus
//! T^d (d = 1..16) and on S² and H² (unit vectors x y z; z ≥ 0 on H²).
//!
//! Spec syntax, dispatched from [`super::torus_sampler`] and
//! [`super::sphere::sphere_sampler`] so that every command taking a sampler
//! spec takes them:
//!
//! - `file:path=P`: P runs to the end of the spec (commas and `=` allowed).
//!   With `{n}` in P, one file per N (`sets/blue_{n}.txt`); without, one
//!   file of sets of one N, which is then the only valid N.
//! - `cmd:TEMPLATE`: TEMPLATE runs to the end; see [`command`].
//!
//! Realization r of a study is the file's realization r (0-based): the
//! sampler reads r from the stream it is handed ([`crate::rng::key_of`]) and
//! draws nothing from it, so a wrapper (the shift on the torus, the rotation
//! on the sphere) draws its transform from the fresh stream: deterministic
//! in (seed, N, r). Realization r ≥ R is an error naming how many there are.
//!
//! On H² a user's set (z ≥ 0) is a sphere pattern whose fold (p ↦ ±p with
//! z ≥ 0, [`super::sphere::fold`]) is the identity, so the hemisphere's
//! homogenization applies unchanged: rotated on S², then folded
//! (paper/hemisphere.md); with `--no-rotate` the fold leaves the set as given.

pub mod array;
pub mod command;
pub mod file;

use super::TorusSampler;
use super::sphere::SphereSampler;
use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::io::point_files::Geometry;
use crate::rng::{Stream, key_of};

/// Where an external sampler's realizations come from.
pub trait Source: Send + Sync {
    /// The canonical spec, as given (`file:path=P`, `cmd:TEMPLATE`).
    fn spec(&self) -> String;
    /// `file` or `cmd`.
    fn name(&self) -> &'static str;
    /// Checks that the source has sets of N points.
    fn check_n(&self, n: usize) -> Result<()>;
    /// Realization r of N points under `seed`.
    fn get(&self, n: usize, seed: u64, r: u64) -> Result<PointSet>;
    /// How many realizations it holds at N (a file's R), None for commands.
    fn realizations(&self, n: usize) -> Option<usize>;
    /// Where the points come from, for the report.
    fn external(&self) -> String;
    /// The file's digest at N, None for commands.
    fn content_digest(&self, n: usize) -> Result<Option<u64>>;
    /// Realizations 0..count at N under `seed` will be asked for.
    fn prepare(&self, n: usize, seed: u64, count: usize) -> Result<()>;
    /// The only N, for one file of one N.
    fn fixed_n(&self) -> Option<usize>;
}

/// A sampler of points from outside: a [`Source`] on a [`Geometry`].
pub struct External {
    source: Box<dyn Source>,
    geometry: Geometry,
}

/// True when `text` names an external sampler (`file:…` or `cmd:…`).
pub fn is_external(text: &str) -> bool {
    text.starts_with("file:") || text.starts_with("cmd:")
}

/// Builds the external sampler of `text` (see [`is_external`]) for `geometry`.
pub fn build(text: &str, geometry: Geometry) -> Result<External> {
    let source: Box<dyn Source> = if let Some(rest) = text.strip_prefix("file:") {
        let Some(path) = rest.strip_prefix("path=") else {
            return Err(Error::param(
                Param::Sampler,
                crate::error::excerpt(text),
                "file:path=P, where P runs to the end of the spec (it may contain {n})",
            ));
        };
        Box::new(file::FileSource::new(path, geometry)?)
    } else if let Some(template) = text.strip_prefix("cmd:") {
        Box::new(command::CommandSource::new(template, geometry)?)
    } else {
        return Err(Error::param(
            Param::Sampler,
            crate::error::excerpt(text),
            "file:path=P or cmd:TEMPLATE",
        ));
    };
    Ok(External { source, geometry })
}

/// A torus sampler of `text` in dimension `dim`.
pub fn torus(text: &str, dim: usize) -> Result<Box<dyn TorusSampler>> {
    Ok(Box::new(build(text, Geometry::Torus(dim))?))
}

/// A sphere sampler of `text`; `hemisphere`: its points must have z ≥ 0.
pub fn sphere(text: &str, hemisphere: bool) -> Result<Box<dyn SphereSampler>> {
    Ok(Box::new(build(text, Geometry::Sphere { hemisphere })?))
}

impl External {
    fn draw(&self, n: usize, rng: &Stream) -> Result<PointSet> {
        let (seed, stream_n, r) = key_of(rng);
        if stream_n != n as u64 {
            return Err(Error::param(
                Param::N,
                n,
                format!("the stream is of N = {stream_n}"),
            ));
        }
        self.source.get(n, seed, r)
    }
}

impl TorusSampler for External {
    fn name(&self) -> &'static str {
        self.source.name()
    }
    fn spec(&self) -> String {
        self.source.spec()
    }
    fn dim(&self) -> usize {
        match self.geometry {
            Geometry::Torus(d) => d,
            Geometry::Sphere { .. } => 3,
        }
    }
    fn check_n(&self, n: usize) -> Result<()> {
        super::check_positive(n)?;
        self.source.check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.draw(n, rng)
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn realizations(&self, n: usize) -> Option<usize> {
        self.source.realizations(n)
    }
    fn external(&self) -> Option<String> {
        Some(self.source.external())
    }
    fn content_digest(&self, n: usize) -> Result<Option<u64>> {
        self.source.content_digest(n)
    }
    fn prepare(&self, n: usize, seed: u64, realizations: usize) -> Result<()> {
        self.source.prepare(n, seed, realizations)
    }
    fn fixed_n(&self) -> Option<usize> {
        self.source.fixed_n()
    }
}

impl SphereSampler for External {
    fn name(&self) -> &'static str {
        self.source.name()
    }
    fn spec(&self) -> String {
        self.source.spec()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        super::check_positive(n)?;
        self.source.check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.draw(n, rng)
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn realizations(&self, n: usize) -> Option<usize> {
        self.source.realizations(n)
    }
    fn external(&self) -> Option<String> {
        Some(self.source.external())
    }
    fn content_digest(&self, n: usize) -> Result<Option<u64>> {
        self.source.content_digest(n)
    }
    fn prepare(&self, n: usize, seed: u64, realizations: usize) -> Result<()> {
        self.source.prepare(n, seed, realizations)
    }
    fn fixed_n(&self) -> Option<usize> {
        self.source.fixed_n()
    }
}

/// The error for a study asking `asked` realizations (trials, or a
/// measured spectrum's realizations: `param`) of a file holding `held`.
pub fn too_many(name: &str, held: usize, asked: usize, param: Param) -> Error {
    Error::param(
        param,
        asked,
        format!("{name} holds {held} realizations; at most {held}"),
    )
}
