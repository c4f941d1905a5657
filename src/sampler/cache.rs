//! An in-memory cache of realizations, for patterns that are slow to make
//! (Poisson disk, and the optimized samplers to come).
//!
//! A realization is a function of its stream alone, and a stream is named by
//! its ChaCha key (seed, tag, N, realization: see [`crate::rng`]). The cache
//! keys on that key and on N, and stores the points together with the word
//! position the stream had reached; a hit sets the stream to that position,
//! so a wrapper drawing after the inner points (a shift, a rotation) draws
//! exactly what it would have drawn on a miss. Results are therefore the
//! same, bit for bit, with or without the cache, and whichever thread fills
//! it. Only streams at position 0 (fresh realizations) are cached.

use crate::domain::PointSet;
use crate::error::Result;
use crate::rng::Stream;
use std::collections::HashMap;
use std::sync::Mutex;

type Key = ([u8; 32], usize);
/// The map and the number of coordinates it holds.
type Entries = (HashMap<Key, (PointSet, u128)>, usize);

/// A bounded map from stream key to (points, stream position after them).
pub struct RealizationCache {
    map: Mutex<Entries>,
    max_values: usize,
}

/// The process-wide cache the slow samplers share: at most 2^25 coordinates
/// (256 MiB). Keys name the sampler (through the stream's tag), so one cache
/// serves every pattern.
pub fn shared() -> &'static RealizationCache {
    static CACHE: std::sync::LazyLock<RealizationCache> =
        std::sync::LazyLock::new(|| RealizationCache::new(1 << 25));
    &CACHE
}

impl RealizationCache {
    /// A cache holding at most `max_values` coordinates in all (8 bytes each);
    /// beyond that, new realizations are computed and not stored.
    pub fn new(max_values: usize) -> Self {
        RealizationCache {
            map: Mutex::new((HashMap::new(), 0)),
            max_values,
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Entries> {
        // A panic while holding the lock cannot leave the map inconsistent
        // (inserts are single calls), so a poisoned lock is still usable.
        self.map.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The realization of `make` on `rng`, from the cache when it is there.
    pub fn get_or_make(
        &self,
        n: usize,
        rng: &mut Stream,
        make: impl FnOnce(&mut Stream) -> Result<PointSet>,
    ) -> Result<PointSet> {
        if rng.get_word_pos() != 0 {
            return make(rng);
        }
        let key = (rng.get_seed(), n);
        if let Some((p, pos)) = self.lock().0.get(&key) {
            rng.set_word_pos(*pos);
            return Ok(p.clone());
        }
        let p = make(rng)?;
        let mut guard = self.lock();
        let (map, used) = &mut *guard;
        if *used + p.coords.len() <= self.max_values && !map.contains_key(&key) {
            *used += p.coords.len();
            map.insert(key, (p.clone(), rng.get_word_pos()));
        }
        Ok(p)
    }
}
