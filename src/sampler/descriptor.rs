//! What a sampler is, written once, in the sampler's own file.
//!
//! Every sampler file ends with a `pub const DESCRIPTOR` of type
//! [`TorusDescriptor`] or [`SphereDescriptor`]: its name, summary, keys, the
//! N it accepts, the dimensions it is implemented in, its cost class, its
//! panel of the paper's Figs. 4 and 5 with the bounds of the caption, and how
//! a convergence slope of it is to be judged against §7's rate. The registry
//! of each domain ([`super::torus::REGISTRY`], [`super::sphere::REGISTRY`]) is
//! one slice of descriptors; `mcvar list`, the recipes, the figures, the
//! report and the registry-wide tests read them, and nothing else matches on
//! a sampler's name.
//!
//! Facts that depend on the sampler's parameters (homogeneity, the §7
//! profile, the closed-form spectrum at a given N) are methods of the sampler
//! itself ([`super::TorusSampler`], [`super::sphere::SphereSampler`]), in the
//! same file.

use super::TorusSampler;
use super::sphere::SphereSampler;
use crate::error::Result;
use crate::params::Spec;
use crate::theory::bounds::PaperBounds;

pub use crate::params::{Key, key_names};

/// How much a realization costs, which decides its schedule in the recipes
/// ([`crate::experiment::Recipe::for_sampler`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cost {
    /// Closed-form or single-pass constructions.
    Fast,
    /// The optimizing samplers: 10–1000× the cost of a white-noise set per
    /// realization, run on the recipes' slower schedule, their sets cached.
    Optimizing,
}

/// Which study a sampler belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// The paper's samplers: every study of `reproduce all`, its figures,
    /// the report and the golden snapshots.
    Paper,
    /// The quasi-Monte Carlo samplers renderers use (Sobol, Halton,
    /// lattices, PMJ02): their own study, `reproduce qmc`; every other
    /// command takes them like any sampler.
    Qmc,
}

/// The largest d of a sampler that does not state its own ([`Dims::Any`]).
pub const DEFAULT_MAX_DIM: usize = 16;

/// The dimensions a torus sampler is implemented in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dims {
    /// Every d from 1 to [`DEFAULT_MAX_DIM`] = 16.
    Any,
    /// Every d from 1 to this one (sobol: 64, the Joe–Kuo table shipped).
    UpTo(usize),
    /// This d only.
    Only(usize),
}

impl Dims {
    /// True when the sampler is implemented in dimension `d`.
    pub fn allows(self, d: usize) -> bool {
        match self {
            Dims::Any | Dims::UpTo(_) => (1..=self.max()).contains(&d),
            Dims::Only(only) => d == only,
        }
    }

    /// The largest d it is implemented in.
    pub const fn max(self) -> usize {
        match self {
            Dims::Any => DEFAULT_MAX_DIM,
            Dims::UpTo(max) | Dims::Only(max) => max,
        }
    }
}

/// How a measured convergence slope of this sampler is held against §7's
/// rate r, with tolerance t (the golden test's and the report's
/// [`crate::experiment::report::slope_verdict`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SlopeRule {
    /// |slope − r| < t.
    Rate,
    /// A floor under a ramp: the slope may be up to `steeper_by` steeper
    /// than r, and at most t shallower.
    FloorUnderRamp {
        /// How much steeper than the rate the slope may be.
        steeper_by: f64,
    },
    /// The profile bounds the spectrum from above only: slope < r + t.
    UpperBoundOnly,
    /// Pre-asymptotic at the recipes' N: no slope check is honest (the
    /// E–10/S–24 ratios still are).
    NotChecked,
}

impl SlopeRule {
    /// True when `slope` is consistent with `rate` under this rule.
    pub fn accepts(self, slope: f64, rate: f64, tol: f64) -> bool {
        match self {
            SlopeRule::Rate => (slope - rate).abs() < tol,
            SlopeRule::FloorUnderRamp { steeper_by } => {
                slope < rate + tol && slope > rate - steeper_by
            }
            SlopeRule::UpperBoundOnly => slope < rate + tol,
            SlopeRule::NotChecked => true,
        }
    }
}

/// A [`SlopeRule`] with the reason for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopeCheck {
    /// The rule.
    pub rule: SlopeRule,
    /// Why, in a sentence (the golden test prints it with a failure).
    pub reason: &'static str,
}

impl SlopeCheck {
    /// The plain check against §7's rate.
    pub const RATE: SlopeCheck = SlopeCheck {
        rule: SlopeRule::Rate,
        reason: "§7's rate holds at the recipes' N",
    };
}

/// The descriptor of a sampler; `B` builds it from a parsed spec.
#[derive(Debug, Clone, Copy)]
pub struct Descriptor<B> {
    /// The name used on the command line.
    pub name: &'static str,
    /// One line on what it is, with its source.
    pub summary: &'static str,
    /// Its keys, in the order `mcvar list` shows them.
    pub keys: &'static [Key],
    /// Which N it accepts.
    pub valid_n: &'static str,
    /// The dimensions it is implemented in (S² is 2-dimensional).
    pub dims: Dims,
    /// Its cost class.
    pub cost: Cost,
    /// The study it belongs to.
    pub family: Family,
    /// The generator's version in the realization caches, for the samplers
    /// worth caching (the registry wraps them in [`super::cache::Cached`]);
    /// None: not cached. A sampler changes it whenever a change of its
    /// algorithm changes the points it makes.
    pub cache: Option<&'static str>,
    /// Its panel of Fig. 4 (torus) or Fig. 5 (sphere) with the caption's
    /// bounds, if the paper has one.
    pub paper: Option<fn() -> PaperBounds>,
    /// How the golden test and the report judge its slopes.
    pub slope: SlopeCheck,
    /// Builds the sampler from a spec whose name is this one; reads (and
    /// checks) its keys. The registry rejects keys it did not read.
    pub build: B,
}

impl<B> Descriptor<B> {
    /// True for the paper's samplers ([`Family::Paper`]): those of
    /// `reproduce all`, its figures and the golden snapshots.
    pub fn in_paper(&self) -> bool {
        self.family == Family::Paper
    }

    /// True for the optimizing samplers.
    pub fn slow(&self) -> bool {
        self.cost == Cost::Optimizing
    }

    /// `k=default (allowed), ...`, or None for a sampler without keys.
    pub fn keys_text(&self) -> Option<String> {
        (!self.keys.is_empty()).then(|| crate::params::keys_text(self.keys))
    }
}

/// Builds a torus sampler in dimension d.
pub type TorusBuild = fn(&mut Spec, usize) -> Result<Box<dyn TorusSampler>>;
/// Builds a sphere sampler.
pub type SphereBuild = fn(&mut Spec) -> Result<Box<dyn SphereSampler>>;
/// A torus sampler's descriptor.
pub type TorusDescriptor = Descriptor<TorusBuild>;
/// A sphere sampler's descriptor (S², and folded H²).
pub type SphereDescriptor = Descriptor<SphereBuild>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_rules_accept_what_they_say() {
        // Rate: within t either side; floor under a ramp: down to r − 0.35.
        assert!(SlopeRule::Rate.accepts(-1.05, -1.0, 0.1));
        assert!(!SlopeRule::Rate.accepts(-1.15, -1.0, 0.1));
        let floor = SlopeRule::FloorUnderRamp { steeper_by: 0.35 };
        assert!(floor.accepts(-1.3, -1.0, 0.1));
        assert!(!floor.accepts(-1.4, -1.0, 0.1));
        assert!(!floor.accepts(-0.85, -1.0, 0.1));
        assert!(SlopeRule::UpperBoundOnly.accepts(-3.4, -2.0, 0.15));
        assert!(!SlopeRule::UpperBoundOnly.accepts(-1.8, -2.0, 0.15));
        assert!(SlopeRule::NotChecked.accepts(0.0, -1.0, 0.1));
    }

    #[test]
    fn dims_allow_what_they_name() {
        assert!(Dims::Any.allows(7) && Dims::Any.allows(16));
        assert!(!Dims::Any.allows(17) && !Dims::Any.allows(0));
        assert!(Dims::UpTo(64).allows(64) && !Dims::UpTo(64).allows(65));
        assert!(!Dims::UpTo(64).allows(0));
        assert!(Dims::Only(2).allows(2) && !Dims::Only(2).allows(3));
        assert_eq!(
            (Dims::Any.max(), Dims::UpTo(64).max(), Dims::Only(2).max()),
            (16, 64, 2)
        );
    }
}
