//! `file:path=P`: realizations read from a point file (txt or NPY,
//! [`crate::io::point_files`]), one file for one N or, with `{n}` in P, one
//! file per N. A file is scanned once (checked whole, streaming) when first
//! needed and its realizations are re-read one at a time.

use super::Source;
use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::io::point_files::{Geometry, PointFile};
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex};

/// The placeholder of N in a path template.
pub const N_PLACEHOLDER: &str = "{n}";

/// A file sampler's files.
pub struct FileSource {
    path: String,
    geometry: Geometry,
    /// The one file, scanned at construction, when P has no `{n}`.
    fixed: Option<Arc<PointFile>>,
    /// With `{n}`: each N's file, scanned when first needed (or its error).
    per_n: Mutex<HashMap<usize, std::result::Result<Arc<PointFile>, Error>>>,
}

impl FileSource {
    /// The source of `path` (the text after `file:path=`).
    pub fn new(path: &str, geometry: Geometry) -> Result<FileSource> {
        if path.is_empty() {
            return Err(Error::param(
                Param::Sampler,
                "file:path=",
                "file:path=P with a path P",
            ));
        }
        let fixed = if path.contains(N_PLACEHOLDER) {
            None
        } else {
            Some(Arc::new(PointFile::scan(Path::new(path), geometry)?))
        };
        Ok(FileSource {
            path: path.to_string(),
            geometry,
            fixed,
            per_n: Mutex::new(HashMap::new()),
        })
    }

    /// The file of N, scanned and checked to hold sets of N points.
    fn file(&self, n: usize) -> Result<Arc<PointFile>> {
        if let Some(f) = &self.fixed {
            if f.n != n {
                return Err(Error::param(
                    Param::N,
                    n,
                    format!("{} holds sets of N = {}", f.name(), f.n),
                ));
            }
            return Ok(f.clone());
        }
        let mut map = self.per_n.lock().expect("file sampler lock");
        let entry = map.entry(n).or_insert_with(|| {
            let path = self.path.replace(N_PLACEHOLDER, &n.to_string());
            let f = PointFile::scan(Path::new(&path), self.geometry)?;
            if f.n != n {
                return Err(Error::Input {
                    path,
                    message: format!("it holds sets of N = {}, not the N = {n} of its name", f.n),
                });
            }
            Ok(Arc::new(f))
        });
        entry.clone()
    }
}

impl Source for FileSource {
    fn spec(&self) -> String {
        format!("file:path={}", self.path)
    }
    fn name(&self) -> &'static str {
        "file"
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.file(n).map(|_| ())
    }
    fn get(&self, n: usize, _seed: u64, r: u64) -> Result<PointSet> {
        let f = self.file(n)?;
        f.read(usize::try_from(r).unwrap_or(usize::MAX))
    }
    fn realizations(&self, n: usize) -> Option<usize> {
        // A file that cannot be read holds none; check_n reports why.
        Some(self.file(n).map_or(0, |f| f.realizations))
    }
    fn external(&self) -> String {
        format!("file {}", self.path)
    }
    fn content_digest(&self, n: usize) -> Result<Option<u64>> {
        Ok(Some(self.file(n)?.digest))
    }
    fn prepare(&self, n: usize, _seed: u64, count: usize) -> Result<()> {
        let f = self.file(n)?;
        if count > f.realizations {
            return Err(super::too_many(
                f.name(),
                f.realizations,
                count,
                Param::Realizations,
            ));
        }
        Ok(())
    }
    fn fixed_n(&self) -> Option<usize> {
        self.fixed.as_ref().map(|f| f.n)
    }
}
