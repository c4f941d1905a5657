//! An in-memory sampler: R realizations of N points held as one array of
//! shape (R, N, d), row-major (what `numpy` hands the Python package,
//! python/). It mirrors the `file:` sampler ([`super::file`]) exactly: every
//! point is checked as a point file's is ([`Geometry::check`]: finite; torus
//! coordinates in [0, 1], taken modulo 1; unit vectors on S², z ≥ 0 on H²),
//! realization r of a study is slice r, the only N is the array's, and
//! asking more realizations than it holds is the same error a file gives.
//! The digest is FNV-1a 64 of the checked coordinates' little-endian bytes.

use super::{External, Source};
use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::io::point_files::{Geometry, MAX_REALIZATIONS};
use crate::rng::{FNV1A64_START, fnv1a64_update};

/// The name an array sampler reports in errors, and its spec's prefix.
pub const ARRAY_NAME: &str = "array";

/// Realizations held in memory.
pub struct ArraySource {
    /// (R, N, d) row-major, checked and wrapped.
    coords: Vec<f64>,
    realizations: usize,
    n: usize,
    dim: usize,
    digest: u64,
}

impl ArraySource {
    /// The source of `coords`, shape `(realizations, n, dim)` row-major, on
    /// `geometry` (whose dimension must be `dim`). Errors name the array
    /// ([`ARRAY_NAME`]), the realization and the point, 1-based, as a file's do.
    pub fn new(mut coords: Vec<f64>, shape: [usize; 3], geometry: Geometry) -> Result<ArraySource> {
        let [realizations, n, dim] = shape;
        if realizations == 0 || realizations > MAX_REALIZATIONS {
            return Err(Error::param(
                Param::Realizations,
                realizations,
                format!("an array of 1 to {MAX_REALIZATIONS} realizations"),
            ));
        }
        crate::sampler::check_positive(n)?;
        if dim != geometry.dim() {
            return Err(Error::param(
                Param::Dim,
                dim,
                match geometry {
                    Geometry::Torus(d) => format!("points of d = {d} coordinates"),
                    Geometry::Sphere { .. } => "unit vectors x y z (d = 3)".to_string(),
                },
            ));
        }
        if Some(coords.len()) != realizations.checked_mul(n).and_then(|x| x.checked_mul(dim)) {
            return Err(Error::param(
                Param::Sampler,
                coords.len(),
                "R·N·d coordinates for an array of shape (R, N, d)",
            ));
        }
        let mut digest = FNV1A64_START;
        for (i, p) in coords.chunks_exact_mut(dim).enumerate() {
            geometry.check(p).map_err(|m| Error::Input {
                path: ARRAY_NAME.to_string(),
                message: format!("realization {}, point {}: {m}", i / n + 1, i % n + 1),
            })?;
            for x in p.iter() {
                digest = fnv1a64_update(digest, &x.to_le_bytes());
            }
        }
        Ok(ArraySource {
            coords,
            realizations,
            n,
            dim,
            digest,
        })
    }
}

impl Source for ArraySource {
    fn spec(&self) -> String {
        format!(
            "{ARRAY_NAME}:shape={}x{}x{}",
            self.realizations, self.n, self.dim
        )
    }
    fn name(&self) -> &'static str {
        ARRAY_NAME
    }
    fn check_n(&self, n: usize) -> Result<()> {
        if n != self.n {
            return Err(Error::param(
                Param::N,
                n,
                format!("{ARRAY_NAME} holds sets of N = {}", self.n),
            ));
        }
        Ok(())
    }
    fn get(&self, n: usize, _seed: u64, r: u64) -> Result<PointSet> {
        self.check_n(n)?;
        let r = usize::try_from(r).unwrap_or(usize::MAX);
        if r >= self.realizations {
            return Err(Error::Input {
                path: ARRAY_NAME.to_string(),
                message: format!(
                    "it holds {} realizations; realization {} was asked for",
                    self.realizations,
                    r.saturating_add(1)
                ),
            });
        }
        let per = self.n * self.dim;
        Ok(PointSet {
            dim: self.dim,
            coords: self.coords[r * per..(r + 1) * per].to_vec(),
        })
    }
    fn realizations(&self, _n: usize) -> Option<usize> {
        Some(self.realizations)
    }
    fn external(&self) -> String {
        format!(
            "an array of {} realizations of {} points in d = {}",
            self.realizations, self.n, self.dim
        )
    }
    fn content_digest(&self, _n: usize) -> Result<Option<u64>> {
        Ok(Some(self.digest))
    }
    fn prepare(&self, n: usize, _seed: u64, count: usize) -> Result<()> {
        self.check_n(n)?;
        if count > self.realizations {
            return Err(super::too_many(
                ARRAY_NAME,
                self.realizations,
                count,
                Param::Realizations,
            ));
        }
        Ok(())
    }
    fn fixed_n(&self) -> Option<usize> {
        Some(self.n)
    }
}

/// The sampler of an array (see [`ArraySource::new`]).
pub fn array_sampler(coords: Vec<f64>, shape: [usize; 3], geometry: Geometry) -> Result<External> {
    Ok(External {
        source: Box::new(ArraySource::new(coords, shape, geometry)?),
        geometry,
    })
}
