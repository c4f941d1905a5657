//! Caches of realizations for the patterns that are slow to make (Poisson
//! disk, BNOT, FPO, step noise, CCVT): one in memory, one on disk, and
//! [`Cached`], the wrapper (like [`super::Shifted`]) through which they are
//! used. A sampler's own `sample()` is pure; the registry
//! ([`super::torus_sampler`], [`super::sphere::sphere_sampler`]) wraps those
//! whose descriptor names a cache version, in that one place. A bench or a
//! test that wants the generator itself builds the sampler from its
//! descriptor's `build`, or uses the struct, and no cache is in the way.
//!
//! A realization is a function of its stream alone, and a stream is named by
//! its ChaCha key (seed, tag, N, realization: see [`crate::rng`]); the tag is
//! the sampler's canonical spec, parameters included. Both caches key on
//! that key, on N and on the generator's *version*, a string each sampler
//! changes whenever its algorithm changes the points it makes, so a cache can
//! never hand back a set the current code would not make. They store the
//! points with the word position the stream had reached; a hit sets the
//! stream to that position, so a wrapper drawing after the inner points (a
//! shift, a rotation) draws exactly what it would have drawn on a miss.
//! Results are therefore the same, bit for bit, with or without the caches,
//! and whichever thread fills them. Only streams at position 0 (fresh
//! realizations) are cached.
//!
//! The disk cache lives in `$MCVAR_CACHE_DIR`, else `$XDG_CACHE_HOME/mcvar`,
//! else `$HOME/.cache/mcvar`; `MCVAR_CACHE_DIR=off` turns it off. One file
//! per realization, named by a hash of the key, holding the whole key (so a
//! hash collision is a miss, not a wrong set), the points as little-endian
//! f64, and a checksum (so a truncated or corrupt file is a miss, and is
//! rewritten). Files are written to a temporary name and renamed, so
//! concurrent runs never read half a file. A cache that cannot be written
//! costs time only: the realization is still returned.

use super::TorusSampler;
use super::sphere::SphereSampler;
use crate::domain::PointSet;
use crate::error::Result;
use crate::rng::{Stream, fnv1a64};
use crate::spectrum::SpectrumModel;
use crate::theory::ProfileClass;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Mutex;

/// The identity of a cached realization: stream key, N, generator version.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct Key {
    stream: [u8; 32],
    n: usize,
    version: &'static str,
}

/// The map and the number of coordinates it holds.
type Entries = (HashMap<Key, (PointSet, u128)>, usize);

/// A bounded in-memory map from key to (points, stream position after them),
/// in front of an optional directory of files.
pub struct RealizationCache {
    map: Mutex<Entries>,
    max_values: usize,
    dir: Option<PathBuf>,
    swept: std::sync::atomic::AtomicBool,
}

/// The process-wide cache the slow samplers share: at most 2^25 coordinates
/// (256 MiB) in memory, and the disk cache directory of the environment.
pub fn shared() -> &'static RealizationCache {
    static CACHE: std::sync::LazyLock<RealizationCache> =
        std::sync::LazyLock::new(|| RealizationCache::new(1 << 25, default_dir()));
    &CACHE
}

/// The disk cache directory named by the environment (see the module docs).
pub fn default_dir() -> Option<PathBuf> {
    match std::env::var_os("MCVAR_CACHE_DIR") {
        Some(d) if d == "off" || d.is_empty() => None,
        Some(d) => Some(PathBuf::from(d)),
        None => std::env::var_os("XDG_CACHE_HOME")
            .filter(|d| !d.is_empty())
            .map(|d| PathBuf::from(d).join("mcvar"))
            .or_else(|| {
                std::env::var_os("HOME")
                    .filter(|d| !d.is_empty())
                    .map(|h| PathBuf::from(h).join(".cache").join("mcvar"))
            }),
    }
    .map(|d| d.join("pointsets-v1"))
}

const MAGIC: &[u8; 8] = b"MCVARPS1";

impl RealizationCache {
    /// A cache holding at most `max_values` coordinates in memory (8 bytes
    /// each; beyond that, realizations are not kept in memory) and files in
    /// `dir` when it is given.
    pub fn new(max_values: usize, dir: Option<PathBuf>) -> Self {
        RealizationCache {
            map: Mutex::new((HashMap::new(), 0)),
            max_values,
            dir,
            swept: std::sync::atomic::AtomicBool::new(false),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Entries> {
        // A panic while holding the lock cannot leave the map inconsistent
        // (inserts are single calls), so a poisoned lock is still usable.
        self.map.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The realization of `make` on `rng`, from a cache when it is there.
    /// `version` names the generator's algorithm (see the module docs).
    pub fn get_or_make(
        &self,
        n: usize,
        rng: &mut Stream,
        version: &'static str,
        make: impl FnOnce(&mut Stream) -> Result<PointSet>,
    ) -> Result<PointSet> {
        if rng.get_word_pos() != 0 {
            return make(rng);
        }
        let key = Key {
            stream: rng.get_seed(),
            n,
            version,
        };
        if let Some((p, pos)) = self.lock().0.get(&key) {
            rng.set_word_pos(*pos);
            return Ok(p.clone());
        }
        let (p, pos) = match self.read(&key) {
            Some(hit) => hit,
            None => {
                let p = make(rng)?;
                let pos = rng.get_word_pos();
                self.write(&key, &p, pos);
                (p, pos)
            }
        };
        rng.set_word_pos(pos);
        let mut guard = self.lock();
        let (map, used) = &mut *guard;
        if *used + p.coords.len() <= self.max_values && !map.contains_key(&key) {
            *used += p.coords.len();
            map.insert(key, (p.clone(), pos));
        }
        Ok(p)
    }

    fn path(&self, key: &Key) -> Option<PathBuf> {
        let dir = self.dir.as_ref()?;
        let mut id = Vec::from(key.stream);
        id.extend_from_slice(&(key.n as u64).to_le_bytes());
        id.extend_from_slice(key.version.as_bytes());
        let name = format!(
            "{:016x}{:016x}.bin",
            fnv1a64(&id),
            fnv1a64(&[&id[..], b"#"].concat())
        );
        Some(dir.join(name))
    }

    fn header(key: &Key) -> Vec<u8> {
        let mut h = Vec::from(&MAGIC[..]);
        h.extend_from_slice(&key.stream);
        h.extend_from_slice(&(key.n as u64).to_le_bytes());
        h.extend_from_slice(&(key.version.len() as u64).to_le_bytes());
        h.extend_from_slice(key.version.as_bytes());
        h
    }

    fn read(&self, key: &Key) -> Option<(PointSet, u128)> {
        let bytes = std::fs::read(self.path(key)?).ok()?;
        let header = Self::header(key);
        let body = bytes.strip_prefix(&header[..])?;
        // dim (8), word position (16), coordinates, checksum (8).
        if body.len() < 32 || (body.len() - 32) % 8 != 0 {
            return None;
        }
        let (content, sum) = body.split_at(body.len() - 8);
        if fnv1a64(&bytes[..header.len() + content.len()]).to_le_bytes() != sum {
            return None;
        }
        let dim = u64::from_le_bytes(content[0..8].try_into().ok()?) as usize;
        let pos = u128::from_le_bytes(content[8..24].try_into().ok()?);
        let coords: Vec<f64> = content[24..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        (dim >= 1 && coords.len() == dim * key.n).then_some((PointSet { dim, coords }, pos))
    }

    fn write(&self, key: &Key, p: &PointSet, pos: u128) {
        let Some(path) = self.path(key) else { return };
        let mut bytes = Self::header(key);
        bytes.extend_from_slice(&(p.dim as u64).to_le_bytes());
        bytes.extend_from_slice(&pos.to_le_bytes());
        for x in &p.coords {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
        let sum = fnv1a64(&bytes);
        bytes.extend_from_slice(&sum.to_le_bytes());
        // Whole or not at all, and no temporary left whatever fails
        // (crate::io::output); those of killed runs go on the first write.
        let Some(dir) = path.parent() else { return };
        if std::fs::create_dir_all(dir).is_err() {
            return;
        }
        if !self.swept.swap(true, std::sync::atomic::Ordering::Relaxed) {
            crate::io::output::sweep_temps(dir);
        }
        let _ = crate::io::output::write_file(&path, &bytes);
    }
}

/// A sampler whose realizations come from [`shared`] when they are there:
/// the same bits as the inner sampler's (see the module docs), sooner.
#[derive(Debug, Clone)]
pub struct Cached<S> {
    /// The sampler.
    pub inner: S,
    /// Its generator's version ([`super::descriptor::Descriptor::cache`]).
    pub version: &'static str,
}

impl<S: TorusSampler> TorusSampler for Cached<S> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn spec(&self) -> String {
        self.inner.spec()
    }
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.inner.check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.inner.check_n(n)?;
        shared().get_or_make(n, rng, self.version, |rng| self.inner.sample(n, rng))
    }
    fn spectrum_model(&self, n: usize) -> Option<Box<dyn SpectrumModel>> {
        self.inner.spectrum_model(n)
    }
    fn deterministic(&self) -> bool {
        self.inner.deterministic()
    }
    fn deterministic_spectrum(&self) -> bool {
        self.inner.deterministic_spectrum()
    }
    fn homogeneous(&self) -> bool {
        self.inner.homogeneous()
    }
    fn profile(&self) -> Option<ProfileClass> {
        self.inner.profile()
    }
    fn stream_tag(&self) -> String {
        self.inner.stream_tag()
    }
    fn realizations(&self, n: usize) -> Option<usize> {
        self.inner.realizations(n)
    }
    fn external(&self) -> Option<String> {
        self.inner.external()
    }
    fn content_digest(&self, n: usize) -> Result<Option<u64>> {
        self.inner.content_digest(n)
    }
    fn prepare(&self, n: usize, seed: u64, realizations: usize) -> Result<()> {
        self.inner.prepare(n, seed, realizations)
    }
    fn fixed_n(&self) -> Option<usize> {
        self.inner.fixed_n()
    }
}

impl<S: SphereSampler> SphereSampler for Cached<S> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn spec(&self) -> String {
        self.inner.spec()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.inner.check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.inner.check_n(n)?;
        shared().get_or_make(n, rng, self.version, |rng| self.inner.sample(n, rng))
    }
    fn homogeneous(&self) -> bool {
        self.inner.homogeneous()
    }
    fn deterministic_spectrum(&self) -> bool {
        self.inner.deterministic_spectrum()
    }
    fn is_white(&self) -> bool {
        self.inner.is_white()
    }
    fn domain(&self) -> crate::domain::SphereDomain {
        self.inner.domain()
    }
    fn profile(&self) -> Option<ProfileClass> {
        self.inner.profile()
    }
    fn stream_tag(&self) -> String {
        self.inner.stream_tag()
    }
    fn realizations(&self, n: usize) -> Option<usize> {
        self.inner.realizations(n)
    }
    fn external(&self) -> Option<String> {
        self.inner.external()
    }
    fn content_digest(&self, n: usize) -> Result<Option<u64>> {
        self.inner.content_digest(n)
    }
    fn prepare(&self, n: usize, seed: u64, realizations: usize) -> Result<()> {
        self.inner.prepare(n, seed, realizations)
    }
    fn fixed_n(&self) -> Option<usize> {
        self.inner.fixed_n()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, uniform};

    fn make(n: usize) -> impl FnOnce(&mut Stream) -> Result<PointSet> {
        move |rng| {
            Ok(PointSet {
                dim: 2,
                coords: (0..2 * n).map(|_| uniform(rng)).collect(),
            })
        }
    }

    fn tempdir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("mcvar-cache-test-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn disk_hits_are_bitwise_and_restore_the_stream() {
        let dir = tempdir("hit");
        let fresh = |r: u64| stream(5, "cache-test", 10, r);
        let a = RealizationCache::new(0, Some(dir.clone()));
        let mut s1 = fresh(0);
        let p1 = a.get_or_make(10, &mut s1, "v1", make(10)).unwrap();
        let after1 = uniform(&mut s1);
        // A second cache (a new process) reads the file: same points, and
        // the stream continues where the generator left it.
        let b = RealizationCache::new(0, Some(dir.clone()));
        let mut s2 = fresh(0);
        let p2 = b
            .get_or_make(10, &mut s2, "v1", |_| panic!("must be a hit"))
            .unwrap();
        assert_eq!(p1, p2);
        assert_eq!(after1, uniform(&mut s2));
        // Another version is a miss.
        let mut s3 = fresh(0);
        let mut called = false;
        b.get_or_make(10, &mut s3, "v2", |r| {
            called = true;
            make(10)(r)
        })
        .unwrap();
        assert!(called);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn corrupt_or_truncated_files_are_misses() {
        let dir = tempdir("corrupt");
        let c = RealizationCache::new(0, Some(dir.clone()));
        let p = c
            .get_or_make(8, &mut stream(6, "t", 8, 0), "v", make(8))
            .unwrap();
        let file = std::fs::read_dir(&dir)
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path();
        let bytes = std::fs::read(&file).unwrap();
        for bad in [bytes[..bytes.len() - 3].to_vec(), {
            let mut b = bytes.clone();
            let k = b.len() - 20;
            b[k] ^= 1;
            b
        }] {
            std::fs::write(&file, bad).unwrap();
            let mut called = false;
            let q = c
                .get_or_make(8, &mut stream(6, "t", 8, 0), "v", |r| {
                    called = true;
                    make(8)(r)
                })
                .unwrap();
            assert!(called, "a damaged file must not be read");
            assert_eq!(p, q);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
