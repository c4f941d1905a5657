//! Samplers: the [`TorusSampler`] trait, the descriptors and registries
//! ([`descriptor`], [`torus::REGISTRY`], [`sphere::REGISTRY`]), and homogenization.
//!
//! A sampler is an immutable description (which pattern, which dimension);
//! randomness comes in from outside as a [`Stream`], so a
//! realization is a pure function of (sampler, N, stream).

pub mod cache;
pub mod descriptor;
pub mod external;
pub mod homogenize;
pub mod scramble;
pub mod sphere;
pub mod torus;

use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::params::{Spec, SpecKind};
use crate::rng::Stream;
use crate::spectrum::SpectrumModel;
use crate::theory::ProfileClass;
use descriptor::Dims;

pub use homogenize::Shifted;
pub use scramble::{NestedScramble, Scrambled};

/// A sampling pattern on the torus T^d.
pub trait TorusSampler: Send + Sync {
    /// The name of its descriptor in the registry (`jittered`): the typed
    /// handle by which studies and figures find it.
    fn name(&self) -> &'static str;
    /// Canonical spec, e.g. `jittered:dim=2`; with the dimension it names the pattern.
    fn spec(&self) -> String;
    /// The dimension d.
    fn dim(&self) -> usize;
    /// Checks that the pattern can produce exactly `n` points; the error names
    /// the nearest valid values where there are any.
    fn check_n(&self, n: usize) -> Result<()>;
    /// One realization of `n` points. Fails exactly when [`check_n`](Self::check_n) fails.
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet>;
    /// The exact expected periodogram ⟨P_S(ω)⟩ at this N, where it has a closed form.
    fn spectrum_model(&self, _n: usize) -> Option<Box<dyn SpectrumModel>> {
        None
    }
    /// True for a fixed pattern: every realization is the same point set.
    fn deterministic(&self) -> bool {
        false
    }
    /// True when every realization has the same periodogram: a fixed
    /// pattern, or one shifted at random (a shift changes only the phases),
    /// so that one realization measures the mean spectrum exactly.
    fn deterministic_spectrum(&self) -> bool {
        self.deterministic()
    }
    /// True when the pattern's statistics are invariant under toroidal translation (§3.1).
    fn homogeneous(&self) -> bool;
    /// The spectral profile class of §7 that bounds the pattern's mean spectrum
    /// near DC, used for the theoretical convergence rates.
    fn profile(&self) -> Option<ProfileClass> {
        None
    }
    /// The tag of the random stream (see [`crate::rng::stream`]). Wrappers that
    /// post-process a pattern keep the inner pattern's tag, so the inner points
    /// of realization r are the same with or without the wrapper.
    fn stream_tag(&self) -> String {
        format!("torus/{}", self.spec())
    }
    /// How many distinct realizations the sampler holds at N: `Some(R)` for
    /// point sets read from outside mcvar (a file of R realizations), where
    /// realization r ≥ R does not exist and a study of more trials is an
    /// error or, in the recipes, runs with R; None for generators, which make
    /// as many as asked.
    fn realizations(&self, _n: usize) -> Option<usize> {
        None
    }
    /// Where the points come from when they come from outside mcvar (a
    /// file's path, a command line), for the report; None for the registered
    /// samplers.
    fn external(&self) -> Option<String> {
        None
    }
    /// A digest of the points at N when they come from a file (a hash of
    /// the file's bytes, computed while it is checked), so that a saved
    /// result keyed by it is not reused after the file changes; None for
    /// generators, whose points are a function of their spec and stream.
    fn content_digest(&self, _n: usize) -> Result<Option<u64>> {
        Ok(None)
    }
    /// Called before a study draws realizations 0..`realizations` at N
    /// under `seed`, so that a sampler that makes them all at once (a
    /// generator command run once per N) can make them; the default does
    /// nothing. Wrappers forward it.
    fn prepare(&self, _n: usize, _seed: u64, _realizations: usize) -> Result<()> {
        Ok(())
    }
    /// The only N the sampler makes, when there is one (a file holding sets
    /// of one size), so that a study may leave N out; None for the others.
    fn fixed_n(&self) -> Option<usize> {
        None
    }
    /// How the pattern is randomized by nested uniform scrambling (Owen
    /// 1995), for the Walsh prediction of [`crate::variance::walsh`]: the
    /// base and the unscrambled pattern whose realization r is the set that
    /// realization r scrambles. Err says why it is not (an unscrambled
    /// pattern, a digital shift only, a shift on top, several bases).
    fn nested_scramble(&self) -> std::result::Result<NestedScramble, String> {
        Err(format!(
            "{} is not randomized by nested uniform scrambling (sobol and pmj02 with \
             scramble=owen are, and any sampler under --scramble owen)",
            self.spec()
        ))
    }
}

impl<T: TorusSampler + ?Sized> crate::spectrum::mean::TorusPoints for T {
    fn points_dim(&self) -> usize {
        self.dim()
    }
    fn check_points(&self, n: usize) -> Result<()> {
        self.check_n(n)
    }
    fn realization(&self, n: usize, seed: u64, r: u64) -> Result<PointSet> {
        self.sample(
            n,
            &mut crate::rng::stream(seed, &self.stream_tag(), n as u64, r),
        )
    }
    fn prepare_points(&self, n: usize, seed: u64, m: usize) -> Result<()> {
        self.prepare(n, seed, m)
    }
}

/// True when `name` is a registered sampler of the torus or the sphere.
pub fn is_registered(name: &str) -> bool {
    torus::descriptor(name).is_some() || sphere::descriptor(name).is_some()
}

/// Builds a torus sampler from a `NAME[:key=value,...]` spec in dimension
/// `dim`, through its descriptor in [`torus::REGISTRY`]; `file:…` and
/// `cmd:…` build point sets from outside ([`external`]).
///
/// d is checked against the sampler's own limit, [`Dims::max`] of its
/// descriptor (16 unless it states more: sobol 64). A sampler without a
/// limit of its own, an unknown name and point sets from outside keep the
/// common message for d > 16.
pub fn torus_sampler(text: &str, dim: usize) -> Result<Box<dyn TorusSampler>> {
    let cap = || Error::param(Param::Dim, dim, "an integer from 1 to 16");
    if dim == 0 {
        return Err(cap());
    }
    if external::is_external(text) {
        if dim > descriptor::DEFAULT_MAX_DIM {
            return Err(cap());
        }
        return external::torus(text, dim);
    }
    let mut spec = Spec::parse(SpecKind::Sampler, text)?;
    let Some(d) = torus::descriptor(&spec.name) else {
        if dim > descriptor::DEFAULT_MAX_DIM {
            return Err(cap());
        }
        let names: Vec<&str> = torus::REGISTRY.iter().map(|s| s.name).collect();
        return Err(Error::param(
            Param::Sampler,
            crate::error::excerpt(&spec.name),
            format!("one of {}", names.join(", ")),
        ));
    };
    match d.dims {
        Dims::UpTo(max) if dim > max => {
            return Err(Error::param(
                Param::Dim,
                dim,
                format!("an integer from 1 to {max} ({}'s limit)", d.name),
            ));
        }
        Dims::Any | Dims::Only(_) if dim > descriptor::DEFAULT_MAX_DIM => return Err(cap()),
        _ => {}
    }
    let sampler = (d.build)(&mut spec, dim)?;
    spec.finish(&descriptor::key_names(d.keys))?;
    if let Dims::Only(only) = d.dims
        && only != dim
    {
        return Err(Error::param(
            Param::Dim,
            dim,
            format!("{} is implemented in d = {only}", d.name),
        ));
    }
    Ok(match d.cache {
        Some(version) => Box::new(cache::Cached {
            inner: sampler,
            version,
        }),
        None => sampler,
    })
}

/// `name`, or `name:key=value,...` listing the keys whose values differ
/// from their defaults, so that the default pattern is named by its name alone.
pub(crate) fn spec_with(name: &str, keys: &[(&str, f64, f64)]) -> String {
    let set: Vec<String> = keys
        .iter()
        .filter(|(_, value, default)| value != default)
        .map(|(key, value, _)| format!("{key}={value}"))
        .collect();
    if set.is_empty() {
        name.to_string()
    } else {
        format!("{name}:{}", set.join(","))
    }
}

/// The largest N mcvar generates: 2^26 points.
pub const MAX_N: usize = 1 << 26;

/// Checks 1 ≤ N ≤ [`MAX_N`], the common precondition of every sampler.
pub(crate) fn check_positive(n: usize) -> Result<()> {
    if n == 0 || n > MAX_N {
        Err(Error::param(
            Param::N,
            n,
            format!("N must be from 1 to {MAX_N}"),
        ))
    } else {
        Ok(())
    }
}

/// Refuses an optimizing sampler's run over the memory budget: its working
/// memory (power diagrams, Delaunay triangulations, neighbour lists and
/// L-BFGS histories, all O(N)) as `bytes_per_point` × N. The constants the
/// samplers pass are measured, not derived: the slope of peak RSS between
/// N = 1024 and 8192 (`sample`, one realization; bnot 1.2 KiB a point, fpo
/// 2.9 KiB, step 5.1 KiB), rounded up by a quarter or more.
pub(crate) fn check_optimizer_memory(name: &str, n: usize, bytes_per_point: f64) -> Result<()> {
    crate::budget::check_memory(
        Param::N,
        n,
        bytes_per_point * n as f64,
        &format!(
            "{name}'s optimization of N points (about {} a point)",
            crate::budget::human_bytes(bytes_per_point)
        ),
    )
}

/// The k with k^d = n, or an error naming the nearest perfect d-th powers.
pub(crate) fn perfect_power_root(n: usize, dim: usize, sampler: &str) -> Result<usize> {
    check_positive(n)?;
    let mut k = (n as f64).powf(1.0 / dim as f64).round() as usize;
    let pow = |k: usize| -> Option<usize> { k.checked_pow(dim as u32) };
    // Correct the floating-point root to the exact integer root.
    while k > 1 && pow(k).is_none_or(|p| p > n) {
        k -= 1;
    }
    while pow(k + 1).is_some_and(|p| p <= n) {
        k += 1;
    }
    if pow(k) == Some(n) {
        return Ok(k);
    }
    let below = pow(k).unwrap_or(1);
    let above = pow(k + 1).map_or("none".to_string(), |p| p.to_string());
    Err(Error::param(
        Param::N,
        n,
        format!(
            "{sampler} needs N = k^{dim} in d = {dim}; the nearest valid values are {below} and {above}"
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perfect_power_root_finds_exact_roots() {
        assert_eq!(perfect_power_root(1, 2, "j").unwrap(), 1);
        assert_eq!(perfect_power_root(4096, 2, "j").unwrap(), 64);
        assert_eq!(perfect_power_root(4096, 3, "j").unwrap(), 16);
        assert_eq!(perfect_power_root(1 << 20, 1, "j").unwrap(), 1 << 20);
        assert_eq!(
            perfect_power_root(3_u64.pow(13) as usize, 13, "j").unwrap(),
            3
        );
    }

    #[test]
    fn perfect_power_root_names_neighbours() {
        match perfect_power_root(10, 2, "jittered") {
            Err(Error::InvalidParameter {
                param: Param::N,
                allowed,
                ..
            }) => assert!(allowed.contains("9 and 16"), "{allowed}"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            perfect_power_root(0, 2, "jittered"),
            Err(Error::InvalidParameter {
                param: Param::N,
                ..
            })
        ));
    }

    #[test]
    fn unknown_sampler_and_keys_are_errors() {
        assert!(torus_sampler("blue", 2).is_err());
        assert!(torus_sampler("white:foo=1", 2).is_err());
        assert!(torus_sampler("white", 0).is_err());
        assert!(torus_sampler("latin-hypercube", 3).is_ok());
    }
}
