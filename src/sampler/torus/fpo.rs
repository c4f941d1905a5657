//! Farthest-point optimization (FPO): Schlömer, Heck & Deussen,
//! "Farthest-point optimized point sets with maximized minimum distance",
//! High Performance Graphics 2011, on T².
//!
//! One full iteration moves every point once, in index order: the point is
//! removed and re-inserted at the farthest point of the others, the centre
//! of their largest empty circle. That centre is the Voronoi vertex farthest
//! from its sites (equivalently the largest Delaunay circumcircle, Schlömer
//! et al. §3). The Voronoi diagram is kept exactly and periodically, cell by
//! cell, with [`crate::domain::power_diagram`] (all weights zero): removing a
//! point changes only the cells of its Delaunay neighbours and inserting it
//! only those of its new neighbours, so each move recomputes about a dozen
//! cells. The vertices wait in a max-heap by empty-circle radius, with lazy
//! deletion: an entry counts only while its cell has not been recomputed
//! since it was pushed. This replaces the paper's dynamic Delaunay
//! triangulation by the dual structure; the moves are the same.
//!
//! Distances are normalized by d_max = √(2/(√3 N)), the spacing of the
//! hexagonal packing (as in the paper): δ_X is the global minimum distance
//! over d_max, δ̄_X the mean nearest-neighbour distance over d_max. The
//! paper's Fig. 1 reaches δ_X = 0.925, δ̄_X = 0.932 after 63 iterations at
//! N = 1024.
//!
//! Termination (documented behaviour): iterate until an iteration raises
//! δ̄_X by less than `tol` (default 10⁻⁴; δ̄_X rises monotonically, §4.1 of
//! the paper), at most `iterations` times (default 200). Reaching the budget
//! first is an error naming the δ̄_X reached; N is always exact.

use crate::domain::PointSet;
use crate::domain::power_diagram::{
    Cell, SELF_EDGE, Scratch, SiteGrid, power_cell_with, power_diagram,
};
use crate::domain::torus::wrap;
use crate::error::{Error, Param, Result};
use crate::rng::{Stream, uniform};
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Family, Key, SlopeCheck, SlopeRule, TorusDescriptor,
};
use crate::sampler::torus::poisson_disk::r_max;
use crate::sampler::{TorusSampler, check_positive, spec_with};
use crate::theory::ProfileClass;
use crate::theory::bounds::PaperBounds;
use crate::theory::profile::SpectralProfile;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The generator's version in the realization caches: change it whenever
/// a change of the algorithm changes the points it makes.
const VERSION: &str = "fpo-1";

/// Farthest-point optimization on T².
#[derive(Debug, Clone, Copy)]
pub struct Fpo {
    /// The budget of full iterations.
    pub iterations: usize,
    /// Convergence: the smallest rise of δ̄_X per iteration that continues.
    pub tol: f64,
}

impl Default for Fpo {
    fn default() -> Self {
        Fpo {
            iterations: 200,
            tol: 1e-4,
        }
    }
}

/// What an FPO run reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FpoReport {
    /// Full iterations run.
    pub iterations: usize,
    /// The normalized global minimum distance δ_X.
    pub min_distance: f64,
    /// The normalized mean nearest-neighbour distance δ̄_X.
    pub mean_min_distance: f64,
}

/// A Voronoi vertex in the heap: squared empty-circle radius, owning cell,
/// that cell's version when it was pushed, and the vertex's position.
#[derive(Debug, Clone, Copy)]
struct Vertex {
    r2: f64,
    cell: u32,
    version: u32,
    at: [f64; 2],
}

impl PartialEq for Vertex {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Vertex {}
impl PartialOrd for Vertex {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Vertex {
    fn cmp(&self, o: &Self) -> Ordering {
        // Ties broken by cell and version: the order is total and
        // deterministic.
        self.r2
            .total_cmp(&o.r2)
            .then(self.cell.cmp(&o.cell))
            .then(self.version.cmp(&o.version))
    }
}

struct State {
    sites: Vec<[f64; 2]>,
    grid: SiteGrid,
    cells: Vec<Cell>,
    version: Vec<u32>,
    heap: BinaryHeap<Vertex>,
    scratch: Scratch,
}

impl State {
    fn recompute(&mut self, j: usize) {
        let cell = &mut self.cells[j];
        power_cell_with(
            &mut self.scratch,
            j,
            &self.sites,
            None,
            0.0,
            &self.grid,
            cell,
        );
        self.version[j] += 1;
        self.push(j);
    }

    fn push(&mut self, j: usize) {
        let s = self.sites[j];
        for v in &self.cells[j].vertices {
            self.heap.push(Vertex {
                r2: v[0] * v[0] + v[1] * v[1],
                cell: j as u32,
                version: self.version[j],
                at: [wrap(s[0] + v[0]), wrap(s[1] + v[1])],
            });
        }
    }

    fn neighbors(&self, i: usize) -> Vec<usize> {
        let mut v: Vec<usize> = self.cells[i]
            .labels
            .iter()
            .filter(|l| l.site != SELF_EDGE && l.site as usize != i)
            .map(|l| l.site as usize)
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Moves point i to the farthest point of the others.
    fn move_point(&mut self, i: usize) {
        let old = self.neighbors(i);
        self.grid.remove(i, self.sites[i]);
        self.version[i] += 1;
        for &j in &old {
            self.recompute(j);
        }
        let target = loop {
            let Some(v) = self.heap.pop() else {
                unreachable!("the heap holds every vertex of every live cell");
            };
            let c = v.cell as usize;
            if c != i && self.version[c] == v.version {
                break v.at;
            }
        };
        self.sites[i] = target;
        self.grid.insert(i, target);
        self.recompute(i);
        for j in self.neighbors(i) {
            self.recompute(j);
        }
    }

    /// Rebuilds the heap from the current cells (drops the stale entries).
    fn rebuild_heap(&mut self) {
        self.heap.clear();
        for j in 0..self.sites.len() {
            self.push(j);
        }
    }

    /// (δ_X, δ̄_X) from the Voronoi neighbours: a nearest neighbour is a
    /// Delaunay neighbour.
    fn distances(&self) -> (f64, f64) {
        let n = self.sites.len();
        let d_max = r_max(n);
        let mut min = f64::INFINITY;
        let mut sum = 0.0;
        for (i, c) in self.cells.iter().enumerate() {
            let nn = c
                .labels
                .iter()
                .filter(|l| l.site as usize != i)
                .map(|l| l.offset[0].hypot(l.offset[1]))
                .fold(f64::INFINITY, f64::min);
            min = min.min(nn);
            sum += nn;
        }
        (min / d_max, sum / n as f64 / d_max)
    }
}

impl Fpo {
    /// One realization without the cache, with what the run reached.
    pub fn generate_with_report(
        &self,
        n: usize,
        rng: &mut Stream,
    ) -> Result<(PointSet, FpoReport)> {
        check_positive(n)?;
        crate::sampler::check_optimizer_memory("fpo", n, 4096.0)?;
        let sites: Vec<[f64; 2]> = (0..n).map(|_| [uniform(rng), uniform(rng)]).collect();
        if n < 3 {
            // No Delaunay triangle to move into: the set is as spread as the
            // torus allows only by symmetry; FPO leaves it as it is.
            let report = FpoReport {
                iterations: 0,
                min_distance: f64::NAN,
                mean_min_distance: f64::NAN,
            };
            return Ok((PointSet::from_points(sites), report));
        }
        // The starting cells are the Voronoi diagram's (the same cells the
        // moves recompute one by one: the same grid, the same function).
        let cells = power_diagram(&sites, None);
        let mut st = State {
            grid: SiteGrid::new(&sites),
            sites,
            cells,
            version: vec![0; n],
            heap: BinaryHeap::new(),
            scratch: Scratch::default(),
        };
        st.rebuild_heap();
        let mut last = st.distances().1;
        for it in 1..=self.iterations {
            for i in 0..n {
                st.move_point(i);
            }
            st.rebuild_heap();
            let (min, mean) = st.distances();
            if mean - last < self.tol {
                let report = FpoReport {
                    iterations: it,
                    min_distance: min,
                    mean_min_distance: mean,
                };
                return Ok((PointSet::from_points(st.sites), report));
            }
            last = mean;
        }
        Err(Error::param(
            Param::sampler_key("fpo", "iterations"),
            self.iterations,
            format!(
                "FPO had not converged after {} iterations (mean minimum distance {last:.4} of d_max, still rising by {} or more); raise fpo:iterations",
                self.iterations, self.tol
            ),
        ))
    }
}

impl TorusSampler for Fpo {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        let d = Fpo::default();
        spec_with(
            "fpo",
            &[
                ("iterations", self.iterations as f64, d.iterations as f64),
                ("tol", self.tol, d.tol),
            ],
        )
    }
    fn dim(&self) -> usize {
        2
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        self.generate_with_report(n, rng).map(|r| r.0)
    }
    fn homogeneous(&self) -> bool {
        true
    }
    fn profile(&self) -> Option<ProfileClass> {
        // Fig. 4: bounded by constants (γ_l = 0.006935, γ_u = 3.78).
        Some(ProfileClass::Constant)
    }
}

/// The registry entry: Fig. 4(g), constant bounds 0.006935 and 3.78.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "fpo",
    summary: "farthest-point optimization (Schlömer et al. 2011), d = 2",
    keys: &[
        Key {
            name: "iterations",
            default: "200",
            allowed: "full passes over the points, an integer from 1 to 1000000",
        },
        Key {
            name: "tol",
            default: "1e-4",
            allowed: "the smallest rise of the mean min distance per pass, 0 < tol < 1",
        },
    ],
    valid_n: "any N >= 1",
    dims: Dims::Only(2),
    cost: Cost::Optimizing,
    family: Family::Paper,
    cache: Some(VERSION),
    paper: Some(|| {
        PaperBounds::new(
            "4(g)",
            SpectralProfile::constant(0.006935),
            SpectralProfile::constant(3.78),
        )
    }),
    slope: SlopeCheck {
        rule: SlopeRule::NotChecked,
        reason: "its constant floor (~0.007, Fig. 4's γ_l = 0.006935) is reached only beyond \
                 ~0.3√N; below N ≈ 256 the lowest frequencies sit on the ramp of a nearly \
                 hexagonal set, so at the quick recipe's N the rate is not yet −1 (the Gaussian \
                 fits −0.52 ± 0.14, the disk −1.29 ± 0.07) and no slope check would be honest; \
                 the E–10 ratios are checked",
    },
    build: |spec, _| {
        let d = Fpo::default();
        Ok(Box::new(Fpo {
            iterations: spec.count("iterations", d.iterations, 1_000_000)?,
            tol: spec.within("tol", d.tol, 0.0, 1.0)?,
        }))
    },
};
