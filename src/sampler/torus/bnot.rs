//! Blue noise through optimal transport (BNOT): de Goes, Breeden,
//! Ostromoukhov & Desbrun, ACM TOG 31(6), SIGGRAPH Asia 2012, on T².
//!
//! A capacity-constrained Voronoi tessellation is a power diagram whose cells
//! all have area 1/N (de Goes et al. §3: the weights are the Kantorovich
//! potentials of the optimal transport from the uniform density to the N
//! sites). BNOT minimizes the transport energy E(X, W) = Σ_i ∫_{V_i^W} |x −
//! x_i|² dx over positions X, with the weights W solving the capacity
//! constraint |V_i^W| = 1/N at every step, by alternating
//! - the weights: Newton's method on the concave dual of the transport
//!   problem, whose gradient is 1/N − |V_i| and whose Hessian is the graph
//!   Laplacian with coefficients |e_ij| / (2|x_i − x_j|) over the shared edges
//!   e_ij (de Goes et al. §4.1); the linear system is solved by
//!   Jacobi-preconditioned conjugate gradients, and the step is damped as in
//!   Kitagawa, Mérigot & Thibert (JEMS 2019), whose damped Newton converges:
//!   a step is halved until every cell keeps at least half the smallest area
//!   it had (and at most 1/(2N)) and the gradient's norm falls by the factor
//!   1 − s/2;
//! - the positions: a Lloyd step, each site to the centroid of its power
//!   cell, which is the gradient step ∂E/∂x_i = 2|V_i|(x_i − b_i) of §4.2.
//!
//! Power cells come from [`crate::domain::power_diagram`], exact and periodic.
//! It starts from white noise with zero weights.
//!
//! Termination (documented behaviour):
//! - inside each outer iteration, Newton runs until max_i |N|V_i| − 1| ≤
//!   10⁻³ (warm-started from the previous weights);
//! - the outer loop stops when the RMS Lloyd displacement falls below
//!   `move_tol` of the mean spacing 1/√N (default 10⁻², key `move_tol`),
//!   within a budget of outer iterations (key `iterations`, default 400).
//!   The default is a measured choice, not the paper's (which gives none):
//!   at 10⁻² (about 15 iterations at any N) the radial spectrum peaks at 3.4
//!   near ρ = 1.06√N, as the paper's Fig. 4 upper bound γ_u = 3 expects;
//!   run on to 10⁻³ (150–270 iterations) the sets grow hexagonal domains
//!   and the peak rises to 6.8 with a second one at 1.9√N (N = 256, 20
//!   realizations);
//! - a final Newton solve then brings every cell area to 1/N within the
//!   relative tolerance `tol` (default 10⁻⁹; key `tol`).
//!
//! If the outer loop reaches its budget, or Newton cannot meet a tolerance in
//! 60 steps, `sample` fails with an error that says what was reached; it never
//! returns a different N or an unconverged set silently.

use crate::domain::PointSet;
use crate::domain::power_diagram::{Cell, power_diagram};
use crate::domain::torus::wrap;
use crate::error::{Error, Param, Result};
use crate::rng::{Stream, uniform};
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Family, Key, SlopeCheck, TorusDescriptor,
};
use crate::sampler::{TorusSampler, check_positive, spec_with};
use crate::theory::ProfileClass;
use crate::theory::bounds::PaperBounds;
use crate::theory::profile::SpectralProfile;

/// The generator's version in the realization caches: change it whenever
/// a change of the algorithm changes the points it makes.
const VERSION: &str = "bnot-1";

/// BNOT on T²: capacity-constrained power diagrams by Newton and Lloyd steps.
#[derive(Debug, Clone, Copy)]
pub struct Bnot {
    /// The budget of outer (Lloyd) iterations.
    pub iterations: usize,
    /// The final relative tolerance on the cell areas, max_i |N|V_i| − 1|.
    pub tol: f64,
    /// The RMS Lloyd displacement, in units of the spacing 1/√N, at which
    /// the positions count as converged.
    pub move_tol: f64,
}

impl Default for Bnot {
    fn default() -> Self {
        Bnot {
            iterations: 400,
            tol: 1e-9,
            move_tol: MOVE_TOL,
        }
    }
}

/// The RMS Lloyd displacement, in units of 1/√N, at which the positions are converged.
pub const MOVE_TOL: f64 = 1e-2;
/// The relative area tolerance of the Newton solves inside the outer loop.
const INNER_TOL: f64 = 1e-3;
/// Newton steps allowed per solve.
const NEWTON_STEPS: usize = 60;

/// What a BNOT run reached, for the tests and the error messages.
#[derive(Debug, Clone, PartialEq)]
pub struct BnotReport {
    /// The final weights (with the points, they give the power diagram).
    pub weights: Vec<f64>,
    /// Outer iterations run.
    pub iterations: usize,
    /// The last RMS displacement, in units of 1/√N.
    pub displacement: f64,
    /// The final max_i |N|V_i| − 1|.
    pub area_error: f64,
    /// Newton steps in all.
    pub newton_steps: usize,
}

fn area_error(cells: &[Cell], n: usize) -> f64 {
    cells
        .iter()
        .map(|c| (c.area * n as f64 - 1.0).abs())
        .fold(0.0, f64::max)
}

fn gradient(cells: &[Cell], n: usize) -> Vec<f64> {
    cells.iter().map(|c| 1.0 / n as f64 - c.area).collect()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The Laplacian of the power diagram: per cell, (neighbour, coefficient).
fn laplacian(cells: &[Cell]) -> Vec<Vec<(u32, f64)>> {
    cells
        .iter()
        .enumerate()
        .map(|(i, c)| {
            c.edges(i)
                .into_iter()
                .map(|e| (e.neighbor, e.length / (2.0 * e.distance)))
                .collect()
        })
        .collect()
}

/// Solves L δ = b (b summing to 0) by Jacobi-preconditioned conjugate
/// gradients in the complement of the constants, to relative residual 1e-12.
fn solve_laplacian(l: &[Vec<(u32, f64)>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let apply = |x: &[f64], out: &mut [f64]| {
        for (i, row) in l.iter().enumerate() {
            let mut s = 0.0;
            for &(j, a) in row {
                s += a * (x[i] - x[j as usize]);
            }
            out[i] = s;
        }
    };
    let diag: Vec<f64> = l
        .iter()
        .map(|row| row.iter().map(|&(_, a)| a).sum::<f64>())
        .map(|d| if d > 0.0 { d } else { 1.0 })
        .collect();
    let mean = b.iter().sum::<f64>() / n as f64;
    let mut r: Vec<f64> = b.iter().map(|x| x - mean).collect();
    let mut x = vec![0.0; n];
    let mut z: Vec<f64> = r.iter().zip(&diag).map(|(r, d)| r / d).collect();
    let mut p = z.clone();
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    let target = 1e-12 * norm(&r);
    let mut q = vec![0.0; n];
    for _ in 0..4 * n + 100 {
        if norm(&r) <= target {
            break;
        }
        apply(&p, &mut q);
        let pq: f64 = p.iter().zip(&q).map(|(a, b)| a * b).sum();
        if pq <= 0.0 {
            break;
        }
        let alpha = rz / pq;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        }
        for i in 0..n {
            z[i] = r[i] / diag[i];
        }
        let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    x
}

/// Damped Newton on the weights until max_i |N|V_i| − 1| ≤ tol. Returns the
/// cells and the steps taken, or the error reached.
fn solve_weights(
    sites: &[[f64; 2]],
    w: &mut [f64],
    tol: f64,
    steps: &mut usize,
) -> std::result::Result<Vec<Cell>, f64> {
    let n = sites.len();
    let mut cells = power_diagram(sites, Some(w));
    if cells.iter().any(|c| c.area <= 0.0) {
        // Damped Newton needs every cell nonempty at the start. After a Lloyd
        // move the old weights may empty a cell; zero weights (the Voronoi
        // diagram) never do.
        w.fill(0.0);
        cells = power_diagram(sites, Some(w));
    }
    for _ in 0..NEWTON_STEPS {
        let err = area_error(&cells, n);
        if err <= tol {
            return Ok(cells);
        }
        *steps += 1;
        let g = gradient(&cells, n);
        let g_norm = norm(&g);
        let l = laplacian(&cells);
        let delta = solve_laplacian(&l, &g);
        let min_area = cells.iter().map(|c| c.area).fold(f64::INFINITY, f64::min);
        let floor = 0.5 * min_area.min(1.0 / n as f64);
        let mut s = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            let trial: Vec<f64> = w.iter().zip(&delta).map(|(w, d)| w + s * d).collect();
            let next = power_diagram(sites, Some(&trial));
            let ok_area = next.iter().all(|c| c.area >= floor);
            if ok_area && norm(&gradient(&next, n)) <= (1.0 - 0.5 * s) * g_norm {
                w.copy_from_slice(&trial);
                cells = next;
                accepted = true;
                break;
            }
            s *= 0.5;
        }
        if !accepted {
            // The gradient cannot shrink further: roundoff in the areas.
            return Err(err);
        }
    }
    let err = area_error(&cells, n);
    if err <= tol { Ok(cells) } else { Err(err) }
}

impl Bnot {
    /// One realization without the cache, with what the run reached.
    pub fn generate_with_report(
        &self,
        n: usize,
        rng: &mut Stream,
    ) -> Result<(PointSet, BnotReport)> {
        check_positive(n)?;
        crate::sampler::check_optimizer_memory("bnot", n, 1536.0)?;
        let mut sites: Vec<[f64; 2]> = (0..n).map(|_| [uniform(rng), uniform(rng)]).collect();
        let mut w = vec![0.0; n];
        let mut report = BnotReport {
            weights: Vec::new(),
            iterations: 0,
            displacement: f64::INFINITY,
            area_error: f64::INFINITY,
            newton_steps: 0,
        };
        let newton_error = |err: f64, tol: f64| {
            Error::param(
                Param::SamplerName("bnot".to_string()),
                format!("N = {n}"),
                format!(
                    "Newton's method on the weights stopped at a relative cell-area error of {err:.2e}, above {tol:.1e}; try a larger bnot:tol"
                ),
            )
        };
        while report.displacement > self.move_tol {
            if report.iterations == self.iterations {
                return Err(Error::param(
                    Param::sampler_key("bnot", "iterations"),
                    self.iterations,
                    format!(
                        "the Lloyd steps had not converged after {} iterations (RMS displacement {:.2e} of the spacing, tolerance {:.0e}); raise bnot:iterations",
                        self.iterations, report.displacement, self.move_tol
                    ),
                ));
            }
            let cells = solve_weights(
                &sites,
                &mut w,
                INNER_TOL.max(self.tol),
                &mut report.newton_steps,
            )
            .map_err(|e| newton_error(e, INNER_TOL.max(self.tol)))?;
            let mut sum2 = 0.0;
            for (s, c) in sites.iter_mut().zip(&cells) {
                *s = [wrap(s[0] + c.centroid[0]), wrap(s[1] + c.centroid[1])];
                sum2 += c.centroid[0].powi(2) + c.centroid[1].powi(2);
            }
            // RMS of |x_i − b_i| over the spacing 1/√N: √(Σ d²/N · N).
            report.displacement = sum2.sqrt();
            report.iterations += 1;
        }
        let cells = solve_weights(&sites, &mut w, self.tol, &mut report.newton_steps)
            .map_err(|e| newton_error(e, self.tol))?;
        report.area_error = area_error(&cells, n);
        report.weights = w;
        let points = PointSet::from_points(sites);
        Ok((points, report))
    }
}

impl TorusSampler for Bnot {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        let d = Bnot::default();
        spec_with(
            "bnot",
            &[
                ("iterations", self.iterations as f64, d.iterations as f64),
                ("tol", self.tol, d.tol),
                ("move_tol", self.move_tol, d.move_tol),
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
        // White-noise start and a translation-equivariant iteration.
        true
    }
    fn profile(&self) -> Option<ProfileClass> {
        // Fig. 4: bounded by quartic ramps (b = 4).
        Some(ProfileClass::Polynomial { b: 4.0 })
    }
}

/// The registry entry: Fig. 4(j), ramps of degree 4.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "bnot",
    summary: "blue noise through optimal transport (de Goes et al. 2012): capacity-constrained power diagrams, d = 2",
    keys: &[
        Key {
            name: "iterations",
            default: "400",
            allowed: "outer (Lloyd) iterations, an integer from 1 to 1000000",
        },
        Key {
            name: "tol",
            default: "1e-9",
            allowed: "the largest cell-area error, relative to 1/N, 0 < tol < 1",
        },
        Key {
            name: "move_tol",
            default: "0.01",
            allowed: "Lloyd's RMS move, in units of the spacing, 0 < move_tol < 1",
        },
    ],
    valid_n: "any N >= 1",
    dims: Dims::Only(2),
    cost: Cost::Optimizing,
    family: Family::Paper,
    cache: Some(VERSION),
    paper: Some(|| {
        PaperBounds::new(
            "4(j)",
            SpectralProfile::ramp(3.5, 0.3, 4.0),
            SpectralProfile::ramp(1.0, 3.0, 4.0),
        )
    }),
    slope: SlopeCheck::RATE,
    build: |spec, _| {
        let d = Bnot::default();
        Ok(Box::new(Bnot {
            iterations: spec.count("iterations", d.iterations, 1_000_000)?,
            tol: spec.within("tol", d.tol, 0.0, 1.0)?,
            move_tol: spec.within("move_tol", d.move_tol, 0.0, 1.0)?,
        }))
    },
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    #[test]
    fn laplacian_is_the_area_jacobian() {
        // Oracle: finite differences of the clipped areas. dA/dw_k = L e_k.
        let n = 64;
        let mut r = stream(3, "bnot-test", n as u64, 0);
        let sites: Vec<[f64; 2]> = (0..n).map(|_| [uniform(&mut r), uniform(&mut r)]).collect();
        let w = vec![0.0; n];
        let cells = power_diagram(&sites, Some(&w));
        let l = laplacian(&cells);
        let k = 5;
        let h = 1e-7;
        let mut wp = w.clone();
        wp[k] += h;
        let plus = power_diagram(&sites, Some(&wp));
        for i in 0..n {
            let fd = (plus[i].area - cells[i].area) / h;
            let an = if i == k {
                l[k].iter().map(|&(_, a)| a).sum::<f64>()
            } else {
                -l[i]
                    .iter()
                    .filter(|&&(j, _)| j as usize == k)
                    .map(|&(_, a)| a)
                    .sum::<f64>()
            };
            assert!(
                (fd - an).abs() < 1e-4 * (1.0 + an.abs()),
                "cell {i}: fd {fd} vs {an}"
            );
        }
    }
}
