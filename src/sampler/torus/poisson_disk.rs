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
//! ρ ≈ 0.78 (tests/it/poisson_disk.rs checks the jamming fraction). The sampler
//! stops at exactly N points; if the region is covered first (the set is
//! maximal with fewer points), it fails and says how many points it reached.
//! The default ρ = 0.7, at 81% of the jamming density, never failed in 100
//! realizations at any N from 16 to 4096; at ρ = 0.75, 2 in 100 failed at
//! N = 16. [`maximal`] runs to coverage at a given radius and returns however
//! many points that is.

use crate::budget::{self, bytes_of};
use crate::domain::PointSet;
use crate::domain::grid::TorusGrid;
use crate::domain::torus::torus_delta;
use crate::error::{Error, Param, Result};
use crate::params::Spec;
use crate::rng::{Stream, below, uniform};
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Family, Key, SlopeCheck, SlopeRule, TorusDescriptor,
};
use crate::sampler::{MAX_N, TorusSampler, check_positive};
use crate::theory::ProfileClass;
use crate::theory::bounds::PaperBounds;
use crate::theory::profile::SpectralProfile;
use std::collections::HashMap;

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

/// The most cells per axis of the background grid: 2^31, so that the k²
/// cell numbers fit in 62 bits and a cell's side 1/k (≥ 4.7e-10) stays far
/// above the resolution of coordinates in [0, 1) (2^−53). This bounds the
/// radius below at r = √2/2^31 ≈ 6.6e-10.
pub const MAX_CELLS_PER_AXIS: u64 = 1 << 31;

/// Grids of at most this many cells per target point are stored densely
/// (a Vec of cells, an explicit list of active cells); larger ones sparsely.
/// The default ρ = 0.7 has k² ≈ √3·N/ρ² ≈ 3.5 N cells.
const DENSE_CELLS_PER_POINT: u128 = 8;

/// The cells per axis for radius r, k = ⌈√2/r⌉ (so 1/k ≤ r/√2 and a cell
/// holds at most one point), or None when r is too small (or not finite)
/// for k ≤ [`MAX_CELLS_PER_AXIS`].
pub fn cells_per_axis(r: f64) -> Option<usize> {
    let k = (std::f64::consts::SQRT_2 / r).ceil();
    (k.is_finite() && k <= MAX_CELLS_PER_AXIS as f64).then(|| (k as usize).max(1))
}

/// True when the grid of k² cells is stored densely for `limit` points.
fn dense(k: usize, limit: usize) -> bool {
    (k as u128) * (k as u128) <= DENSE_CELLS_PER_POINT * limit as u128 + 4096
}

/// The peak bytes of the RSA with k cells per axis and `limit` points, an
/// estimate: dense, the cells ([f64; 2], NaN when empty: 16 bytes each), the active
/// list (16 bytes a cell) and the first split's list (capacity twice the
/// active cells, 32 bytes a cell); sparse, about 4 hash entries of ~48
/// bytes per point (cells, moved active entries). Both: the points
/// (16 bytes each) and the point set made of them.
pub fn memory_estimate(k: usize, limit: usize) -> f64 {
    let points = 32.0 * limit as f64;
    if dense(k, limit) {
        (k as f64) * (k as f64) * (16.0 + 16.0 + 32.0) + points
    } else {
        limit as f64 * 4.0 * 48.0 + points
    }
}

/// Which cell holds which accepted point: a Vec of k² cells
/// ([`DenseCells`]), or for a large sparse grid a map from the occupied
/// cells' numbers ([`SparseCells`]). Generic, so the dense default pays no
/// dispatch in its inner loop.
trait Cells {
    fn new(k: usize) -> Self;
    fn get(&self, c: usize) -> Option<[f64; 2]>;
    fn set(&mut self, c: usize, p: [f64; 2]);
}

/// Every cell's point, NaN in an empty cell: 16 bytes a cell against an
/// `Option`'s 24, since a dart's test reads a 5 × 5 block of cells at a
/// random place (the cache misses are most of RSA's time at large N).
struct DenseCells(Vec<[f64; 2]>);

impl Cells for DenseCells {
    fn new(k: usize) -> Self {
        DenseCells(vec![[f64::NAN; 2]; k * k])
    }
    #[inline]
    fn get(&self, c: usize) -> Option<[f64; 2]> {
        let p = self.0[c];
        (!p[0].is_nan()).then_some(p)
    }
    #[inline]
    fn set(&mut self, c: usize, p: [f64; 2]) {
        self.0[c] = p;
    }
}

struct SparseCells(HashMap<usize, [f64; 2]>);

impl Cells for SparseCells {
    fn new(_k: usize) -> Self {
        SparseCells(HashMap::new())
    }
    #[inline]
    fn get(&self, c: usize) -> Option<[f64; 2]> {
        self.0.get(&c).copied()
    }
    #[inline]
    fn set(&mut self, c: usize, p: [f64; 2]) {
        self.0.insert(c, p);
    }
}

/// A list of active cells by their lower-left corners, with
/// `Vec::swap_remove`'s semantics.
trait ActiveList {
    fn len(&self) -> usize;
    fn get(&self, c: usize) -> [f64; 2];
    fn swap_remove(&mut self, c: usize);
}

impl ActiveList for Vec<[f64; 2]> {
    #[inline]
    fn len(&self) -> usize {
        Vec::len(self)
    }
    #[inline]
    fn get(&self, c: usize) -> [f64; 2] {
        self[c]
    }
    #[inline]
    fn swap_remove(&mut self, c: usize) {
        Vec::swap_remove(self, c);
    }
}

/// The level-0 active list of a sparse grid: it stands for the list of all
/// k² cells in order, cell c at [(c / k)·s, (c mod k)·s], s = 1/k, and
/// stores only the entries that removals moved: the same list, element for
/// element, so the darts and points are those of the dense form.
struct LazyActive {
    len: usize,
    k: usize,
    side: f64,
    moved: HashMap<usize, [f64; 2]>,
}

impl ActiveList for LazyActive {
    fn len(&self) -> usize {
        self.len
    }
    #[inline]
    fn get(&self, c: usize) -> [f64; 2] {
        self.moved.get(&c).copied().unwrap_or([
            (c / self.k) as f64 * self.side,
            (c % self.k) as f64 * self.side,
        ])
    }
    fn swap_remove(&mut self, c: usize) {
        let last = self.len - 1;
        if c != last {
            let v = self.get(last);
            self.moved.insert(c, v);
        }
        self.moved.remove(&last);
        self.len = last;
    }
}

/// The accepted points in a toroidal cell grid of at most one point per cell.
struct Accepted<C> {
    grid: TorusGrid,
    r: f64,
    cells: C,
    points: Vec<[f64; 2]>,
}

impl<C: Cells> Accepted<C> {
    fn new(r: f64, k: usize) -> Self {
        Accepted {
            grid: TorusGrid::new(k),
            r,
            cells: C::new(k),
            points: Vec::new(),
        }
    }

    fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        self.grid.cell(p)
    }

    /// Points in the cells within `reach` cells of (i, j), toroidally.
    fn near(&self, i: usize, j: usize, reach: usize, mut f: impl FnMut([f64; 2]) -> bool) -> bool {
        self.grid
            .any_near(i, j, reach, |c| self.cells.get(c).is_some_and(&mut f))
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
        self.cells.set(self.grid.index(p), p);
        self.points.push(p);
    }
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    let dx = torus_delta(a[0], b[0]);
    let dy = torus_delta(a[1], b[1]);
    dx * dx + dy * dy
}

/// Runs RSA at radius r with k cells per axis ([`cells_per_axis`]) until
/// `limit` points or coverage, on a dense or a sparse grid (the same points).
fn rsa(r: f64, k: usize, limit: usize, dense: bool, rng: &mut Stream) -> Result<Vec<[f64; 2]>> {
    let side = 1.0 / k as f64;
    if dense {
        let active: Vec<[f64; 2]> = (0..k * k)
            .map(|c| [(c / k) as f64 * side, (c % k) as f64 * side])
            .collect();
        rsa_on(Accepted::<DenseCells>::new(r, k), active, side, limit, rng)
    } else {
        let active = LazyActive {
            len: k * k,
            k,
            side,
            moved: HashMap::new(),
        };
        rsa_on(Accepted::<SparseCells>::new(r, k), active, side, limit, rng)
    }
}

/// One level's darts: as many as there are active cells, until `limit`
/// points or no active cell. True when done (either).
fn throw<C: Cells>(
    g: &mut Accepted<C>,
    active: &mut impl ActiveList,
    side: f64,
    limit: usize,
    rng: &mut Stream,
) -> bool {
    let darts = active.len();
    for _ in 0..darts {
        if active.len() == 0 || g.points.len() >= limit {
            break;
        }
        let c = below(rng, active.len() as u64) as usize;
        let [x, y] = active.get(c);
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
    active.len() == 0 || g.points.len() >= limit
}

/// Every active cell split in four, the children not covered kept. (A
/// sparse level-0 list gets here only after k² darts: a maximal set of a
/// huge grid, checked against the budget first.)
fn split<C: Cells>(g: &Accepted<C>, active: &impl ActiveList, side: f64) -> Result<Vec<[f64; 2]>> {
    let len = active.len();
    budget::check_memory(
        Param::sampler_key("poisson-disk", "rho"),
        format!("r = {:e}", g.r),
        bytes_of::<[f64; 2]>(4.0 * len as f64),
        &format!("splitting {len} active cells"),
    )?;
    let half = side / 2.0;
    let mut next = Vec::with_capacity(len * 2);
    for c in 0..len {
        let [x, y] = active.get(c);
        for [cx, cy] in [[x, y], [x + half, y], [x, y + half], [x + half, y + half]] {
            if !g.covered(cx, cy, half) {
                next.push([cx, cy]);
            }
        }
    }
    Ok(next)
}

/// Level 0 on `level0`, then levels 1..=MAX_LEVEL on split lists.
fn rsa_on<C: Cells>(
    mut g: Accepted<C>,
    mut level0: impl ActiveList,
    side: f64,
    limit: usize,
    rng: &mut Stream,
) -> Result<Vec<[f64; 2]>> {
    if throw(&mut g, &mut level0, side, limit, rng) {
        return Ok(g.points);
    }
    let mut active = split(&g, &level0, side)?;
    let mut side = side / 2.0;
    for _level in 1..=MAX_LEVEL {
        if throw(&mut g, &mut active, side, limit, rng) {
            break;
        }
        active = split(&g, &active, side)?;
        side /= 2.0;
    }
    Ok(g.points)
}

/// The grid of radius r for `limit` points, checked: its size against
/// [`MAX_CELLS_PER_AXIS`], its memory against the budget.
fn grid_for(r: f64, limit: usize, rho: f64, n: usize) -> Result<usize> {
    let key = Param::sampler_key("poisson-disk", "rho");
    let Some(k) = cells_per_axis(r) else {
        let r_min = std::f64::consts::SQRT_2 / MAX_CELLS_PER_AXIS as f64;
        return Err(Error::param(
            key,
            crate::params::num(rho),
            format!(
                "rho = {rho:e} gives a disk radius r = {r:.1e} at N = {n}, below the {r_min:.1e} \
                 the background grid resolves (at most 2^31 cells per axis); use rho >= {:.1e} \
                 (or white noise, which tiny disks approach)",
                r_min / r_max(n.max(1))
            ),
        ));
    };
    budget::check_memory(
        key,
        crate::params::num(rho),
        memory_estimate(k, limit),
        &format!("Poisson disk's grid of {k}² cells for N = {n}"),
    )?;
    Ok(k)
}

/// A maximal Poisson-disk set of radius r on T²: RSA until no uncovered
/// region remains (to cells of side 2^−40/k). The number of points is random.
/// Fails when r is below the grid's resolution ([`MAX_CELLS_PER_AXIS`]) or
/// the grid is over the memory budget.
pub fn maximal(r: f64, rng: &mut Stream) -> Result<PointSet> {
    // A maximal set has at most 1/(π(r/2)²) points (disjoint disks of radius r/2).
    let most = (4.0 / (std::f64::consts::PI * r * r)).min(MAX_N as f64) as usize;
    let k = grid_for(r, most, r, most)?;
    let pts = rsa(r, k, usize::MAX, dense(k, most), rng)?;
    Ok(PointSet::from_points(pts))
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
        let k = grid_for(r, n, self.rho, n)?;
        let pts = rsa(r, k, n, dense(k, n), rng)?;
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
    family: Family::Paper,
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
/// tests/it/poisson_disk.rs measures it).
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    /// The sparse grid stands for the dense one element for element, so both
    /// draw the same darts: oracle, the dense form (the algorithm as it was
    /// before the sparse form existed), bit for bit, at N points and run to
    /// coverage (which goes through the split of a sparse level-0 list).
    #[test]
    fn sparse_and_dense_grids_give_the_same_points() {
        for (rho, n) in [(0.7, 64), (0.3, 100), (0.05, 40), (0.75, 16)] {
            let r = rho * r_max(n);
            let k = cells_per_axis(r).unwrap();
            for t in 0..4 {
                let a = rsa(r, k, n, true, &mut stream(9, "pd", n as u64, t)).unwrap();
                let b = rsa(r, k, n, false, &mut stream(9, "pd", n as u64, t)).unwrap();
                assert_eq!(a, b, "rho {rho}, N {n}, trial {t}");
            }
        }
        let r = 0.08;
        let k = cells_per_axis(r).unwrap();
        let a = rsa(r, k, usize::MAX, true, &mut stream(9, "max", 0, 0)).unwrap();
        let b = rsa(r, k, usize::MAX, false, &mut stream(9, "max", 0, 0)).unwrap();
        assert!(a.len() > 50);
        assert_eq!(a, b);
    }

    #[test]
    fn tiny_radii_are_refused_not_overflowed() {
        for rho in [1e-10, 1e-12, 1e-20, 1e-300, 5e-324] {
            let e = PoissonDisk { rho }
                .generate(16, &mut stream(1, "pd", 16, 0))
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("invalid sampler key poisson-disk:rho"), "{e}");
            assert!(e.contains("use rho >= 2.5e-9"), "{e}");
            assert!(!e.contains("covered"), "{e}");
        }
        // √2/r ≤ 2^31 at rho = 2.5e-9, N = 16: r = 2.5e-9·0.2686 = 6.7e-10 ≥ 6.59e-10.
        assert!(cells_per_axis(2.5e-9 * r_max(16)).is_some());
    }

    #[test]
    fn small_radii_take_memory_by_points_not_by_cells() {
        // rho = 1e-4, N = 16: k = ⌈√2/(1e-4·r_max)⌉, r_max = √(2/(√3·16)):
        // 52 643 cells per axis (computed in Python),
        // 2.8e9 cells: 66 GB dense; sparse, about 16·(4·48 + 32) bytes.
        let k = cells_per_axis(1e-4 * r_max(16)).unwrap();
        assert_eq!(k, 52_643);
        assert!(!dense(k, 16));
        assert!(memory_estimate(k, 16) < 1e4);
        let p = PoissonDisk { rho: 1e-4 }
            .generate(16, &mut stream(1, "pd", 16, 0))
            .unwrap();
        assert_eq!(p.len(), 16);
    }
}
