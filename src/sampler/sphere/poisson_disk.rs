//! Poisson-disk sampling on S², as §8 of the paper does it: a dense set of
//! uniform candidates (as in Li et al. 2010), then rejection of every
//! candidate closer than r (geodesic) to one already kept, in candidate
//! order (Bridson 2007's test). Candidates are independent and uniform, so
//! their order is random: this is random sequential adsorption restricted to
//! the candidates.
//!
//! Radius and N: ρ = θ_r/θ_max with θ_max = √(8π/(√3 N)), the spacing of a
//! hexagonal packing of N disks on the sphere's area 4π (small-angle). The
//! sampler keeps exactly N points; when the candidates run out first it
//! fails and says how many it kept; at most max(64N, 65536) candidates are drawn. The
//! default ρ = 0.7 never failed in 200 realizations at N = 12, 48, …, 3072
//! (nor in 5000 at N = 12, 48, 192);
//! ρ = 0.75 failed in 20% to 97% of them (the candidates run out near jamming).

use super::SphereSampler;
use crate::budget;
use crate::domain::PointSet;
use crate::domain::sphere::uniform_point;
use crate::error::{Error, Param, Result};
use crate::rng::Stream;
use crate::sampler::check_positive;
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, SphereDescriptor};
use crate::sampler::torus::poisson_disk::{FLOOR_UNDER_RAMP, RHO_KEY, rho_key};
use crate::theory::ProfileClass;
use crate::theory::bounds::PaperBounds;
use crate::theory::profile::SpectralProfile;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// The cell map's hasher: the packed cell word times an odd constant
/// (Fibonacci hashing), its high bits folded down; the word is already
/// mixed by [`SpherePoissonDisk::generate`].
#[derive(Default)]
struct WordHasher(u64);

impl Hasher for WordHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ u64::from(b)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    fn write_u64(&mut self, w: u64) {
        let m = w.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        self.0 = m ^ (m >> 29);
    }
}

/// The generator's version in the realization caches: change it whenever
/// a change of the algorithm changes the points it makes.
const VERSION: &str = "sphere-poisson-disk-1";

/// The most candidates per kept point.
const MAX_CANDIDATES_PER_POINT: usize = 64;
/// The least candidate budget, for small N, whose last points need more tries.
const MIN_CANDIDATES: usize = 1 << 16;

/// Poisson disk on S² with relative radius ρ.
#[derive(Debug, Clone, Copy)]
pub struct SpherePoissonDisk {
    /// ρ = θ_r/θ_max, 0 < ρ < 1.
    pub rho: f64,
}

/// θ_max(N) = √(8π/(√3 N)).
pub fn theta_max(n: usize) -> f64 {
    (8.0 * std::f64::consts::PI / (3f64.sqrt() * n as f64)).sqrt()
}

impl SphereSampler for SpherePoissonDisk {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("poisson-disk:rho={}", crate::params::num(self.rho))
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        self.generate(n, rng)
    }
    fn homogeneous(&self) -> bool {
        true
    }
    fn profile(&self) -> Option<ProfileClass> {
        Some(ProfileClass::Constant)
    }
}

impl SpherePoissonDisk {
    fn generate(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        let theta = (self.rho * theta_max(n)).min(std::f64::consts::PI);
        // Chord length of the geodesic radius: |p − q| < c ⟺ angle(p, q) < θ.
        let c = 2.0 * (theta / 2.0).sin();
        let c2 = c * c;
        let h = c.max(1e-9);
        // Each candidate looks in its cell and the 26 around it. A cell's
        // three indices are packed into one word by wrapping arithmetic: two
        // cells that share a word share a list, which costs distance checks
        // but never correctness (a clash is a distance below c, whichever
        // list the point came from). The word is hashed by one multiply
        // (Fx-style): a SipHash of a tuple took most of the time.
        let word = |i: i64, j: i64, k: i64| -> u64 {
            (i as u64)
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add((j as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F))
                .wrapping_add((k as u64).wrapping_mul(0x1656_67B1_9E37_79F9))
        };
        let index = |p: &[f64; 3]| -> (i64, i64, i64) {
            (
                (p[0] / h).floor() as i64,
                (p[1] / h).floor() as i64,
                (p[2] / h).floor() as i64,
            )
        };
        // Memory: the kept points (3 doubles each), a next-index per point
        // and the cell map, at most one entry per kept point (16 bytes, ~2x
        // for the map's spare capacity): under 24 + 4 + 48 bytes a point,
        // whatever rho (cells are hashed, not a grid).
        budget::check_memory(
            Param::sampler_key("poisson-disk", "rho"),
            crate::params::num(self.rho),
            n as f64 * (24.0 + 4.0 + 48.0),
            &format!("Poisson disk on the sphere's {n} points and cell map"),
        )?;
        // The first point of each cell's list, and each point's next (NONE ends a list).
        const NONE: u32 = u32::MAX;
        let mut head: HashMap<u64, u32, BuildHasherDefault<WordHasher>> =
            HashMap::with_capacity_and_hasher(n, Default::default());
        let mut next: Vec<u32> = Vec::with_capacity(n);
        let mut kept: Vec<[f64; 3]> = Vec::with_capacity(n);
        let mut tried = 0usize;
        let budget = (MAX_CANDIDATES_PER_POINT * n).max(MIN_CANDIDATES);
        while kept.len() < n && tried < budget {
            tried += 1;
            let p = uniform_point(rng);
            let (i, j, k) = index(&p);
            let mut clash = false;
            'near: for di in -1..=1 {
                for dj in -1..=1 {
                    for dk in -1..=1 {
                        let mut q = head
                            .get(&word(i + di, j + dj, k + dk))
                            .copied()
                            .unwrap_or(NONE);
                        while q != NONE {
                            let o = &kept[q as usize];
                            let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
                            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < c2 {
                                clash = true;
                                break 'near;
                            }
                            q = next[q as usize];
                        }
                    }
                }
            }
            if !clash {
                let slot = head.entry(word(i, j, k)).or_insert(NONE);
                next.push(*slot);
                *slot = kept.len() as u32;
                kept.push(p);
            }
        }
        if kept.len() < n {
            return Err(Error::param(
                Param::sampler_key("poisson-disk", "rho"),
                self.rho,
                format!(
                    "{} candidates left room for {} of N = {n} points; use a smaller rho",
                    tried,
                    kept.len()
                ),
            ));
        }
        Ok(PointSet::from_points(kept))
    }
}

/// The registry entry: Fig. 5(g), constant bounds 0.055 and 1.8.
pub const DESCRIPTOR: SphereDescriptor = Descriptor {
    name: "poisson-disk",
    summary: "Poisson disk: dense uniform candidates, geodesic rejection (paper §8)",
    keys: &[RHO_KEY],
    valid_n: "any N >= 1 that fits at rho",
    dims: Dims::Only(2),
    cost: Cost::Fast,
    family: Family::Paper,
    cache: Some(VERSION),
    paper: Some(|| {
        PaperBounds::new(
            "5(g)",
            SpectralProfile::constant(0.055),
            SpectralProfile::constant(1.8),
        )
    }),
    slope: FLOOR_UNDER_RAMP,
    build: |spec| {
        Ok(Box::new(SpherePoissonDisk {
            rho: rho_key(spec)?,
        }))
    },
};
