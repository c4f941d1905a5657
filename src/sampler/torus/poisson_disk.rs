//! Poisson-disk sampling on T² by random sequential adsorption over the
//! exactly tracked uncovered region, after Gamito & Maddock, "Accurate
//! multidimensional Poisson-disk sampling", ACM TOG 29(1), 2009, and Ebeida
//! et al., "Efficient maximal Poisson-disk sampling", SIGGRAPH 2011.
//!
//! A background grid of cells of side a ≤ r/√2 holds at most one point per
//! cell. Active cells (level L, side a/2^L) are those not yet known to be
//! covered by a disk of radius r about an accepted point. A dart picks an
//! active cell uniformly (all have the same area) and a uniform point in it:
//! so each dart is uniform over the union of active cells, which contains the
//! uncovered region, and an accepted dart is uniform over the uncovered region
//! (exact RSA). A rejected dart's cell is dropped if a single disk covers it
//! (all four corners inside one disk: disks are convex). After as many darts
//! as there are active cells, every active cell is split in four and covered
//! children are dropped. Distances are toroidal.
//!
//! Radius and N: the relative radius ρ = r/r_max of Lagae & Dutré ("A
//! comparison of methods for generating Poisson disk distributions", CGF
//! 2008), r_max = √(2/(√3 N)) the spacing of the densest (hexagonal) packing
//! of N disks in unit area. RSA jams at packing fraction 0.547, that is at
//! ρ ≈ 0.78 (tests/poisson_disk.rs checks the jamming fraction). The sampler
//! stops at exactly N points; if the region is covered first (the set is
//! maximal with fewer points), it fails and says how many points it reached.
//! The default ρ = 0.7, at 81% of the jamming density, never failed in 100
//! realizations at any N from 16 to 4096; at ρ = 0.75, 2 in 100 failed at
//! N = 16. [`maximal`] runs to coverage at a given radius and returns however
//! many points that is.

use crate::domain::PointSet;
use crate::domain::grid::TorusGrid;
use crate::domain::torus::torus_delta;
use crate::error::{Error, Param, Result};
use crate::params::Spec;
use crate::rng::{Stream, below, uniform};
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Key, SlopeCheck, SlopeRule, TorusDescriptor,
};
use crate::sampler::{TorusSampler, check_positive};
use crate::theory::ProfileClass;
use crate::theory::bounds::PaperBounds;
use crate::theory::profile::SpectralProfile;

/// The generator's version in the realization caches: change it whenever
/// a change of the algorithm changes the points it makes.
const VERSION: &str = "torus-poisson-disk-1";

/// Subdivision levels before the remaining active area (< N·(a/2^40)²) is
/// declared covered.
const MAX_LEVEL: u32 = 40;

/// Poisson-disk sampling with relative radius ρ at target N, in d = 2.
#[derive(Debug, Clone, Copy)]
pub struct PoissonDisk {
    /// The relative radius ρ = r/r_max, 0 < ρ < 1.
    pub rho: f64,
}

/// r_max(N) = √(2/(√3 N)).
pub fn r_max(n: usize) -> f64 {
    (2.0 / (3f64.sqrt() * n as f64)).sqrt()
}

/// The accepted points in a toroidal cell grid of at most one point per cell.
struct Accepted {
    grid: TorusGrid,
    r: f64,
    cells: Vec<Option<[f64; 2]>>,
    points: Vec<[f64; 2]>,
}

impl Accepted {
    fn new(r: f64) -> Self {
        // k cells per axis with 1/k ≤ r/√2, so a cell holds at most one point.
        let k = ((std::f64::consts::SQRT_2 / r).ceil() as usize).max(1);
        Accepted {
            grid: TorusGrid::new(k),
            r,
            cells: vec![None; k * k],
            points: Vec::new(),
        }
    }

    fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        self.grid.cell(p)
    }

    /// Points in the cells within `reach` cells of (i, j), toroidally.
    fn near(&self, i: usize, j: usize, reach: usize, mut f: impl FnMut([f64; 2]) -> bool) -> bool {
        self.grid
            .near(i, j, reach)
            .any(|c| self.cells[c].is_some_and(&mut f))
    }

    fn reach(&self) -> usize {
        // |x_q − x_p| < r puts q at most ⌊r·k⌋ + 1 cells from p along an axis.
        (self.r * self.grid.k() as f64).floor() as usize + 1
    }

    fn conflicts(&self, p: [f64; 2]) -> bool {
        let (i, j) = self.cell_of(p);
        let r2 = self.r * self.r;
        self.near(i, j, self.reach(), |q| dist2(p, q) < r2)
    }

    /// True when one disk covers the square [x, x+s] × [y, y+s]: when its
    /// farthest corner, at offsets (|dx| + s/2, |dy| + s/2) from the disk's
    /// centre with (dx, dy) the square centre's offset, lies within r.
    fn covered(&self, x: f64, y: f64, s: f64) -> bool {
        let (i, j) = self.cell_of([x, y]);
        let r2 = self.r * self.r;
        let h = s / 2.0;
        let c = [x + h, y + h];
        self.near(i, j, self.reach(), |q| {
            let dx = torus_delta(c[0], q[0]).abs() + h;
            let dy = torus_delta(c[1], q[1]).abs() + h;
            dx * dx + dy * dy <= r2
        })
    }

    fn insert(&mut self, p: [f64; 2]) {
        self.cells[self.grid.index(p)] = Some(p);
        self.points.push(p);
    }
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    let dx = torus_delta(a[0], b[0]);
    let dy = torus_delta(a[1], b[1]);
    dx * dx + dy * dy
}

/// Runs RSA at radius r until `limit` points or coverage.
fn rsa(r: f64, limit: usize, rng: &mut Stream) -> Vec<[f64; 2]> {
    let mut g = Accepted::new(r);
    let k = g.grid.k();
    let mut side = 1.0 / k as f64;
    // Active cells by their lower-left corners.
    let mut active: Vec<[f64; 2]> = (0..k * k)
        .map(|c| [(c / k) as f64 * side, (c % k) as f64 * side])
        .collect();
    for _level in 0..=MAX_LEVEL {
        let darts = active.len();
        for _ in 0..darts {
            if active.is_empty() || g.points.len() >= limit {
                break;
            }
            let c = below(rng, active.len() as u64) as usize;
            let [x, y] = active[c];
            let p = [x + side * uniform(rng), y + side * uniform(rng)];
            let p = [
                p[0].min(1.0 - f64::EPSILON / 2.0),
                p[1].min(1.0 - f64::EPSILON / 2.0),
            ];
            if g.conflicts(p) {
                if g.covered(x, y, side) {
                    active.swap_remove(c);
                }
            } else {
                g.insert(p);
                active.swap_remove(c);
            }
        }
        if active.is_empty() || g.points.len() >= limit {
            break;
        }
        // Split every active cell in four; keep the children not covered.
        let half = side / 2.0;
        let mut next = Vec::with_capacity(active.len() * 2);
        for &[x, y] in &active {
            for [cx, cy] in [[x, y], [x + half, y], [x, y + half], [x + half, y + half]] {
                if !g.covered(cx, cy, half) {
                    next.push([cx, cy]);
                }
            }
        }
        active = next;
        side = half;
    }
    g.points
}

/// A maximal Poisson-disk set of radius r on T²: RSA until no uncovered
/// region remains (to cells of side 2^−40/k). The number of points is random.
pub fn maximal(r: f64, rng: &mut Stream) -> PointSet {
    let pts = rsa(r, usize::MAX, rng);
    PointSet::from_points(pts)
}

impl TorusSampler for PoissonDisk {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("poisson-disk:rho={}", crate::params::num(self.rho))
    }
    fn dim(&self) -> usize {
        2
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
        // §7.3: bounded below by a constant (Torquato et al.: about 1/20).
        Some(ProfileClass::Constant)
    }
}

impl PoissonDisk {
    /// One realization without the cache ([`TorusSampler::sample`] caches it).
    pub fn generate(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        let r = self.rho * r_max(n);
        let pts = rsa(r, n, rng);
        if pts.len() < n {
            return Err(Error::param(
                Param::sampler_key("poisson-disk", "rho"),
                self.rho,
                format!(
                    "the torus was covered after {} of N = {n} points (a maximal set at this radius); use a smaller rho",
                    pts.len()
                ),
            ));
        }
        Ok(PointSet::from_points(pts))
    }
}

/// The registry entry: Fig. 4(d), constant bounds 1/20 and 1.75.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "poisson-disk",
    summary: "Poisson disk by exact RSA (Gamito & Maddock 2009), d = 2",
    keys: &[RHO_KEY],
    valid_n: "any N >= 1 that fits at rho",
    dims: Dims::Only(2),
    cost: Cost::Fast,
    cache: Some(VERSION),
    paper: Some(|| {
        PaperBounds::new(
            "4(d)",
            SpectralProfile::constant(1.0 / 20.0),
            SpectralProfile::constant(1.75),
        )
    }),
    slope: FLOOR_UNDER_RAMP,
    build: |spec, _| {
        Ok(Box::new(PoissonDisk {
            rho: rho_key(spec)?,
        }))
    },
};

/// The default relative radius ρ = r/r_max.
pub const DEFAULT_RHO: f64 = 0.7;

/// The packing fraction at which random sequential addition of disks jams
/// (Hinrichsen, Feder & Jøssang, J. Stat. Phys. 44, 1986: 0.5472;
/// tests/poisson_disk.rs measures it).
pub const JAMMING_FRACTION: f64 = 0.547;

/// The packing fraction of N disks of diameter r = ρ·r_max in unit area:
/// N·π(r/2)² = πρ²/(2√3), 1 at ρ = 1 scaled by the hexagonal density π/(2√3).
pub fn packing_fraction(rho: f64) -> f64 {
    std::f64::consts::PI * rho * rho / (2.0 * 3f64.sqrt())
}

/// The key `rho` = r/r_max of both Poisson-disk samplers (T² and S²).
pub const RHO_KEY: Key = Key {
    name: "rho",
    default: "0.7", // DEFAULT_RHO
    allowed: "r/r_max, r_max the spacing of the densest packing, 0 < rho < 1",
};

/// The key `rho` of a Poisson-disk spec (default 0.7), checked to lie in (0, 1).
pub(crate) fn rho_key(spec: &mut Spec) -> Result<f64> {
    let rho = spec.f64("rho", DEFAULT_RHO)?;
    if !(rho > 0.0 && rho < 1.0) {
        return Err(Error::param(
            Param::sampler_key("poisson-disk", "rho"),
            crate::params::num(rho),
            "a relative radius with 0 < rho < 1",
        ));
    }
    Ok(rho)
}

/// How both Poisson-disk samplers' slopes are judged.
pub const FLOOR_UNDER_RAMP: SlopeCheck = SlopeCheck {
    rule: SlopeRule::FloorUnderRamp { steeper_by: 0.35 },
    reason: "its constant profile is a floor of ~0.08 under a ramp up to ~√N: until the \
             integrand's spectrum sits in the floor, the ramp makes the variance fall faster \
             than N^−1 (−1.19 to −1.27 over the quick recipe's N), towards −1 from below",
};
